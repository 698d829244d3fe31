#!/usr/bin/env python3
"""The paper's experiment (Liu 2020, Section 6) through fmpy, for every law the controller FMU
offers, without and with disturbances. Writes <out>/report.md, PNG figures and one CSV per run.

    study.py --fmu-dir target/fmu --out target/study

The set of laws is read from the controller's modelDescription (the `law` Integer's min..max), so a
law added there is studied without changes here. The closed loop is python/cosim.py's Gauss-Seidel
master (1 ms communication step, torques held over a step).
"""
import argparse
import contextlib
import io
import math
import os
import pathlib
import re
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from fmpy import read_model_description  # noqa: E402

from cosim import CONTROLLER_RECORD, PLANT_RECORD, closed_loop  # noqa: E402
from metrics import chattering_rate, high_frequency_rms, step_response  # noqa: E402

# ----------------------------------------------------------------------------- the experiment
#: Initial attitude (phi, theta, psi) = (pi/2, pi/4, pi/4), paper Section 6; rates zero.
START = (math.pi / 2, math.pi / 4, math.pi / 4)
#: Desired attitude (phi_d, theta_d, psi_d) = (pi/6, pi/3, pi/2), paper Section 6.
TARGET = (math.pi / 6, math.pi / 3, math.pi / 2)
#: Communication step and horizon. The paper gives no sample time (findings.md, "Missing data");
#: 1 ms and 0..3 s are this study's choice (the paper's Figs. 3-7 span about 3 s).
STEP = 1e-3
STOP = 3.0
#: Disturbance bounds D1, D2, D3 = 0.2, 0.1, 0.3, paper Section 6 ("modeling errors and
#: interferences"), fed to the plant's d1, d2, d3 inputs (accelerations added to phi'', theta'',
#: psi'', eq. 31). The paper gives only the bounds; the signal shape is this study's choice:
#: d_i(t) = D_i sin(2 pi f_i t + pi/4) with f = (0.5, 1, 2) Hz (distinct, several periods in 3 s;
#: the phase pi/4 borrowed from the paper's current disturbance 0.6 + 0.8 sin(0.8 t + pi/4)).
D_BOUNDS = (0.2, 0.1, 0.3)  # paper Section 6
D_FREQ = (0.5, 1.0, 2.0)  # Hz, chosen here
D_PHASE = math.pi / 4  # chosen here (cf. the paper's tau_w phase)
#: The paper's claims (Section 6, on Figs. 3-7).
CLAIM_RISE = 0.6  # s, "the rise time is less than 0.6 s"
CLAIM_SETTLE = 1.0  # s, "the transition time is less than 1 s"
#: Criteria this study uses for the qualitative claims (stated in the report):
NO_OSC_OVERSHOOT = 2.0  # %: "no oscillation" = overshoot within the 2 % band and no swing through it
SMOOTH_RATE = 10.0  # 1/s: "no chattering" = at most this many sign changes of d(tau)/dt per second
SMALL_CHATTER_RMS = 5.0  # N.m: "small chattering" = high-frequency RMS below the estimated motor
#                           limit |tau1| <= 5 N.m (findings.md, an estimate, not from the paper)
ANGLES = [("phi", "roll"), ("theta", "pitch"), ("psi", "yaw")]


def disturbance(t):
    return tuple(D * math.sin(2 * math.pi * f * t + D_PHASE) for D, f in zip(D_BOUNDS, D_FREQ))


# ----------------------------------------------------------------------------- model descriptions

def variables(fmu):
    return {v.name: v for v in read_model_description(fmu).modelVariables}


def laws(controller_vars):
    """(law number, description) for every law the controller declares: the `law` Integer's
    min..max, with the text 'N = ...' of its description where there is one."""
    v = controller_vars["law"]
    lo, hi = int(v.min), int(v.max)
    text = v.description or ""
    named = {}
    for num, body in re.findall(r"(?:^|[:;])\s*(\d+)\s*=\s*([^;]+)", text):
        # drop a trailing aside such as "(2, the working law, is not available yet)"
        named[int(num)] = re.sub(r"\s*\(\d+\s*,[^()]*\)\s*$", "", body).strip()
    return [(n, named.get(n, f"law {n}")) for n in range(lo, hi + 1)]


