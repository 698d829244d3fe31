"""The closed loop of SphericalRobot and HsmcController in fmpy (issue 6): how much of a Python
master's wall time is spent inside our FMUs.

Three versions of the same Gauss-Seidel loop (python/cosim.py's wiring: plant outputs ->
controller inputs -> controller outputs -> plant inputs -> doStep both), 10 s at 1 ms, law 0,
every wired variable read and written with ONE vectorized call per direction:

  fmpy   : fmpy's FMU2Slave wrappers (getReal/setReal/doStep), as python/cosim.py runs it
  raw    : the same C functions through ctypes directly, with preallocated arrays (fmpy's
           loaded function pointers, no per-call list/array conversion and status wrapper)
  inside : the time the FMUs themselves take for the loop, from the Rust benchmark of the
           same loop through the C ABI (target/criterion/closed_loop_10s_1ms, written by
           `cargo bench --bench fmu`); without it, the raw loop is the (upper) bound

and the per-call costs: fmpy getReal of one variable vs the raw ctypes call vs the FMU's own
work (plant doStep from the Rust benchmark).

Usage: python benches/fmpy_loop.py [--fmu-dir target/fmu] [--criterion target/criterion]
"""
import argparse
import ctypes
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "python"))

from cosim import CONTROLLER_TO_PLANT, PLANT_TO_CONTROLLER, Unit  # noqa: E402

STOP, STEP = 10.0, 1e-3


def criterion_ns(crit_dir, name):
    """Mean ns per iteration of one criterion benchmark, or None."""
    path = os.path.join(crit_dir, name, "new", "estimates.json")
    try:
        with open(path) as f:
            return json.load(f)["mean"]["point_estimate"]
    except (OSError, KeyError, ValueError):
        return None


def setup(fmu_dir):
    plant = Unit(os.path.join(fmu_dir, "SphericalRobot.fmu"), "plant")
    ctrl = Unit(os.path.join(fmu_dir, "HsmcController.fmu"), "controller")
    for u in (plant, ctrl):
        u.fmu.setupExperiment(startTime=0.0, stopTime=STOP)
        u.fmu.enterInitializationMode()
    p_out, c_in = plant.vr(PLANT_TO_CONTROLLER), ctrl.vr(PLANT_TO_CONTROLLER)
    c_out, p_in = ctrl.vr(CONTROLLER_TO_PLANT), plant.vr(CONTROLLER_TO_PLANT)
    ctrl.fmu.setReal(c_in, plant.fmu.getReal(p_out))
    plant.fmu.setReal(p_in, ctrl.fmu.getReal(c_out))
    for u in (plant, ctrl):
        u.fmu.exitInitializationMode()
    return plant, ctrl, (p_out, c_in, c_out, p_in)


def close(*units):
    for u in units:
        u.close()


def loop_fmpy(fmu_dir):
    plant, ctrl, (p_out, c_in, c_out, p_in) = setup(fmu_dir)
    n = int(round(STOP / STEP))
    pf, cf = plant.fmu, ctrl.fmu
    t0 = time.perf_counter()
    for i in range(n):
        t = i * STEP
        cf.setReal(c_in, pf.getReal(p_out))
        pf.setReal(p_in, cf.getReal(c_out))
        pf.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        cf.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
    wall = time.perf_counter() - t0
    final = pf.getReal(p_out)
    close(plant, ctrl)
    return wall, final


def raw(unit, name):
    return unit.fmu._functions[name]


def loop_raw(fmu_dir):
    plant, ctrl, (p_out, c_in, c_out, p_in) = setup(fmu_dir)
    n = int(round(STOP / STEP))
    VR, R = ctypes.c_uint, ctypes.c_double
    a_p_out, a_c_in = (VR * 7)(*p_out), (VR * 7)(*c_in)
    a_c_out, a_p_in = (VR * 2)(*c_out), (VR * 2)(*p_in)
    y, u = (R * 7)(), (R * 2)()
    pc, cc = plant.fmu.component, ctrl.fmu.component
    p_get, p_set, p_step = raw(plant, "fmi2GetReal"), raw(plant, "fmi2SetReal"), raw(plant, "fmi2DoStep")
    c_get, c_set, c_step = raw(ctrl, "fmi2GetReal"), raw(ctrl, "fmi2SetReal"), raw(ctrl, "fmi2DoStep")
    bad = 0
    t0 = time.perf_counter()
    for i in range(n):
        t = i * STEP
        bad |= p_get(pc, a_p_out, 7, y)
        bad |= c_set(cc, a_c_in, 7, y)
        bad |= c_get(cc, a_c_out, 2, u)
        bad |= p_set(pc, a_p_in, 2, u)
        bad |= p_step(pc, t, STEP, 1)
        bad |= c_step(cc, t, STEP, 1)
    wall = time.perf_counter() - t0
    assert bad == 0, "an FMI call failed in the raw loop"
    final = plant.fmu.getReal(p_out)
    close(plant, ctrl)
    return wall, final


