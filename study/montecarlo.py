"""Monte Carlo robustness study of the attitude loop (SphericalRobot + HsmcController).

Samples start and target attitudes (|theta| <= 0.9 rad, any phi, psi), the controller's model
error (k1, k2 each off by up to +-10 %) and disturbance signals within the paper's bounds
(Section 6: D1 = 0.2, D2 = 0.1, D3 = 0.3 rad/s2), runs every case as a two-FMU co-simulation and
writes montecarlo.md, montecarlo.csv and plots. The master is the native batch master (batch/,
python/batch.py; by default, its threads here) or fmpy (python/cosim.py, --master fmpy); both give
the same trajectories bit for bit, and the figures of a run are computed here, by evaluate(), from
either master's records.

With --scheduler the cases run on a dask.distributed cluster: a task is a chunk of cases through
the native master, whose binary (built for glibc 2.17) travels with the tasks as the FMUs do
(scattered once), or a case through fmpy; a remote cluster needs only the pinned Python packages
of python/requirements.txt, not this checkout. --master fmpy without --scheduler runs on a
LocalCluster, as the study did before the native master.
"""
import argparse
import hashlib
import math
import os
import pathlib
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT / "python"))

D_BOUNDS = (0.2, 0.1, 0.3)  # paper Section 6: D1, D2, D3
K1, K2, K4 = 1 / 0.27, 1 / (0.27 + 0.105), 1 / (0.03 + 0.17)  # eq. (26), the plant's estimated inertias (findings.md)
TOL = 0.02  # rad, settled band (primary criterion)
TAU1_MAX, TAU2_MAX = 5.0, 10.0  # N.m, issue 5 (b) and (c): the torque limits the runs use by default
STOP_TIME = 10.0  # s, the length of a run by default
DEADLINE = 8.0  # s, issue 5 (c)
#: the plant's state a run keeps at the deadline, as columns at_deadline_<name> (study/hold_bound.py
#: --arrivals asks what a law could hold from there)
ARRIVAL = ("phi", "theta", "psi", "p", "q", "r", "alpha", "omega_sleeve")
PHASES = ("ORIENT", "MOVE", "ROLL", "HOLD")  # law 2's `mode` output 0..3 (docs/law2.md, section 4)
MODE_HOLD = 3


def wrap(x):
    return np.arctan2(np.sin(x), np.cos(x))


AMPLITUDES = ("bound", "uniform")


def sample_cases(n, seed, band=(0.1, 2.0), amplitudes="bound"):
    """The sampled cases. Each disturbance's amplitude is its bound D_i ("bound", the worst case and
    the default) or a uniform fraction of it ("uniform", from a stream of its own, so both choices
    sample the same attitudes, errors, frequencies and phases)."""
    if amplitudes not in AMPLITUDES:
        raise ValueError(f"amplitudes must be one of {AMPLITUDES}, not {amplitudes!r}")
    rng, amp_rng = np.random.default_rng(seed), np.random.default_rng([seed, 1])
    cases = []
    for i in range(n):
        cases.append(dict(
            case=i,
            phi0=rng.uniform(-math.pi, math.pi), theta0=rng.uniform(-0.9, 0.9), psi0=rng.uniform(-math.pi, math.pi),
            phi_ref=rng.uniform(-math.pi, math.pi), theta_ref=rng.uniform(-0.9, 0.9), psi_ref=rng.uniform(-math.pi, math.pi),
            k1_err=rng.uniform(-0.1, 0.1), k2_err=rng.uniform(-0.1, 0.1), k4_unit=rng.uniform(-1.0, 1.0),
            **{f"d{j + 1}_freq": rng.uniform(*band) for j in range(3)},
            **{f"d{j + 1}_phase": rng.uniform(0, 2 * math.pi) for j in range(3)},
        ))
        cases[-1].update({f"d{j + 1}_amp": amp_rng.uniform(0, 1) if amplitudes == "uniform" else 1.0 for j in range(3)})
    return cases