# ----------------------------------------------------------------------------- runs

class Progress:
    """One text line on stderr per run, updated in place every 10 %."""

    def __init__(self, label, total_runs, index):
        self.label, self.total, self.index, self.last = label, total_runs, index, -1

    def __call__(self, i, n):
        pct = 100 * i // n
        if pct // 10 != self.last // 10 or i == n:
            self.last = pct
            sys.stderr.write(f"\rstudy: run {self.index}/{self.total} {self.label:<24s} {pct:3d} %")
            sys.stderr.flush()

    def done(self, note=""):
        sys.stderr.write(f"\rstudy: run {self.index}/{self.total} {self.label:<24s} done {note}\n")
        sys.stderr.flush()


def run(plant, controller, law, disturbed, progress, plant_interface="CoSimulation"):
    """One closed-loop run. If the plant refuses a step (fmi2Discard: singular attitude, more than
    1e6 substeps, non-finite state) the run is repeated up to the last step that was taken, and the
    failure is returned with it."""
    kw = dict(
        stop_time=STOP, step=STEP,
        plant_start={"phi0": START[0], "theta0": START[1], "psi0": START[2]},
        controller_start={"law": law, "phi_ref": TARGET[0], "theta_ref": TARGET[1], "psi_ref": TARGET[2]},
        disturbance=disturbance if disturbed else None,
        plant_interface=plant_interface,
    )
    last = [0]

    def prog(i, n):
        last[0] = i
        progress(i, n)

    log = io.StringIO()  # fmpy's default FMU logger prints; keep what the FMUs say
    try:
        with contextlib.redirect_stdout(log):
            return closed_loop(plant, controller, progress=prog, **kw), None
    except Exception as e:  # fmpy's FMICallException from fmi2DoStep (or another call)
        k = last[0]
        said = [ln.strip() for ln in log.getvalue().splitlines() if ln.startswith(("[DISCARD]", "[ERROR]", "[FATAL]"))]
        failure = {"time": k * STEP, "error": f"{e}" + (f"; the FMU logged: {said[-1]}" if said else "")}
        if k < 1:
            return None, failure
        kw["stop_time"] = k * STEP
        with contextlib.redirect_stdout(io.StringIO()):
            return closed_loop(plant, controller, **kw), failure


def with_disturbance_columns(res, disturbed):
    d = np.array([disturbance(t) if disturbed else (0.0, 0.0, 0.0) for t in res.time])
    return d


def write_csv(path, res, d):
    names = list(res.dtype.names) + ["d1", "d2", "d3"]
    cols = [res[n] for n in res.dtype.names] + [d[:, 0], d[:, 1], d[:, 2]]
    data = np.column_stack(cols)
    with open(path, "w") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for row in data:
            f.write(",".join(repr(float(x)) for x in row) + "\n")


# ----------------------------------------------------------------------------- analysis

def singularities(res, k2, big_c):
    """Where the law divides by (nearly) zero: C F2 + F3 = k2 (C cos(beta) + sin(beta)/cos(theta)),
    beta = phi + alpha (eqs. 31, 50), and cos(theta) (Euler angles)."""
    beta = res.phi + res.alpha
    den = k2 * (big_c * np.cos(beta) + np.sin(beta) / np.cos(res.theta))
    return {
        "den_sign_changes": int(np.count_nonzero(np.diff(np.sign(den)) != 0)),
        "den_min": float(np.min(np.abs(den))),
        "den_scale": float(k2 * big_c),
        "cos_theta_min": float(np.min(np.abs(np.cos(res.theta)))),
    }


