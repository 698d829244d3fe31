"""What any law could hold: a feasibility bound for the end of issue 5 (c)'s runs.

(c) counts a run as settled when all three angles stay within 0.02 rad from some time <= 8 s to
the end (10 s). For each sampled case of the Monte Carlo study (same sampler, same seed) this asks:
is there *any* control that keeps the band over the window [t0, 10] s, if it may choose the state
at t0 freely (inside the band) and where u points, and knows the disturbance? A case that fails is
out of reach of every law; one that passes is not thereby reachable by a causal law.

The model (docs/law2.md, section 7): near the target the error is a small rotation e in the body
frame, e'' = a + w(t), w the disturbance of eq. (31) mapped to the body rates at the target
attitude; the roll acceleration and the acceleration along u are free (tau1 and tau2 have two
orders of magnitude more than any w needs), the acceleration across u is bounded by `authority`
(the mean push of an in-phase dither, (L18): 0.021 rad/s2 at law 2's default cap; 0: none). u's
angle in the y-z plane is beta(t) = b0 + c (t - t0) + (2 k4/k1) int int w1 (F2, F4: holding the
roll against w1 spins the sleeve), b0 the aim (free), c the sleeve-plus-shell momentum at t0 that
the disturbance leaves along the way (computed with theta at its target). The band is on the
Euler angles: |J^-1 e| <= 0.02, J the Euler-rate matrix of eq. (5) at the target. Each (case,
window, aim) is a sparse linear programme for the smallest excess s over the band (s = 0:
holdable).
"""
import argparse
import math
import os
import pathlib
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from scipy.optimize import linprog, minimize_scalar
from scipy.sparse import coo_matrix, csr_matrix, vstack

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import montecarlo as mc  # noqa: E402  (study/, beside this file: the sampler and the bounds)

SPIN = 2 * mc.K4 / mc.K1  # c' = (2 k4/k1) w1, F4
END = 10.0  # s, the Monte Carlo's run length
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


class Window:
    """The linear programme of one case over [t0, END] with step h, minus the aim's rows."""

    def __init__(self, case, t0, h, scale=1.0):
        self.n = n = int(round((END - t0) / h))
        phi, th = case["phi_ref"], case["theta_ref"]
        signal = mc.disturbance_signal(case, scale)
        quad = t0 + h * (np.arange(n)[:, None] + (np.arange(4)[None, :] + 0.5) / 4)  # 4 points per step
        w = body_disturbance(phi, th, np.array([signal(t) for t in quad.ravel()])).reshape(n, 4, 3).mean(axis=1)
        c_int = np.concatenate([[0.0], np.cumsum(w[:, 0] * h)])
        cc_int = np.concatenate([[0.0], np.cumsum((c_int[:-1] + 0.5 * w[:, 0] * h) * h)])
        self.turn = SPIN * 0.5 * (cc_int[:-1] + cc_int[1:])  # u's turn from w1 at the step midpoints
        self.mid = (np.arange(n) + 0.5) * h
        sf, cf, st, ct = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th)
        j_inv = np.linalg.inv(np.array([[1, 0, -st], [0, cf, sf * ct], [0, -sf, cf * ct]]))  # eq. (5) at the target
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

    def excess(self, b0, c0, authority):
        """Smallest excess over the band with u aimed at b0 at t0 [rad]; inf if the LP fails."""
        n = self.n
        beta = b0 + c0 * self.mid + self.turn
        ny, nz = -np.sin(beta), np.cos(beta)  # across u
        r = np.arange(n)
        across = coo_matrix((np.concatenate([ny, nz, -ny, -nz]),
                             (np.concatenate([r, r, r + n, r + n]), np.concatenate([self.acc_y, self.acc_z] * 2))),
                            shape=(2 * n, self.nv))
        res = linprog(self.cost, A_ub=vstack([self.a_band, across]).tocsr(),
                      b_ub=np.concatenate([self.b_band, np.full(2 * n, authority)]),
                      A_eq=self.a_eq, b_eq=self.b_eq, bounds=self.bounds, method="highs")
        return float(res.fun) if res.status == 0 else math.inf


