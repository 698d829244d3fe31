"""study/hold_bound.py: the linear-programme bound on what any law could hold (docs/law2-research.md, section R3)."""
import math
import sys

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "study"))
import hold_bound as hb  # noqa: E402
import montecarlo as mc  # noqa: E402


def slow_d3_only(**kw):
    """Level target, only d3 (0.3 rad/s2 at 0.1 Hz): in the body it pushes along z alone."""
    case = dict(case=0, phi_ref=0.0, theta_ref=0.0, psi_ref=0.0, d1_freq=0.5, d2_freq=0.5, d3_freq=0.1,
                d1_phase=0.0, d2_phase=0.0, d3_phase=1.0, d1_amp=0.0, d2_amp=0.0, d3_amp=1.0)
    case.update(kw)
    return case


def test_a_slow_push_across_u_cannot_be_held_and_along_u_it_can():
    win = hb.Window(slow_d3_only(), 8.0, 0.02)
    c0 = hb.momentum_at(slow_d3_only(), 8.0, 1.0)
    assert c0 == 0.0  # no roll disturbance at theta = 0: the sleeve does not spin up
    across, along = 0.0, math.pi / 2  # u along y, across the push; u along z
    assert win.excess(across, c0, 0.0) > 5e-3  # measured 8 mrad past the band without a dither
    assert 0 < win.excess(across, c0, 0.021) < win.excess(across, c0, 0.0)  # 0.021 helps, not enough
    assert win.excess(across, c0, hb.LAW2_DITHER) <= hb.FEASIBLE  # law 2's dither really pushes 0.051
    assert win.excess(across, c0, 1.0) <= hb.FEASIBLE  # with authority across u it is holdable
    assert win.excess(along, c0, 0.0) <= hb.FEASIBLE
    best, share = hb.judge(slow_d3_only(), 8.0, 0.02, 0.0, 1.0)
    assert best <= hb.FEASIBLE and 0.0 < share < 1.0  # some aims hold, not all


def test_the_sleeve_momentum_integrates_the_roll_disturbance():
    # a constant roll bias d1 = 0.2 sin(0.7) spins the sleeve up linearly (F4)
    bias = slow_d3_only(d1_freq=0.0, d1_phase=0.7, d1_amp=1.0, d3_amp=0.0)
    assert hb.momentum_at(bias, 4.0, 1.0) == pytest.approx(hb.SPIN * 0.2 * math.sin(0.7) * 4.0)
    # a sinusoid and d3's roll part at a tilted target, against the integral taken numerically
    case = slow_d3_only(theta_ref=0.6, d1_freq=0.37, d1_phase=0.2, d1_amp=0.8, d3_freq=0.23)
    t = (np.arange(80000) + 0.5) * 1e-4
    d = np.array([[0.8 * 0.2 * math.sin(2 * math.pi * 0.37 * x + 0.2), 0.0, 0.3 * math.sin(2 * math.pi * 0.23 * x + 1.0)]
                  for x in t])
    w1 = hb.body_disturbance(0.0, 0.6, d)[:, 0]
    assert hb.momentum_at(case, 8.0, 1.0) == pytest.approx(hb.SPIN * w1.sum() * 1e-4, rel=1e-6)


def test_the_study_writes_its_table_and_refuses_bad_windows(tmp_path):
    hb.main(["--out", str(tmp_path), "--runs", "3", "--starts", "8,5", "--workers", "1"])
    text = (tmp_path / "hold_bound.md").read_text()
    assert "| 8 - 10 s |" in text and "| 5 - 10 s |" in text and "out of reach of any law" in text
    rows = (tmp_path / "hold_bound.csv").read_text().splitlines()
    assert rows[0].startswith("case,t0,excess") and len(rows) == 1 + 2 * 3
    for bad in (["--starts", "10"], ["--starts", "-1"], ["--authority", "-0.1"], ["--step", "0"]):
        with pytest.raises(SystemExit, match="hold_bound"):
            hb.main(["--out", str(tmp_path)] + bad)


