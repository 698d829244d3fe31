"""A two-FMU co-simulation master over fmpy's FMI 2.0 API: SphericalRobot and HsmcController
wired in Gauss-Seidel order (plant outputs -> controller inputs -> controller outputs -> plant
inputs -> doStep both), as tests/python and study/ use it. The plant runs as Co-Simulation (its
own quaternion RK4) or as Model Exchange (eq. (28) in z1..z8, integrated here by scipy between
communication points, the torques held)."""
import ctypes
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Slave
from scipy.integrate import solve_ivp

#: plant output -> controller input
PLANT_TO_CONTROLLER = ["phi", "theta", "psi", "p", "q", "r", "alpha"]
#: controller output -> plant input
CONTROLLER_TO_PLANT = ["tau1", "tau2"]
#: what a run records, besides time
PLANT_RECORD = ["phi", "theta", "psi", "p", "q", "r", "alpha", "omega_sleeve", "phi_dot", "theta_dot", "psi_dot"]
CONTROLLER_RECORD = ["tau1", "tau2", "s1", "s2", "s3", "S"]
#: the controller's Integer outputs a run records (law 2's phase; -1 under laws 0 and 1)
CONTROLLER_RECORD_INT = ["mode"]


class MeStepper:
    """A Model Exchange instance behind the calls a Co-Simulation master makes: doStep integrates
    the FMU's states from t to t + h with scipy's DOP853 (rtol, atol), inputs held, through
    fmi2SetTime / fmi2SetContinuousStates / fmi2GetDerivatives, and stops with an error where an
    event indicator changes sign (the plant's only event ends the simulation, 1 mrad before the
    Euler singularity)."""

    def __init__(self, md, unzip_dir, name, rtol=1e-10, atol=1e-12):
        self.fmu = FMU2Model(guid=md.guid, unzipDirectory=unzip_dir,
                             modelIdentifier=md.modelExchange.modelIdentifier, instanceName=name)
        self.nx, self.nz = md.numberOfContinuousStates, md.numberOfEventIndicators
        self.rtol, self.atol = rtol, atol
        self._x = np.zeros(self.nx)
        self._dx = np.zeros(self.nx)
        self._z = np.zeros(max(self.nz, 1))

    def __getattr__(self, name):  # getReal, setReal, setupExperiment, terminate, ... as they are
        return getattr(self.fmu, name)

    @staticmethod
    def _p(a):
        return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    def exitInitializationMode(self):
        self.fmu.exitInitializationMode()
        if self.fmu.newDiscreteStates()[1]:
            raise RuntimeError("the FMU asked to terminate at initialization")
        self.fmu.enterContinuousTimeMode()

    def _set(self, t, x):
        self.fmu.setTime(t)
        self._x[:] = x
        self.fmu.setContinuousStates(self._p(self._x), self.nx)

    def _rhs(self, t, x):
        self._set(t, x)
        self.fmu.getDerivatives(self._p(self._dx), self.nx)
        return self._dx.copy()

    def _indicator(self, t, x):
        self._set(t, x)
        self.fmu.getEventIndicators(self._p(self._z), self.nz)
        return self._z[0]

    _indicator.terminal = True

    def doStep(self, currentCommunicationPoint, communicationStepSize):
        t0 = currentCommunicationPoint
        x0 = np.zeros(self.nx)
        self.fmu.getContinuousStates(self._p(x0), self.nx)
        events = [self._indicator] if self.nz else None
        sol = solve_ivp(self._rhs, (t0, t0 + communicationStepSize), x0, method="DOP853",
                        rtol=self.rtol, atol=self.atol, events=events)
        if sol.status != 0:
            raise RuntimeError(f"Model Exchange step from t = {t0}: {sol.message}")
        self._set(t0 + communicationStepSize, sol.y[:, -1])
        self.fmu.completedIntegratorStep()


class Fmi3Slave:
    """An FMI 3.0 Co-Simulation instance behind the FMI 2.0 calls this module makes (Real is
    Float64, Integer is Int32; fmi3EnterInitializationMode takes what fmi2SetupExperiment took)."""

    def __init__(self, md, unzip_dir, name):
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzip_dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self._experiment = {}

    def __getattr__(self, name):  # instantiate, exitInitializationMode, terminate, freeInstance
        return getattr(self.fmu, name)

    def setupExperiment(self, startTime=0.0, stopTime=None, tolerance=None):
        self._experiment = dict(startTime=startTime, stopTime=stopTime, tolerance=tolerance)

    def enterInitializationMode(self):
        self.fmu.enterInitializationMode(**self._experiment)

    def getReal(self, vr):
        return self.fmu.getFloat64(vr)

    def setReal(self, vr, values):
        self.fmu.setFloat64(vr, values)

    def getInteger(self, vr):
        return self.fmu.getInt32(vr)

    def setInteger(self, vr, values):
        self.fmu.setInt32(vr, values)

    def doStep(self, currentCommunicationPoint, communicationStepSize):
        self.fmu.doStep(currentCommunicationPoint, communicationStepSize)


class Unit:
    """One FMU instance with its variables by name; `interface` "ModelExchange" runs an ME FMU
    behind the Co-Simulation calls (MeStepper); an FMI 3.0 archive runs behind the same calls
    (Fmi3Slave)."""

    def __init__(self, path, name, interface="CoSimulation"):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        if self.md.fmiVersion == "3.0":
            if interface != "CoSimulation":
                raise ValueError("FMI 3.0 archives run here as Co-Simulation")
            self.fmu = Fmi3Slave(self.md, self.dir, name)
        elif interface == "ModelExchange":
            self.fmu = MeStepper(self.md, self.dir, name)
        else:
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
            if v.type in ("Integer", "Int32"):
                self.fmu.setInteger([v.valueReference], [int(value)])
            else:
                self.fmu.setReal([v.valueReference], [float(value)])

    def close(self, quiet=False):
        """fmi2Terminate, then fmi2FreeInstance whatever it said. `quiet` after a failed run: the
        instance may refuse fmi2Terminate in the state the failure left it (an instance still in
        initialization, say), and that refusal must not hide the failure."""
        try:
            self.fmu.terminate()
        except Exception:
            if not quiet:
                raise
        finally:
            self.fmu.freeInstance()
            shutil.rmtree(self.dir, ignore_errors=True)


def closed_loop(plant_fmu, controller_fmu, stop_time=3.0, step=1e-3, plant_start=None,
                controller_start=None, disturbance=None, progress=None, plant_interface="CoSimulation"):
    """Runs the loop from 0 to stop_time. `disturbance(t) -> (d1, d2, d3)` feeds the plant's d
    inputs; `plant_interface` is "CoSimulation" or "ModelExchange". Returns a numpy structured
    array: time, the plant's and the controller's records."""
    plant = Unit(plant_fmu, "plant", plant_interface)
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
        records = np.rec.fromarrays(rows.T, names=names)
    except BaseException:
        # the run's own error stands; both units are still closed, the plant first
        plant.close(quiet=True)
        ctrl.close(quiet=True)
        raise
    try:
        plant.close()
    finally:
        ctrl.close()
    return records
