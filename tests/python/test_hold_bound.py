"""study/hold_bound.py: the linear-programme bound on what any law could hold (docs/law2-research.md, section R3)."""
import math
import sys

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "study"))
import hold_bound as hb  # noqa: E402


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
    assert 0 < win.excess(across, c0, 0.021) < win.excess(across, c0, 0.0)  # the dither helps, not enough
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
    # d3 at half its bound and 0.1 Hz, u across it: the dither's 0.021 rad/s2 and a placed start
    # ride out 8-10 s, not longer; a longer window holds every constraint of a shorter one
    case = slow_d3_only(d3_amp=0.5)
    excess = [hb.Window(case, 8.0, 0.02, end=end).excess(0.0, 0.0, 0.021) for end in (10.0, 12.0, 20.0)]
    assert excess[0] <= hb.FEASIBLE < excess[1] <= excess[2]  # measured 0, 72, 248 mrad
    hb.main(["--out", str(tmp_path), "--runs", "2", "--starts", "8", "--end", "12", "--workers", "1"])
    assert "| 8 - 12 s |" in (tmp_path / "hold_bound.md").read_text()
    with pytest.raises(SystemExit, match="hold_bound"):
        hb.main(["--out", str(tmp_path), "--starts", "12", "--end", "12"])


def test_a_dither_buys_authority_across_u_with_band(tmp_path):
    # 0.09 rad/s2 at 0.1 Hz across u over 8-20 s: beyond a fixed 0.021, within what a dither can buy
    win = hb.Window(slow_d3_only(d3_amp=0.3), 8.0, 0.02, end=20.0)
    assert win.excess(0.0, 0.0, 0.021) > 0.1  # measured 112 mrad
    assert win.excess(0.0, 0.0, 0.0, dither=True) <= hb.FEASIBLE
    # never more than the whole band's worth of authority, never less than none
    win = hb.Window(slow_d3_only(d3_amp=0.9), 8.0, 0.02, end=16.0)
    none, dither, whole = (win.excess(0.0, 0.0, 0.0), win.excess(0.0, 0.0, 0.0, dither=True),
                           win.excess(0.0, 0.0, hb.PUSH_PER_SWING * 0.02))
    assert none > dither >= whole - 1e-9 and dither > hb.FEASIBLE  # measured 436, 135, 135 mrad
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
    assert "| not settled, at 8 s: HOLD to the end, the error outside the band | 1 | 0 (0.0 %) | 1 (100.0 %) | 0 (0.0 %) |" in text
    assert "Of the 2 runs that did not settle, 0 (0.0 % of all runs)" in text
    assert len((tmp_path / "hold_bound_arrivals.csv").read_text().splitlines()) == 1 + 3
    with pytest.raises(SystemExit, match="no Monte Carlo results"):
        hb.main(["--out", str(tmp_path), "--arrivals", str(tmp_path / "none.csv")])
    old = tmp_path / "old.csv"
    old.write_text('"case","settle","error"\n0.0,1.0,""\n')
    with pytest.raises(SystemExit, match="no run with a state"):
        hb.main(["--out", str(tmp_path), "--arrivals", str(old)])
