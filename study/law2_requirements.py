"""Issue 5's requirements (a) and (b) for law 2, measured through the FMUs in fmpy at the
communication steps masters use (1 ms and 10 ms): prints the figures and writes law2.md.
(Requirement (c) is the Monte Carlo study, `cargo xtask montecarlo`.) A check that prints, not a
test that fails (tests/python/test_law2.py holds the assertions)."""
import argparse
import math
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
import cosim  # noqa: E402
from metrics import step_response  # noqa: E402  (study/, beside this file)

START = (math.pi / 2, math.pi / 4, math.pi / 4)  # paper Section 6
TARGET = (math.pi / 6, math.pi / 3, math.pi / 2)  # paper Section 6
ANGLES = ("phi", "theta", "psi")

CASES = [
    # (requirement, label, limits, extra parameters, run length, deadline, overshoot bound %)
    ("a", "no limit, defaults", (1e9, 1e9), {}, 3.0, 1.0, 5.0),
    ("b", "limits tau1 5, tau2 10 N.m", (5.0, 10.0), {}, 8.0, 5.0, math.inf),
]


def settling_and_overshoot(t, x, target, x0):
    """2 % settling time (inf if the run ends outside the band) and overshoot in %, as the study
    defines them (study/metrics.py)."""
    r = step_response(t, x, x0, target)
    return (math.inf if r["settling"] is None else r["settling"]), r["overshoot"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu-dir", required=True, type=pathlib.Path)
    ap.add_argument("--out", required=True, type=pathlib.Path)
    a = ap.parse_args(argv)
    plant, ctrl = str(a.fmu_dir / "SphericalRobot.fmu"), str(a.fmu_dir / "HsmcController.fmu")
    lines = ["# Law 2 against issue 5's requirements (a) and (b)", "",
             "Paper scenario (Section 6), through the FMUs in fmpy (Gauss-Seidel, python/cosim.py). Settling: ",
             "within 2 % of each angle's step, for good. (c) is the Monte Carlo study (`montecarlo.md`).", "",
             "| req. | case | h | phi settle, overshoot | theta | psi | peak tau1, tau2 | limits kept | met |",
             "|---|---|---|---|---|---|---|---|---|"]
    for req, label, (t1, t2), extra, stop, deadline, max_ov in CASES:
        for h in (1e-3, 1e-2):
            r = cosim.closed_loop(plant, ctrl, stop_time=stop, step=h,
                                  controller_start={"law": 2, "tau1_max": t1, "tau2_max": t2, **extra})
            cells, ok = [], True
            for n, tg, x0 in zip(ANGLES, TARGET, START):
                ts, ov = settling_and_overshoot(r["time"], r[n], tg, x0)
                ok &= ts <= deadline and ov <= max_ov
                cells.append(f"{ts:.2f} s, {ov:.1f} %" if math.isfinite(ts) else f"not settled, {ov:.1f} %")
            p1, p2 = float(np.max(np.abs(r["tau1"]))), float(np.max(np.abs(r["tau2"])))
            kept = p1 <= t1 and p2 <= t2
            ok &= kept
            row = (f"| ({req}) | {label} | {h * 1e3:g} ms | {' | '.join(cells)} | {p1:.3g}, {p2:.3g} N.m | "
                   f"{'yes' if kept else 'NO'} | {'**yes**' if ok else '**no**'} |")
            lines.append(row)
            print(row)
    lines += ["", "(a): each angle within 2 % by 1.0 s, overshoot <= 5 %, no torque limit. "
              "(b): within 2 % by 5 s with |tau1| <= 5 and |tau2| <= 10 N.m, limits never exceeded.", ""]
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "law2.md").write_text("\n".join(lines))
    print(f"law2_requirements: wrote {a.out / 'law2.md'}")


if __name__ == "__main__":
    main()
