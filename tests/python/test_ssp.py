"""target/fmu/AttitudeLoop.ssp (written by `cargo xtask dist`, xtask/src/ssp.rs) in three SSP masters:
fmpy's simulate_ssp, the Open Simulation Platform's libcosim (libcosimpy) and ecos (ecospy).

What is compared with what, and why (details in ssp_masters.py):

* The shipped SSP binds law 2 (docs/law2.md), which runs the 2 s to the end in all three masters.
  The printed law (law 0), bound in the `ssp_printed` variant, is the hard case the comparisons
  below were built for.
* All three masters exchange Jacobi-style: the plant holds over [t_k, t_k+1] the torque the
  controller computed from y_k-1, one step older than in python/cosim.py's Gauss-Seidel loop, and
  fmpy also starts every connector at 0 without an initial exchange. The printed law (eqs. 50, 57,
  sgn switching, torques up to 1e4-1e8 N.m) is so sensitive that this one-sample delay alone changes
  psi by about 0.5 rad within 50 ms and, in libcosim's and ecos's schedule, drives the plant to a
  refused step (fmi2Discard: more than 1e6 RK4 substeps) at t = 0.167 s. A whole-run tolerance
  against the Gauss-Seidel loop would therefore have to be of the size of the signals and would
  test nothing.
* So each master is compared with the direct two-FMU loop run in that master's own schedule
  (ssp_masters.direct_jacobi: the FMUs from inside the SSP, driven through cosim.Unit). Same binaries,
  same IEEE operations in the same order: the results must agree to round-off (atol 1e-12; they are
  in fact bit-identical), including the step at which the plant refuses to go on.
* Against the Gauss-Seidel loop itself (cosim.closed_loop) the first steps are checked exactly: the
  delay is the only difference, and because eq. (28) has p' = k1 tau1 with k1 constant, the
  difference it makes to p after one delayed step is known in closed form.
"""
import hashlib
import math
import os
import shutil
import zipfile

import numpy as np
import pytest
from lxml import etree

import ssp_masters as M
from conftest import packed
from cosim import CONTROLLER_TO_PLANT, PLANT_TO_CONTROLLER, closed_loop

#: Same binaries and the same floating-point operations in the same order: only round-off could
#: differ (none is seen).
ATOL = 1e-12

#: The paper's desired attitude, Section 6: (phi_d, theta_d, psi_d) = (pi/6, pi/3, pi/2).
PAPER_TARGET = {"phi_ref": math.pi / 6, "theta_ref": math.pi / 3, "psi_ref": math.pi / 2}
#: A second, arbitrary reference (not from the paper) to show the bindings reach the controller.
OTHER_TARGET = {"phi_ref": 0.3, "theta_ref": 0.9, "psi_ref": 1.2}


@pytest.fixture(scope="session")
def ssp(fmu_dir):
    return packed(fmu_dir, "AttitudeLoop.ssp")


def _edited_copy(ssp, out, edit):
    """A copy of the SSP whose SystemStructure.ssd went through edit(root) (lxml, in place)."""
    with zipfile.ZipFile(ssp) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                root = etree.fromstring(data)
                edit(root)
                data = etree.tostring(root, xml_declaration=True, encoding="UTF-8")
            zout.writestr(item, data)
    return str(out)


@pytest.fixture(scope="session")
def ssp_other(ssp, tmp_path_factory):
    """A copy of the SSP whose parameter binding carries OTHER_TARGET instead of the paper's."""
    def edit(root):
        for p in root.iterfind(".//ssv:Parameter", M.NS):
            if p.get("name") in OTHER_TARGET:
                p.find("ssv:Real", M.NS).set("value", repr(OTHER_TARGET[p.get("name")]))
    return _edited_copy(ssp, tmp_path_factory.mktemp("ssp") / "AttitudeLoop_other.ssp", edit)


@pytest.fixture(scope="session")
def ssp_printed(ssp, tmp_path_factory):
    """A copy of the SSP with the controller's law bound to 0: eqs. (50), (57) as printed."""
    def edit(root):
        (law,) = [p for p in root.iterfind(".//ssv:Parameter", M.NS) if p.get("name") == "law"]
        law.find("ssv:Integer", M.NS).set("value", "0")
    return _edited_copy(ssp, tmp_path_factory.mktemp("ssp") / "AttitudeLoop_printed.ssp", edit)


