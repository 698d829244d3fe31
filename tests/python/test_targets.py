"""Issue 22's targets for law 2 through the FMUs, on the native batch master (batch/; issue 34:
tests/python/test_batch_master.py checks it against fmpy bit for bit), as a benchmark: it prints each figure with its
95 % interval and whether the target is met, and writes target/study/targets.md. It asserts what
must hold whatever the figures (no NaN, no refused step, the torque limits), and that the figure
is not significantly below the one measured when the law last changed (docs/law2.md, section 6):
the upper end of its 95 % interval must reach the lower end of that measurement's. The targets
themselves are printed, not asserted: the floors are the regression check, and they stand above
the targets since (L20b).

HSMC_TARGET_RUNS sets the runs per figure. The default is 4000 (the cases of docs/law2.md's
4000-run figures), four times the issue's 1000, for intervals half as wide: about 40 s per figure
at 1 ms and 5 s at 10 ms on 2 idle cores (the 1000 runs through fmpy took 2.5 minutes). Fewer
runs only widen the interval, so the regression check stays sound at any count."""
import csv
import os
import sys

import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "study"))
import montecarlo  # noqa: E402

RUNS = int(os.environ.get("HSMC_TARGET_RUNS", "4000"))
REPORT = ROOT / "target" / "study" / "targets.md"
REPORT.unlink(missing_ok=True)  # one report per session: the figures of this run only
# (name, scale, band [Hz], step [s], target, floor): floor = the lower end of the 95 % interval of
# the figure measured with (L20b) and (L24) fed forward (docs/law2.md, section 6, 2026-12-21: (A)
# 98.1 % on 4000 runs, 97.7-98.5 %; (A) at 10 ms 97.5 %, 96.3-98.3 %; (B) at 10 ms 99.6 %,
# 99.0-99.8 %; (C) 88.0 % on 4000 runs, 87.0-89.0 %, whose lower end is below the first 1000's,
# 87.1 %), or that of an earlier run where it was higher ((B) 99.9 %, 99.4-100.0 %, as before):
# floors only go up
FIGURES = [
    ("(A) the paper's bounds, every f_i in 0.4-2 Hz, 1 ms", 1.0, (0.4, 2.0), 1e-3, 0.95, 0.977),
    ("(A) at 10 ms", 1.0, (0.4, 2.0), 1e-2, 0.95, 0.963),
    ("(B) 0.3 x the bounds, 0.1-2 Hz, 1 ms", 0.3, (0.1, 2.0), 1e-3, 0.95, 0.994),
    ("(B) at 10 ms", 0.3, (0.1, 2.0), 1e-2, 0.95, 0.990),
    ("(C) the paper's bounds, 0.1-2 Hz, 1 ms", 1.0, (0.1, 2.0), 1e-3, 0.85, 0.870),
]


@pytest.mark.parametrize("name,scale,band,step,target,floor", FIGURES, ids=[f[0] for f in FIGURES])
def test_issue_22_targets(fmu_dir, tmp_path, name, scale, band, step, target, floor):
    out = tmp_path / "mc"
    montecarlo.main(["--fmu-dir", str(fmu_dir), "--out", str(out), "--runs", str(RUNS), "--step", str(step),
                     "--disturbance-scale", str(scale), "--freq-min", str(band[0]), "--freq-max", str(band[1])])
    rows = list(csv.DictReader(open(out / "montecarlo.csv")))
    assert len(rows) == RUNS
    settled = sum(float(r["settle"]) <= montecarlo.DEADLINE for r in rows)
    lo, hi = montecarlo.wilson(settled, RUNS)
    share = settled / RUNS
    line = (f"{name}: {100 * share:.1f} % settled by {montecarlo.DEADLINE:g} s, 95 % interval {100 * lo:.1f}-"
            f"{100 * hi:.1f} % ({RUNS} runs); target {100 * target:g} %: "
            + ("met (the whole interval above it)" if lo >= target else "met by the share, not by its whole interval"
               if share >= target else "NOT met"))
    print("\n" + line)
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    with open(REPORT, "a") as f:
        f.write(line + "\n")
    assert all(r["error"] == "" for r in rows), [r["error"] for r in rows if r["error"]][:3]
    assert all(float(r["finite"]) == 1.0 for r in rows)
    assert max(float(r["peak_tau1"]) for r in rows) <= montecarlo.TAU1_MAX + 1e-9
    assert max(float(r["peak_tau2"]) for r in rows) <= montecarlo.TAU2_MAX + 1e-9
    assert hi >= floor, f"{line}: significantly below the {100 * floor:.1f} % measured before"
