"""What any law could hold: a feasibility bound for the end of issue 5 (c)'s runs.

(c) counts a run as settled when all three angles stay within 0.02 rad from some time <= 8 s to
the end (10 s). For each sampled case of the Monte Carlo study (same sampler, same seed) this asks:
is there *any* control that keeps the band over the window [t0, 10] s, if it may choose the state
at t0 freely (inside the band) and where u points, and knows the disturbance? A case that fails is
out of reach of every law; one that passes is not thereby reachable by a causal law.

The model (docs/law2-research.md, section R3): near the target the error is a small rotation e in the body
frame, e'' = a + w(t), w the disturbance of eq. (31) mapped to the body rates at the target
attitude; the roll acceleration and the acceleration along u are free (tau1 and tau2 have two
orders of magnitude more than any w needs), the acceleration across u is bounded by `authority`
(what law 2's in-phase dither (L18) pushes at its base cap, dither_acc = 10 (it grows to 25 where (L25) finds a slow push): |kappa| A b / 2 = 0.051 rad/s2; 0:
none). u's angle in the y-z plane is beta(t) = b0 + c0 (t - t0) + (2 k4/k1) int int w1 (F2, F4:
holding the roll against w1 spins the sleeve) + (1 + kappa) e_x (a roll offset inside the band
turns u: the static steering, linearised about the push that cancels w along u), b0 the aim
(free) and c0 the sleeve-plus-shell momentum at t0. c0 is a decision too: c' = (2 k4/k1)(d1 - d3
sin theta) along whatever path the approach takes, so c0 may lie anywhere in (2 k4/k1) [int d1 -
int |d3|, int d1 + int |d3|] over [0, t0] (`momentum_range`); the nominal value, theta at its
target all the way, is tried first. The band is on the Euler angles: |J^-1 e| <= 0.02, J the
Euler-rate matrix of eq. (5) at the target. Each (case, window, aim, c0) is a sparse linear
programme for the smallest excess s over the band (s = 0: holdable).

With --end the window ends later than the Monte Carlo's 10 s: a hold that must last. With --dither
the across-u authority is not a fixed bound but bought with band, as a roll/push dither buys it:
the dither's swing of the tilt along u, s, and of the roll, b, are variables of every step; its
mean push across u is kappa <phi a_u> = kappa <p' s> (the push along u a_u tilts u with the roll
phi by (1 + kappa) phi (F2), and the roll acceleration p' about the axis tilted by the along-u
swing s pushes across u by -p' s; for a periodic dither <phi a_u> = <p' s> by parts, so the two
add to kappa <phi a_u>). Whatever the waveform, |<phi a_u>| <= b k2 tau2max and |<p' s>| <= s k1
tau1max, so the push across u is at most PUSH_PER_SWING s and at most PUSH_PER_ROLL b (a sinusoid
gets half of either), and the error plus both swings must stay in the band. (Favourable to the
law: the whole of both torque budgets goes to the dither, and its mean push acts at once, without
averaging over a period.) tests/python/test_hold_bound.py checks these averaged models against
eq. (28) by simulation.

With --arrivals (a montecarlo.csv) the window is [8, 10] s and the start is no longer free: each
run starts from the plant state law 2 had reached at 8 s (recorded by the Monte Carlo), so the
bound says what a better hold, even one that knew the disturbance to come, could still save from
where the law arrived.
"""
import argparse
import csv
import math
import os
import pathlib
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from scipy.optimize import linprog, minimize_scalar
from scipy.sparse import coo_matrix, csr_matrix, hstack, vstack

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import montecarlo as mc  # noqa: E402  (study/, beside this file: the sampler and the bounds)

SPIN = 2 * mc.K4 / mc.K1  # c' = (2 k4/k1) w1, F4
END = mc.STOP_TIME  # s, the Monte Carlo's run length
KAPPA = 1 - 2 * mc.K4 / mc.K1  # F2: alpha' = kappa p + c; -1.70 with the estimated inertias
# The push across u of a roll/push dither (module docstring): kappa <phi a_u>, phi the roll, a_u
# the push along u. The sleeve turning u alone would give (1 + kappa) <phi a_u> (-0.70, the
# coefficient before issue 22); the roll axis tilted by the along-u swing adds -<p' s> = -<phi a_u>.
ACROSS_PER_PRODUCT = abs(KAPPA)  # 1.70
STEER = 1 + KAPPA  # u's turn per rad of static roll offset (F2): -0.70


