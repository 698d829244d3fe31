"""The arc experiment (paper Section 6, Figs. 8-11; docs/arc.md): law 3 on a yaw ramp through the
FMUs, ArcExperiment.ssp in fmpy, libcosim and ecos, and study/arc.py's report and CSV.

Bounds are the measured values with a stated margin (docs/arc.md, section 6), far below the
paper's claims, so a regression of the tracking shows as a failure here, not only in the report.
"""
import csv
import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import ssp_masters as M
from conftest import packed
from cosim import PLANT_TO_CONTROLLER, Unit

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "study"))
import arc  # noqa: E402


@pytest.fixture(scope="module")
def arc_ssp(fmu_dir):
    return packed(fmu_dir, "ArcExperiment.ssp")


# --------------------------------------------------------------------------- the ramp, through the FMUs

W, T0, STOP, H = 0.2, 0.5, 4.0, 1e-3  # rad/s (the arc's turn rate at 0.1 m/s on 0.5 m), s, s, s


def _ramp(plant_fmu, controller_fmu, law):
    """psi_ref = W (t - T0) after T0 from level at rest, alpha0 = pi/2, Gauss-Seidel 1 ms loop:
    the largest |psi - psi_ref| after T0 + 1 s."""
    plant, ctrl = Unit(plant_fmu, "plant"), Unit(controller_fmu, "controller")
    try:
        for u, start in ((plant, {"phi0": 0.0, "theta0": 0.0, "psi0": 0.0, "alpha0": math.pi / 2}),
                         (ctrl, {"law": law, "phi_ref": 0.0, "theta_ref": 0.0, "psi_ref": 0.0, "tau1_max": 5.0, "tau2_max": 10.0})):
            u.fmu.setupExperiment(startTime=0.0)
            u.set_start(start)
            u.fmu.enterInitializationMode()
        y_out, y_in = plant.vr(PLANT_TO_CONTROLLER), ctrl.vr(PLANT_TO_CONTROLLER)
        ref_in = ctrl.vr(["psi_ref", "psi_ref_rate"])
        tau_out, tau_in = ctrl.vr(["tau1", "tau2"]), plant.vr(["tau1", "tau2"])
        for u in (plant, ctrl):
            u.fmu.exitInitializationMode()
        worst = 0.0
        for i in range(int(round(STOP / H)) + 1):
            t = i * H
            y = plant.fmu.getReal(y_out)
            ref = (W * (t - T0), W) if t > T0 else (0.0, 0.0)
            if t > T0 + 1.0:
                worst = max(worst, abs(y[2] - ref[0]))
            ctrl.fmu.setReal(y_in, y)
            ctrl.fmu.setReal(ref_in, list(ref))
            plant.fmu.setReal(tau_in, ctrl.fmu.getReal(tau_out))
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        return worst
    finally:
        plant.close()
        ctrl.close()


def test_law3_follows_a_yaw_ramp_that_law2_lags(plant_fmu, controller_fmu):
    """Law 2's HOLD lags a ramp by 4 W / k_hold = 26.7 mrad (docs/arc.md (T1)); law 3 feeds the
    rate forward. Measured through the FMUs: law 2 26.7 mrad, law 3 7e-8 rad (as in process,
    tests/tracking.rs); bound 1e-5 rad."""
    e2 = _ramp(plant_fmu, controller_fmu, 2)
    e3 = _ramp(plant_fmu, controller_fmu, 3)
    assert 0.025 < e2 < 0.029, e2
    assert e3 < 1e-5, e3


# --------------------------------------------------------------------------- the SSP in three masters

RECORD = [(comp, var) for _, comp, var in arc.COLUMNS + arc.EXTRA]


def _as_columns(r):
    """A master's run keyed like study/arc.py's (column names)."""
    out = {"time": np.asarray(r["time"])}
    for col, comp, var in arc.COLUMNS + arc.EXTRA:
        out[col] = np.asarray(r[f"{comp}.{var}"])
    return out