def _sha(data):
    return hashlib.sha256(data).hexdigest()


def test_archive_holds_both_fmus_as_built(ssp, plant_fmu, controller_fmu):
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        assert {"SystemStructure.ssd", "resources/SphericalRobot.fmu", "resources/HsmcController.fmu"} <= names
        for inner, outer in (("resources/SphericalRobot.fmu", plant_fmu), ("resources/HsmcController.fmu", controller_fmu)):
            assert _sha(z.read(inner)) == _sha(open(outer, "rb").read()), f"{inner} is not the FMU dist built"


def test_ssd_is_valid_and_wired_by_name(ssp, plant_fmu, controller_fmu):
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(ssp)  # validates against the SSP 1.0 schema fmpy ships
    assert ssd.version == "1.0"
    info = M.SspInfo(ssp)
    wanted = {("plant", n, "controller", n) for n in PLANT_TO_CONTROLLER}
    wanted |= {("controller", n, "plant", n) for n in CONTROLLER_TO_PLANT}
    assert set(info.connections) == wanted and len(info.connections) == len(wanted)
    # Every connector exists in its FMU with the causality its kind claims.
    mds = {"plant": read_model_description(plant_fmu), "controller": read_model_description(controller_fmu)}
    for comp in ssd.system.elements:
        causality = {v.name: v.causality for v in mds[comp.name].modelVariables}
        for c in comp.connectors:
            assert causality.get(c.name) == c.kind, (comp.name, c.name)
    # The reference attitude as an inline parameter binding of the controller, nothing on the plant.
    assert info.parameter_sets["plant"] == []
    (name, values), = info.parameter_sets["controller"]
    assert name and values == {**PAPER_TARGET, "law": 2}
    # Default experiment 0..2 s; step 1 ms from the OSP annotation.
    assert (info.start_time, info.stop_time, info.step_size) == (0.0, 2.0, 1e-3)


def _run_master(master, path, info):
    """Runs `master`; returns (result or None, failed?). fmpy raises on a refused step and then
    returns nothing; libcosim stops and says so; ecos carries on past it with the state frozen."""
    try:
        r = M.MASTERS[master](path, info)
    except Exception as e:  # fmpy: FMICallException from fmi2DoStep
        assert master == "fmpy", f"{master} raised {e!r}"
        return None, True
    if master == "libcosim":
        return r, not r["ok"]
    return r, None


@pytest.mark.parametrize("variant", ["shipped", "other", "printed"])
@pytest.mark.parametrize("master", ["fmpy", "libcosim", "ecos"])
def test_master_matches_direct_loop_in_its_schedule(master, variant, ssp, ssp_other, ssp_printed):
    path = {"shipped": ssp, "other": ssp_other, "printed": ssp_printed}[variant]
    info = M.SspInfo(path)
    ref = M.direct_jacobi(path, info, master)
    got, failed = _run_master(master, path, info)
    k_fail = ref["failed_at"]
    if master == "fmpy" and failed:
        assert k_fail is not None, "fmpy refused a step the direct loop took"
        # fmpy keeps no partial result: rerun it up to the last step the direct loop took.
        got = M.run_fmpy(path, info, stop_time=(k_fail - 0.5) * info.step_size)
    if master == "libcosim":
        assert failed == (k_fail is not None), got.get("error")
    if master == "fmpy" and not failed:
        assert k_fail is None, f"the direct loop was refused the step from t = {k_fail * info.step_size} s, fmpy was not"

    k, ia, ib = M.aligned(got, ref, info.step_size)
    last = k_fail if k_fail is not None else info.n_steps
    assert k[-1] == last and len(k) >= last, f"{master} reports steps {k[0]}..{k[-1]}, expected up to {last}"
    for name in M.RECORD:
        np.testing.assert_allclose(got[name][ia], ref[name][ib], rtol=0, atol=ATOL, err_msg=f"{master} {variant} {name}")

    if master == "ecos" and k_fail is not None:
        # ecos does not stop on fmi2Discard: the plant refuses every later step and its state stays.
        after = np.rint(got["time"] / info.step_size).astype(int) > k_fail
        assert after.any()
        for name in M.RECORD:
            assert np.all(got[name][after] == ref[name][-1]), name