def sinusoid_push(push, roll):
    """Mean push across u [rad/s2] of an in-phase sinusoidal dither with push amplitude `push`
    along u [rad/s2] and roll amplitude `roll` [rad]: |kappa| A b / 2."""
    return ACROSS_PER_PRODUCT * push * roll / 2


LAW2_DITHER = sinusoid_push(10.0, 0.006)  # law 2's base cap and roll when the bound was corrected (issue 22; the roll is 8.7 mrad and the base cap 12 rad/s2 since (L26), src/law2.rs (L18), and the push a flat top since (L18b), 0.100 rad/s2 at the base cap): 0.051 rad/s2
# Waveform-free: |kappa <phi a_u>| <= |kappa| b k2 tau2max and |kappa <p' s>| <= |kappa| s k1 tau1max
# (the Monte Carlo's limits).
PUSH_PER_SWING = ACROSS_PER_PRODUCT * mc.K1 * mc.TAU1_MAX  # 1/s2: 31.5
PUSH_PER_ROLL = ACROSS_PER_PRODUCT * mc.K2 * mc.TAU2_MAX  # 1/s2: 45.3
C0_GRID = 9  # values of c0 tried over its reachable range when the nominal one does not hold
AIMS = 24  # aims b0 tried over [0, pi) (u and -u are the same direction for tau2)
FEASIBLE = 1e-6  # rad: an excess below this is holdable (LP tolerance)


def body_disturbance(phi, theta, d):
    """Eq. (31)'s (d1, d2, d3) as body-rate derivatives at (phi, theta); d has shape (n, 3)."""
    sf, cf, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    return np.column_stack([d[:, 0] - d[:, 2] * st, d[:, 1] * cf + d[:, 2] * sf * ct,
                            -d[:, 1] * sf + d[:, 2] * cf * ct])


def momentum_at(case, t0, scale):
    """c at t0: (2 k4/k1) int_0^t0 w1, w1 = d1 - d3 sin(theta_ref) (the case starts at rest, c = 0)."""
    integral = []
    for j in range(3):
        a = scale * case.get(f"d{j + 1}_amp", 1.0) * mc.D_BOUNDS[j]
        f, ph = case[f"d{j + 1}_freq"], case[f"d{j + 1}_phase"]
        integral.append(a * t0 * math.sin(ph) if f == 0 else
                        a / (2 * math.pi * f) * (math.cos(ph) - math.cos(2 * math.pi * f * t0 + ph)))
    return SPIN * (integral[0] - math.sin(case["theta_ref"]) * integral[2])


def momentum_range(case, t0, scale, h=1e-3):
    """The c at t0 that some approach can reach [rad/s]: c' = (2 k4/k1)(d1 - d3 sin theta) with
    theta free along the way, so (2 k4/k1) [int d1 - int |d3|, int d1 + int |d3|] over [0, t0]
    (a superset: theta cannot jump, and must end at its target)."""
    signal = mc.disturbance_signal(case, scale)
    t = (np.arange(int(round(t0 / h))) + 0.5) * h
    d = np.array([signal(x) for x in t]).reshape(-1, 3)
    i1, i3 = d[:, 0].sum() * h, np.abs(d[:, 2]).sum() * h
    return SPIN * (i1 - i3), SPIN * (i1 + i3)


def c0_candidates(case, t0, scale, grid=C0_GRID):
    """The nominal c0 (theta at its target since t = 0) first, then `grid` values over the range."""
    lo, hi = momentum_range(case, t0, scale)
    return [momentum_at(case, t0, scale)] + list(np.linspace(lo, hi, grid))


def euler_to_body(phi, theta):
    """J of eq. (5) inverted: body rates from Euler rates at (phi, theta)."""
    sf, cf, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    return np.array([[1, 0, -st], [0, cf, sf * ct], [0, -sf, cf * ct]])


