"""fmpy round trips of SphericalRobot.fmu and HsmcController.fmu: validation, the full CS
function set, each FMU alone against the independent numpy/scipy implementation, and the
two-FMU loop against both the Rust closed loop and the independent one."""
import ctypes
import math
import platform
import sys
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu, supported_platforms
from fmpy.validation import validate_fmu

import cosim
import independent as ind

CS_FUNCTIONS = """fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative
fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep fmi2GetStatus
fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus""".split()
ME_ONLY = """fmi2EnterEventMode fmi2NewDiscreteStates fmi2EnterContinuousTimeMode
fmi2CompletedIntegratorStep fmi2SetTime fmi2SetContinuousStates fmi2GetDerivatives
fmi2GetEventIndicators fmi2GetContinuousStates fmi2GetNominalsOfContinuousStates""".split()


@pytest.fixture(params=["SphericalRobot", "HsmcController"])
def any_fmu(request, fmu_dir):
    return request.param, str(fmu_dir / f"{request.param}.fmu")


# What `cargo xtask dist` packs into the FMI 2.0 archives when it runs on x86_64 Linux: linux64
# (glibc 2.17), win64 and darwin64 (a universal binary); FMI 2.0 names no aarch64 Linux platform.
ON_X86_64_LINUX = sys.platform == "linux" and platform.machine() == "x86_64"
BUILT_PLATFORMS = {"linux64", "win64", "darwin64"} if ON_X86_64_LINUX else set()


def test_validates(any_fmu):
    _, path = any_fmu
    assert validate_fmu(path) == []
    assert BUILT_PLATFORMS <= set(supported_platforms(path))


def test_exports_the_cs_function_set_and_the_me_one_where_declared(any_fmu):
    """Both export the 34 CS functions; the plant, whose XML declares <ModelExchange>, the 10 ME
    functions too; the controller, CS only, none of them."""
    name, path = any_fmu
    d = extract(path)
    lib = ctypes.CDLL(f"{d}/binaries/linux64/{name}.so")
    missing = [f for f in CS_FUNCTIONS if not hasattr(lib, f)]
    assert missing == []
    assert len(CS_FUNCTIONS) == 34 and len(ME_ONLY) == 10
    me = read_model_description(path).modelExchange is not None
    assert me == (name == "SphericalRobot")
    assert [f for f in ME_ONLY if hasattr(lib, f)] == (ME_ONLY if me else [])


def test_archive_layout(any_fmu):
    name, path = any_fmu
    names = set(zipfile.ZipFile(path).namelist())
    assert {"modelDescription.xml", f"binaries/linux64/{name}.so", "documentation/index.html"} <= names
    if "win64" in BUILT_PLATFORMS:
        assert f"binaries/win64/{name}.dll" in names
    if "darwin64" in BUILT_PLATFORMS:
        assert f"binaries/darwin64/{name}.dylib" in names
    assert not any(n.startswith("binaries/aarch64") for n in names)
    md = read_model_description(path)
    assert md.coSimulation.modelIdentifier == name
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert not md.coSimulation.providesDirectionalDerivative


def _inputs(t):
    return 0.4 * np.sin(2 * t), 0.6 * np.cos(3 * t) + 0.2


def test_plant_alone_matches_eq28(plant_fmu):
    """simulate_fmu with smooth torques as an input signal (held per step by fmpy) against
    scipy's DOP853 on eq. (28) with the same held inputs."""
    h, stop = 1e-3, 1.0
    t = np.arange(0, stop + h / 2, h)
    tau1, tau2 = _inputs(t)
    signal = np.rec.fromarrays([t, tau1, tau2], names=["time", "tau1", "tau2"])
    res = simulate_fmu(plant_fmu, stop_time=stop, output_interval=h, input=signal,
                       output=["phi", "theta", "psi", "p", "q", "r", "omega_sleeve", "alpha", "theta_dot"])
    z = np.array([*ind.START, 0, 0, 0, 0, 0], dtype=float)
    worst = 0.0
    for i in range(len(t) - 1):
        u1, u2 = _inputs(i * h)
        z = ind.solve_ivp(lambda _, y: ind.rhs(y, u1, u2), (0, h), z, method="DOP853", rtol=1e-12, atol=1e-13).y[:, -1]
        row = res[i + 1]
        got = [row[n] for n in ("phi", "theta", "psi", "p", "q", "r", "omega_sleeve", "alpha")]
        worst = max(worst, float(np.max(np.abs(np.array(got) - z))))
    assert res["time"][-1] == pytest.approx(stop)
    assert abs(res["psi"][-1] - ind.START[2]) > 0.05, "inputs too weak to test anything"
    assert worst < 1e-7