def test_a_hold_that_must_last_is_harder_than_the_last_2_s(tmp_path):
    # d3 at half its bound and 0.1 Hz, u across it: law 2's dither (0.051 rad/s2) and a placed start
    # ride out 8-10 s, not longer; a longer window holds every constraint of a shorter one
    case = slow_d3_only(d3_amp=0.5)
    excess = [hb.Window(case, 8.0, 0.02, end=end).excess(0.0, 0.0, hb.LAW2_DITHER) for end in (10.0, 12.0, 20.0)]
    assert excess[0] <= hb.FEASIBLE < excess[1] <= excess[2]  # measured 0, 42, 152 mrad
    hb.main(["--out", str(tmp_path), "--runs", "2", "--starts", "8", "--end", "12", "--workers", "1"])
    assert "| 8 - 12 s |" in (tmp_path / "hold_bound.md").read_text()
    with pytest.raises(SystemExit, match="hold_bound"):
        hb.main(["--out", str(tmp_path), "--starts", "12", "--end", "12"])


def test_a_dither_buys_authority_across_u_with_band(tmp_path):
    # 0.09 rad/s2 at 0.1 Hz across u over 8-20 s: beyond a fixed 0.021, within what a dither can buy
    win = hb.Window(slow_d3_only(d3_amp=0.3), 8.0, 0.02, end=20.0)
    assert win.excess(0.0, 0.0, 0.021) > 0.1  # measured 112 mrad
    assert win.excess(0.0, 0.0, 0.0, dither=True) <= hb.FEASIBLE
    # never more than the whole band's worth of authority, never less than none: d3 at three
    # times the paper's bound (0.9 rad/s2) is beyond even the whole band's 0.63 rad/s2
    win = hb.Window(slow_d3_only(d3_amp=3.0), 8.0, 0.02, end=16.0)
    none, dither, whole = (win.excess(0.0, 0.0, 0.0), win.excess(0.0, 0.0, 0.0, dither=True),
                           win.excess(0.0, 0.0, hb.PUSH_PER_SWING * 0.02))
    assert none > dither >= whole - 1e-9 and dither > hb.FEASIBLE  # measured 1740, 145, 145 mrad
    # d3 at its full bound and 0.1 Hz across u for 22 s: out of reach of law 2's fixed dither, held
    # by one that spends band on it
    win = hb.Window(slow_d3_only(), 8.0, 0.02, end=30.0)
    assert win.excess(0.0, 0.0, hb.LAW2_DITHER) > 0.1 and win.excess(0.0, 0.0, 0.0, dither=True) <= hb.FEASIBLE
    # a push along u needs no dither, and a dither left at zero costs no band
    along = hb.Window(slow_d3_only(d3_amp=0.3), 8.0, 0.02, end=20.0)
    assert along.excess(math.pi / 2, 0.0, 0.0, dither=True) <= hb.FEASIBLE
    hb.main(["--out", str(tmp_path), "--runs", "2", "--starts", "8", "--end", "12", "--dither", "--workers", "1"])
    assert "bought with band" in (tmp_path / "hold_bound.md").read_text()


def arrived(case, **state):
    """A Monte Carlo row for --arrivals: the case, the scale, and the plant's state at 8 s (at the
    target and at rest unless given)."""
    row = dict(case, disturbance_scale=1.0, settle=math.inf, mode_at_deadline=3.0, held_to_end=1.0)
    at = dict(phi=case["phi_ref"], theta=case["theta_ref"], psi=case["psi_ref"], p=0.0, q=0.0, r=0.0, alpha=0.0,
              omega_sleeve=0.0)
    at.update(state)
    row.update({f"at_deadline_{k}": v for k, v in at.items()})
    return row


def test_a_fixed_arrival_is_judged_from_its_own_state():
    quiet = arrived(slow_d3_only(d3_amp=0.0))
    assert hb.judge_arrival(quiet, 0.02, 0.021) == (True, True, True)
    # the slow push along z with u along y (alpha = 0): not holdable from rest at the target, nor from
    # any start (the first test); u along z would hold it, so some aim does
    assert hb.judge_arrival(arrived(slow_d3_only()), 0.02, 0.021) == (False, True, False)
    # arriving 30 mrad off in theta, outside the band: held from nowhere, though a free start could be
    assert hb.judge_arrival(arrived(slow_d3_only(d3_amp=0.0), theta=0.03), 0.02, 0.021) == (False, False, True)
    # the start is the Euler error through eq. (5) at the target, and c = z7 + (2 k4/k1) p
    tilted = arrived(slow_d3_only(theta_ref=0.5), psi=0.01, p=0.2, omega_sleeve=-0.1)
    (e, rates), aim, c0 = hb.arrival(tilted)
    assert e == pytest.approx([-math.sin(0.5) * 0.01, 0.0, math.cos(0.5) * 0.01])
    assert list(rates) == [0.2, 0.0, 0.0] and aim == 0.0 and c0 == pytest.approx(-0.1 + hb.SPIN * 0.2)


