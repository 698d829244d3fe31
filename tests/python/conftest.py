"""Shared fixtures for the fmpy round trips. `cargo xtask test` sets FMU_DIR (the packed FMUs)
and REFERENCE_DIR (the Rust closed-loop runs); both default to the folders under target/."""
import os
import pathlib

import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))


def _dir(var, default):
    d = pathlib.Path(os.environ.get(var, ROOT / "target" / default))
    if not d.is_dir():
        pytest.exit(f"{d} does not exist: run `cargo xtask test` (or `cargo xtask dist`) first", 2)
    return d


def packed(fmu_dir, name):
    """The path of an archive `cargo xtask dist` writes into fmu_dir (an FMU or an SSP); fails the
    test, saying so, if it is missing."""
    p = fmu_dir / name
    if not p.is_file():
        pytest.fail(f"{p} is missing: `cargo xtask dist` writes it")
    return str(p)


@pytest.fixture(scope="session")
def fmu_dir():
    return _dir("FMU_DIR", "fmu")


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir):
    return str(fmu_dir / "SphericalRobot.fmu")


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir):
    return str(fmu_dir / "HsmcController.fmu")


@pytest.fixture(scope="session")
def reference_dir():
    return _dir("REFERENCE_DIR", "reference")


@pytest.fixture(scope="session")
def batch_master():
    """The native batch master's binary: BATCH_MASTER (cargo xtask test builds it and sets it),
    by default where cargo xtask builds it on x86_64 Linux."""
    import batch
    path = os.environ.get("BATCH_MASTER", str(ROOT / batch.BUILT))
    if not os.access(path, os.X_OK):
        pytest.fail(f"BATCH_MASTER={path!r} is not an executable: `cargo xtask test` builds batch-master and sets it")
    return path