def test_plant_parameters_and_calculated_gains(plant_fmu):
    res = simulate_fmu(plant_fmu, stop_time=0.01, output_interval=0.01, output=["k1", "k2", "k4", "phi"],
                       start_values={"I1x": 0.5, "phi0": 0.3})
    assert res["k1"][0] == pytest.approx(2.0)  # eq. (26)
    assert res["k2"][0] == pytest.approx(1 / 0.375)
    assert res["k4"][0] == pytest.approx(5.0)
    assert res["phi"][0] == pytest.approx(0.3)


@pytest.mark.parametrize("law", [0, 1])
def test_controller_alone_matches_eqs_50_57(controller_fmu, law):
    rng = np.random.default_rng(7 + law)
    names = ["phi", "theta", "psi", "p", "q", "r", "alpha"]
    for _ in range(20):
        x = dict(zip(names, [rng.uniform(-3, 3), rng.uniform(-1.2, 1.2), rng.uniform(-3, 3),
                             *rng.uniform(-2, 2, 3), rng.uniform(-3, 3)]))
        res = simulate_fmu(controller_fmu, stop_time=1e-3, output_interval=1e-3,
                           start_values={**x, "law": law}, output=["tau1", "tau2", "s1", "s2", "s3", "S"])
        want = ind.law(*(x[n] for n in names), corrected=bool(law))
        for n, w in zip(["tau1", "tau2", "s1", "s2", "s3", "S"], want):
            assert res[n][0] == pytest.approx(w, rel=1e-9, abs=1e-9), n


@pytest.mark.parametrize("law", [0, 1, 2])
def test_closed_loop_matches_rust_closed_loop(plant_fmu, controller_fmu, reference_dir, law):
    """fmpy driving both FMUs reproduces the project's own Rust loop (same arithmetic: bit for
    bit is expected; 1e-9 allows for nothing but the CSV's decimal round trip)."""
    ref = np.genfromtxt(reference_dir / f"closed_loop_law{law}.csv", delimiter=",", names=True)
    res = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=3.0, step=1e-3, controller_start={"law": law})
    assert len(res) == len(ref) == 3001
    for n in ["phi", "theta", "psi", "p", "q", "r", "alpha", "tau1", "tau2", "s1", "s2", "s3", "S"]:
        np.testing.assert_allclose(res[n], ref[n], rtol=1e-9, atol=1e-12, err_msg=n)


@pytest.mark.parametrize("law", [0, 1])
def test_closed_loop_matches_independent_simulation(plant_fmu, controller_fmu, law):
    """An independent master (this fmpy loop) against an independent simulation (numpy law, scipy
    plant), over the first 0.1 s where the loop is still well-conditioned: the printed law's
    torques reach thousands of N.m and switch with sgn, so later any 1e-12 difference grows."""
    stop = 0.1
    ind_run = ind.closed_loop(stop, corrected=bool(law))
    res = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=stop, step=1e-3, controller_start={"law": law})
    for i, n in enumerate(["phi", "theta", "psi", "alpha"]):
        assert np.max(np.abs(res[n] - ind_run[:, 1 + i])) < 1e-6, n
    for i, n in enumerate(["tau1", "tau2"]):
        peak = np.max(np.abs(ind_run[:, 5 + i]))
        assert peak > 1000  # the printed law's torques are large: this is not a trivial run
        assert np.max(np.abs(res[n] - ind_run[:, 5 + i])) < 1e-6 * peak, n


def test_printed_law_does_not_reach_the_target(reference_dir):
    """The headline finding (findings.md), measured on the Rust loop: after 3 s at least one angle
    of the printed law is far from its target."""
    for law in (0, 1):
        ref = np.genfromtxt(reference_dir / f"closed_loop_law{law}.csv", delimiter=",", names=True)
        err = [abs(ref[n][-1] - t) for n, t in zip(["phi", "theta", "psi"], ind.TARGET)]
        assert max(err) > 0.5, (law, err)


