"""The FMI cross-check artifacts beside each FMU (study/crosscheck.py, run by `cargo xtask test` and
`cargo xtask study` after dist): <Model>_in.csv, <Model>_ref.csv, <Model>_ref.opt.

1. Format: comma separated, quoted header, "time" first and increasing, numeric values; the .opt
   has StartTime, StopTime, StepSize, RelTol; the inputs are the FMU's inputs, the reference its
   outputs.
2. Re-simulation: the FMU through fmpy from _in.csv with _ref.opt reproduces _ref.csv within RelTol
   (relative to each signal's range; the same build gives the same numbers, so any drift means the
   FMU or the artifacts changed without the other).
3. Independent check of the reference: numpy implementations written from the paper, eq. (28) for
   the plant (RK4 with 20 substeps per held-input step) and eqs. (5), (31), (35), (43), (50), (52),
   (57) for the controller, fed the same inputs, agree with _ref.csv within RelTol.
"""
import math
import pathlib
import sys

import numpy as np
import pytest
from fmpy import read_model_description

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "study"))
import crosscheck as X  # noqa: E402

MODELS = ["SphericalRobot", "HsmcController"]


def _files(fmu_dir, model):
    paths = {k: fmu_dir / f"{model}{k}" for k in ("_in.csv", "_ref.csv", "_ref.opt")}
    missing = [str(p) for p in paths.values() if not p.is_file()]
    if missing:
        pytest.fail(f"missing {missing}: run study/crosscheck.py --fmu-dir {fmu_dir} (cargo xtask test does)")
    return paths


def _close(name, got, ref, rel_tol):
    scale = max(float(np.max(np.abs(ref))), 1.0)
    err = float(np.max(np.abs(got - ref)))
    assert err <= rel_tol * scale, f"{name}: max |diff| = {err:.3g} > RelTol * {scale:.3g}"


@pytest.mark.parametrize("model", MODELS)
def test_artifact_format(fmu_dir, model):
    paths = _files(fmu_dir, model)
    opts = X.read_opt(paths["_ref.opt"])
    assert set(opts) == {"StartTime", "StopTime", "StepSize", "RelTol"}
    assert opts["StopTime"] > opts["StartTime"] and opts["StepSize"] > 0 and 0 < opts["RelTol"] < 1
    md = read_model_description(str(fmu_dir / f"{model}.fmu"))
    causality = {v.name: v.causality for v in md.modelVariables}
    for kind, want in (("_in.csv", "input"), ("_ref.csv", "output")):
        header = paths[kind].read_text().splitlines()[0].split(",")
        assert all(h.startswith('"') and h.endswith('"') for h in header), header
        names = [h.strip('"') for h in header]
        assert names[0] == "time"
        assert names[1:] and all(causality.get(n) == want for n in names[1:]), (kind, names)
        data = X.read_csv(paths[kind])
        assert np.all(np.isfinite(np.column_stack([data[n] for n in names])))
        assert np.all(np.diff(data.time) > 0)
        assert data.time[0] == pytest.approx(opts["StartTime"]) and data.time[-1] == pytest.approx(opts["StopTime"])
    # Every input of the FMU is driven by the table.
    ins = {v.name for v in md.modelVariables if v.causality == "input"}
    assert set(X.read_csv(paths["_in.csv"]).dtype.names[1:]) == ins


@pytest.mark.parametrize("model", MODELS)
def test_resimulation_reproduces_reference(fmu_dir, model):
    paths = _files(fmu_dir, model)
    opts = X.read_opt(paths["_ref.opt"])
    ref = X.read_csv(paths["_ref.csv"])
    res, n = X.simulate(str(fmu_dir / f"{model}.fmu"), opts, X.read_csv(paths["_in.csv"]))
    assert len(res) == len(ref) == n + 1
    np.testing.assert_allclose(res["time"], ref.time, rtol=0, atol=1e-12)
    for name in ref.dtype.names[1:]:
        _close(name, res[name], ref[name], opts["RelTol"])


def _starts(fmu):
    return {v.name: v.start for v in read_model_description(fmu).modelVariables}


def _euler_rates(phi, theta, p, q, r):
    """Eq. (5)."""
    return (p + q * np.sin(phi) * np.tan(theta) + r * np.cos(phi) * np.tan(theta),
            q * np.cos(phi) - r * np.sin(phi),
            (q * np.sin(phi) + r * np.cos(phi)) / np.cos(theta))