def test_the_arrivals_study_reads_a_monte_carlo_csv(tmp_path):
    rows = [dict(arrived(slow_d3_only(d3_amp=0.0)), settle=2.0), arrived(slow_d3_only()),
            dict(arrived(slow_d3_only(), theta=0.2), mode_at_deadline=0.0)]
    rows.append(dict(rows[0], at_deadline_phi=math.nan))  # a run without a state at 8 s is left out
    cols = list(rows[0])
    csv_path = tmp_path / "montecarlo.csv"
    with open(csv_path, "w") as f:
        f.write(",".join(f'"{c}"' for c in cols + ["error"]) + "\n")
        for r in rows:
            f.write(",".join(repr(float(r[c])) for c in cols) + ',""\n')
    hb.main(["--out", str(tmp_path), "--arrivals", str(csv_path), "--workers", "1"])
    text = (tmp_path / "hold_bound_arrivals.md").read_text()
    assert "3 Monte Carlo runs with a state at 8 s" in text
    assert "| settled by 8 s | 1 | 1 (100.0 %) | 1 (100.0 %) | 1 (100.0 %) |" in text
    assert "| not settled, at 8 s: ORIENT | 1 | 0 (0.0 %) | 0 (0.0 %) |" in text
    # (law 2's dither, 0.051 rad/s2 by default, holds the slow push from a placed start)
    assert "| not settled, at 8 s: HOLD to the end, the error outside the band | 1 | 0 (0.0 %) | 1 (100.0 %) | 1 (100.0 %) |" in text
    assert "Of the 2 runs that did not settle, 0 (0.0 % of all runs)" in text
    assert len((tmp_path / "hold_bound_arrivals.csv").read_text().splitlines()) == 1 + 3
    with pytest.raises(SystemExit, match="no Monte Carlo results"):
        hb.main(["--out", str(tmp_path), "--arrivals", str(tmp_path / "none.csv")])
    old = tmp_path / "old.csv"
    old.write_text('"case","settle","error"\n0.0,1.0,""\n')
    with pytest.raises(SystemExit, match="no run with a state"):
        hb.main(["--out", str(tmp_path), "--arrivals", str(old)])


# --- The bound's averaged and linearised models against eq. (28) (tests/python/independent.py, written
# from the paper, integrated by RK4 at a quarter of a 1 ms hold). Each of these fails with the model the
# bound used before issue 22 (the dither's coefficient 1 + kappa, a sinusoid's half, c0 from theta at its
# target all the way).

import independent as plant  # noqa: E402


def _rk4(z, tau1, tau2, d, h):
    f = lambda y: np.array(plant.rhs(y, tau1, tau2, d))  # noqa: E731
    a = f(z)
    b = f(z + h / 2 * a)
    c = f(z + h / 2 * b)
    e = f(z + h * c)
    return z + h / 6 * (a + 2 * b + 2 * c + e)


def _euler_rates(z):
    phi, th, _, p, q, r = z[:6]
    yz = q * math.sin(phi) + r * math.cos(phi)
    return p + yz * math.tan(th), q * math.cos(phi) - r * math.sin(phi), yz / math.cos(th)


def _simulate(z, control, disturbance, stop, h=1e-3, sub=4):
    """Sampled-data loop on eq. (28): control(t, z) -> (tau1, tau2), held over each step of h;
    disturbance(t) -> (d1, d2, d3). Returns t and the states at the sample points."""
    n = int(round(stop / h))
    ts, zs = np.arange(n + 1) * h, np.zeros((n + 1, 8))
    z = np.array(z, dtype=float)
    for i in range(n + 1):
        zs[i] = z
        if i == n:
            break
        tau1, tau2 = control(ts[i], z)
        for k in range(sub):
            z = _rk4(z, tau1, tau2, disturbance(ts[i] + (k + 0.5) * h / sub), h / sub)
    return ts, zs


def _mean_acceleration(t, x, w, harmonics=6):
    """x'' averaged: the t^2/2 coefficient of a least-squares fit with the dither's harmonics."""
    cols = [np.ones_like(t), t, t * t / 2] + [g(k * w * t) for k in range(1, harmonics + 1) for g in (np.sin, np.cos)]
    return float(np.linalg.lstsq(np.column_stack(cols), x, rcond=None)[0][2])


