"""The Monte Carlo study's pipeline end to end, small: sampling, the dask cluster (a scheduler
given by address, as a user with a cluster would pass it), the closed loops, and the outputs."""
import csv
import math
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "study"))
import montecarlo  # noqa: E402


def test_sampler_is_seeded_and_within_bounds():
    a, b = montecarlo.sample_cases(50, 3), montecarlo.sample_cases(50, 3)
    assert a == b
    assert a != montecarlo.sample_cases(50, 4)
    for c in a:
        assert abs(c["theta0"]) <= 0.9 and abs(c["theta_ref"]) <= 0.9
        assert abs(c["k1_err"]) <= 0.1 and abs(c["k2_err"]) <= 0.1
        assert -math.pi <= c["phi0"] <= math.pi


def test_frequency_band_is_respected_and_the_default_band_unchanged():
    default = montecarlo.sample_cases(100, 5)
    assert default == montecarlo.sample_cases(100, 5, (0.1, 2.0))
    fast = montecarlo.sample_cases(100, 5, (1.0, 2.0))
    freqs = [c[f"d{j}_freq"] for c in fast for j in (1, 2, 3)]
    assert min(freqs) >= 1.0 and max(freqs) <= 2.0
    # Only the frequencies move with the band: the attitudes are the same cases.
    assert [c["phi0"] for c in fast] == [c["phi0"] for c in default]


def test_a_zero_band_gives_constant_biases_within_the_bounds():
    bias = montecarlo.sample_cases(20, 6, (0.0, 0.0))
    for c in bias:
        d = montecarlo.disturbance_signal(c)
        assert d(0.0) == d(3.7) == d(9.9)
        assert all(abs(x) <= b for x, b in zip(d(0.0), montecarlo.D_BOUNDS))
    assert any(abs(montecarlo.disturbance_signal(c)(0.0)[2]) > 0.15 for c in bias)
    # the default band moves: a sinusoid, half the bounds at 0.5 scale
    c = montecarlo.sample_cases(1, 6)[0]
    d = montecarlo.disturbance_signal(c, 0.5)
    assert d(0.0) != d(0.3)
    assert max(abs(d(t / 100)[2]) for t in range(1000)) == pytest.approx(0.15, rel=1e-3)


def test_uniform_amplitudes_stay_within_the_bounds_on_the_same_cases():
    at, within = montecarlo.sample_cases(200, 7), montecarlo.sample_cases(200, 7, amplitudes="uniform")
    assert all(c[f"d{j}_amp"] == 1.0 for c in at for j in (1, 2, 3))
    amps = [c[f"d{j}_amp"] for c in within for j in (1, 2, 3)]
    assert 0.0 <= min(amps) < 0.05 and 0.95 < max(amps) <= 1.0
    # the same attitudes, errors, frequencies and phases: only the amplitudes differ
    strip = lambda cs: [{k: v for k, v in c.items() if not k.endswith("_amp")} for c in cs]  # noqa: E731
    assert strip(at) == strip(within)
    for c in within[:20]:
        peak = [max(abs(montecarlo.disturbance_signal(c)(t / 200)[j]) for t in range(4000)) for j in range(3)]
        for j in range(3):
            assert peak[j] == pytest.approx(c[f"d{j + 1}_amp"] * montecarlo.D_BOUNDS[j], rel=2e-2, abs=1e-9)
    with pytest.raises(ValueError, match="amplitudes"):
        montecarlo.sample_cases(1, 7, amplitudes="worst")


def test_a_bad_band_is_refused_before_any_cluster_starts():
    for band in (["--freq-min", "-0.1"], ["--freq-min", "1", "--freq-max", "0.5"]):
        with pytest.raises(SystemExit, match="freq-min"):
            montecarlo.main(["--fmu-dir", "nowhere", "--out", "nowhere", "--scheduler", "tcp://192.0.2.1:1"] + band)