def _materialize(data, suffix, mode=0o644):
    """Writes bytes (an FMU, the native master) to a per-worker cache file once, with `mode`;
    returns its path."""
    h = hashlib.sha256(data).hexdigest()[:16]
    path = pathlib.Path(tempfile.gettempdir()) / f"hsmc-mc-{h}{suffix}"
    if not path.exists():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_bytes(data)
        tmp.chmod(mode)
        tmp.replace(path)
    return str(path)


def wilson(successes, n, z=1.96):
    """The 95 % Wilson score interval of a binomial share [0, 1] (z = 1.96)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    mid = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, mid - half), min(1.0, mid + half))


def settling_time(t, err, tol):
    """First time after which every |err| stays within tol; inf if never."""
    bad = np.any(np.abs(err) > tol, axis=1)
    if bad[-1]:
        return math.inf
    idx = np.nonzero(bad)[0]
    return float(t[idx[-1] + 1]) if len(idx) else float(t[0])


def chatter(t, x):
    """Sign changes of dx/dt per second (study/metrics.py), ignoring steps below 1e-9 of the
    torque's scale."""
    from metrics import chattering_rate
    return chattering_rate(t, x, floor=1e-9 * max(1.0, float(np.max(np.abs(x)))))


def disturbance_terms(case, d_scale=1.0):
    """The terms (s a_i D_i, f_i, phase_i) of eq. (31)'s d_i = s a_i D_i sin(2 pi f_i t + phase_i),
    a_i the case's amplitude fraction (1 at the bounds), as both masters take them."""
    return [(d_scale * case.get(f"d{j + 1}_amp", 1.0) * b, case[f"d{j + 1}_freq"], case[f"d{j + 1}_phase"])
            for j, b in enumerate(D_BOUNDS)]


def disturbance_signal(case, d_scale=1.0):
    """d(t) = (d1, d2, d3) of eq. (31) (disturbance_terms); a case sampled with f_i = 0 has
    constant biases s a_i D_i sin(phase_i). The native master computes the same expression in the
    same order with the C library's sin, as math.sin is, so both feed the plant the same doubles."""
    terms = disturbance_terms(case, d_scale)
    return lambda t: [D * math.sin(2 * math.pi * f * t + ph) for D, f, ph in terms]


# Controller parameters the study sets itself, from its own options or from the sampled case.
SET_BY_THE_STUDY = {"law": "--law", "tau1_max": "--tau1-max", "tau2_max": "--tau2-max", "k1": "the sampled k1 error",
                    "k2": "the sampled k2 error", "law2_k4": "--k4-error"}


def parse_settings(items, controller_fmu):
    """--set NAME=VALUE pairs: parameters of the controller FMU, checked against its model
    description before any cluster starts."""
    settings = {}
    if not items:
        return settings
    from fmpy import read_model_description
    params = {v.name: v for v in read_model_description(str(controller_fmu)).modelVariables
              if v.causality == "parameter"}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep:
            raise SystemExit(f"montecarlo: --set {item!r}: expected NAME=VALUE")
        if name in SET_BY_THE_STUDY:
            raise SystemExit(f"montecarlo: --set {name}: the study sets it ({SET_BY_THE_STUDY[name]})")
        if name not in params:
            raise SystemExit(f"montecarlo: --set {name}: not a parameter of {controller_fmu.name} "
                             f"(parameters: {', '.join(sorted(n for n in params if n not in SET_BY_THE_STUDY))})")
        try:
            x = float(value)
        except ValueError:
            raise SystemExit(f"montecarlo: --set {name}={value!r}: not a number") from None
        if not math.isfinite(x) or (params[name].type == "Integer" and x != int(x)):
            raise SystemExit(f"montecarlo: --set {name}={value!r}: not a finite {params[name].type.lower()}")
        settings[name] = int(x) if params[name].type == "Integer" else x
    return settings


