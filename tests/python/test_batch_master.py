"""The native batch master (batch/, python/batch.py) against the fmpy master (python/cosim.py):
the same cases give the same trajectories bit for bit, the same figures and the same verdicts, on
every target of issue 22 (tests/python/test_targets.py's figures); and what the master refuses it
refuses with its reason.

HSMC_AGREEMENT_RUNS sets how many of each target's 1000 cases are compared (spread evenly over
them; default 50, about half a minute on 2 cores in all). With 1000 the whole of each target is
compared, verdict by verdict (docs/performance.md has that run's result)."""
import math
import os
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "study"))
import batch  # noqa: E402
import cosim  # noqa: E402
import montecarlo  # noqa: E402
from test_targets import FIGURES  # noqa: E402

RUNS = int(os.environ.get("HSMC_AGREEMENT_RUNS", "50"))
LAW, TAU1, TAU2 = 2, montecarlo.TAU1_MAX, montecarlo.TAU2_MAX


def _fmpy(args):
    """One case through fmpy, as study/montecarlo.py's run_case runs it: (records or the error)."""
    plant, ctrl, case, step, scale = args
    try:
        return montecarlo.fmpy_records(plant, ctrl, case, LAW, TAU1, TAU2, montecarlo.STOP_TIME, step, scale)
    except Exception as e:  # noqa: BLE001 (a refusal is compared like a result)
        return str(e)


def _native(batch_master, plant, ctrl, cases, step, scale):
    jobs = [montecarlo.native_case(c, LAW, TAU1, TAU2, montecarlo.STOP_TIME, step, scale) for c in cases]
    out = [None] * len(cases)
    for i, r, header in batch.run(batch_master, plant, ctrl, jobs, threads=2):
        out[i] = r if r is not None else header["error"]
    return out


def _same(a, b):
    """Two figures equal, NaN equal to NaN."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b


@pytest.mark.parametrize("name,scale,band,step,target,floor", FIGURES, ids=[f[0] for f in FIGURES])
def test_trajectories_figures_and_verdicts_equal_fmpys(batch_master, plant_fmu, controller_fmu, name, scale, band,
                                                       step, target, floor):
    cases = montecarlo.sample_cases(1000, 1, band)[::1000 // RUNS][:RUNS]
    native = _native(batch_master, plant_fmu, controller_fmu, cases, step, scale)
    with ProcessPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        fmpy = list(pool.map(_fmpy, [(plant_fmu, controller_fmu, c, step, scale) for c in cases]))
    verdicts = []
    for c, n, f in zip(cases, native, fmpy):
        assert isinstance(n, str) == isinstance(f, str), f"case {c['case']}: native {n!r:.200}, fmpy {f!r:.200}"
        if isinstance(n, str):
            verdicts.append((False, False))
            continue
        assert n.dtype.names == f.dtype.names and len(n) == len(f)
        for col in batch.NAMES:
            bad = np.nonzero(n[col].view(np.uint64) != f[col].view(np.uint64))[0]
            assert len(bad) == 0, (f"case {c['case']}: {col} differs first at t = {f['time'][bad[0]]}: "
                                   f"native {n[col][bad[0]]!r}, fmpy {f[col][bad[0]]!r}")
        en, ef = montecarlo.evaluate(c, n, scale), montecarlo.evaluate(c, f, scale)
        assert all(_same(en[k], ef[k]) for k in ef), [(k, en[k], ef[k]) for k in ef if not _same(en[k], ef[k])]
        verdicts.append((en["settle"] <= montecarlo.DEADLINE, ef["settle"] <= montecarlo.DEADLINE))
    assert [v[0] for v in verdicts] == [v[1] for v in verdicts]
    share = sum(v[0] for v in verdicts) / len(verdicts)
    print(f"\n{name}: {len(cases)} cases bit for bit equal; {100 * share:.1f} % settled by both masters")


def test_a_case_an_fmu_refuses_is_refused_by_both_masters(batch_master, plant_fmu, controller_fmu):
    case = montecarlo.sample_cases(1, 2)[0]
    ps, cs = montecarlo.starts(case, LAW, TAU1, TAU2, settings={"tau1_max": -1.0})  # below its min="0"
    with pytest.raises(Exception) as fmpy:
        cosim.closed_loop(plant_fmu, controller_fmu, stop_time=0.1, plant_start=ps, controller_start=cs)
    [(_, records, header)] = batch.run(batch_master, plant_fmu, controller_fmu, [batch.case(0.1, 1e-3, ps, cs)])
    assert records is None and header["rows"] == 0
    assert "fmi2SetReal of the controller" in header["error"], header
    assert "tau1_max" in header["error"], header  # the FMU's own reason, from its log
    assert "fmi2SetReal" in str(fmpy.value)  # the refusal itself, not a refused fmi2Terminate after it
    # the study records it as a refused run, as it does fmpy's refusals
    out = montecarlo.refused(case, header["error"])
    assert out["error"].startswith("fmi2SetReal") and not out["finite"]


def test_a_bad_job_is_refused_before_any_case_runs(batch_master, plant_fmu, controller_fmu):
    good = batch.case(0.01, 1e-3)
    for cases, why in (([good, batch.case(0.01, 1e-3, controller_start={"no_such": 1.0})], 'no variable "no_such"'),
                       ([batch.case(0.01, 0.0)], "step 0 is not a positive number"),
                       ([batch.case(0.01, 1e-3, controller_start={"law": 1.5})], "is an Integer"),
                       ([batch.case(0.01, 1e-3, sinusoids=[(1, 1, 0)])], "1 sinusoids for 3")):
        with pytest.raises(batch.Refused, match=why):
            list(batch.run(batch_master, plant_fmu, controller_fmu, cases))
    with pytest.raises(batch.Refused, match="nowhere.fmu"):
        list(batch.run(batch_master, "nowhere.fmu", controller_fmu, [good]))


def test_many_cases_on_few_threads_come_back_complete_and_in_any_order(batch_master, plant_fmu, controller_fmu):
    cases = [batch.case(0.05, 1e-3, controller_start={"law": law}) for law in (0, 1, 2) * 4]
    seen = {}
    for i, r, header in batch.run(batch_master, plant_fmu, controller_fmu, cases, threads=3):
        assert header["error"] is None and i not in seen
        assert 0 < header["fmu_seconds"] <= header["seconds"]
        seen[i] = r
    assert sorted(seen) == list(range(len(cases)))
    assert all(len(r) == 51 and r["time"][-1] == 50 * 1e-3 for r in seen.values())
    # the same case gives the same records whichever thread ran it
    for i in range(3, len(cases)):
        assert np.array_equal(seen[i].view(np.float64), seen[i % 3].view(np.float64))
    # law 2 records its phase, laws 0 and 1 -1
    assert set(seen[0]["mode"]) == {-1.0} and set(seen[2]["mode"]) <= {0.0, 1.0, 2.0, 3.0}