class Window:
    """The linear programme of one case over [t0, end] with step h, minus the aim's rows."""

    def __init__(self, case, t0, h, scale=1.0, end=END):
        self.n = n = int(round((end - t0) / h))
        phi, th = case["phi_ref"], case["theta_ref"]
        signal = mc.disturbance_signal(case, scale)
        quad = t0 + h * (np.arange(n)[:, None] + (np.arange(4)[None, :] + 0.5) / 4)  # 4 points per step
        self.w = w = body_disturbance(phi, th, np.array([signal(t) for t in quad.ravel()])).reshape(n, 4, 3).mean(axis=1)
        c_int = np.concatenate([[0.0], np.cumsum(w[:, 0] * h)])
        cc_int = np.concatenate([[0.0], np.cumsum((c_int[:-1] + 0.5 * w[:, 0] * h) * h)])
        self.turn = SPIN * 0.5 * (cc_int[:-1] + cc_int[1:])  # u's turn from w1 at the step midpoints
        self.mid = (np.arange(n) + 0.5) * h
        self.j_inv = j_inv = np.linalg.inv(euler_to_body(phi, th))  # eq. (5) at the target
        # variables: e at n + 1 nodes (3 each), e' at the nodes, the acceleration per step, s
        ne = 3 * (n + 1)
        self.nv = nv = 2 * ne + 3 * n + 1
        k = np.repeat(np.arange(n), 3)
        m = np.tile(np.arange(3), n)
        e0, e1, v0, v1, acc = 3 * k + m, 3 * (k + 1) + m, ne + 3 * k + m, ne + 3 * (k + 1) + m, 2 * ne + 3 * k + m
        rows = np.arange(3 * n)
        # e_{k+1} = e_k + h e'_k + h^2/2 (a_k + w_k);  e'_{k+1} = e'_k + h (a_k + w_k)
        eq = coo_matrix((np.concatenate([np.ones(3 * n), -np.ones(3 * n), np.full(3 * n, -h), np.full(3 * n, -h * h / 2),
                                         np.ones(3 * n), -np.ones(3 * n), np.full(3 * n, -h)]),
                         (np.concatenate([rows] * 4 + [rows + 3 * n] * 3),
                          np.concatenate([e1, e0, v0, acc, v1, v0, acc]))), shape=(6 * n, nv))
        self.a_eq = csr_matrix(eq)
        self.b_eq = np.concatenate([h * h / 2 * w.ravel(), h * w.ravel()])
        # +-(J^-1 e_k)_i - s <= 0.02 at every node
        band = []
        for node in range(n + 1):
            for i in range(3):
                for sign in (1.0, -1.0):
                    band.append((3 * node, sign * j_inv[i]))
        r = np.repeat(np.arange(len(band)), 4)
        c = np.array([[b + 0, b + 1, b + 2, nv - 1] for b, _ in band]).ravel()
        v = np.array([[*coef, -1.0] for _, coef in band]).ravel()
        self.a_band = csr_matrix(coo_matrix((v, (r, c)), shape=(len(band), nv)))
        self.b_band = np.full(len(band), mc.TOL)
        self.acc_y, self.acc_z = 2 * ne + 3 * np.arange(n) + 1, 2 * ne + 3 * np.arange(n) + 2
        self.cost = np.zeros(nv)
        self.cost[-1] = 1.0
        self.bounds = [(None, None)] * (nv - 1) + [(0.0, None)]

    def excess(self, b0, c0, authority, start=None, dither=False, steering=True, push=None):
        """Smallest excess over the band with u aimed at b0 at t0 [rad]; inf if the LP fails.
        `start` = (e, e') fixes the state at t0 (default: free). With `dither` the across-u
        authority is bought with band (module docstring) and `authority` is not used; `push` =
        (per swing, per roll) replaces PUSH_PER_SWING, PUSH_PER_ROLL (to compare models).
        `steering`: u turned by a roll offset in band (module docstring)."""
        per_swing, per_roll = push if push is not None else (PUSH_PER_SWING, PUSH_PER_ROLL)
        n, nv = self.n, self.nv
        extra = 2 * n if dither else 0  # the dither's swings s_k (tilt along u) and b_k (roll), per step
        bounds = list(self.bounds) + [(0.0, mc.TOL)] * extra
        if start is not None:
            ne = 3 * (n + 1)
            for m in range(3):
                bounds[m] = (start[0][m],) * 2
                bounds[ne + m] = (start[1][m],) * 2
        beta = b0 + c0 * self.mid + self.turn
        ny, nz = -np.sin(beta), np.cos(beta)  # across u
        r = np.arange(n)
        # the static steering: a roll offset e_x turns u by STEER e_x, which turns the push that
        # cancels w along u, -(u . w) u, by as much: across u it adds STEER e_x (u . w), e_x at the
        # step's midpoint (the mean of its two nodes)
        steer = 0.5 * STEER * (np.cos(beta) * self.w[:, 1] + np.sin(beta) * self.w[:, 2]) * steering
        ex0, ex1 = 3 * r, 3 * (r + 1)
        cols = np.concatenate([self.acc_y, self.acc_z, ex0, ex1] * 2)
        rows = np.concatenate([r] * 4 + [r + n] * 4)
        vals = np.concatenate([ny, nz, steer, steer, -ny, -nz, -steer, -steer])
        a_band, a_eq = self.a_band, self.a_eq
        n_across = 2 * n
        if dither:  # |across . a_k| <= per_swing s_k: the rows above, right-hand side 0
            cols = np.concatenate([cols, nv + r, nv + r])
            rows = np.concatenate([rows, r, r + n])
            vals = np.concatenate([vals, np.full(2 * n, -per_swing)])
            # and <= per_roll b_k: the same rows again
            cols = np.concatenate([cols, cols[:8 * n], nv + n + r, nv + n + r])
            rows = np.concatenate([rows, rows[:8 * n] + 2 * n, r + 2 * n, r + 3 * n])
            vals = np.concatenate([vals, vals[:8 * n], np.full(2 * n, -per_roll)])
            n_across = 4 * n
            a_band = hstack([a_band, self.swings_in_band(beta)]).tocsr()
            a_eq = hstack([a_eq, csr_matrix((a_eq.shape[0], 2 * n))]).tocsr()
        across = coo_matrix((vals, (rows, cols)), shape=(n_across, nv + extra))
        res = linprog(np.concatenate([self.cost, np.zeros(extra)]), A_ub=vstack([a_band, across]).tocsr(),
                      b_ub=np.concatenate([self.b_band, np.full(n_across, 0.0 if dither else authority)]),
                      A_eq=a_eq, b_eq=self.b_eq, bounds=bounds, method="highs")
        return float(res.fun) if res.status == 0 else math.inf

    def swings_in_band(self, beta):
        """The band rows' columns for the dither's swings (s_k, then b_k): at node k, an Euler
        angle's share of step k's swing along u (the last node: the last step's) and of its roll."""
        n = self.n
        node = np.repeat(np.minimum(np.arange(n + 1), n - 1), 6)  # a_band's order: node, angle, sign
        along = np.abs(np.outer(np.cos(beta), self.j_inv[:, 1]) + np.outer(np.sin(beta), self.j_inv[:, 2]))
        along = np.repeat(np.vstack([along, along[-1:]]).ravel(), 2)
        roll = np.tile(np.repeat(np.abs(self.j_inv[:, 0]), 2), n + 1)
        band_rows = np.arange(6 * (n + 1))
        return coo_matrix((np.concatenate([along, roll]), (np.tile(band_rows, 2), np.concatenate([node, n + node]))),
                          shape=(6 * (n + 1), 2 * n))