def analyse(res, failure, k2, big_c):
    out = {"failure": failure, "t_end": float(res.time[-1])}
    for name, _ in ANGLES:
        i = [a for a, _ in ANGLES].index(name)
        out[name] = step_response(res.time, getattr(res, name), START[i], TARGET[i])
        out[name]["max_abs_err_last_s"] = float(np.max(np.abs(getattr(res, name)[res.time >= res.time[-1] - 1.0] - TARGET[i])))
    for tau in ("tau1", "tau2"):
        x = getattr(res, tau)
        out[tau] = {
            "peak": float(np.max(np.abs(x))),
            "chatter": chattering_rate(res.time, x),
            "hf_rms": high_frequency_rms(res.time, x),
        }
    out["alpha_final"] = float(res.alpha[-1])
    out["sliding_final"] = {n: float(getattr(res, n)[-1]) for n in ("s1", "s2", "s3", "S")}
    out["finite"] = bool(np.all(np.isfinite(np.column_stack([res[n] for n in res.dtype.names]))))
    out["sing"] = singularities(res, k2, big_c)
    return out


CLAIM_NAMES = {"rise": "rise time", "settle": "settling", "no_osc": "no oscillation",
               "tau1_small": "small tau1 chattering", "tau2_none": "no tau2 chattering"}


def verdicts(a):
    """Per-claim verdicts for one run (True = holds), with the deciding figures."""
    full = a["failure"] is None and a["t_end"] >= STOP - 1e-9
    rise = [a[n]["rise"] for n, _ in ANGLES]
    settle = [a[n]["settling"] for n, _ in ANGLES]
    osc = [(a[n]["overshoot"], a[n]["band_crossings"]) for n, _ in ANGLES]
    return {
        "rise": full and all(r is not None and r < CLAIM_RISE for r in rise),
        "settle": full and all(s is not None and s < CLAIM_SETTLE for s in settle),
        "no_osc": full and all(o <= NO_OSC_OVERSHOOT and c == 0 for o, c in osc),
        # "small chattering" is a bound: a torque that does not chatter at all satisfies it too
        "tau1_small": full and (a["tau1"]["chatter"] <= SMOOTH_RATE or a["tau1"]["hf_rms"] <= SMALL_CHATTER_RMS),
        "tau2_none": full and a["tau2"]["chatter"] <= SMOOTH_RATE,
    }


# ----------------------------------------------------------------------------- figures

def _torque_axis(ax, t, x, name, title):
    ax.plot(t, x, lw=0.8)
    peak = np.max(np.abs(x))
    if peak > 100:
        ax.set_yscale("symlog", linthresh=10)
        title += f" - symlog axis, linear within +-10 N.m; peak |{name}| = {peak:.3g} N.m"
    ax.set_ylabel(f"{name} (N.m)")
    ax.set_title(title, fontsize=9, loc="left")
    ax.grid(True, which="both", alpha=0.3)


