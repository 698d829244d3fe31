"""The FMI 3.0 archives (target/fmu/fmi3/, written by `cargo xtask dist` from the same library and
the same XML source as the FMI 2.0 ones): fmpy validates them, the plant runs as Co-Simulation and
as Model Exchange, and fmpy's FMI 3.0 API wires both into the Gauss-Seidel loop of python/cosim.py,
which ends where the FMI 2.0 loop ends."""
import ctypes
import platform
import sys
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu, supported_platforms
from fmpy.validation import validate_fmu

import cosim
import independent as ind


@pytest.fixture(scope="session")
def fmi3_dir(fmu_dir):
    d = fmu_dir / "fmi3"
    if not d.is_dir():
        pytest.fail(f"{d} is missing: `cargo xtask dist` writes it")
    return d


@pytest.fixture(params=["SphericalRobot", "HsmcController"])
def fmi3_fmu(request, fmi3_dir):
    return request.param, str(fmi3_dir / f"{request.param}.fmu")


# What `cargo xtask dist` packs into the FMI 3.0 archives on x86_64 Linux: a library per platform
# tuple, the same libraries as the FMI 2.0 archives' and the aarch64 Linux one.
BUILT_TUPLES = {"x86_64-linux", "x86_64-windows", "aarch64-linux", "x86_64-darwin", "aarch64-darwin"}


def test_fmi3_validates(fmi3_fmu):
    _, path = fmi3_fmu
    assert validate_fmu(path) == []
    if sys.platform == "linux" and platform.machine() == "x86_64":
        folders = {n.split("/")[1] for n in zipfile.ZipFile(path).namelist() if n.startswith("binaries/")}
        assert folders == BUILT_TUPLES
        # fmpy names platforms by OS and bitness (darwin64 for both macOS tuples) and has no name
        # for aarch64 Linux, though its FMI 3.0 loader picks binaries/aarch64-linux there.
        assert set(supported_platforms(path)) == {"linux64", "win64", "darwin64"}


def test_fmi3_archive_layout_and_names(fmi3_fmu, fmu_dir):
    """x86_64-linux binaries; Float64 and Int32 where FMI 2.0 has Real and Integer, with the same
    value references; one library exports both versions' functions."""
    name, path = fmi3_fmu
    assert f"binaries/x86_64-linux/{name}.so" in zipfile.ZipFile(path).namelist()
    md3, md2 = read_model_description(path), read_model_description(str(fmu_dir / f"{name}.fmu"))
    assert md3.fmiVersion == "3.0" and md2.fmiVersion == "2.0"
    assert md3.guid == md2.guid  # instantiationToken = guid
    v2 = {v.name: v for v in md2.modelVariables}
    for v in md3.modelVariables:
        assert v.valueReference == v2[v.name].valueReference
        assert v.type == {"Real": "Float64", "Integer": "Int32"}[v2[v.name].type]
    assert len(md3.modelVariables) == len(md2.modelVariables)
    assert (md3.modelExchange is not None) == (name == "SphericalRobot")
    lib = ctypes.CDLL(f"{extract(path)}/binaries/x86_64-linux/{name}.so")
    assert all(hasattr(lib, f) for f in ("fmi2DoStep", "fmi3DoStep", "fmi3InstantiateCoSimulation", "fmi3GetFloat64"))


def test_fmi3_plant_cs_and_me_match_fmi2(fmi3_dir, plant_fmu):
    """The FMI 3.0 plant gives the FMI 2.0 plant's numbers: bit for bit as Co-Simulation (same
    code), to the solver's tolerance as Model Exchange."""
    kw = dict(stop_time=1.0, start_values={"tau1": 0.1, "tau2": 0.2})
    p3 = str(fmi3_dir / "SphericalRobot.fmu")
    cs3 = simulate_fmu(p3, fmi_type="CoSimulation", output_interval=1e-3, **kw)
    cs2 = simulate_fmu(plant_fmu, fmi_type="CoSimulation", output_interval=1e-3, **kw)
    for n in ["phi", "theta", "psi", "alpha"]:
        assert np.array_equal(cs3[n], cs2[n]), n
    me3 = simulate_fmu(p3, fmi_type="ModelExchange", relative_tolerance=1e-10, **kw)
    assert abs(me3["theta"][-1] - cs2["theta"][-1]) < 1e-6


def test_fmi3_loop_ends_where_the_fmi2_loop_ends(fmi3_dir, plant_fmu, controller_fmu):
    """Law 2, the paper's scenario (Section 6), 1 ms Gauss-Seidel through fmpy's FMI 3.0 API
    against the same loop through its FMI 2.0 API: within 1e-9 rad at the end (the same library
    and arithmetic: identical is expected)."""
    start = {"law": 2}
    r2 = cosim.closed_loop(plant_fmu, controller_fmu, stop_time=3.0, controller_start=start)
    r3 = cosim.closed_loop(str(fmi3_dir / "SphericalRobot.fmu"), str(fmi3_dir / "HsmcController.fmu"),
                           stop_time=3.0, controller_start=start)
    assert len(r2) == len(r3) == 3001
    for n in ["phi", "theta", "psi", "alpha", "tau1", "tau2"]:
        assert abs(r3[n][-1] - r2[n][-1]) < 1e-9, n
        assert np.max(np.abs(r3[n] - r2[n])) < 1e-9, n
    for n, target in zip(["phi", "theta", "psi"], ind.TARGET):
        assert abs(r3[n][-1] - target) < 0.02, n