@pytest.fixture(scope="module")
def arc_runs(arc_ssp):
    info = M.SspInfo(arc_ssp)
    runs = {"fmpy": arc.run_fmpy(arc_ssp)}
    lc = M.run_libcosim(arc_ssp, info, record=RECORD)
    assert lc["ok"], lc["error"]
    runs["libcosim"] = _as_columns(lc)
    runs["ecos"] = _as_columns(M.run_ecos(arc_ssp, info, record=RECORD))
    return info, runs


@pytest.mark.parametrize("master", ["fmpy", "libcosim", "ecos"])
def test_the_arc_ssp_runs_to_the_end_and_follows_the_arc(arc_runs, master):
    """Each master runs the 7.85 s to the end. Measured in all three: heading error 0.014 rad,
    position errors 1.2 mm (x) and 2.3 mm (y), distance from the centre 0.4977..0.5000 m, level
    within 1e-14 rad. Bounds: twice those (still 7x to 35x inside the paper's claims)."""
    info, runs = arc_runs
    r = runs[master]
    assert r["time"][-1] == pytest.approx(info.stop_time, abs=1.5 * info.step_size)
    m = arc.metrics(r)
    assert m["heading"] < 0.03, m
    assert m["x"] < 0.0025 and m["y"] < 0.005, m
    assert 0.495 < m["radius_min"] and m["radius_max"] < 0.5005, m
    assert m["tilt"] < 1e-9, m
    assert m["tau1"] <= 5.0 and m["tau2"] <= 10.0, m  # the bound limits
    # it ends at the arc's end, (0.5, 0), heading pi/2
    assert r["x"][-1] == pytest.approx(0.5, abs=0.005) and r["y"][-1] == pytest.approx(0.0, abs=0.01)
    assert r["heading"][-1] == pytest.approx(math.pi / 2, abs=0.03)


def test_the_three_masters_agree(arc_runs):
    """Their Jacobi schedules differ only at the start (fmpy's connectors start at 0, libcosim
    and ecos exchange initial values): the trajectories agree to 50 um (measured: fmpy 3.7 um from
    libcosim, ecos 1e-15 m: the same schedule)."""
    info, runs = arc_runs
    ref = runs["libcosim"]
    for name in ("fmpy", "ecos"):
        common, ia, ib = M.aligned(ref, runs[name], info.step_size)
        assert len(common) > 0.99 * info.n_steps
        for col in ("x", "y"):
            assert np.max(np.abs(ref[col][ia] - runs[name][col][ib])) < 5e-5, (name, col)


@pytest.mark.parametrize("model", ["PlanarMotion", "ArcGuidance", "HsmcController"])
def test_the_new_and_changed_model_descriptions_validate(fmu_dir, model):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(fmu_dir / f"{model}.fmu")) == []


# --------------------------------------------------------------------------- study/arc.py

def test_the_study_writes_the_csv_the_report_and_the_figures(fmu_dir, tmp_path):
    subprocess.run([sys.executable, str(ROOT / "study" / "arc.py"), "--fmu-dir", str(fmu_dir), "--out", str(tmp_path)],
                   check=True, cwd=ROOT)
    with open(tmp_path / "arc.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["time", "x", "y", "heading", "x_ref", "y_ref", "heading_ref"]
    data = np.array(rows[1:], dtype=float)
    assert len(data) > 7800 and np.all(np.diff(data[:, 0]) > 0)
    # SI units: the reference arc of radius 0.5 m, the heading in rad from 0 to pi/2
    assert np.allclose(np.hypot(data[:, 4], data[:, 5]), 0.5, atol=1e-9)
    assert data[-1, 6] == pytest.approx(math.pi / 2, abs=2e-3)
    md = (tmp_path / "arc.md").read_text()
    for claim in ("< 0.2 rad", "< 0.1 m", "< 0.08 m", "radius"):
        assert claim in md
    # every claim has a measured value and a verdict
    table = [line for line in md.splitlines() if line.startswith("| abs") or line.startswith("| an arc")]
    assert len(table) == 4 and all(line.rstrip().endswith(("| holds |", "| does not hold |")) for line in table)
    for fig in ("arc_heading.png", "arc_y.png", "arc_x.png", "arc_trajectory.png"):
        assert (tmp_path / fig).stat().st_size > 10_000
