"""SphericalRobot.fmu as FMI 2.0 Model Exchange, through fmpy: CVode on eq. (28) against the
independent numpy/scipy solution of tests/python/independent.py, the closed loop with the plant as
Model Exchange against the Co-Simulation loop, and the end of a simulation before the Euler
singularity."""
import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

import cosim
import independent as ind

STATES = ["phi", "theta", "psi", "p", "q", "r", "omega_sleeve", "alpha"]  # z1..z8 of eq. (28)
D = (0.05, -0.03, 0.02)  # constant disturbances d1, d2, d3 (eq. 31), not from the paper


def test_me_states_are_eq28s_z1_to_z8(plant_fmu):
    md = read_model_description(plant_fmu)
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    assert [d.variable.derivative.name for d in md.derivatives] == STATES
    assert md.numberOfEventIndicators == 1
    assert md.defaultExperiment.tolerance is not None


def test_me_cvode_matches_an_independent_solution_of_eq28(plant_fmu):
    """fmpy's CVode (rtol 1e-10) on the ME interface against scipy's DOP853 (rtol 1e-12) on
    independent.rhs: within 1e-6 on all eight states over 3 s. Torques and disturbances are held
    (start values of the inputs), from a start with all three body rates nonzero: fmpy 0.3.32's
    CVode sets input tables only in its root function and at output points, not in the right-hand
    side, so a time-varying input would test fmpy's sampling rather than the FMU."""
    stop = 3.0
    tau = (0.3, -0.25)
    rates = {"p0": 0.2, "q0": -0.1, "r0": 0.3}
    start = {"tau1": tau[0], "tau2": tau[1], **dict(zip(["d1", "d2", "d3"], D)), **rates}
    res = simulate_fmu(plant_fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                       stop_time=stop, output_interval=0.01, output=STATES, start_values=start)
    assert res["time"][-1] == pytest.approx(stop)
    z0 = np.array([*ind.START, rates["p0"], rates["q0"], rates["r0"], 0, 0], dtype=float)
    sol = ind.solve_ivp(lambda t, y: ind.rhs(y, *tau, D), (0, stop), z0, method="DOP853",
                        rtol=1e-12, atol=1e-12, t_eval=res["time"])
    got = np.array([res[n] for n in STATES])
    worst = float(np.max(np.abs(got - sol.y)))
    assert np.max(np.abs(res["theta"] - ind.START[1])) > 0.3, "a trajectory too tame to test anything"
    assert np.max(np.abs(np.cos(res["theta"]))) > 0.1
    assert worst < 1e-6, worst


@pytest.mark.parametrize("law", [2])
def test_closed_loop_with_the_plant_as_me_ends_where_the_cs_loop_ends(plant_fmu, controller_fmu, law):
    """The same Gauss-Seidel loop (python/cosim.py), the plant once as Co-Simulation (its
    quaternion RK4), once as Model Exchange integrated by scipy between communication points: law
    2 over the paper's 3 s ends at the same attitude within 1e-9 rad (two integrators of eq. (28),
    both far below it)."""
    cs = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=3.0, controller_start={"law": law})
    me = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=3.0, controller_start={"law": law},
                           plant_interface="ModelExchange")
    assert len(cs) == len(me) == 3001
    for n in ["phi", "theta", "psi", "alpha"]:
        assert np.max(np.abs(cs[n] - me[n])) < 1e-9, n
    # and law 2 reaches the paper's target (Section 6) either way
    for n, target in zip(["phi", "theta", "psi"], ind.TARGET):
        assert abs(me[n][-1] - target) < 0.02, n


def test_me_ends_before_the_euler_singularity_where_cs_goes_on(plant_fmu):
    """theta0 = 1.4, q0 = 1 rad/s (phi0 = 0): theta reaches pi/2 after about 0.17 s. The ME
    simulation stops at the event 1 mrad before it, every value finite; Co-Simulation (a
    quaternion) runs through to the end."""
    start = {"phi0": 0.0, "theta0": 1.4, "psi0": 0.0, "q0": 1.0}
    me = simulate_fmu(plant_fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-8,
                      stop_time=1.0, output_interval=1e-3, start_values=start, output=["theta", "psi_dot"])
    assert 0.1 < me["time"][-1] < 0.25
    assert np.all(np.isfinite(me["theta"])) and np.all(np.isfinite(me["psi_dot"]))
    assert math.cos(me["theta"][-1]) == pytest.approx(1e-3, rel=1e-3)
    assert np.max(me["theta"]) < math.pi / 2
    cs = simulate_fmu(plant_fmu, fmi_type="CoSimulation", stop_time=1.0, output_interval=1e-3,
                      start_values=start, output=["theta"])
    assert cs["time"][-1] == pytest.approx(1.0)