def test_plant_reference_matches_eq28(fmu_dir):
    fmu = str(fmu_dir / "SphericalRobot.fmu")
    st = _starts(fmu)
    if int(st["sleeve_model"]) != 0:
        pytest.skip("this check implements the published sleeve equation (sleeve_model = 0)")
    f = lambda n: float(st[n])  # noqa: E731
    k1 = 1 / f("I1x")  # eq. (26)
    k2 = k3 = 1 / (f("I1y") + f("I2y"))  # eq. (26)
    k4 = 1 / (f("I2x") + f("I3x"))  # eq. (26)
    paths = _files(fmu_dir, "SphericalRobot")
    opts = X.read_opt(paths["_ref.opt"])
    u = X.read_csv(paths["_in.csv"])
    ref = X.read_csv(paths["_ref.csv"])
    assert np.all(u.d1 == 0) and np.all(u.d2 == 0) and np.all(u.d3 == 0)

    def rhs(z, tau1, tau2):  # eq. (28)
        z1, z2, z3, z4, z5, z6, z7, z8 = z
        return np.array([
            z4 + z5 * math.sin(z1) * math.tan(z2) + z6 * math.cos(z1) * math.tan(z2),
            z5 * math.cos(z1) - z6 * math.sin(z1),
            z5 * math.sin(z1) / math.cos(z2) + z6 * math.cos(z1) / math.cos(z2),
            k1 * tau1,
            k2 * tau2 * math.cos(z8),
            k3 * tau2 * math.sin(z8),
            -2 * k4 * tau1,
            z4 + z7,
        ])

    z = np.array([f("phi0"), f("theta0"), f("psi0"), f("p0"), f("q0"), f("r0"), f("omega_sleeve0"), f("alpha0")])
    h, m = opts["StepSize"], 20
    traj = [z.copy()]
    for k in range(len(u.time) - 1):
        tau1, tau2 = u.tau1[k], u.tau2[k]  # held over the step (canInterpolateInputs = false)
        dt = h / m
        for _ in range(m):
            a = rhs(z, tau1, tau2)
            b = rhs(z + dt / 2 * a, tau1, tau2)
            c = rhs(z + dt / 2 * b, tau1, tau2)
            d = rhs(z + dt * c, tau1, tau2)
            z = z + dt / 6 * (a + 2 * b + 2 * c + d)
        traj.append(z.copy())
    traj = np.array(traj)
    model = dict(zip(["phi", "theta", "psi", "p", "q", "r", "omega_sleeve", "alpha"], traj.T))
    model["phi_dot"], model["theta_dot"], model["psi_dot"] = _euler_rates(model["phi"], model["theta"], model["p"], model["q"], model["r"])
    assert len(ref) == len(traj)
    for name in ref.dtype.names[1:]:
        _close(name, model[name], ref[name], opts["RelTol"])
    # The inputs must have moved the plant (else this compares constants).
    assert np.ptp(ref.theta) > 1e-3 and np.ptp(ref.alpha) > 1e-3


def _sgn(s, boundary_layer):
    if boundary_layer > 0:
        return np.clip(s / boundary_layer, -1, 1)
    return np.sign(s)  # eq. (39)


def test_controller_reference_matches_eqs_50_57(fmu_dir):
    fmu = str(fmu_dir / "HsmcController.fmu")
    st = {k: float(v) for k, v in _starts(fmu).items() if v is not None}
    law = int(st["law"])
    if law not in (0, 1):
        pytest.skip(f"this check implements laws 0 and 1 (eqs. 50, 57, printed / corrected f2); the default is {law}")
    paths = _files(fmu_dir, "HsmcController")
    opts = X.read_opt(paths["_ref.opt"])
    u = X.read_csv(paths["_in.csv"])
    ref = X.read_csv(paths["_ref.csv"])
    c1, c2, c3, C = st["c1"], st["c2"], st["c3"], st["C"]
    p1, p2, p1p, p2p, D2, D3 = st["p1"], st["p2"], st["p1_prime"], st["p2_prime"], st["D2"], st["D3"]
    k1, k2, bl = st["k1"], st["k2"], st["boundary_layer"]
    # fmpy samples the outputs at t_k+1 right after the step from t_k, before it applies the inputs
    # of t_k+1: a direct feed-through output recorded at t_k+1 shows the inputs of t_k (at t_0,
    # those of t_0).
    u = {n: np.concatenate([u[n][:1], u[n][:-1]]) for n in u.dtype.names}
    phi, theta, psi, alpha = u["phi"], u["theta"], u["psi"], u["alpha"]
    e12, e22, e32 = _euler_rates(phi, theta, u["p"], u["q"], u["r"])  # eq. (5)
    s1 = c1 * (phi - u["phi_ref"]) + e12  # eq. (52)
    s2 = c2 * (theta - u["theta_ref"]) + e22  # eq. (35)
    s3 = c3 * (psi - u["psi_ref"]) + e32  # eq. (35)
    S = C * s2 + s3  # eq. (43)
    beta = phi + alpha
    f1 = e12 * e22 * np.tan(theta) + e22 * e32 * np.sin(theta) * np.tan(theta) + e22 * e32 * np.cos(theta)  # eq. (31)
    f2 = -e12 * e32 * (np.sin(theta) if law == 0 else np.cos(theta))  # eq. (31) printed / erratum 1
    f3 = e12 * e22 / np.cos(theta) + e22 * e32 * np.tan(theta)  # eq. (31)
    F1 = k2 * np.tan(theta) * np.sin(beta)  # eq. (31)
    F2 = k2 * np.cos(beta)  # eq. (31)
    F3 = k2 / np.cos(theta) * np.sin(beta)  # eq. (31)
    den = C * F2 + F3
    assert np.min(np.abs(den)) > 1.0, "the chosen inputs must keep the law away from its pole"
    tau2 = -(c3 * e32 + f3 + D3 * _sgn(s3, bl) + C * c2 * e22 + C * f2 + C * D2 * _sgn(s2, bl)
             + p1 * _sgn(S, bl) + p2 * S) / den  # eq. (50)
    tau2 = np.clip(tau2, -st["tau2_max"], st["tau2_max"])
    tau1 = -(p1p * _sgn(s1, bl) + p2p * s1 + c1 * e12 + f1 + F1 * tau2) / k1  # eq. (57)
    tau1 = np.clip(tau1, -st["tau1_max"], st["tau1_max"])
    zero = np.zeros_like(tau1)
    # Law 2's diagnostics read -1 (mode) and 0 (tilt, roll error) under laws 0 and 1.
    model = {"tau1": tau1, "tau2": tau2, "s1": s1, "s2": s2, "s3": s3, "S": S,
             "mode": zero - 1, "tilt": zero, "roll_error": zero}
    assert set(ref.dtype.names[1:]) == set(model)
    for name in model:
        _close(name, model[name], ref[name], opts["RelTol"])