def _open_loop_dither(roll, push, w, periods=40):
    """Level target, u along body y (alpha = 0), no disturbance: the roll made to follow roll(x)
    and the push along u push(x), x = w t, open loop. Returns (mean psi'' of eq. (28), <phi a_u>,
    peak |phi|, peak |a_u|)."""
    x = np.linspace(0, 2 * math.pi, 4097)[:-1]
    r, dr, ddr = roll(x), np.gradient(roll(x), x) * w, np.gradient(np.gradient(roll(x), x), x) * w * w
    a_u = push(x)
    s_rate = np.cumsum(a_u) * (x[1] - x[0]) / w
    s_rate -= s_rate.mean()  # the along-u swing's rate, zero mean: the swing stays put
    ddr_of = lambda t: float(np.interp((w * t) % (2 * math.pi), x, ddr, period=2 * math.pi))  # noqa: E731
    push_of = lambda t: float(np.interp((w * t) % (2 * math.pi), x, a_u, period=2 * math.pi))  # noqa: E731
    z0 = [r[0], 0, 0, dr[0], s_rate[0], 0, -hb.SPIN * dr[0], 0]  # c = 0
    t, z = _simulate(z0, lambda t, z: (ddr_of(t) / plant.K1, push_of(t) / plant.K2), lambda t: (0, 0, 0),
                     periods * 2 * math.pi / w, h=2 * math.pi / w / 64, sub=2)
    return _mean_acceleration(t, z[:, 2], w), float(np.mean(r * a_u)), float(np.abs(r).max()), float(np.abs(a_u).max())


def test_the_in_phase_dither_pushes_across_u_by_kappa_not_one_plus_kappa():
    # the review's open-loop check (issue 22): A = 10 rad/s2, b = 6 mrad at 45 rad/s
    acc, product, *_ = _open_loop_dither(lambda x: 0.006 * np.sin(x), lambda x: 10.0 * np.sin(x), 45.0)
    assert acc == pytest.approx(-0.0510, abs=5e-4)  # measured -0.05100
    assert acc == pytest.approx(hb.KAPPA * product, rel=0.02)
    assert abs(acc) == pytest.approx(hb.sinusoid_push(10.0, 0.006), rel=0.02) == pytest.approx(hb.LAW2_DITHER, rel=0.02)
    assert abs(acc) > 2 * abs(1 + hb.KAPPA) * product  # the old model's -0.021 is 2.4 times too small


def test_any_dither_waveform_pushes_kappa_times_roll_by_push_within_the_bound():
    # a near-square push against a sinusoidal roll, and a near-square roll against a sinusoidal push
    square = lambda x: np.tanh(4 * np.sin(x)) / math.tanh(4)  # noqa: E731
    for roll, push in ((lambda x: 0.01 * np.sin(x), lambda x: 20.0 * square(x)),
                       (lambda x: 0.01 * square(x), lambda x: 20.0 * np.sin(x))):
        acc, product, peak_roll, peak_push = _open_loop_dither(roll, push, 40.0)
        assert acc == pytest.approx(hb.KAPPA * product, rel=0.03)
        assert abs(acc) > hb.sinusoid_push(peak_push, peak_roll) * 1.15  # more than a sinusoid's half
        assert abs(acc) <= hb.ACROSS_PER_PRODUCT * peak_push * peak_roll  # the waveform-free bound


def test_a_roll_offset_in_band_steers_the_push_that_cancels_the_disturbance():
    # a constant theta'' disturbance D along u, cancelled by a constant push along u, at a static roll
    # offset phi0 reached from alpha = 0 with c = 0 (so alpha = kappa phi0, F2): the push turns with u
    # by (1 + kappa) phi0, and across u the plant accelerates by -(1 + kappa) phi0 D, the bound's STEER
    D, phi0 = 0.1, 0.01
    t, z = _simulate([phi0, 0, 0, 0, 0, 0, 0, hb.KAPPA * phi0], lambda t, z: (0.0, -D / plant.K2), lambda t: (0, D, 0), 2.0)
    acc = _mean_acceleration(t, z[:, 2], 1.0, harmonics=0)
    assert acc == pytest.approx(-hb.STEER * phi0 * D, rel=0.03)  # measured 7.0e-4 rad/s2
    assert abs(acc - (-hb.KAPPA * phi0 * D)) > 1e-3  # not the sleeve's turn alone


