"""The FMUs in the real OpenModelica OMSimulator, as shipped: a manual check (CI cannot fetch
OMSimulator's source, and its PyPI package downloads binaries at install time).

Run with the Python of an environment where OMSimulator's own Python package imports (`from
OMSimulator import OMSimulator`; built from OMSimulator's public source, which this project does
not carry):

    python tests/manual/omsimulator_check.py target/fmu

It checks, and prints what it measured:
1. AttitudeLoop.ssp as shipped (plant and law-2 controller, OMSimulator's fixed-step master):
   every call OK, and the angles at 2 s within 10 mrad of the references.
2. ArcExperiment.ssp as shipped (the four FMUs of docs/arc.md): every call OK, x at the end.
3. The same SSP with the master annotation's tolerances set to 0 (what OMSimulator 2.1.3 sends
   when the annotation has none): every call OK.
4. The plant as Model Exchange in a strongly coupled system (CVODE, tolerances 1e-10) against the
   plant as Co-Simulation in a weakly coupled one, the same constant torques for 1 s: theta agrees
   to 1e-6.
Exit status 0 when all hold.
"""

import os
import re
import shutil
import sys
import tempfile
import zipfile

from OMSimulator import OMSimulator

OK = 0


def check(what, status):
    if status != OK:
        raise SystemExit(f"FAIL: {what} returned status {status}")


def run_ssp(oms, ssp, stop, reads):
    model, status = oms.importFile(ssp)
    check(f"importFile({os.path.basename(ssp)})", status)
    check("setResultFile", oms.setResultFile(model, ""))
    if stop is not None:
        check("setStopTime", oms.setStopTime(model, stop))
    for step in ("instantiate", "initialize", "simulate"):
        check(f"{step}({model})", getattr(oms, step)(model))
    values = {}
    for name, cref in reads.items():
        value, status = oms.getReal(f"{model}.{cref}")
        check(f"getReal({cref})", status)
        values[name] = value
    check("terminate", oms.terminate(model))
    check("delete", oms.delete(model))
    return values


def with_zero_tolerance(ssp, out_dir):
    """A copy of the SSP whose OMSimulator annotation gives tolerances of 0."""
    out = os.path.join(out_dir, "tol0-" + os.path.basename(ssp))
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                text = data.decode()
                text = re.sub(r'(absoluteTolerance|relativeTolerance)="[^"]*"', r'\1="0"', text)
                data = text.encode()
            dst.writestr(item, data)
    return out


def plant_alone(oms, fmu, system, stop):
    """The plant alone with constant torques in a system of the given type; theta at `stop`."""
    model = "plantcheck"
    check("newModel", oms.newModel(model))
    check("addSystem root", oms.addSystem(f"{model}.root", oms.system_wc))
    parent = f"{model}.root"
    if system == oms.system_sc:
        check("addSystem sc", oms.addSystem(f"{model}.root.sc", oms.system_sc))
        parent = f"{model}.root.sc"
        check("setTolerance", oms.setTolerance(parent, 1e-10, 1e-10))
    check("addSubModel", oms.addSubModel(f"{parent}.plant", fmu))
    check("setResultFile", oms.setResultFile(model, ""))
    check("setStopTime", oms.setStopTime(model, stop))
    check("setFixedStepSize", oms.setFixedStepSize(f"{model}.root", 1e-3))
    check("instantiate", oms.instantiate(model))
    check("setReal tau1", oms.setReal(f"{parent}.plant.tau1", 0.1))
    check("setReal tau2", oms.setReal(f"{parent}.plant.tau2", 0.2))
    check("initialize", oms.initialize(model))
    check("simulate", oms.simulate(model))
    theta, status = oms.getReal(f"{parent}.plant.theta")
    check("getReal theta", status)
    check("terminate", oms.terminate(model))
    check("delete", oms.delete(model))
    return theta


def main():
    fmus = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "target/fmu")
    work = tempfile.mkdtemp(prefix="oms-check-")
    oms = OMSimulator()
    print("OMSimulator", oms.getVersion())
    check("setTempDirectory", oms.setTempDirectory(work))
    loop = os.path.join(fmus, "AttitudeLoop.ssp")
    angles = {"phi": "AttitudeLoop.plant.phi", "theta": "AttitudeLoop.plant.theta", "psi": "AttitudeLoop.plant.psi"}
    refs = {"phi": 0.5235987755982988, "theta": 1.0471975511965976, "psi": 1.5707963267948966}
    got = run_ssp(oms, loop, 2.0, angles)
    errors = {k: abs(got[k] - refs[k]) for k in refs}
    print("1. AttitudeLoop.ssp as shipped: all calls OK; errors at 2 s (mrad): "
          + ", ".join(f"{k} {1e3 * e:.1f}" for k, e in errors.items()))
    if max(errors.values()) > 0.01:
        raise SystemExit("FAIL: AttitudeLoop does not settle within 10 mrad at 2 s")
    arc = run_ssp(oms, os.path.join(fmus, "ArcExperiment.ssp"), None,
                  {"x": "ArcExperiment.motion.x", "y": "ArcExperiment.motion.y"})
    print(f"2. ArcExperiment.ssp as shipped (its own stop time): all calls OK; at the end x = {arc['x']:.4f} m, y = {arc['y']:.4f} m")
    run_ssp(oms, with_zero_tolerance(loop, work), 0.5, angles)
    print("3. AttitudeLoop.ssp with tolerances 0 in its annotation: all calls OK")
    plant = os.path.join(fmus, "SphericalRobot.fmu")
    me = plant_alone(oms, plant, oms.system_sc, 1.0)
    cs = plant_alone(oms, plant, oms.system_wc, 1.0)
    print(f"4. SphericalRobot as ME (SC system, CVODE) vs CS (WC): theta at 1 s {me:.9f} / {cs:.9f} rad, "
          f"difference {abs(me - cs):.2e}")
    if abs(me - cs) > 1e-6:
        raise SystemExit("FAIL: Model Exchange and Co-Simulation disagree")
    shutil.rmtree(work, ignore_errors=True)
    print("OMSimulator check passed")


if __name__ == "__main__":
    main()