def test_the_plant_at_rest_stays_exactly_at_rest(plant_fmu):
    """Zero torques, zero disturbances and zero rates are an exact equilibrium of eq. (28): after
    a thousand 1 ms steps the angles are the start values to the bit (no quaternion round-trip ulp)."""
    md = read_model_description(plant_fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    start = {v.name: float(v.start) for v in md.modelVariables if v.name in ("phi0", "theta0", "psi0")}
    unit = cosim.Unit(plant_fmu, "rest")
    try:
        unit.fmu.setupExperiment(startTime=0.0)
        unit.fmu.enterInitializationMode()
        unit.fmu.exitInitializationMode()
        for k in range(1000):
            unit.fmu.doStep(k * 1e-3, 1e-3)
        got = unit.fmu.getReal([vr["phi"], vr["theta"], vr["psi"]])
    finally:
        unit.close()
    assert got == [start["phi0"], start["theta0"], start["psi0"]]


def _initial_unknowns(path):
    """(unknown name, causality, declared dependency names or None) of
    ModelStructure/InitialUnknowns, and the knowns of initialization mode (inputs, exact/approx
    parameters) as (name, type)."""
    from lxml import etree
    root = etree.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
    svs = root.findall("ModelVariables/ScalarVariable")
    out = []
    for u in root.findall("ModelStructure/InitialUnknowns/Unknown"):
        deps = u.get("dependencies")
        sv = svs[int(u.get("index")) - 1]
        out.append((sv.get("name"), sv.get("causality"), None if deps is None else [svs[int(i) - 1].get("name") for i in deps.split()]))
    knowns = [(sv.get("name"), sv[0].tag) for sv in svs
              if sv.get("causality") == "input"
              or (sv.get("causality") == "parameter" and sv.get("initial") in ("exact", "approx"))]
    return out, knowns


def test_initial_unknowns_depend_on_exactly_the_declared_knowns(any_fmu):
    """In initialization mode, each InitialUnknown with declared dependencies stays bit-identical
    when any known it does not declare (the torques included, for the outputs) is perturbed, and
    moves with each one it declares at one of two base points (every Integer known at its start,
    then at its max: sleeve_model = 1 makes der_omega_sleeve depend on I1x): the declaration is
    what the FMU computes (OMSimulator builds its initialization graph from it)."""
    name, path = any_fmu
    unknowns, knowns = _initial_unknowns(path)
    declared = [(u, d) for u, _, d in unknowns if d is not None]
    if name == "SphericalRobot":
        assert len(declared) == len(unknowns) == 19  # every one declared
        outputs = [d for _, c, d in unknowns if c == "output"]
        assert len(outputs) == 11
        assert not any(k in d for d in outputs for k in ("tau1", "tau2", "d1", "d2", "d3"))
    if not declared:
        pytest.skip(f"{name} declares no InitialUnknowns dependencies (all knowns, as its outputs are)")

    def initial_values(integers_at_max, perturb=None):
        """Every Real known a little off its start (so no rate or sine is zero by accident), the
        one to perturb a little further; an Integer known to perturb changes by one."""
        unit = cosim.Unit(path, "deps")
        try:
            unit.fmu.setupExperiment(startTime=0.0)
            unit.fmu.enterInitializationMode()
            for k, ty in knowns:
                v = unit.vars[k]
                if ty == "Integer":
                    x = int(v.max) if integers_at_max else int(v.start)
                    if perturb == k:
                        x = x - 1 if x == int(v.max) else x + 1
                    unit.fmu.setInteger([v.valueReference], [x])
                    continue
                x = float(v.start) + (0.15 if perturb == k else 0.05)
                if v.max is not None and x > float(v.max):
                    x -= 0.3
                unit.fmu.setReal([v.valueReference], [x])
            return dict(zip([u for u, _ in declared], unit.fmu.getReal(unit.vr([u for u, _ in declared]))))
        finally:
            unit.fmu.terminate = lambda: None  # still in initialization mode: free only
            unit.close()

    moves = {(u, k): False for u, deps in declared for k in deps}
    for at_max in (False, True):
        base = initial_values(at_max)
        for k, _ in knowns:
            moved = initial_values(at_max, k)
            for u, deps in declared:
                if k in deps:
                    moves[(u, k)] |= moved[u] != base[u]
                else:
                    assert moved[u] == base[u], f"{u} moves with {k}, which it does not declare"
    assert [uk for uk, m in moves.items() if not m] == [], "declared dependencies that never move the unknown"
