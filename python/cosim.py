"""A two-FMU co-simulation master over fmpy's FMI 2.0 API: SphericalRobot and HsmcController
wired in Gauss-Seidel order (plant outputs -> controller inputs -> controller outputs -> plant
inputs -> doStep both), as tests/python and study/ use it."""
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

#: plant output -> controller input
PLANT_TO_CONTROLLER = ["phi", "theta", "psi", "p", "q", "r", "alpha"]
#: controller output -> plant input
CONTROLLER_TO_PLANT = ["tau1", "tau2"]
#: what a run records, besides time
PLANT_RECORD = ["phi", "theta", "psi", "p", "q", "r", "alpha", "omega_sleeve", "phi_dot", "theta_dot", "psi_dot"]
CONTROLLER_RECORD = ["tau1", "tau2", "s1", "s2", "s3", "S"]
#: the controller's Integer outputs a run records (law 2's phase; -1 under laws 0 and 1)
CONTROLLER_RECORD_INT = ["mode"]


class Unit:
    """One FMU instance with its variables by name."""

    def __init__(self, path, name):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def set_start(self, values):
        """Sets Real and Integer start values by name (before initialization)."""
        for name, value in values.items():
            v = self.vars[name]
            if v.type == "Integer":
                self.fmu.setInteger([v.valueReference], [int(value)])
            else:
                self.fmu.setReal([v.valueReference], [float(value)])

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def closed_loop(plant_fmu, controller_fmu, stop_time=3.0, step=1e-3, plant_start=None,
                controller_start=None, disturbance=None, progress=None):
    """Runs the loop from 0 to stop_time. `disturbance(t) -> (d1, d2, d3)` feeds the plant's d
    inputs. Returns a numpy structured array: time, the plant's and the controller's records."""
    plant = Unit(plant_fmu, "plant")
    ctrl = Unit(controller_fmu, "controller")
    try:
        for u, start in ((plant, plant_start), (ctrl, controller_start)):
            u.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
            u.set_start(start or {})
            u.fmu.enterInitializationMode()
        # Initialization: plant outputs -> controller inputs before the controller leaves init.
        p2c_out, p2c_in = plant.vr(PLANT_TO_CONTROLLER), ctrl.vr(PLANT_TO_CONTROLLER)
        c2p_out, c2p_in = ctrl.vr(CONTROLLER_TO_PLANT), plant.vr(CONTROLLER_TO_PLANT)
        d_in = plant.vr(["d1", "d2", "d3"])
        rec_p, rec_c, rec_ci = plant.vr(PLANT_RECORD), ctrl.vr(CONTROLLER_RECORD), ctrl.vr(CONTROLLER_RECORD_INT)
        ctrl.fmu.setReal(p2c_in, plant.fmu.getReal(p2c_out))
        plant.fmu.setReal(c2p_in, ctrl.fmu.getReal(c2p_out))
        for u in (plant, ctrl):
            u.fmu.exitInitializationMode()

        n = int(round(stop_time / step))
        rows = np.zeros((n + 1, 1 + len(PLANT_RECORD) + len(CONTROLLER_RECORD) + len(CONTROLLER_RECORD_INT)))
        c0 = 1 + len(PLANT_RECORD)
        ci0 = c0 + len(CONTROLLER_RECORD)
        # The records start with the wired variables, so one GetReal per FMU and step serves both.
        assert PLANT_RECORD[:len(PLANT_TO_CONTROLLER)] == PLANT_TO_CONTROLLER
        assert CONTROLLER_RECORD[:len(CONTROLLER_TO_PLANT)] == CONTROLLER_TO_PLANT
        k, m = len(PLANT_TO_CONTROLLER), len(CONTROLLER_TO_PLANT)
        to_plant = c2p_in + (d_in if disturbance is not None else [])
        for i in range(n + 1):
            t = i * step
            xp = plant.fmu.getReal(rec_p)
            ctrl.fmu.setReal(p2c_in, xp[:k])
            xc = ctrl.fmu.getReal(rec_c)
            plant.fmu.setReal(to_plant, xc[:m] + (list(disturbance(t)) if disturbance is not None else []))
            rows[i, 0] = t
            rows[i, 1:1 + len(PLANT_RECORD)] = xp
            rows[i, c0:ci0] = xc
            rows[i, ci0:] = ctrl.fmu.getInteger(rec_ci)
            if i == n:
                break
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            if progress is not None:
                progress(i + 1, n)
        names = ["time"] + PLANT_RECORD + CONTROLLER_RECORD + CONTROLLER_RECORD_INT
        return np.rec.fromarrays(rows.T, names=names)
    finally:
        plant.close()
        ctrl.close()