def test_the_report_names_the_disturbance_class(tmp_path):
    import argparse
    for band, expect, table in (((0.0, 0.0), "f_i = 0: constant biases", False),
                                ((0.1, 2.0), "f_i uniform in [0.1, 2] Hz", True)):
        results = []
        for i, c in enumerate(montecarlo.sample_cases(6, 2, band)):
            settle = 2.0 + i if i % 2 else math.inf
            results.append(dict(c, finite=True, settle=settle, settle_2pct=settle, final_err=0.0, peak_tau1=1.0,
                                peak_tau2=1.0, chatter_tau1=1.0, chatter_tau2=1.0, hf_tau1=0.1, hf_tau2=0.1,
                                max_abs_theta=0.5, error=""))
        a = argparse.Namespace(out=tmp_path, law=2, runs=6, seed=2, step=1e-3, stop_time=10.0, tau1_max=5.0,
                               tau2_max=10.0, disturbance_scale=1.0, k4_error=0.0, freq_min=band[0], freq_max=band[1])
        montecarlo.write_outputs(a, results, 1.0)
        text = (tmp_path / "montecarlo.md").read_text()
        assert expect in text and "**50.0 %**" in text
        assert ("each d_i's own frequency" in text) == table
    # amplitudes within the bounds are named as such, in the sampling line and in the verdict
    results = [dict(c, finite=True, settle=2.0, settle_2pct=2.0, final_err=0.0, peak_tau1=1.0, peak_tau2=1.0,
                    chatter_tau1=1.0, chatter_tau2=1.0, hf_tau1=0.1, hf_tau2=0.1, max_abs_theta=0.5, error="")
               for c in montecarlo.sample_cases(4, 2, amplitudes="uniform")]
    a = argparse.Namespace(out=tmp_path, law=2, runs=4, seed=2, step=1e-3, stop_time=10.0, tau1_max=5.0, tau2_max=10.0,
                           disturbance_scale=1.0, k4_error=0.0, freq_min=0.1, freq_max=2.0, amplitudes="uniform",
                           settings={"law2_dither_acc": 20.0})
    montecarlo.write_outputs(a, results, 1.0)
    text = (tmp_path / "montecarlo.md").read_text()
    assert "a_i uniform in [0, 1]" in text and "amplitudes within the bounds" in text
    assert "against each d_i's amplitude" in text
    assert "Controller parameters set for every run: `law2_dither_acc = 20`." in text
    assert "d1_amp" in (tmp_path / "montecarlo.csv").read_text().splitlines()[0]


def test_success_is_broken_down_by_the_disturbance_frequencies():
    import numpy as np
    results = [dict(d1_freq=f1, d2_freq=1.9, d3_freq=f3) for f1, f3 in ((0.2, 1.8), (0.25, 1.8), (0.7, 0.4), (1.2, 1.8))]
    ok = np.array([True, False, True, True])
    table = montecarlo.by_frequency(results, ok)
    # columns: slowest, f1, f2, f3; a band with no run in a column shows "-"; no row is empty here
    assert "| 0 - 0.3 Hz | 2: 50.0 % | 2: 50.0 % | - | - |" in table
    assert "| 0.3 - 0.6 Hz | 1: 100.0 % | - | - | 1: 100.0 % |" in table
    assert "| 0.6 - 1 Hz | - | 1: 100.0 % | - | - |" in table
    assert "| 1 - 1.5 Hz | 1: 100.0 % | 1: 100.0 % | - | - |" in table
    assert "| >= 1.5 Hz | - | - | 4: 75.0 % | 3: 66.7 % |" in table


def test_success_is_broken_down_by_the_amplitudes():
    import numpy as np
    results = [dict(d1_amp=a1, d2_amp=0.5, d3_amp=a3) for a1, a3 in ((0.1, 1.0), (0.2, 0.95), (0.99, 0.1))]
    table = montecarlo.by_amplitude(results, np.array([True, False, True]))
    # bands [lo, hi), the last one closed: an amplitude of exactly 1 counts; the empty 0.6-0.8 band is left out
    assert "| 0 - 0.2 | 1: 100.0 % | - | 1: 100.0 % |" in table
    assert "| 0.2 - 0.4 | 1: 0.0 % | - | - |" in table
    assert "| 0.4 - 0.6 | - | 3: 66.7 % | - |" in table
    assert "| 0.8 - 1 | 1: 100.0 % | - | 2: 50.0 % |" in table
    assert "0.6 - 0.8" not in table