def test_the_sleeve_momentum_follows_the_path_and_stays_in_the_reachable_range():
    # an approach that tilts theta to 0.9 rad and back to the (level) target under d1 and d3: c =
    # z7 + (2 k4/k1) p integrates (2 k4/k1)(d1 - d3 sin theta) along the real path, not at theta_ref
    case = slow_d3_only(d1_freq=0.3, d1_phase=0.4, d1_amp=1.0, d3_freq=0.15, d3_phase=0.5)
    signal = mc.disturbance_signal(case)
    theta_path = lambda t: 0.9 * math.sin(math.pi * t / 8) ** 2  # noqa: E731

    def control(t, z):
        dphi, dth, _ = _euler_rates(z)
        target = theta_path(t)
        dtarget = 0.9 * math.pi / 8 * math.sin(math.pi * t / 4)
        # roll held at 0 by tau1; pitch along the path by tau2 (u along y while alpha stays near 0)
        return (-(100 * z[0] + 20 * dphi) / plant.K1,
                (100 * (target - z[1]) + 20 * (dtarget - dth)) / (plant.K2 * math.cos(z[7])))

    t, z = _simulate([0] * 8, control, lambda t: signal(t), 8.0)
    c = z[:, 6] + hb.SPIN * z[:, 3]
    d = np.array([signal(x) for x in t])
    integral = hb.SPIN * np.sum((d[:-1, 0] - d[:-1, 2] * np.sin(z[:-1, 1])) * 1e-3)
    assert c[-1] == pytest.approx(integral, abs=3e-3)
    lo, hi = hb.momentum_range(case, 8.0, 1.0)
    assert lo <= c[-1] <= hi
    assert abs(c[-1] - hb.momentum_at(case, 8.0, 1.0)) > 0.05  # the shortcut misses it
    assert hb.momentum_at(case, 8.0, 1.0) in hb.c0_candidates(case, 8.0, 1.0)[:1]


def _review_hold(D=0.25, b=0.014, w=35.0):
    """The review's hold on eq. (28) (issue 22): level target, u along y, a constant psi'' disturbance
    D across u; tau1 makes the roll track b sin(w t), tau2 pushes A sin(w t) along u with A = 2 a_perp /
    (kappa b), a_perp = -D - 4 psi - 4 psi', plus a PD on theta about the dither's own swing."""
    def control(t, z):
        dphi, dth, dpsi = _euler_rates(z)
        s, c = math.sin(w * t), math.cos(w * t)
        tau1 = (-b * w * w * s + 900 * (b * s - z[0]) + 60 * (b * w * c - dphi)) / plant.K1
        A = 2 * (-D - 4 * z[2] - 4 * dpsi) / (hb.KAPPA * b)
        tau2 = (A * s + 900 * (-A / w ** 2 * s - z[1]) + 60 * (-A / w * c - dth)) / plant.K2
        return tau1, tau2
    t, z = _simulate([0] * 8, control, lambda t: (0, 0, D), 10.0)
    tau = np.array([control(x, y) for x, y in zip(t, z)])
    return t, z, tau


def test_the_review_counterexample_holds_on_the_plant_and_the_bound_agrees():
    D = 0.25
    t, z, tau = _review_hold(D)
    late = t >= 2.0
    assert np.abs(z[late, :3]).max() < mc.TOL  # measured 14, 17, 1.4 mrad in phi, theta, psi
    assert np.abs(tau[late, 0]).max() < mc.TAU1_MAX and np.abs(tau[late, 1]).max() < mc.TAU2_MAX
    # the bound: this case over 2-10 s, u along y and c0 = 0 (no roll disturbance at theta = 0)
    case = slow_d3_only(d3_freq=0.0, d3_phase=math.pi / 2, d3_amp=D / mc.D_BOUNDS[2])
    win = hb.Window(case, 2.0, 0.04)
    assert win.excess(0.0, 0.0, 0.0, dither=True) <= hb.FEASIBLE
    # the old dither model, (1 + kappa) and a sinusoid's half, called it out of reach
    old = tuple(abs(1 + hb.KAPPA) * k * tau / 2 for k, tau in ((mc.K1, mc.TAU1_MAX), (mc.K2, mc.TAU2_MAX)))
    assert win.excess(0.0, 0.0, 0.0, dither=True, push=old) > 0.05
