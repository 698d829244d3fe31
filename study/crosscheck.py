#!/usr/bin/env python3
"""FMI cross-check artifacts beside each FMU: <Model>_in.csv (input signals), <Model>_ref.csv
(reference result, computed by simulating the FMU with fmpy from those inputs) and <Model>_ref.opt
(StartTime, StopTime, StepSize, RelTol), as the FMI cross-check repository lays them out.

    crosscheck.py --fmu-dir target/fmu

Run by `cargo xtask test` and `cargo xtask study` after dist. tests/python/test_crosscheck.py
re-simulates each FMU from _in.csv and _ref.opt, compares with _ref.csv, and checks _ref.csv against
an independent numpy implementation of the paper's equations.

The input signals are smooth (sinusoids) and chosen to keep both models away from their
singularities over the run (|theta| well below pi/2; the law's denominator C F2 + F3 far from 0).
"""
import argparse
import math
import pathlib
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu

#: Relative tolerance written to _ref.opt and used by the test's comparison.
REL_TOL = 1e-6


def plant_inputs(t):
    """SphericalRobot: the two motor torques (N.m), small smooth sinusoids; no disturbance."""
    return {
        "tau1": 0.4 * np.sin(2 * np.pi * 0.5 * t),
        "tau2": 0.6 * np.sin(2 * np.pi * 0.8 * t + np.pi / 3),
        "d1": np.zeros_like(t),
        "d2": np.zeros_like(t),
        "d3": np.zeros_like(t),
    }


def controller_inputs(t):
    """HsmcController: a measured attitude wandering around the paper's target, body rates, sleeve
    angle, and the paper's target (pi/6, pi/3, pi/2), Section 6, as constant references."""
    return {
        "phi": np.pi / 6 + 0.2 * np.sin(2 * np.pi * 0.7 * t),
        "theta": np.pi / 4 + 0.2 * np.sin(2 * np.pi * 0.4 * t + 0.5),
        "psi": np.pi / 2 + 0.3 * np.sin(2 * np.pi * 0.3 * t + 1.0),
        "p": 0.5 * np.cos(2 * np.pi * 0.7 * t),
        "q": 0.3 * np.sin(2 * np.pi * 0.9 * t + 0.2),
        "r": 0.2 * np.cos(2 * np.pi * 1.1 * t + 0.4),
        "alpha": 0.3 * np.sin(2 * np.pi * 0.25 * t),
        "phi_ref": np.full_like(t, np.pi / 6),  # paper Section 6
        "theta_ref": np.full_like(t, np.pi / 3),  # paper Section 6
        "psi_ref": np.full_like(t, np.pi / 2),  # paper Section 6
        # constant references: their rates and second derivatives (law 3's inputs) are zero
        **{f"{a}_ref_{d}": np.zeros_like(t) for a in ("phi", "theta", "psi") for d in ("rate", "acc")},
    }


INPUTS = {"SphericalRobot": plant_inputs, "HsmcController": controller_inputs}


def write_csv(path, names, columns):
    """FMI cross-check CSV: comma separated, quoted header, "time" first, numeric values."""
    data = np.column_stack(columns)
    with open(path, "w") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for row in data:
            f.write(",".join(repr(float(x)) for x in row) + "\n")


def read_opt(path):
    opts = {}
    for line in pathlib.Path(path).read_text().splitlines():
        if line.strip():
            k, v = line.split(",", 1)
            opts[k.strip()] = float(v)
    return opts


def read_csv(path):
    """Reads a cross-check CSV into a numpy structured array (names from the quoted header)."""
    with open(path) as f:
        header = [h.strip().strip('"') for h in f.readline().strip().split(",")]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return np.rec.fromarrays(data.T, names=header)


def input_table(md, signals, t):
    names = [v.name for v in md.modelVariables if v.causality == "input" and v.name in signals]
    return names, [signals[n] for n in names]


def simulate(fmu, opts, inputs):
    """The FMU through fmpy from an input table, with the options of _ref.opt."""
    n = int(round((opts["StopTime"] - opts["StartTime"]) / opts["StepSize"]))
    return simulate_fmu(
        fmu,
        start_time=opts["StartTime"],
        stop_time=opts["StopTime"],
        output_interval=opts["StepSize"],
        relative_tolerance=opts["RelTol"],
        input=inputs,
        validate=False,
    ), n


def write_model(fmu_dir, model):
    fmu = fmu_dir / f"{model}.fmu"
    md = read_model_description(str(fmu))
    de = md.defaultExperiment
    opts = {"StartTime": float(de.startTime), "StopTime": float(de.stopTime), "StepSize": float(de.stepSize), "RelTol": REL_TOL}
    n = int(round((opts["StopTime"] - opts["StartTime"]) / opts["StepSize"]))
    # the same time expression fmpy uses for its communication points
    t = np.array([opts["StartTime"] + k * opts["StepSize"] for k in range(n + 1)])
    names, cols = input_table(md, INPUTS[model](t), t)
    write_csv(fmu_dir / f"{model}_in.csv", ["time"] + names, [t] + cols)
    (fmu_dir / f"{model}_ref.opt").write_text(
        f"StartTime, {opts['StartTime']!r}\nStopTime, {opts['StopTime']!r}\nStepSize, {opts['StepSize']!r}\nRelTol, {opts['RelTol']!r}\n"
    )
    inputs = read_csv(fmu_dir / f"{model}_in.csv")  # simulate from the file, as the test does
    res, _ = simulate(str(fmu), read_opt(fmu_dir / f"{model}_ref.opt"), inputs)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    write_csv(fmu_dir / f"{model}_ref.csv", ["time"] + outputs, [res["time"]] + [res[o] for o in outputs])
    sys.stderr.write(f"crosscheck: wrote {model}_in.csv, {model}_ref.csv, {model}_ref.opt ({len(res)} rows)\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description="FMI cross-check artifacts beside each FMU")
    ap.add_argument("--fmu-dir", required=True, type=pathlib.Path)
    args = ap.parse_args(argv)
    for model in INPUTS:
        write_model(args.fmu_dir, model)


if __name__ == "__main__":
    main()