def starts(case, law, tau1_max, tau2_max, k4_error=0.0, settings=None):
    """The plant's and the controller's start values for a case, as both masters set them."""
    plant = {"phi0": case["phi0"], "theta0": case["theta0"], "psi0": case["psi0"]}
    controller = {"law": law, "tau1_max": tau1_max, "tau2_max": tau2_max,
                  "k1": K1 * (1 + case["k1_err"]), "k2": K2 * (1 + case["k2_err"]),
                  "law2_k4": K4 * (1 + k4_error * case["k4_unit"]),
                  "phi_ref": case["phi_ref"], "theta_ref": case["theta_ref"], "psi_ref": case["psi_ref"],
                  "phi": case["phi0"], "theta": case["theta0"], "psi": case["psi0"],
                  **(settings or {})}
    return plant, controller


def evaluate(case, r, d_scale=1.0):
    """A case's figures from its records `r` (closed_loop's structured array, from either master):
    the one place the study's metrics are computed."""
    from metrics import high_frequency_rms

    t = r["time"]
    err = np.column_stack([wrap(r["phi"] - case["phi_ref"]), r["theta"] - case["theta_ref"],
                           wrap(r["psi"] - case["psi_ref"])])
    steps = np.abs([wrap(case["phi_ref"] - case["phi0"]), case["theta_ref"] - case["theta0"],
                    wrap(case["psi_ref"] - case["psi0"])])
    finite = bool(np.all(np.isfinite(err)))
    late = t >= DEADLINE - 1e-9  # law 2's phase from the deadline on (-1 under laws 0 and 1)
    mode = r["mode"][late]
    arrival = {f"at_deadline_{k}": float(r[k][late][0]) if len(mode) else math.nan for k in ARRIVAL}
    return dict(
        case, disturbance_scale=d_scale,
        finite=finite,
        settle=settling_time(t, err, TOL) if finite else math.inf,
        settle_2pct=settling_time(t, err / np.maximum(steps, 1e-3), 0.02) if finite else math.inf,
        final_err=float(np.max(np.abs(err[-1]))),
        peak_tau1=float(np.max(np.abs(r["tau1"]))), peak_tau2=float(np.max(np.abs(r["tau2"]))),
        chatter_tau1=chatter(t, r["tau1"]), chatter_tau2=chatter(t, r["tau2"]),
        hf_tau1=high_frequency_rms(t, r["tau1"]), hf_tau2=high_frequency_rms(t, r["tau2"]),
        max_abs_theta=float(np.max(np.abs(r["theta"]))),
        mode_at_deadline=float(mode[0]) if len(mode) else math.nan,
        held_to_end=float(np.all(mode == MODE_HOLD)) if len(mode) else math.nan, **arrival, error="")


def refused(case, error, d_scale=1.0):
    """The figures of a case an FMU refused: a result, not a crash of the study."""
    return dict(case, disturbance_scale=d_scale, finite=False, settle=math.inf, settle_2pct=math.inf,
                final_err=math.nan, peak_tau1=math.nan, peak_tau2=math.nan, chatter_tau1=math.nan,
                chatter_tau2=math.nan, hf_tau1=math.nan, hf_tau2=math.nan, max_abs_theta=math.nan,
                mode_at_deadline=math.nan, held_to_end=math.nan, **{f"at_deadline_{k}": math.nan for k in ARRIVAL},
                error=str(error)[:200])


def fmpy_records(plant, ctrl, case, law, tau1_max, tau2_max, stop_time, step, d_scale=1.0, k4_error=0.0,
                 settings=None):
    """A case's records through fmpy (python/cosim.py's closed_loop), from the archives' paths;
    raises what the FMUs refuse."""
    import cosim  # shipped to the workers with upload_file

    plant_start, controller_start = starts(case, law, tau1_max, tau2_max, k4_error, settings)
    return cosim.closed_loop(plant, ctrl, stop_time=stop_time, step=step, plant_start=plant_start,
                             controller_start=controller_start, disturbance=disturbance_signal(case, d_scale))


