"""The seed corpus of the `state` fuzz target (fuzz/fuzz_targets/state.rs): real FMU states of every
model, interface and law, taken through fmpy from the packed FMUs, each written as the target's
input: the model selector byte, then the postcard payload (the serialized state without its
16-byte header and 4-byte CRC, which the target puts back).

    python fuzz/seeds.py <fmu dir> <corpus dir>
"""

import os
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave

# selector byte of fuzz_targets/state.rs: (model, Model Exchange)
SELECTORS = {("SphericalRobot", False): 0, ("SphericalRobot", True): 1, ("HsmcController", False): 2,
             ("PlanarMotion", False): 3, ("ArcGuidance", False): 4}


def states(fmu_path, model, me, setup):
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(fmu_path)
    cls = FMU2Model if me else FMU2Slave
    fmu = cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=model, instanceName="seed")
    fmu.instantiate()
    for name, value in setup.items():
        (fmu.setInteger if isinstance(value, int) else fmu.setReal)([vr[name]], [value])
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    inputs = [v.valueReference for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    out = []
    if me:
        fmu.newDiscreteStates()
        out.append(fmu.serializeFMUstate(fmu.getFMUstate()))
        fmu.enterContinuousTimeMode()
        fmu.setReal(inputs, [0.1] * len(inputs))
        fmu.setTime(0.01)
        out.append(fmu.serializeFMUstate(fmu.getFMUstate()))
    else:
        out.append(fmu.serializeFMUstate(fmu.getFMUstate()))
        t = 0.0
        for k in range(1500):
            fmu.setReal(inputs, [0.05 * ((k % 7) - 3)] * len(inputs))
            fmu.doStep(t, 1e-3)
            t += 1e-3
            if k in (10, 400, 1499):
                out.append(fmu.serializeFMUstate(fmu.getFMUstate()))
    fmu.terminate()
    fmu.freeInstance()
    return [bytes(s)[16:-4] for s in out]


def main():
    fmus, corpus = sys.argv[1], sys.argv[2]
    os.makedirs(corpus, exist_ok=True)
    cases = [("SphericalRobot", False, {}), ("SphericalRobot", True, {}), ("PlanarMotion", False, {}), ("ArcGuidance", False, {})]
    cases += [("HsmcController", False, {"law": law}) for law in range(4)]
    n = 0
    for model, me, setup in cases:
        for k, payload in enumerate(states(os.path.join(fmus, f"{model}.fmu"), model, me, setup)):
            tag = "-".join([model, "me" if me else "cs"] + [f"{a}{b}" for a, b in setup.items()] + [str(k)])
            with open(os.path.join(corpus, tag), "wb") as f:
                f.write(bytes([SELECTORS[(model, me)]]) + payload)
            n += 1
    print(f"fuzz/seeds.py: {n} seed states in {corpus}")


if __name__ == "__main__":
    main()