def judge(case, t0, h, authority, scale):
    """(smallest excess over all aims, share of the AIMS aims that hold) for one case and window."""
    win = Window(case, t0, h, scale)
    c0 = momentum_at(case, t0, scale)
    aims = np.arange(AIMS) * math.pi / AIMS
    excess = np.array([win.excess(b, c0, authority) for b in aims])
    best = float(excess.min())
    if best > FEASIBLE:  # refine around the best grid aim before calling the case out of reach
        b = aims[int(excess.argmin())]
        r = minimize_scalar(lambda x: win.excess(x, c0, authority), bracket=(b - math.pi / AIMS, b, b + math.pi / AIMS),
                            options=dict(maxiter=40))
        best = min(best, float(r.fun))
    return best, float(np.mean(excess <= FEASIBLE))


def _job(args):
    return judge(*args)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True, type=pathlib.Path)
    ap.add_argument("--runs", type=int, default=200, help="cases of the Monte Carlo sampler (the first N of its seed)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--starts", default="8,6,4,2", help="window starts t0 [s], comma-separated (the window ends at 10 s)")
    ap.add_argument("--authority", type=float, default=0.021,
                    help="bound on the acceleration across u [rad/s2] (default: law 2's dither at its default cap)")
    ap.add_argument("--disturbance-scale", type=float, default=1.0)
    ap.add_argument("--amplitudes", choices=mc.AMPLITUDES, default="bound")
    ap.add_argument("--step", type=float, default=0.04, help="time step of the programme [s]")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    a = ap.parse_args(argv)
    starts = [float(s) for s in a.starts.split(",")]
    if not all(0.0 <= s < END for s in starts) or not a.authority >= 0.0 or not a.step > 0.0:
        raise SystemExit(f"hold_bound: need 0 <= each start < {END:g} s, authority >= 0 and step > 0")
    cases = mc.sample_cases(a.runs, a.seed, amplitudes=a.amplitudes)
    jobs = [(c, t0, a.step, a.authority, a.disturbance_scale) for t0 in starts for c in cases]
    t_start = time.time()
    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        results = list(pool.map(_job, jobs, chunksize=8))
    wall = time.time() - t_start
    a.out.mkdir(parents=True, exist_ok=True)
    with open(a.out / "hold_bound.csv", "w") as f:
        f.write("case,t0,excess,aims_that_hold,d1_freq,d2_freq,d3_freq\n")
        for (c, t0, *_), (best, share) in zip(jobs, results):
            f.write(f"{c['case']},{t0:g},{best:.3e},{share:.4f},{c['d1_freq']:.4f},{c['d2_freq']:.4f},{c['d3_freq']:.4f}\n")
    lines = [f"# What any law could hold over the end of a run (issue 5 (c))", "",
             f"{a.runs} cases of the Monte Carlo sampler (seed {a.seed}), disturbances at {a.disturbance_scale:g} x the "
             f"paper's bounds ({a.amplitudes}), across-u authority {a.authority:g} rad/s2, programme step "
             f"{a.step * 1e3:g} ms; wall time {wall:.0f} s. Model and assumptions: study/hold_bound.py, "
             "docs/law2.md section 7. Out of reach: no state at t0 and no aim keeps the band to 10 s.", "",
             "| window | out of reach of any law | cases where every aim holds | median share of aims that hold |",
             "|---|---|---|---|"]
    for i, t0 in enumerate(starts):
        part = results[i * len(cases):(i + 1) * len(cases)]
        excess = np.array([r[0] for r in part])
        share = np.array([r[1] for r in part])
        lines.append(f"| {t0:g} - {END:g} s | {100 * np.mean(excess > FEASIBLE):.1f} % | "
                     f"{100 * np.mean(share == 1.0):.1f} % | {100 * np.median(share):.0f} % |")
        print(lines[-1])
    (a.out / "hold_bound.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