def test_failures_are_broken_down_by_law_2s_phase_at_the_deadline():
    import numpy as np
    modes = [(0, 0), (0, 0), (1, 0), (3, 0), (3, 1), (3, 1), (math.nan, math.nan), (3, 1)]
    results = [dict(mode_at_deadline=float(m), held_to_end=float(h)) for m, h in modes]
    ok = np.array([False] * 7 + [True])  # the last run settled: it is not counted
    table = montecarlo.at_the_deadline(results, ok)
    assert "The 7 runs that did not settle" in table
    assert "| ORIENT | 2 | 28.6 % |" in table and "| MOVE | 1 | 14.3 % |" in table
    assert "| HOLD, then a touch-up before the end | 1 | 14.3 % |" in table
    assert "| HOLD to the end, the error outside the band | 2 | 28.6 % |" in table
    assert "| no record" in table and "ROLL" not in table  # a phase no failing run was in is left out
    # laws 0 and 1 have no phase (mode -1): no table
    assert montecarlo.at_the_deadline([dict(mode_at_deadline=-1.0, held_to_end=0.0)], np.array([False])) == ""


def test_a_run_records_law_2s_phase_from_the_deadline_on(fmu_dir):
    case = montecarlo.sample_cases(1, 5)[0]
    pb, cb = (fmu_dir / "SphericalRobot.fmu").read_bytes(), (fmu_dir / "HsmcController.fmu").read_bytes()
    r = montecarlo.run_case(case, pb, cb, 2, 5.0, 10.0, montecarlo.DEADLINE + 0.05, 1e-3)
    assert r["error"] == "" and r["mode_at_deadline"] in (0.0, 1.0, 2.0, 3.0) and r["held_to_end"] in (0.0, 1.0)
    # and the plant's state there, for study/hold_bound.py --arrivals
    assert r["disturbance_scale"] == 1.0
    assert all(math.isfinite(r[f"at_deadline_{k}"]) for k in montecarlo.ARRIVAL)
    # undisturbed, this case holds from well before the deadline
    quiet = montecarlo.run_case(case, pb, cb, 2, 5.0, 10.0, montecarlo.DEADLINE + 0.05, 1e-3, d_scale=0.0)
    assert quiet["settle"] < montecarlo.DEADLINE and (quiet["mode_at_deadline"], quiet["held_to_end"]) == (3.0, 1.0)
    assert abs(quiet["at_deadline_theta"] - case["theta_ref"]) < montecarlo.TOL  # settled: the state is at the target
    # a run shorter than the deadline has no phase there
    short = montecarlo.run_case(case, pb, cb, 2, 5.0, 10.0, 0.2, 1e-3)
    assert math.isnan(short["mode_at_deadline"]) and math.isnan(short["held_to_end"])
    assert all(math.isnan(short[f"at_deadline_{k}"]) for k in montecarlo.ARRIVAL)


def test_settling_time():
    import numpy as np
    t = np.linspace(0, 1, 11)
    err = np.zeros((11, 3))
    err[:4, 1] = 0.5
    assert montecarlo.settling_time(t, err, 0.02) == pytest.approx(0.4)
    err[-1, 2] = 0.1
    assert montecarlo.settling_time(t, err, 0.02) == math.inf