@pytest.mark.parametrize("master", ["libcosim", "ecos"])
def test_bindings_reach_the_controller(master, ssp_other):
    info = M.SspInfo(ssp_other)
    if master == "ecos":
        M.load_tbb()
        from ecospy import EcosSimulation

        sim = EcosSimulation(ssp_path=os.path.abspath(ssp_other), step_size=info.step_size)
        try:
            assert sim.init(parameter_set=info.bound("controller")[0])
            got = {n: sim.get_real(f"controller::{n}") for n in OTHER_TARGET}
            sim.terminate()
        finally:
            sim.free()
    else:
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimObserver import CosimObserver

        log_output_level(CosimLogLevel.ERROR)
        ex = CosimExecution.from_ssp_file(os.path.abspath(ssp_other))
        idx = {M._s(s.name): s.index for s in ex.slave_infos()}
        vr = {M._s(v.name): v.reference for v in ex.slave_variables(idx["controller"])}
        obs = CosimObserver.create_last_value()
        ex.add_observer(obs)
        assert ex.step(1)
        got = dict(zip(OTHER_TARGET, obs.last_real_values(idx["controller"], [vr[n] for n in OTHER_TARGET])))
        del ex
    assert got == pytest.approx(OTHER_TARGET, abs=0)


def _k1(plant_fmu):
    from fmpy import read_model_description

    start = {v.name: v.start for v in read_model_description(plant_fmu).modelVariables}
    return 1.0 / float(start["I1x"])  # eq. (26): k1 = 1/I1x


@pytest.mark.parametrize("master", ["fmpy", "libcosim", "ecos"])
def test_first_steps_differ_from_gauss_seidel_by_the_delay_only(master, ssp_printed, plant_fmu, controller_fmu):
    """cosim.closed_loop (Gauss-Seidel) applies law(y_k) over [t_k, t_k+1]. libcosim and ecos apply
    law(y_0) over the first two steps, fmpy applies 0 over the first. With p' = k1 tau1 (eq. 28)
    the effect on p is exact: dp = k1 h (tau1_master - tau1_GS)."""
    info = M.SspInfo(ssp_printed)
    h = info.step_size
    gs = closed_loop(plant_fmu, controller_fmu, stop_time=5 * h, step=h,
                     controller_start=info.bound("controller")[1])
    jac = M.direct_jacobi(ssp_printed, info, master)  # equals the master bit for bit (test above)
    k1 = _k1(plant_fmu)
    if master == "fmpy":
        # t1: fmpy's plant held tau1 = 0, the Gauss-Seidel plant held tau1 = law(y0).
        i = int(np.flatnonzero(np.isclose(jac["time"], h))[0])
        dp = jac["p"][i] - gs.p[1]
        assert dp == pytest.approx(-k1 * h * gs.tau1[0], rel=1e-9)
        assert abs(dp) > 0.1  # the delay matters: law(y0) gives |tau1| ~ 1e2 N.m at the paper's start
    else:
        for name in M.RECORD:  # t1: identical (both held law(y0))
            assert jac[name][1] == pytest.approx(getattr(gs, name)[1], abs=ATOL), name
        # t2: the master still held law(y0), Gauss-Seidel law(y1).
        dp = jac["p"][2] - gs.p[2]
        assert dp == pytest.approx(k1 * h * (gs.tau1[0] - gs.tau1[1]), rel=1e-9)
        assert abs(dp) > 1e-4


@pytest.mark.parametrize("master", ["fmpy", "libcosim", "ecos"])
def test_shipped_ssp_runs_to_the_end_in_every_master(master, ssp):
    """As it is, the SSP runs its 2 s in each master without a refused step, and law 2 brings all
    three angles to the paper's target despite the Jacobi schedule's extra step of delay."""
    info = M.SspInfo(ssp)
    got, failed = _run_master(master, ssp, info)
    assert not failed
    k, _, _ = M.aligned(got, got, info.step_size)
    assert k[-1] >= info.n_steps  # fmpy takes one step more (its time accumulates in floating point)
    for name, target in (("phi", math.pi / 6), ("theta", math.pi / 3), ("psi", math.pi / 2)):  # paper Section 6
        assert abs(got[name][-1] - target) < 0.01, (master, name, got[name][-1])