def run_case(case, plant_bytes, ctrl_bytes, law, tau1_max, tau2_max, stop_time, step, d_scale=1.0, k4_error=0.0,
             settings=None):
    """One case's figures through fmpy, in a Dask worker or here."""
    plant = _materialize(plant_bytes, ".SphericalRobot.fmu")
    ctrl = _materialize(ctrl_bytes, ".HsmcController.fmu")
    try:
        r = fmpy_records(plant, ctrl, case, law, tau1_max, tau2_max, stop_time, step, d_scale, k4_error, settings)
    except Exception as e:  # an FMU refusing a step is a result, not a crash of the study
        return refused(case, e, d_scale)
    return evaluate(case, r, d_scale)


def native_case(case, law, tau1_max, tau2_max, stop_time, step, d_scale=1.0, k4_error=0.0, settings=None):
    """A case as the native master takes it (python/batch.py): the same start values and
    disturbance as run_case gives fmpy."""
    import batch
    plant_start, controller_start = starts(case, law, tau1_max, tau2_max, k4_error, settings)
    return batch.case(stop_time, step, plant_start, controller_start, disturbance_terms(case, d_scale))


def run_native(binary, plant, ctrl, cases, params, threads=None, done=None):
    """`cases` through the native master at `params` (run_case's arguments after the FMUs);
    returns their figures in the order of `cases`. `done(n)` is called as cases finish."""
    import batch
    d_scale = params["d_scale"]
    jobs = [native_case(c, **params) for c in cases]
    results = [None] * len(cases)
    for i, r, header in batch.run(binary, plant, ctrl, jobs, threads):
        results[i] = refused(cases[i], header["error"], d_scale) if r is None else evaluate(cases[i], r, d_scale)
        if done is not None:
            done(1)
    return results


def run_chunk(cases, binary_bytes, plant_bytes, ctrl_bytes, params):
    """A Dask task: a chunk of cases through the native master, which travels with the task as
    bytes like the FMUs (built for glibc 2.17, it runs on any Linux worker), one thread per task."""
    binary = _materialize(binary_bytes, ".batch-master", 0o755)
    plant = _materialize(plant_bytes, ".SphericalRobot.fmu")
    ctrl = _materialize(ctrl_bytes, ".HsmcController.fmu")
    return run_native(binary, plant, ctrl, cases, params, threads=1)


_last_bar = [0.0]