def judge(case, t0, h, authority, scale, end=END, dither=False):
    """(smallest excess over all aims and c0, share of the AIMS aims that hold at the first c0
    that holds, or at the nominal c0) for one case and window [t0, end]; `dither`: the across-u
    authority bought with band instead of `authority`. c0 runs over `c0_candidates`, nominal first,
    until one holds."""
    win = Window(case, t0, h, scale, end)
    aims = np.arange(AIMS) * math.pi / AIMS
    best, share = math.inf, 0.0
    for k, c0 in enumerate(c0_candidates(case, t0, scale)):
        excess = np.array([win.excess(b, c0, authority, dither=dither) for b in aims])
        here = float(excess.min())
        if here > FEASIBLE:  # refine around the best grid aim before calling this c0 out of reach
            b = aims[int(excess.argmin())]
            # a programme the solver gives up on counts as 1 rad over, so the search never meets inf - inf
            r = minimize_scalar(lambda x: min(win.excess(x, c0, authority, dither=dither), 1.0),
                                bracket=(b - math.pi / AIMS, b, b + math.pi / AIMS),
                                options=dict(maxiter=40))
            here = min(here, float(r.fun))
        if k == 0 or here <= FEASIBLE:
            share = float(np.mean(excess <= FEASIBLE))
        best = min(best, here)
        if best <= FEASIBLE:
            break
    return best, share


def _job(args):
    return judge(*args)


def arrival(row):
    """The programme's start from a Monte Carlo row's plant state at the deadline: the error
    e = J (Euler error), its rate (the body rates), u's aim (the sleeve angle) and c = z7 + (2 k4/k1) p."""
    j = euler_to_body(row["phi_ref"], row["theta_ref"])
    d = np.array([mc.wrap(row["at_deadline_phi"] - row["phi_ref"]), row["at_deadline_theta"] - row["theta_ref"],
                  mc.wrap(row["at_deadline_psi"] - row["psi_ref"])])
    rates = np.array([row["at_deadline_p"], row["at_deadline_q"], row["at_deadline_r"]])
    return (j @ d, rates), row["at_deadline_alpha"], row["at_deadline_omega_sleeve"] + SPIN * row["at_deadline_p"]


