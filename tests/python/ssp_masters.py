"""Runs target/fmu/AttitudeLoop.ssp in three SSP masters and, for each, the same exchange schedule
rebuilt by hand on python/cosim.py's FMU wrapper (cosim.Unit), so that the SSP run can be compared
with a direct two-FMU loop step for step.

How each master schedules the exchange (read from their sources, fmpy 0.3.32 fmpy/ssp/simulation.py,
libcosim src/cosim/algorithm/fixed_step_algorithm.cpp + slave_instance.cpp, ecos src/ecos/simulation.cpp
+ algorithm/fixed_step_algorithm.cpp):

- All three are Jacobi: every FMU steps from t_k with the inputs it got after the previous step, and
  outputs are passed on only after all FMUs have stepped. The controller is direct feed-through, so
  the torque the plant holds over [t_k, t_k+1] is law(y_k-1), one step older than in cosim.py's
  Gauss-Seidel loop, which gives the plant law(y_k).
- fmpy starts every connector at 0.0 and exchanges nothing during initialization: the plant's first
  step sees tau = 0 and its second sees the law evaluated at phi = theta = psi = ... = 0.
  It records, under time t_k, the values after the step from t_k (i.e. at t_k+1), with t_k+1 = t_k + h
  accumulated in floating point.
- libcosim and ecos propagate initial values through the connections during initialization, so the
  first two steps both use law(y_0). libcosim counts time in integer nanoseconds and passes
  h_k = t_k+1 - t_k computed from those, in double; ecos passes h and accumulates t_k+1 = t_k + h.

Each run returns a dict: "time" and the plant outputs by name (numpy arrays), at the communication
points t_k where the master reports them.
"""
import os
import shutil
import tempfile
import zipfile

import numpy as np
from lxml import etree

from fmpy.fmi1 import FMICallException

from cosim import CONTROLLER_TO_PLANT, PLANT_TO_CONTROLLER, Unit

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
#: what the comparisons look at: the plant's states as outputs
RECORD = ["phi", "theta", "psi", "p", "q", "r", "alpha"]


class SspInfo:
    """What the SSD says: components (name -> FMU path in the archive), connections, the inline
    parameter sets of each component, the default experiment and the OSP step size."""

    def __init__(self, ssp_path):
        with zipfile.ZipFile(ssp_path) as z:
            self.names = z.namelist()
            root = etree.fromstring(z.read("SystemStructure.ssd"))
        self.components = {}
        self.parameter_sets = {}  # component -> [(set name, {parameter: value})]
        for c in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
            self.components[c.get("name")] = c.get("source")
            sets = []
            for ps in c.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet", NS):
                values = {}
                for p in ps.findall("ssv:Parameters/ssv:Parameter", NS):
                    real, integer = p.find("ssv:Real", NS), p.find("ssv:Integer", NS)
                    values[p.get("name")] = float(real.get("value")) if real is not None else int(integer.get("value"))
                sets.append((ps.get("name"), values))
            self.parameter_sets[c.get("name")] = sets
        self.connections = [
            (c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
            for c in root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)
        ]
        de = root.find("ssd:DefaultExperiment", NS)
        self.start_time = float(de.get("startTime", "0"))
        self.stop_time = float(de.get("stopTime"))
        fsa = de.find("ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']/osp:Algorithm/osp:FixedStepAlgorithm", NS)
        self.step_size = float(fsa.get("baseStepSize"))

    @property
    def n_steps(self):
        return int(round((self.stop_time - self.start_time) / self.step_size))

    def bound(self, component):
        """The first inline parameter set of a component (what libcosim applies by default)."""
        sets = self.parameter_sets.get(component) or [(None, {})]
        return sets[0]


def _extract_fmus(ssp_path, info):
    d = tempfile.mkdtemp(prefix="ssp_")
    with zipfile.ZipFile(ssp_path) as z:
        z.extractall(d)
    return d, {name: os.path.join(d, src) for name, src in info.components.items()}


# --------------------------------------------------------------------------- the three masters

def run_fmpy(ssp_path, info, stop_time=None):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import ParameterSet, Parameter

    # fmpy's simulate_ssp takes start/stop/step and the parameters as arguments: it reads neither
    # DefaultExperiment nor the SSD's ParameterBindings. Pass it exactly what the SSD says.
    ps = ParameterSet(name="ssd")
    for comp in info.components:
        for name, value in info.bound(comp)[1].items():
            ps.parameters.append(Parameter(name=f"{comp}.{name}", type="Integer" if isinstance(value, int) else "Real",
                                           value=value))
    res = simulate_ssp(ssp_path, start_time=info.start_time, stop_time=stop_time or info.stop_time,
                       step_size=info.step_size, parameter_set=ps)
    # Row k holds the values after the step from t_k: report them at t_k + h.
    out = {"time": res["time"] + info.step_size}
    for n in RECORD:
        out[n] = np.asarray(res[f"plant.{n}"], dtype=float)
    return out


def _record(record):
    """(component, variable, result key) of what to record: the plant's RECORD by default (keys
    as the plant names them), or the given (component, variable) pairs (keys "component.variable")."""
    if record is None:
        return [("plant", n, n) for n in RECORD]
    return [(c, n, f"{c}.{n}") for c, n in record]


