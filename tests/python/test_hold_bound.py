"""study/hold_bound.py: the linear-programme bound on what any law could hold (docs/law2.md, section 7)."""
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