def figure_paper(path, law, title, nominal, disturbed):
    """Figs. 3-7 of the paper: roll, pitch, yaw against their targets; tau1; tau2."""
    fig, axes = plt.subplots(5, 1, figsize=(9, 13), sharex=True, constrained_layout=True)
    for ax, (name, label), target in zip(axes[:3], ANGLES, TARGET):
        for res, style, lab in ((nominal, "-", "no disturbance"), (disturbed, "--", "with d1, d2, d3")):
            if res is not None:
                ax.plot(res.time, getattr(res, name), style, lw=1.2, label=lab)
        ax.axhline(target, color="k", ls=":", lw=1.2, label=f"target {target:.4f} rad")
        # Axis range from the nominal run and the target; a diverging disturbed run may leave it.
        x = getattr(nominal, name)
        lo, hi = min(np.min(x), target), max(np.max(x), target)
        pad = 0.1 * (hi - lo) + 0.05
        ax.set_ylim(lo - pad, hi + pad)
        if disturbed is not None:
            xd = getattr(disturbed, name)
            if np.min(xd) < lo - pad or np.max(xd) > hi + pad:
                ax.text(0.01, 0.03, f"disturbed run leaves the axis: {np.min(xd):.3g} .. {np.max(xd):.3g} rad",
                        transform=ax.transAxes, fontsize=8, color="C1")
        ax.set_ylabel(f"{label} {name} (rad)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center right", fontsize=8)
    src1, src2 = ("eq. (57)", "eq. (50)") if law in (0, 1) else (f"law {law}", f"law {law}")
    for ax, tau, lab in ((axes[3], "tau1", f"long-axis motor torque tau1, {src1}, no disturbance"),
                         (axes[4], "tau2", f"short-axis motor torque tau2, {src2}, no disturbance")):
        _torque_axis(ax, nominal.time, getattr(nominal, tau), tau, lab)
    for res, lab in ((nominal, "no disturbance"), (disturbed, "disturbed")):
        if res is not None and res.time[-1] < STOP - 1e-9:
            for ax in axes:
                ax.axvline(res.time[-1], color="r", lw=0.8, ls="-.")
            axes[0].text(0.99, 0.97, f"{lab}: plant refused the step at t = {res.time[-1]:.3f} s (red line)",
                         transform=axes[0].transAxes, color="r", fontsize=8, ha="right", va="top")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"Law {law}: {title}\nstart (pi/2, pi/4, pi/4) -> target (pi/6, pi/3, pi/2), 1 ms step", fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure_sliding(path, law, title, nominal):
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True, constrained_layout=True)
    labels = [("s1", "s1 = c1 e1 + e1', eq. (52)"), ("s2", "s2 = c2 e2 + e2', eq. (35)"),
              ("s3", "s3 = c3 e3 + e3', eq. (35)"), ("S", "S = C s2 + s3, eq. (43)")]
    if law not in (0, 1):  # law 2 reports its own surfaces in these outputs (docs/law2.md)
        labels = [("s1", "s1: surface of the active phase (L7)"), ("s2", "Sy: tilt surface (L9)"),
                  ("s3", "Sz: tilt surface (L9)"), ("S", "|(Sy, Sz)| (L9)")]
    for ax, (name, lab) in zip(axes, labels):
        x = getattr(nominal, name)
        ax.plot(nominal.time, x, lw=0.9)
        ax.axhline(0, color="k", lw=0.6)
        if np.max(np.abs(x)) > 100:
            ax.set_yscale("symlog", linthresh=1)
            lab += " (symlog)"
        ax.set_ylabel(f"{name} (rad/s)")
        ax.set_title(lab, fontsize=9, loc="left")
        ax.grid(True, which="both", alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"Law {law}: {title} - sliding variables (no disturbance)", fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ----------------------------------------------------------------------------- report

def f3(x, unit=""):
    return "n.r." if x is None else f"{x:.3f}{unit}"


def g(x):
    return "n/a" if x != x else f"{x:.3g}"


def yes(b):
    return "**holds**" if b else "**fails**"


def report(out, law_list, results, meta):
    L = []
    w = L.append
    w("# Liu (2020) hierarchical sliding-mode attitude control: what the FMUs measure\n")
    w(f"Paper's experiment (Section 6) through fmpy: start (phi, theta, psi) = (pi/2, pi/4, pi/4), target "
      f"(pi/6, pi/3, pi/2), gains c1=48, c2=60, c3=80, C=96, p1=8, p2=9, p1'=7, p2'=12, D2=0.1, D3=0.3 "
      f"(controller defaults), {STEP*1e3:g} ms Gauss-Seidel exchange (python/cosim.py), 0 to {STOP:g} s. "
      f"Inertias are estimates (no data in the paper). Study wall time {meta['wall']:.1f} s.\n")
    w("**Claims of Section 6 (no disturbance).** Figures per angle roll / pitch / yaw. "
      "n.r. = not reached within the run.\n")
    w("| claim (paper) | law | measured: roll / pitch / yaw | verdict |")
    w("|---|---|---|---|")
    for law, _ in law_list:
        a = results[(law, False)]["a"]
        v = results[(law, False)]["v"]
        rise = " / ".join(f3(a[n]["rise"], " s") for n, _ in ANGLES)
        settle = " / ".join(f3(a[n]["settling"], " s") for n, _ in ANGLES)
        osc = " / ".join("%s %%, %d" % (g(a[n]["overshoot"]), a[n]["band_crossings"]) for n, _ in ANGLES)
        w(f"| rise time 10-90 % < {CLAIM_RISE} s | {law} | {rise} | {yes(v['rise'])} |")
        w(f"| transition (2 % settling) < {CLAIM_SETTLE} s | {law} | {settle} | {yes(v['settle'])} |")
        w(f"| no oscillation (overshoot %, swings) | {law} | {osc} | {yes(v['no_osc'])} |")
        w(f"| small chattering of tau1 | {law} | {g(a['tau1']['chatter'])} /s, HF RMS {g(a['tau1']['hf_rms'])} N.m, peak {g(a['tau1']['peak'])} N.m | {yes(v['tau1_small'])} |")
        w(f"| no chattering of tau2 | {law} | {g(a['tau2']['chatter'])} /s, peak {g(a['tau2']['peak'])} N.m | {yes(v['tau2_none'])} |")
    w("")
    for law, title in law_list:
        a = results[(law, False)]["a"]
        fin = " / ".join(f"{a[n]['final_error']:+.3g}" for n, _ in ANGLES)
        s = a["sing"]
        status = "ran to the end" if a["failure"] is None else f"**stopped at t = {a['failure']['time']:.3f} s** ({a['failure']['error']})"
        w(f"- Law {law} ({title}): {status}; final error roll/pitch/yaw {fin} rad; alpha ends at {a['alpha_final']:.3g} rad; "
          f"along the run the printed law's denominator C F2 + F3 changes sign {s['den_sign_changes']} times (min |.| = {g(s['den_min'])}, "
          f"scale k2 C = {g(s['den_scale'])}), min |cos theta| = {g(s['cos_theta_min'])}.")
    for law, _ in law_list:
        a1 = results[(law, True)]["a"]
        st = "ran to the end" if a1["failure"] is None else f"**stopped at t = {a1['failure']['time']:.3f} s** (plant refused the step)"
        w(f"- Law {law} with the paper's disturbances (D1, D2, D3 = 0.2, 0.1, 0.3 as sinusoids, see below): {st}; "
          f"claims that hold: {', '.join(CLAIM_NAMES[k] for k, ok in results[(law, True)]['v'].items() if ok) or 'none'}.")
    w("")
    w("Verdict rules: rise and settling must hold for all three angles over a complete run; \"no oscillation\" = "
      f"overshoot <= {NO_OSC_OVERSHOOT:g} % and no swing through the +-2 % band; \"no chattering\" = at most "
      f"{SMOOTH_RATE:g} sign changes of d(tau)/dt per second; \"small chattering\" = no chattering, or a "
      f"high-frequency RMS (tau minus its 25 ms moving average, t >= 1 s; n/a for a run shorter than that) <= {SMALL_CHATTER_RMS:g} N.m, the estimated "
      "motor limit. A run that stops early fails every claim.\n")

    w("## Measured figures, every run\n")
    w("Chattering = sign changes of d(tau)/dt per second (1 ms samples). Final error = x(end) - target. "
      "Max |err| last 1 s = largest distance from the target over the last second of the run.\n")
    w("| law | run | angle | rise 10-90 % | settling 2 % | overshoot | swings | final error (rad) | max \\|err\\| last 1 s |")
    w("|---|---|---|---|---|---|---|---|---|")
    for law, _ in law_list:
        for dist in (False, True):
            a = results[(law, dist)]["a"]
            for n, label in ANGLES:
                m = a[n]
                w(f"| {law} | {'disturbed' if dist else 'nominal'} | {label} | {f3(m['rise'], ' s')} | {f3(m['settling'], ' s')} | "
                  f"{g(m['overshoot'])} % | {m['band_crossings']} | {m['final_error']:+.4g} | {g(m['max_abs_err_last_s'])} |")
    w("")
    w("| law | run | ends at | peak \\|tau1\\| | tau1 chattering | tau1 HF RMS | peak \\|tau2\\| | tau2 chattering | tau2 HF RMS | C F2 + F3 sign changes |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    for law, _ in law_list:
        for dist in (False, True):
            a = results[(law, dist)]["a"]
            w(f"| {law} | {'disturbed' if dist else 'nominal'} | {a['t_end']:.3f} s | {g(a['tau1']['peak'])} N.m | {g(a['tau1']['chatter'])} /s | "
              f"{g(a['tau1']['hf_rms'])} N.m | {g(a['tau2']['peak'])} N.m | {g(a['tau2']['chatter'])} /s | {g(a['tau2']['hf_rms'])} N.m | {a['sing']['den_sign_changes']} |")
    w("")

    w("## Disturbed runs\n")
    w(f"d_i(t) = D_i sin(2 pi f_i t + pi/4) on the plant's inputs d1, d2, d3 (accelerations on phi'', theta'', psi'', eq. 31), "
      f"D = ({', '.join(f'{d:g}' for d in D_BOUNDS)}) rad/s^2 (paper Section 6), f = ({', '.join(f'{f:g}' for f in D_FREQ)}) Hz "
      "(this study's choice; the paper gives the bounds only). The controller's D2, D3 are the same bounds (eq. 38); "
      "the law has no D1 term (eq. 57).\n")
    for law, title in law_list:
        a0, a1 = results[(law, False)]["a"], results[(law, True)]["a"]
        v1 = results[(law, True)]["v"]
        status = "ran to the end" if a1["failure"] is None else f"stopped at t = {a1['failure']['time']:.3f} s ({a1['failure']['error']})"
        held = [CLAIM_NAMES[k] for k, ok in v1.items() if ok]
        sat = [t for t in ("tau1", "tau2") if a1[t]["peak"] >= meta[f"{t}_max"]]
        e1 = " / ".join("%+.3g" % a1[n]["final_error"] for n, _ in ANGLES)
        e0 = " / ".join("%+.3g" % a0[n]["final_error"] for n, _ in ANGLES)
        w(f"- Law {law}: {status}. Final error roll/pitch/yaw {e1} rad "
          f"(nominal {e0}); claims that hold: {', '.join(held) if held else 'none'}."
          + (f" Before that {' and '.join(sat)} reached the controller's clip |tau| = {meta['tau1_max']:g} N.m "
             "(tau1_max, tau2_max defaults: in effect no limit)." if sat else ""))
    w("")

    w("## Errata in the paper\n")
    w("1. **f2 of eq. (31): sin(theta) should be cos(theta).** From eq. (5), theta' = q cos(phi) - r sin(phi). "
      "Differentiating, theta'' = q' cos(phi) - r' sin(phi) - phi' (q sin(phi) + r cos(phi)). Eq. (28) gives "
      "q' = k2 tau2 cos(alpha), r' = k2 tau2 sin(alpha), so q' cos(phi) - r' sin(phi) = k2 cos(phi + alpha) tau2 = F2 tau2 "
      "(as printed); and eq. (5) gives q sin(phi) + r cos(phi) = psi' cos(theta). Hence "
      "theta'' = -phi' psi' cos(theta) + F2 tau2, i.e. f2 = -phi' psi' cos(theta); the paper prints -phi' psi' sin(theta). "
      "f1, f3, F1, F2, F3 check out (findings.md: symbolically and against the integrated model to 1e-6). "
      "Law 1 is the printed law with this f2.")
    w("2. **Sleeve equation.** Eq. (28) has z7' = -2 k4 tau1 and alpha' = z4 + z7, so alpha'' = (k1 - 2 k4) tau1, as eqs. (29), (31) "
      "print. If alpha is the sleeve's angle relative to the shell (eq. 6) and tau1 acts between shell and sleeve, the shell "
      "gets I1x p' = tau1 (k1 tau1) and the sleeve with pendulum the reaction, absolute acceleration -k4 tau1; their difference is "
      "alpha'' = -(k1 + k4) tau1. The plant keeps the published form by default (`sleeve_model` = 0) and offers the torque "
      "balance as `sleeve_model` = 1; this study uses the default.")
    w(f"3. **Missing data.** The paper gives no masses, inertias, torque limits or sample time, and no model for the "
      f"arc-tracking experiment (Figs. 8-11, not reproduced). The plant's inertias are estimates for a 0.4 m neutrally buoyant "
      f"sphere (findings.md): I1x = I1y = {meta['I1x']:g}, I2x = {meta['I2x']:g}, I2y = {meta['I2y']:g}, I3x = {meta['I3x']:g} kg.m2, "
      f"giving k1 = {meta['k1']:.3f}, k2 = {meta['k2']:.3f}, k4 = {meta['k4']:.3f} 1/(kg.m2) (eq. 26). The controller's k1, k2 "
      "match. Sample time 1 ms and the disturbance signals are this study's choices.\n")

    w("## Why the printed law cannot reach the target\n")
    w("- The second layer only drives S = C s2 + s3 to zero (eqs. 43-49); nothing drives s2 and s3 to zero separately. "
      "On S = 0, s3 = -C s2 is free, so theta and psi need not converge.")
    w("- tau2 acts on (theta'', psi'') only along the direction beta = phi + alpha (F2 = k2 cos(beta), F3 = k2 sin(beta)/cos(theta)), "
      "and tau1, spent on phi (eq. 57), also turns alpha (z7' = -2 k4 tau1). Two torques, three angles: the system is "
      "underactuated, and Brockett's condition, which the paper itself cites [7-9], rules out a smooth static feedback that "
      "stabilizes it.")
    w("- The denominator C F2 + F3 = k2 (C cos(beta) + sin(beta)/cos(theta)) vanishes whenever tan(beta) = -C cos(theta): the law "
      "divides by zero in normal operation (the sign-change counts above are measured crossings through zero between two "
      "samples); theta = +-pi/2 is a second singularity (Euler angles).")
    for law, _ in law_list:
        sf = results[(law, False)]["a"]["sliding_final"]
        w(f"- Measured, law {law}, end of the nominal run: S = {sf['S']:.3g} rad/s while s2 = {sf['s2']:.3g} and "
          f"s3 = {sf['s3']:.3g} rad/s (s3 = -C s2 + S); s1 = {sf['s1']:.3g} rad/s. See the sliding-variable figures.")
    w("- Measured here: phi goes to pi/6 (tau1 has authority over it), theta and psi do not; psi winds up and alpha spins. "
      "findings.md reports the same picture for a continuous-time RK4 integration at 0.1 ms (theta at 0.10 rad and psi at "
      "69.6 rad after 2 s with the printed f2; theta into the Euler singularity at 1.44 s with the corrected one). The numbers "
      "here differ from those because the FMUs exchange every 1 ms and hold the torque over the step: with a law this "
      "discontinuous and gains this high the trajectory depends on the sampling, not only on the equations.\n")

    w("## Figures and data\n")
    for law, title in law_list:
        w(f"- Law {law} ({title}): [attitude and torques, Figs. 3-7 style](law{law}_paper_figs.png), "
          f"[sliding variables s1, s2, s3, S](law{law}_sliding.png), data: [nominal](law{law}_nominal.csv), "
          f"[disturbed](law{law}_disturbed.csv)")
    w("")
    w("CSV: comma separated, quoted header, \"time\" first (s), then the plant's outputs, the controller's outputs and the "
      "disturbance inputs d1, d2, d3 actually applied, in SI units (rad, rad/s, N.m, rad/s^2).\n")
    w("## Method\n")
    plant_how = ("Co-Simulation: RK4 with internal substeps" if meta["plant_interface"] == "CoSimulation"
                 else "Model Exchange: z1..z8 integrated by scipy's DOP853 between communication points")
    w(f"- FMUs: {meta['fmu_dir']}/SphericalRobot.fmu (eq. 28, {plant_how}) and HsmcController.fmu "
      "(eqs. 35, 43, 50, 52, 57; `law` selects the variant), run by python/cosim.py: plant outputs -> controller, controller "
      "outputs -> plant, then doStep of both (Gauss-Seidel, torques held over the 1 ms step). If the plant refuses a step "
      "(fmi2Discard), the run is reported up to the last step taken.")
    w(f"- Laws studied: those the controller's modelDescription declares (`law` {law_list[0][0]}..{law_list[-1][0]}).")
    w("- Rise time: between the first crossings of 10 % and 90 % of the set-point change; settling: from the last "
      "sample outside +-2 % of the change on; overshoot: beyond 100 % of the change, in percent of it.")
    (out / "report.md").write_text("\n".join(L) + "\n")


# ----------------------------------------------------------------------------- main

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu-dir", required=True, type=pathlib.Path)
    ap.add_argument("--out", required=True, type=pathlib.Path)
    ap.add_argument("--plant-interface", choices=["CoSimulation", "ModelExchange"], default="CoSimulation",
                    help="run the plant FMU as Co-Simulation (its own quaternion RK4) or as Model Exchange "
                         "(eq. (28) in z1..z8, integrated by scipy between communication points; slow for the printed "
                         "law's switching torques, README 'Which interface for which tool')")
    args = ap.parse_args(argv)
    t_start = time.time()
    plant = str(args.fmu_dir / "SphericalRobot.fmu")
    controller = str(args.fmu_dir / "HsmcController.fmu")
    args.out.mkdir(parents=True, exist_ok=True)

    pv, cv = variables(plant), variables(controller)
    law_list = laws(cv)
    start = lambda vs, n: float(vs[n].start)  # noqa: E731
    meta = {n: start(pv, n) for n in ("I1x", "I1y", "I2x", "I2y", "I3x")}
    meta["k1"] = 1 / meta["I1x"]  # eq. (26)
    meta["k2"] = 1 / (meta["I1y"] + meta["I2y"])  # eq. (26)
    meta["k4"] = 1 / (meta["I2x"] + meta["I3x"])  # eq. (26)
    k2_law, big_c = start(cv, "k2"), start(cv, "C")
    meta["tau1_max"], meta["tau2_max"] = start(cv, "tau1_max"), start(cv, "tau2_max")
    meta["fmu_dir"] = str(args.fmu_dir)
    meta["plant_interface"] = args.plant_interface

    results = {}
    total = 2 * len(law_list)
    i = 0
    for law, title in law_list:
        for dist in (False, True):
            i += 1
            label = f"law {law} {'disturbed' if dist else 'nominal'}"
            prog = Progress(label, total, i)
            res, failure = run(plant, controller, law, dist, prog, args.plant_interface)
            prog.done("" if failure is None else f"(plant refused the step at t = {failure['time']:.3f} s)")
            if res is None:
                raise SystemExit(f"study: {label} failed at the first step: {failure['error']}")
            d = with_disturbance_columns(res, dist)
            write_csv(args.out / f"law{law}_{'disturbed' if dist else 'nominal'}.csv", res, d)
            a = analyse(res, failure, k2_law, big_c)
            results[(law, dist)] = {"res": res, "a": a, "v": verdicts(a)}
        figure_paper(args.out / f"law{law}_paper_figs.png", law, title, results[(law, False)]["res"], results[(law, True)]["res"])
        figure_sliding(args.out / f"law{law}_sliding.png", law, title, results[(law, False)]["res"])
    meta["wall"] = time.time() - t_start
    report(args.out, law_list, results, meta)
    sys.stderr.write(f"study: {len(results)} runs in {meta['wall']:.1f} s; wrote {args.out / 'report.md'}\n")


if __name__ == "__main__":
    main()