def run_libcosim(ssp_path, info, record=None):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy._internal import get_last_error_message

    log_output_level(CosimLogLevel.ERROR)
    # Step size from the SSD's OSP annotation (no step_size argument).
    ex = CosimExecution.from_ssp_file(os.path.abspath(ssp_path))
    idx = {_s(s.name): s.index for s in ex.slave_infos()}
    refs = {n: {_s(v.name): v.reference for v in ex.slave_variables(i)} for n, i in idx.items()}
    n = info.n_steps
    ts = CosimObserver.create_time_series(buffer_size=n + 10)
    ex.add_observer(ts)
    for comp, name, _ in _record(record):
        ts.start_time_series(idx[comp], refs[comp][name], CosimVariableType.REAL)
    ok = ex.simulate_until(int(round(info.stop_time * 1e9)))
    out = {"ok": ok, "error": None if ok else get_last_error_message()}
    for comp, name, key in _record(record):
        # (time points in ns, step numbers, values). libcosimpy 0.0.6 trims the arrays by counting
        # step numbers equal to 0, so a request that includes step 0 loses its last sample: read
        # from step 1 (the state after the first step) on.
        times, steps, vals = ts.time_series_real_samples(idx[comp], refs[comp][name], from_step=1, sample_count=n)
        out[key] = np.asarray(vals, dtype=float)
        out["time"] = np.asarray(times, dtype=float) * 1e-9
    del ex
    return out


def load_tbb():
    """ecospy's library needs libtbb.so.12: take it from PyPI's tbb wheel in this venv (no system
    package), loaded globally before ecospy is imported, as the README's ecos example does."""
    import ctypes
    import sys
    ctypes.CDLL(f"{sys.prefix}/lib/libtbb.so.12", mode=ctypes.RTLD_GLOBAL)


def run_ecos(ssp_path, info, record=None):
    load_tbb()
    from ecospy import EcosSimulation

    sim = EcosSimulation(ssp_path=os.path.abspath(ssp_path), step_size=info.step_size)
    try:
        # ecos applies SSP parameter sets by name at init.
        set_name = info.bound("controller")[0]
        if not sim.init(start_time=info.start_time, parameter_set=set_name):
            raise RuntimeError("ecos: init failed")
        n = info.n_steps
        rec = _record(record)
        rows = np.zeros((n + 1, 1 + len(rec)))
        for k in range(n + 1):
            rows[k, 0] = sim.get_time()
            rows[k, 1:] = [sim.get_real(f"{comp}::{name}") for comp, name, _ in rec]
            if k < n:
                sim.step()
        sim.terminate()
    finally:
        sim.free()
    return {"time": rows[:, 0], **{key: rows[:, 1 + i] for i, (_, _, key) in enumerate(rec)}}


def _s(x):
    return x.decode() if isinstance(x, bytes) else x


# --------------------------------------------------------------------------- the same schedules by hand

def direct_jacobi(ssp_path, info, master):
    """The exchange schedule of `master` ("fmpy", "libcosim", "ecos") rebuilt on cosim.Unit with the
    FMUs from inside the SSP and its parameter bindings. Returns the same dict as the masters."""
    d, fmus = _extract_fmus(ssp_path, info)
    plant = Unit(fmus["plant"], "plant")
    ctrl = Unit(fmus["controller"], "controller")
    try:
        y_out, y_in = plant.vr(PLANT_TO_CONTROLLER), ctrl.vr(PLANT_TO_CONTROLLER)
        tau_out, tau_in = ctrl.vr(CONTROLLER_TO_PLANT), plant.vr(CONTROLLER_TO_PLANT)
        rec = plant.vr(RECORD)
        for u, comp in ((plant, "plant"), (ctrl, "controller")):
            u.fmu.setupExperiment(startTime=info.start_time)
            u.set_start(info.bound(comp)[1])
            u.fmu.enterInitializationMode()
        if master == "fmpy":
            for u in (plant, ctrl):
                u.fmu.exitInitializationMode()
            u_tau, u_y = [0.0] * len(tau_in), [0.0] * len(y_in)
        else:
            ctrl.fmu.setReal(y_in, plant.fmu.getReal(y_out))
            plant.fmu.setReal(tau_in, ctrl.fmu.getReal(tau_out))
            for u in (plant, ctrl):
                u.fmu.exitInitializationMode()
            u_tau, u_y = ctrl.fmu.getReal(tau_out), plant.fmu.getReal(y_out)
        n = info.n_steps
        h = info.step_size
        times, rows = [], []
        t = info.start_time
        if master != "fmpy":
            times.append(t)
            rows.append(plant.fmu.getReal(rec))
        failed_at = None
        for k in range(n):
            if master == "libcosim":
                t0_ns = int(round(info.start_time * 1e9)) + k * int(round(h * 1e9))
                t1_ns = t0_ns + int(round(h * 1e9))
                t, hk = t0_ns / 1e9, t1_ns / 1e9 - t0_ns / 1e9
            else:
                hk = h
            plant.fmu.setReal(tau_in, list(u_tau))
            try:
                plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=hk)
            except FMICallException:
                failed_at = k  # the step from t_k was refused (fmi2Discard)
                break
            y = plant.fmu.getReal(y_out)
            ctrl.fmu.setReal(y_in, list(u_y))
            ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=hk)
            tau = ctrl.fmu.getReal(tau_out)
            u_tau, u_y = tau, y
            t = t1_ns / 1e9 if master == "libcosim" else t + h
            times.append(t)
            rows.append(plant.fmu.getReal(rec))
        rows = np.asarray(rows)
        return {"time": np.asarray(times), "failed_at": failed_at,
                **{name: rows[:, i] for i, name in enumerate(RECORD)}}
    finally:
        plant.close()
        ctrl.close()
        shutil.rmtree(d, ignore_errors=True)


MASTERS = {"fmpy": run_fmpy, "libcosim": run_libcosim, "ecos": run_ecos}


def aligned(a, b, step):
    """The samples of runs a and b at the communication points both report (by step number)."""
    ka = np.rint(np.asarray(a["time"]) / step).astype(int)
    kb = np.rint(np.asarray(b["time"]) / step).astype(int)
    common, ia, ib = np.intersect1d(ka, kb, return_indices=True)
    return common, ia, ib