def judge_arrival(row, h, authority):
    """(holdable from the arrival with u as it was, with some aim, from a free start with u as it
    was) for one Monte Carlo row."""
    win = Window(row, mc.DEADLINE, h, row["disturbance_scale"])
    start, aim, c0 = arrival(row)
    ok = lambda x: x <= FEASIBLE  # noqa: E731
    as_was = ok(win.excess(aim, c0, authority, start))
    some_aim = as_was or any(ok(win.excess(b, c0, authority, start)) for b in np.arange(AIMS) * math.pi / AIMS)
    return as_was, some_aim, ok(win.excess(aim, c0, authority))


def _arrival_job(args):
    return judge_arrival(*args)


def read_arrivals(path):
    """The rows of a montecarlo.csv that have a state at the deadline, with numbers as floats."""
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            row = {k: (v if k == "error" else float(v)) for k, v in r.items()}
            if all(math.isfinite(row.get(f"at_deadline_{k}", math.nan)) for k in mc.ARRIVAL):
                rows.append(row)
    return rows


def arrivals_report(rows, results, authority, wall):
    """hold_bound_arrivals.md: per group of runs (settled; not settled, by law 2's phase at 8 s), how
    many a law knowing the disturbance to come could hold over [8, 10] s from where they were."""
    groups = [("settled by 8 s", lambda r: r["settle"] <= mc.DEADLINE)]
    groups += [(f"not settled, at 8 s: {phase}", lambda r, phase=phase: r["settle"] > mc.DEADLINE and mc.phase_at_deadline(r) == phase)
               for phase in mc.DEADLINE_PHASES]
    lines = ["# What a better hold could save from where law 2 arrived (issue 5 (c))", "",
             f"{len(rows)} Monte Carlo runs with a state at 8 s; window 8 - 10 s, across-u authority {authority:g} "
             f"rad/s2; wall time {wall:.0f} s. Each run starts from its own state at 8 s; the control knows the "
             "disturbance to come (study/hold_bound.py, docs/law2-research.md section R3).", "",
             "| runs | count | holdable from their state, u as it was | ... with some aim of u | from a free start in the band, u as it was |",
             "|---|---:|---:|---:|---:|"]
    for label, member in groups:
        idx = [i for i, r in enumerate(rows) if member(r)]
        if not idx:
            continue
        col = lambda j: f"{sum(results[i][j] for i in idx)} ({100 * np.mean([results[i][j] for i in idx]):.1f} %)"  # noqa: E731
        lines.append(f"| {label} | {len(idx)} | {col(0)} | {col(1)} | {col(2)} |")
    failed = [i for i, r in enumerate(rows) if r["settle"] > mc.DEADLINE]
    saved = sum(results[i][0] for i in failed)
    lines += ["", f"Of the {len(failed)} runs that did not settle, {saved} ({100 * saved / max(len(rows), 1):.1f} % of all "
              "runs) could be held from where law 2 was at 8 s, u as it was: what a better hold alone could add."]
    return "\n".join(lines) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, type=pathlib.Path)
    ap.add_argument("--runs", type=int, default=200, help="cases of the Monte Carlo sampler (the first N of its seed)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--starts", default="8,6,4,2", help="window starts t0 [s], comma-separated")
    ap.add_argument("--end", type=float, default=END,
                    help=f"end of every window [s] (default {END:g}, the Monte Carlo's run; later: a hold that must last)")
    ap.add_argument("--authority", type=float, default=round(LAW2_DITHER, 4),
                    help="bound on the acceleration across u [rad/s2] (default: law 2's dither at its base cap)")
    ap.add_argument("--dither", action="store_true",
                    help="buy the authority across u with band, as a roll/push dither does, instead of --authority")
    ap.add_argument("--disturbance-scale", type=float, default=1.0)
    ap.add_argument("--amplitudes", choices=mc.AMPLITUDES, default="bound")
    ap.add_argument("--step", type=float, default=0.04, help="time step of the programme [s]")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--arrivals", type=pathlib.Path, default=None,
                    help="a montecarlo.csv: judge [8, 10] s from each run's state at 8 s instead of a free start "
                         "(the runs, their disturbances and scale then come from the CSV; --runs, --seed, --starts, "
                         "--end, --dither, --disturbance-scale and --amplitudes are not used)")
    a = ap.parse_args(argv)
    if a.arrivals is not None:
        return main_arrivals(a)
    starts = [float(s) for s in a.starts.split(",")]
    if not all(0.0 <= s < a.end for s in starts) or not a.authority >= 0.0 or not a.step > 0.0:
        raise SystemExit(f"hold_bound: need 0 <= each start < the end ({a.end:g} s), authority >= 0 and step > 0")
    cases = mc.sample_cases(a.runs, a.seed, amplitudes=a.amplitudes)
    jobs = [(c, t0, a.step, a.authority, a.disturbance_scale, a.end, a.dither) for t0 in starts for c in cases]
    t_start = time.time()
    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        results = list(pool.map(_job, jobs, chunksize=8))
    wall = time.time() - t_start
    a.out.mkdir(parents=True, exist_ok=True)
    with open(a.out / "hold_bound.csv", "w") as f:
        f.write("case,t0,excess,aims_that_hold,d1_freq,d2_freq,d3_freq\n")
        for (c, t0, *_), (best, share) in zip(jobs, results):
            f.write(f"{c['case']},{t0:g},{best:.3e},{share:.4f},{c['d1_freq']:.4f},{c['d2_freq']:.4f},{c['d3_freq']:.4f}\n")
    authority = (f"across-u authority bought with band by a dither (at most {PUSH_PER_SWING:.2f} rad/s2 per rad of "
                 f"along-u swing and {PUSH_PER_ROLL:.2f} per rad of roll swing)" if a.dither
                 else f"across-u authority {a.authority:g} rad/s2")
    lines = ["# What any law could hold over the end of a run (issue 5 (c))", "",
             f"{a.runs} cases of the Monte Carlo sampler (seed {a.seed}), disturbances at {a.disturbance_scale:g} x the "
             f"paper's bounds ({a.amplitudes}), {authority}, programme step "
             f"{a.step * 1e3:g} ms; wall time {wall:.0f} s. Model and assumptions: study/hold_bound.py, "
             f"docs/law2-research.md section R3. Out of reach: no state at t0 and no aim keeps the band to {a.end:g} s.", "",
             "| window | out of reach of any law | cases where every aim holds | median share of aims that hold |",
             "|---|---|---|---|"]
    for i, t0 in enumerate(starts):
        part = results[i * len(cases):(i + 1) * len(cases)]
        excess = np.array([r[0] for r in part])
        share = np.array([r[1] for r in part])
        lines.append(f"| {t0:g} - {a.end:g} s | {100 * np.mean(excess > FEASIBLE):.1f} % | "
                     f"{100 * np.mean(share == 1.0):.1f} % | {100 * np.median(share):.0f} % |")
        print(lines[-1])
    (a.out / "hold_bound.md").write_text("\n".join(lines) + "\n")


