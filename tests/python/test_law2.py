"""Law 2 in the FMU against its Python reference (tests/python/law2_reference.py, the design
model the Rust port in src/law2.rs follows line by line), each closed over an independent plant:
the FMU pair through fmpy against law2_reference.step + scipy on eq. (28)."""
import math
import sys

import numpy as np
import pytest

import cosim
from conftest import ROOT
import independent as ind
import law2_reference as ref

sys.path.insert(0, str(ROOT / "study"))


def disturbance(scale):
    """The study's sinusoids (D = 0.2, 0.1, 0.3 rad/s2 at 0.5, 1, 2 Hz), scaled."""
    if scale == 0.0:
        return None
    return lambda t: tuple(scale * a * math.sin(2 * math.pi * f * t) for a, f in ((0.2, 0.5), (0.1, 1.0), (0.3, 2.0)))


def reference_loop(stop, h, tau1_max, tau2_max, dist=None, **tuning):
    P = ref.Params(k1=ind.K1, k2=ind.K2, k4=ind.K4, tau1_max=tau1_max, tau2_max=tau2_max, **tuning)
    st = ref.Internal(alpha0=0.0)
    ident, cfg = ref.Identifier(), ref.IdConfig()
    z = np.array([*ind.START, 0, 0, 0, 0, 0], dtype=float)
    n = int(round(stop / h))
    out = np.zeros((n + 1, 6))
    modes, swings = [], []
    for i in range(n + 1):
        inp = dict(phi=z[0], theta=z[1], psi=z[2], p=z[3], q=z[4], r=z[5], alpha=z[7],
                   phi_ref=ind.TARGET[0], theta_ref=ind.TARGET[1], psi_ref=ind.TARGET[2])
        # what the FMU's identifier has seen by its last doStep, evaluated now (L20)-(L23); the
        # FMU's first evaluation, before the master's first step, assumes 1 ms (FIRST_STEP)
        seen = ident.prediction(i * h) if P.swing_gate > 0.0 else None
        tau1, tau2, st, diag = ref.step(P, st, inp, h if i > 0 else 1e-3, seen)
        out[i] = [i * h, z[0], z[1], z[2], tau1, tau2]
        if P.swing_gate > 0.0 and i < n:  # fmi2DoStep shows the identifier this point
            ident.observe(cfg, P.k1, P.k2, i * h, inp, tau1, tau2)
        modes.append(diag["mode"])
        swings.append(diag["swing"])
        if i == n:
            break
        d = dist(i * h) if dist else (0.0, 0.0, 0.0)  # held over the step, as the master does
        z = ind.solve_ivp(lambda _, y: ind.rhs(y, tau1, tau2, d), (0, h), z, method="DOP853",
                          rtol=1e-12, atol=1e-13).y[:, -1]
    return out, modes, np.array(swings)


# The disturbed cases end in HOLD with the dither working against a disturbance (L16)-(L18), the
# second with the dither's cap set through law2_dither_acc; they run 5 s so that the identifier's
# first fit, and the swing HOLD follows, comes in the run (at 4.7 s with tau1's ramp (L26), at
# 3.8 s without). The last case runs at 20 ms, where the law stretches its gains (L19).
@pytest.mark.parametrize("limits, stop, scale, h, dither_acc", [
    ((5.0, 10.0), 1.5, 0.0, 1e-3, None), ((1e9, 1e9), 1.5, 0.0, 1e-3, None), ((5.0, 10.0), 5.0, 0.3, 1e-3, None),
    ((5.0, 10.0), 5.0, 0.3, 1e-3, 20.0), ((1e9, 1e9), 3.0, 0.0, 2e-2, None)])
def test_fmu_law2_follows_the_reference_design(plant_fmu, controller_fmu, limits, stop, scale, h, dither_acc):
    tuning = {} if dither_acc is None else {"dither_acc": dither_acc}
    want, modes, swings = reference_loop(stop, h, *limits, dist=disturbance(scale), **tuning)
    got = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=stop, step=h, disturbance=disturbance(scale),
                            controller_start={"law": 2, "tau1_max": limits[0], "tau2_max": limits[1],
                                              **({} if dither_acc is None else {"law2_dither_acc": dither_acc})})
    assert len(set(modes)) >= 2, "the run should pass through more than one phase"
    if limits[0] > 1e8 or scale > 0.0:
        assert ref.MODE_HOLD in modes, "the run should reach the final hold"
    if scale > 0.0:  # and the hold follows the identified swing (L20)-(L23), so that is compared too
        assert np.max(np.abs(swings)) > 1e-4, np.max(np.abs(swings))
    for i, n in enumerate(["phi", "theta", "psi"]):
        assert np.max(np.abs(got[n] - want[:, 1 + i])) < 1e-6, n
    for i, n in enumerate(["tau1", "tau2"]):
        assert np.max(np.abs(got[n] - want[:, 4 + i])) < 1e-6 * max(1.0, np.max(np.abs(want[:, 4 + i]))), n


@pytest.mark.parametrize("h", [1e-3, 1e-2, 2e-2])
@pytest.mark.parametrize("limits, stop, tol", [((1e9, 1e9), 3.0, 0.01), ((5.0, 10.0), 8.0, 0.005)])
def test_law2_reaches_the_paper_target(plant_fmu, controller_fmu, limits, stop, tol, h):
    """What the printed law cannot do: all three angles at the target (over the last 0.5 s of the
    run), torques within their limits."""
    r = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=stop, step=h,
                          controller_start={"law": 2, "tau1_max": limits[0], "tau2_max": limits[1]})
    assert np.max(np.abs(r["tau1"])) <= limits[0] and np.max(np.abs(r["tau2"])) <= limits[1]
    last = r["time"] >= stop - 0.5
    for n, t in zip(["phi", "theta", "psi"], ind.TARGET):
        assert np.max(np.abs(r[n][last] - t)) < tol, (n, np.max(np.abs(r[n][last] - t)))


@pytest.mark.parametrize("h", [1e-3, 1e-2])
@pytest.mark.parametrize("req", ["a", "b"])
def test_issue5_requirements_a_and_b(plant_fmu, controller_fmu, req, h):
    """Issue 5: (a) no torque limit, each angle within 2 % of its step by 1.0 s for good, overshoot
    <= 5 %; (b) |tau1| <= 5, |tau2| <= 10 N.m, within 2 % by 5 s, limits never exceeded. With the
    controller's default parameters, as a master sampling at 1 ms or 10 ms runs it."""
    import law2_requirements as lr
    (_, _, (t1, t2), extra, stop, deadline, max_ov), = [c for c in lr.CASES if c[0] == req]
    r = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=stop, step=h,
                          controller_start={"law": 2, "tau1_max": t1, "tau2_max": t2, **extra})
    assert np.max(np.abs(r["tau1"])) <= t1 and np.max(np.abs(r["tau2"])) <= t2
    for n, tg, x0 in zip(lr.ANGLES, lr.TARGET, lr.START):
        settling, overshoot = lr.settling_and_overshoot(r["time"], r[n], tg, x0)
        assert settling <= deadline, (n, settling)
        assert overshoot <= max_ov, (n, overshoot)