def per_call(fmu_dir, reps=20000):
    """Per-call cost of one-variable GetReal: fmpy wrapper vs raw ctypes."""
    plant, ctrl, (p_out, *_rest) = setup(fmu_dir)
    vr = [p_out[0]]
    f = plant.fmu
    best_fmpy = best_raw = float("inf")
    get = raw(plant, "fmi2GetReal")
    a_vr, val = (ctypes.c_uint * 1)(vr[0]), (ctypes.c_double * 1)()
    pc = f.component
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(reps):
            f.getReal(vr)
        best_fmpy = min(best_fmpy, (time.perf_counter() - t0) / reps)
        t0 = time.perf_counter()
        for _ in range(reps):
            get(pc, a_vr, 1, val)
        best_raw = min(best_raw, (time.perf_counter() - t0) / reps)
    close(plant, ctrl)
    return best_fmpy, best_raw


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu-dir", default=os.environ.get("FMU_DIR", os.path.join(ROOT, "target", "fmu")))
    ap.add_argument("--criterion", default=os.path.join(ROOT, "target", "criterion"))
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()

    fmpy_runs = [loop_fmpy(a.fmu_dir) for _ in range(a.repeat)]
    raw_runs = [loop_raw(a.fmu_dir) for _ in range(a.repeat)]
    t_fmpy = min(w for w, _ in fmpy_runs)
    t_raw = min(w for w, _ in raw_runs)
    # Same arithmetic, same order: both loops must end in the same state.
    assert fmpy_runs[0][1] == raw_runs[0][1], (fmpy_runs[0][1], raw_runs[0][1])
    g_fmpy, g_raw = per_call(a.fmu_dir)

    n = int(round(STOP / STEP))
    loop_ns = criterion_ns(a.criterion, "closed_loop_10s_1ms")
    plant_ns = criterion_ns(a.criterion, "plant_doStep_1ms")
    ctrl_ns = criterion_ns(a.criterion, "controller_law0")
    print(f"==== fmpy closed loop, {STOP:g} s at {STEP * 1e3:g} ms ({n} steps, 6 FMI calls per step), best of {a.repeat} ====")
    print(f"fmpy wrappers           {t_fmpy * 1e3:9.1f} ms   {t_fmpy / n * 1e6:7.2f} us/step")
    print(f"raw ctypes calls        {t_raw * 1e3:9.1f} ms   {t_raw / n * 1e6:7.2f} us/step")
    print(f"getReal(1 var): fmpy {g_fmpy * 1e9:.0f} ns, raw ctypes {g_raw * 1e9:.0f} ns")
    if plant_ns is not None and ctrl_ns is not None:
        print(f"FMU work per call (Rust bench): plant set+doStep+get11 {plant_ns:.0f} ns, controller set+get+doStep {ctrl_ns:.0f} ns")
    if loop_ns is not None:
        inside = loop_ns * 1e-9
        print(f"inside the FMUs (Rust bench of the same loop) {inside * 1e3:.2f} ms")
        print(f"FMU share of fmpy loop wall time   {100 * inside / t_fmpy:5.1f} %")
        print(f"FMU share of raw ctypes loop       {100 * inside / t_raw:5.1f} %")
        print(f"fmpy overhead per step             {(t_fmpy - inside) / n * 1e6:5.2f} us")
    else:
        print("no target/criterion/closed_loop_10s_1ms: run `cargo bench --bench fmu` first for the FMU share;")
        print(f"upper bound from the raw loop: FMU share <= {100 * t_raw / t_fmpy:.1f} % of the fmpy loop")
    print(f"raw ctypes loop / fmpy loop        {100 * t_raw / t_fmpy:5.1f} % (upper bound of the FMU share)")


if __name__ == "__main__":
    main()