def _study_on_a_cluster(fmu_dir, batch_master, tmp_path, master, monkeypatch):
    """The study through `master` on a cluster given by address, as a user with one passes it;
    checks the outputs and returns the CSV's rows."""
    from dask.distributed import LocalCluster

    # native: tasks of two cases each, so that the 4 runs are spread over both workers' tasks
    monkeypatch.setattr(montecarlo, "CHUNK", 2)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        montecarlo.main(["--fmu-dir", str(fmu_dir), "--out", str(tmp_path), "--runs", "4", "--law", "1",
                         "--stop-time", "0.5", "--scheduler", cluster.scheduler_address, "--master", master,
                         "--batch-master", batch_master])
    rows = list(csv.DictReader(open(tmp_path / "montecarlo.csv")))
    assert [int(float(r["case"])) for r in rows] == [0, 1, 2, 3]
    for r in rows:
        assert r["error"] == "" or "fmi2" in r["error"]
        assert float(r["peak_tau1"]) <= 5.0 + 1e-12  # the default limit is applied
    text = (tmp_path / "montecarlo.md").read_text()
    assert "law 1" in text and "settled" in text
    assert "chattering amplitude" in text and all("hf_tau1" in r for r in rows)
    # 0.5 s runs are too short for the amplitude (measured from 1 s): the report says so
    assert "tau1 n/a N.m; tau2 n/a N.m" in text and "nan /" not in text
    assert (tmp_path / "montecarlo_settling.png").stat().st_size > 1000
    assert (tmp_path / "montecarlo_success_map.png").stat().st_size > 1000
    return rows


def test_runs_on_a_cluster_given_by_address_with_the_same_figures_on_both_masters(fmu_dir, batch_master, tmp_path,
                                                                                  monkeypatch):
    """The same 4 cases on Dask, a chunk per task through the native master (its binary carried by
    the tasks) and a case per task through fmpy: every figure in the CSV the same (a refusal's
    text is each master's own: only whether there was one is compared)."""
    out = {m: [dict(r, error=bool(r["error"])) for r in _study_on_a_cluster(fmu_dir, batch_master, tmp_path / m, m, monkeypatch)]
           for m in ("native", "fmpy")}
    assert out["native"] == out["fmpy"]


def test_controller_parameters_are_checked_before_the_cluster_and_reach_every_run(fmu_dir, tmp_path):
    ctrl = fmu_dir / "HsmcController.fmu"
    assert montecarlo.parse_settings([], ctrl) == {}
    assert montecarlo.parse_settings(["law2_dither_acc=20", "boundary_layer = 0.05"], ctrl) == {
        "law2_dither_acc": 20.0, "boundary_layer": 0.05}
    for bad, why in ((["law2_dither_acc"], "NAME=VALUE"), (["no_such=1"], "not a parameter"),
                     (["law=1"], "--law"), (["k1=3"], "k1 error"), (["tau1"], "NAME=VALUE"),
                     (["tau1=1"], "not a parameter"), (["law2_rho=x"], "not a number"),
                     (["law2_rho=nan"], "not a finite real")):
        with pytest.raises(SystemExit, match=why):
            montecarlo.parse_settings(bad, ctrl)
    # refused before any cluster starts: the scheduler address leads nowhere
    with pytest.raises(SystemExit, match="not a parameter"):
        montecarlo.main(["--fmu-dir", str(fmu_dir), "--out", str(tmp_path), "--scheduler", "tcp://192.0.2.1:1",
                         "--set", "no_such=1"])
    # the setting reaches the controller: law 1 with a boundary layer instead of sgn chatters less
    case = montecarlo.sample_cases(1, 3)[0]
    pb, cb = (fmu_dir / "SphericalRobot.fmu").read_bytes(), ctrl.read_bytes()
    runs = [montecarlo.run_case(case, pb, cb, 1, 5.0, 10.0, 0.3, 1e-3, settings=s)
            for s in (None, {"boundary_layer": 5.0})]
    assert runs[1]["chatter_tau2"] < runs[0]["chatter_tau2"], runs


def test_the_success_share_comes_with_its_95_percent_interval():
    lo, hi = montecarlo.wilson(635, 1000)
    assert lo == pytest.approx(0.6047, abs=1e-4) and hi == pytest.approx(0.6643, abs=1e-4)
    assert montecarlo.wilson(1000, 1000)[1] == 1.0 and montecarlo.wilson(1000, 1000)[0] > 0.996
    assert montecarlo.wilson(0, 0) == (0.0, 1.0)
