"""The study's cases through both masters (issue 34): runs per second of the native batch master
(batch/) and of the fmpy master (python/cosim.py), and the native master's own overhead beside
the time spent inside the FMUs' functions, both from one run.

The cases: law 2 with the paper's disturbances, 10 s at 1 ms, the (C) target's band (0.1-2 Hz),
seed 1, as `cargo xtask montecarlo` samples them.

  native            : batch-master with one thread per core; the stream is read, nothing computed
  native + figures  : the same, with study/montecarlo.py's figures computed from each record, as
                      `cargo xtask montecarlo` runs it
  fmpy              : the same cases through cosim.closed_loop, one process per core

The master reports, per case, the time inside the FMUs' functions (instantiate to free; the calls
of one communication point timed as one block, with only the five inputs copied between them) and
the case's whole time in its worker: overhead = whole - FMU. The targets of issue 34 (2 cores):
at least 100 runs/s, overhead at most 25 % of the FMU time.

Usage: python benches/batch_master.py --fmu-dir target/fmu --batch-master PATH [--runs 1000] [--fmpy-runs 40]
"""
import argparse
import os
import pathlib
import sys
import time
from concurrent.futures import ProcessPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "study"))

import batch  # noqa: E402
import montecarlo as mc  # noqa: E402

PARAMS = dict(law=2, tau1_max=mc.TAU1_MAX, tau2_max=mc.TAU2_MAX, stop_time=10.0, step=1e-3, d_scale=1.0)


def native(binary, plant, ctrl, cases, figures):
    jobs = [mc.native_case(c, **PARAMS) for c in cases]
    fmu = whole = 0.0
    t0 = time.perf_counter()
    for i, r, header in batch.run(binary, plant, ctrl, jobs):
        assert header["error"] is None, header["error"]
        fmu += header["fmu_seconds"]
        whole += header["seconds"]
        if figures:
            mc.evaluate(cases[i], r)
    return time.perf_counter() - t0, fmu, whole


def _fmpy(args):
    plant, ctrl, case = args
    return mc.run_case(case, plant.read_bytes(), ctrl.read_bytes(), PARAMS["law"], PARAMS["tau1_max"],
                       PARAMS["tau2_max"], PARAMS["stop_time"], PARAMS["step"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu-dir", required=True, type=pathlib.Path)
    ap.add_argument("--batch-master", required=True)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--fmpy-runs", type=int, default=40, help="cases through fmpy (it is slow; 0: skip)")
    a = ap.parse_args()
    plant, ctrl = a.fmu_dir / "SphericalRobot.fmu", a.fmu_dir / "HsmcController.fmu"
    cases = mc.sample_cases(a.runs, 1, (0.1, 2.0))
    cores = os.cpu_count() or 1
    print(f"batch master: {a.runs} cases, law 2 with the paper's disturbances, 10 s at 1 ms, {cores} cores")

    wall, fmu, whole = native(a.batch_master, plant, ctrl, cases, figures=False)
    rate = a.runs / wall
    over = (whole - fmu) / fmu
    print(f"  native            : {rate:7.1f} runs/s ({wall:.2f} s for {a.runs}); per case {1e3 * whole / a.runs:.2f} ms "
          f"in its worker, {1e3 * fmu / a.runs:.2f} ms inside the FMUs; overhead {100 * over:.1f} % of the FMU time")
    print(f"    target >= 100 runs/s: {'met' if rate >= 100 else 'NOT met'}; overhead <= 25 %: "
          f"{'met' if over <= 0.25 else 'NOT met'}")
    wall_f, _, _ = native(a.batch_master, plant, ctrl, cases, figures=True)
    print(f"  native + figures  : {a.runs / wall_f:7.1f} runs/s ({wall_f:.2f} s): the study's own pace here")
    if a.fmpy_runs:
        sub = cases[:a.fmpy_runs]
        t0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=cores) as pool:
            list(pool.map(_fmpy, [(plant, ctrl, c) for c in sub]))
        wall_p = time.perf_counter() - t0
        rate_p = len(sub) / wall_p
        print(f"  fmpy              : {rate_p:7.1f} runs/s ({wall_p:.1f} s for {len(sub)}, with the figures)")
        print(f"  native / fmpy     : {rate / rate_p:7.1f} x the runs per second")
    busy = cores * wall
    print(f"  the whole batch: cores x wall - FMU time = {100 * (busy - fmu) / fmu:.1f} % of the FMU time (the master, "
          "its start, the archives unpacked, the stream, the Python reader, idle cores at the end)")


if __name__ == "__main__":
    main()