def main_arrivals(a):
    if not a.authority >= 0.0 or not a.step > 0.0:
        raise SystemExit("hold_bound: need authority >= 0 and step > 0")
    if not a.arrivals.is_file():
        raise SystemExit(f"hold_bound: no Monte Carlo results at {a.arrivals} (run cargo xtask montecarlo first)")
    rows = read_arrivals(a.arrivals)
    if not rows:
        raise SystemExit(f"hold_bound: {a.arrivals} has no run with a state at {mc.DEADLINE:g} s "
                         "(runs shorter than the deadline, or results from before the state was recorded)")
    t_start = time.time()
    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        results = list(pool.map(_arrival_job, [(r, a.step, a.authority) for r in rows], chunksize=8))
    wall = time.time() - t_start
    a.out.mkdir(parents=True, exist_ok=True)
    with open(a.out / "hold_bound_arrivals.csv", "w") as f:
        f.write("case,settle,mode_at_deadline,held_to_end,holdable_as_was,holdable_some_aim,holdable_free_start\n")
        for r, res in zip(rows, results):
            f.write(f"{int(r['case'])},{r['settle']},{r['mode_at_deadline']:g},{r['held_to_end']:g},"
                    + ",".join(str(int(x)) for x in res) + "\n")
    text = arrivals_report(rows, results, a.authority, wall)
    (a.out / "hold_bound_arrivals.md").write_text(text)
    print(text.splitlines()[-1])


if __name__ == "__main__":
    main()