def bar(done, total, t0):
    """A progress bar on stderr, redrawn at most twice a second (and at the end)."""
    now = time.time()
    if done < total and now - _last_bar[0] < 0.5:
        return
    _last_bar[0] = now
    width = 40
    k = int(width * done / total)
    rate = done / max(time.time() - t0, 1e-9)
    eta = (total - done) / rate if rate > 0 else 0
    sys.stderr.write(f"\r[{'#' * k}{'.' * (width - k)}] {done}/{total}  {rate:.1f} runs/s  eta {eta:.0f} s ")
    sys.stderr.flush()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu-dir", required=True, type=pathlib.Path)
    ap.add_argument("--out", required=True, type=pathlib.Path)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--law", type=int, default=2)
    ap.add_argument("--tau1-max", type=float, default=TAU1_MAX)
    ap.add_argument("--tau2-max", type=float, default=TAU2_MAX)
    ap.add_argument("--stop-time", type=float, default=STOP_TIME)
    ap.add_argument("--step", type=float, default=1e-3)
    ap.add_argument("--k4-error", type=float, default=0.0,
                    help="law 2's k4 off by up to this fraction (uniform), like k1, k2 (default 0: exact)")
    ap.add_argument("--disturbance-scale", type=float, default=1.0,
                    help="amplitudes as a fraction of the paper's bounds (1 = D1, D2, D3 of Section 6; 0 = none)")
    ap.add_argument("--freq-min", type=float, default=0.1,
                    help="lowest disturbance frequency [Hz] (default 0.1; 0 with --freq-max 0: constant biases)")
    ap.add_argument("--freq-max", type=float, default=2.0, help="highest disturbance frequency [Hz] (default 2)")
    ap.add_argument("--amplitudes", choices=AMPLITUDES, default="bound",
                    help="each d_i's amplitude: its bound (default, the worst case) or uniform within it")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="a controller parameter for every run, e.g. law2_dither_acc=20 (repeatable)")
    ap.add_argument("--master", choices=("native", "fmpy"), default="native",
                    help="the co-simulation master: the native batch master (default) or fmpy (python/cosim.py)")
    import batch
    ap.add_argument("--batch-master", default=os.environ.get("BATCH_MASTER", str(ROOT / batch.BUILT)),
                    help=f"the native master's binary (default $BATCH_MASTER, else {batch.BUILT}, "
                         "where cargo xtask montecarlo builds it)")
    ap.add_argument("--scheduler", default=None,
                    help="address of a running dask scheduler (default: the native master's threads here, or a "
                         "LocalCluster with --master fmpy)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                    help="the native master's threads, or the LocalCluster's workers with --master fmpy")
    a = ap.parse_args(argv)
    if not 0 <= a.freq_min <= a.freq_max:
        raise SystemExit("montecarlo: need 0 <= --freq-min <= --freq-max")
    a.settings = parse_settings(a.set, a.fmu_dir / "HsmcController.fmu")
    if a.master == "native" and not (a.batch_master and os.access(a.batch_master, os.X_OK)):
        raise SystemExit(f"montecarlo: the native master needs --batch-master (or $BATCH_MASTER; cargo xtask "
                         f"montecarlo builds it), not {a.batch_master!r}; or run --master fmpy")

    a.out.mkdir(parents=True, exist_ok=True)
    cases = sample_cases(a.runs, a.seed, (a.freq_min, a.freq_max), a.amplitudes)
    params = dict(law=a.law, tau1_max=a.tau1_max, tau2_max=a.tau2_max, stop_time=a.stop_time, step=a.step,
                  d_scale=a.disturbance_scale, k4_error=a.k4_error, settings=a.settings)
    plant, ctrl = a.fmu_dir / "SphericalRobot.fmu", a.fmu_dir / "HsmcController.fmu"
    t0 = time.time()
    if a.master == "native" and not a.scheduler:
        # here: the native master's threads, the figures computed in this process as cases finish
        done = [0]

        def tick(n):
            done[0] += n
            bar(done[0], len(cases), t0)
        results = run_native(a.batch_master, plant, ctrl, cases, params, threads=a.workers, done=tick)
    else:
        results = on_dask(a, cases, params, plant, ctrl, t0)
    sys.stderr.write("\n")
    wall = time.time() - t0
    results.sort(key=lambda r: r["case"])
    write_outputs(a, results, wall)


#: cases per Dask task on the native master: big enough that a task's start (the master's
#: process, the archives unpacked) is small beside its runs, small enough to spread 1000 cases
CHUNK = 25


def on_dask(a, cases, params, plant, ctrl, t0):
    """The cases on a Dask cluster (a LocalCluster unless --scheduler names one): with the native
    master a task is a chunk of cases and the master's binary travels with it; with fmpy a task is
    a case. The FMUs and the binary are scattered once."""
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        for module in (ROOT / "python" / "cosim.py", ROOT / "python" / "batch.py", ROOT / "study" / "metrics.py"):
            client.upload_file(str(module))
        pb, cb = client.scatter([plant.read_bytes(), ctrl.read_bytes()], broadcast=True)
        if a.master == "native":
            [mb] = client.scatter([pathlib.Path(a.batch_master).read_bytes()], broadcast=True)
            futures = [client.submit(run_chunk, cases[i:i + CHUNK], mb, pb, cb, params, pure=False)
                       for i in range(0, len(cases), CHUNK)]
        else:
            futures = [client.submit(run_case, c, pb, cb, pure=False, **params) for c in cases]
        results = []
        for fut in as_completed(futures):
            r = fut.result()  # a chunk's list of figures, or one case's
            results.extend(r if isinstance(r, list) else [r])
            bar(len(results), len(cases), t0)
        return results
    finally:
        if cluster is not None:
            # our own cluster: retire its workers while the scheduler still answers their
            # heartbeats, so closing it does not log a worker's failed heartbeat (dask/distributed#7192)
            client.retire_workers(close_workers=True)
        client.close()
        if cluster is not None:
            cluster.close()


def band_rows(columns, edges, ok, label):
    """Table rows "runs in the band: share settled", one row per band [lo, hi) of `edges` (the last
    band closed), one cell per array in `columns`; bands empty in every column are left out."""
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        cells = []
        for v in columns:
            m = (v >= lo) & ((v < hi) if hi < edges[-1] else (v <= hi))
            cells.append(f"{m.sum()}: {100 * ok[m].mean():.1f} %" if m.any() else "-")
        if any(c != "-" for c in cells):
            rows.append(f"| {label(lo, hi)} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def by_frequency(results, ok):
    """Success against the slowest of the three disturbance frequencies, and against each d_i's own
    frequency: a disturbance across the direction tau2 can push is rejected only when it is fast
    enough, and d3 (the largest bound) decides most cases (docs/law2-research.md, section R3)."""
    f = np.array([[r["d1_freq"], r["d2_freq"], r["d3_freq"]] for r in results])
    rows = band_rows([f.min(axis=1)] + [f[:, j] for j in range(3)], [0.0, 0.3, 0.6, 1.0, 1.5, np.inf], ok,
                     lambda lo, hi: f">= {lo:g} Hz" if not np.isfinite(hi) else f"{lo:g} - {hi:g} Hz")
    return (f"\nSettled by {DEADLINE:g} s against the disturbance frequencies (runs in the band: share settled), "
            "by the slowest min(f1, f2, f3) and by each d_i's own frequency:\n\n"
            "| frequency | slowest | f1 (d1, roll) | f2 (d2, theta) | f3 (d3, psi) |\n|---|---:|---:|---:|---:|\n"
            + rows + "\n")


def by_amplitude(results, ok):
    """Success against each d_i's amplitude fraction a_i (with --amplitudes uniform)."""
    amp = np.array([[r[f"d{j + 1}_amp"] for j in range(3)] for r in results])
    rows = band_rows([amp[:, j] for j in range(3)], [0.0, 0.2, 0.4, 0.6, 0.8, 1.0], ok, lambda lo, hi: f"{lo:g} - {hi:g}")
    return (f"\nSettled by {DEADLINE:g} s against each d_i's amplitude a_i (a fraction of its bound; runs in the "
            "band: share settled):\n\n| a_i | d1 (roll) | d2 (theta) | d3 (psi) |\n|---|---:|---:|---:|\n"
            + rows + "\n")


#: where a run is at the deadline, in the order the reports list them
DEADLINE_PHASES = PHASES[:MODE_HOLD] + ("HOLD, then a touch-up before the end", "HOLD to the end, the error outside the band",
                                        "no record (a failed run, or one shorter than the deadline)")


def phase_at_deadline(row):
    """One of DEADLINE_PHASES: law 2's phase at the deadline, and for HOLD whether it lasted to
    the end (the error left the band while HOLD held, whose own exit is wider) or a touch-up followed."""
    mode, held = row.get("mode_at_deadline", math.nan), row.get("held_to_end", math.nan)
    if mode in range(MODE_HOLD):
        return PHASES[int(mode)]
    if mode == MODE_HOLD:
        return DEADLINE_PHASES[MODE_HOLD + int(held == 1)]
    return DEADLINE_PHASES[-1]


def at_the_deadline(results, ok):
    """The runs that did not settle by their phase at the deadline (phase_at_deadline). Empty when
    no run has a phase (laws 0 and 1)."""
    if not any(r.get("mode_at_deadline", math.nan) >= 0 for r in results):
        return ""
    phases = [phase_at_deadline(r) for r, good in zip(results, ok) if not good]
    n = max(len(phases), 1)
    body = "\n".join(f"| {label} | {phases.count(label)} | {100 * phases.count(label) / n:.1f} % |"
                     for label in DEADLINE_PHASES if label in phases)
    return (f"\nThe {len(phases)} runs that did not settle, by law 2's phase at {DEADLINE:g} s (`mode`; "
            "docs/law2.md, section 4):\n\n| phase at the deadline | runs | share of them |\n|---|---:|---:|\n"
            + body + "\n")


def write_outputs(a, results, wall):
    cols = list(results[0].keys())
    with open(a.out / "montecarlo.csv", "w") as f:
        f.write(",".join(f'"{c}"' for c in cols) + "\n")
        for r in results:
            f.write(",".join(f'"{r[c]}"' if isinstance(r[c], str) else repr(float(r[c])) for c in cols) + "\n")
    settle = np.array([r["settle"] for r in results])
    settle2 = np.array([r["settle_2pct"] for r in results])
    ok = settle <= DEADLINE
    nan = sum(not r["finite"] for r in results)
    errors = sum(bool(r["error"]) for r in results)
    band = (f"f_i uniform in [{a.freq_min:g}, {a.freq_max:g}] Hz" if a.freq_max > 0
            else "f_i = 0: constant biases s D_i sin(phase_i)")
    peak1 = np.nanmax([r["peak_tau1"] for r in results])
    peak2 = np.nanmax([r["peak_tau2"] for r in results])
    ch1 = np.array([r["chatter_tau1"] for r in results], dtype=float)
    ch2 = np.array([r["chatter_tau2"] for r in results], dtype=float)
    hf1 = np.array([r["hf_tau1"] for r in results], dtype=float)
    hf2 = np.array([r["hf_tau2"] for r in results], dtype=float)
    def med_max(x, digits):
        # "n/a" when no run has the figure (the amplitude needs runs longer than 1 s)
        x = x[np.isfinite(x)]
        return f"{np.median(x):.{digits}f} / {np.max(x):.{digits}f}" if len(x) else "n/a"

    fin = settle[np.isfinite(settle)]
    pct = (lambda q: f"{np.percentile(fin, q):.2f} s") if len(fin) else (lambda q: "n/a")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.hist(np.minimum(settle, a.stop_time + 0.5), bins=40, color="tab:blue")
    ax.axvline(DEADLINE, color="tab:red", ls="--", label=f"{DEADLINE:g} s deadline")
    ax.set_xlabel(f"settling time to |e| <= {TOL} rad [s] (never settled: plotted at {a.stop_time + 0.5:g} s)")
    ax.set_ylabel("runs")
    ax.set_title(f"law {a.law}: settling time over {len(results)} runs")
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out / "montecarlo_settling.png", dpi=120)
    plt.close(fig)

    dth = np.array([r["theta_ref"] - r["theta0"] for r in results])
    dps = np.array([wrap(r["psi_ref"] - r["psi0"]) for r in results])
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.scatter(dps[ok], dth[ok], s=8, c="tab:green", label="settled by 8 s")
    ax.scatter(dps[~ok], dth[~ok], s=14, c="tab:red", marker="x", label="not settled")
    ax.set_xlabel("yaw step (wrapped) [rad]")
    ax.set_ylabel("pitch step [rad]")
    ax.set_title(f"law {a.law}: success over start/target")
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(a.out / "montecarlo_success_map.png", dpi=120)
    plt.close(fig)

    verdict = "MET" if ok.mean() >= 0.95 and nan == 0 else "NOT MET"
    if a.disturbance_scale < 1.0:
        verdict += f" at {a.disturbance_scale:g} x the paper's disturbance bounds; (c) asks for 1 x"
    uniform = getattr(a, "amplitudes", "bound") == "uniform"
    settings = getattr(a, "settings", {})
    settings_line = ("\nController parameters set for every run: "
                     + ", ".join(f"`{k} = {v:g}`" for k, v in settings.items()) + ".") if settings else ""
    if uniform:
        verdict += "; amplitudes within the bounds, the default samples them at the bounds"
    lo, hi = wilson(int(ok.sum()), len(ok))
    interval = f"95 % interval {100 * lo:.1f}-{100 * hi:.1f} %"
    md = f"""# Monte Carlo robustness study, law {a.law}

{len(results)} runs (seed {a.seed}), {a.step * 1e3:g} ms communication step, {a.stop_time:g} s each, torque limits
|tau1| <= {a.tau1_max:g} N.m, |tau2| <= {a.tau2_max:g} N.m, disturbances at {a.disturbance_scale:g} x the paper's
bounds{" (each amplitude a uniform fraction of that)" if uniform else ""}; wall time {wall:.0f} s.{settings_line}

| criterion (issue 5 (c)) | measured |
|---|---|
| settled (all angles within {TOL} rad, phi and psi modulo 2 pi) by {DEADLINE:g} s in >= 95 % of runs | **{100 * ok.mean():.1f} %**, {interval} ({verdict}) |
| settled within 2 % of each step by {DEADLINE:g} s | {100 * np.mean(settle2 <= DEADLINE):.1f} % |
| runs with NaN or a refused step | {nan} ({errors} refused by an FMU) |
| settling time median / p90 / p95 | {pct(50)} / {pct(90)} / {pct(95)} |
| peak torques over all runs | tau1 {peak1:.3g} N.m, tau2 {peak2:.3g} N.m |
| chattering (sign changes of dtau/dt per s), median / max | tau1 {med_max(ch1, 2)}; tau2 {med_max(ch2, 2)} |
| chattering amplitude (RMS of tau minus its 25 ms moving average, from 1 s), median / max | tau1 {med_max(hf1, 3)} N.m; tau2 {med_max(hf2, 3)} N.m |

Sampled: start and target phi, psi uniform in [-pi, pi], theta uniform in [-0.9, 0.9] rad; the
controller's k1, k2 each off by a uniform +-10 % from the plant's (eq. 26 with the estimated
inertias), law 2's k4 by up to +-{100 * a.k4_error:g} %; disturbances d_i(t) = s a_i D_i sin(2 pi f_i t + phase_i) with the paper's bounds D = (0.2, 0.1,
0.3) rad/s2 (Section 6) scaled by s = {a.disturbance_scale:g}, {"a_i uniform in [0, 1]" if uniform else "a_i = 1"}, {band}, random phases.
{by_frequency(results, ok) if a.disturbance_scale > 0 and a.freq_max > 0 else ""}{at_the_deadline(results, ok) if not ok.all() else ""}{by_amplitude(results, ok) if uniform and a.disturbance_scale > 0 else ""}

![settling time](montecarlo_settling.png)

![success map](montecarlo_success_map.png)

Raw results: `montecarlo.csv` (one row per run, the sampled case first).
"""
    (a.out / "montecarlo.md").write_text(md)
    print(f"montecarlo: {100 * ok.mean():.1f} % settled by {DEADLINE:g} s ({interval}, {len(ok)} runs); "
          f"wrote {a.out / 'montecarlo.md'}")


if __name__ == "__main__":
    main()
