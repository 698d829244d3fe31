"""The README's fmpy example runs as written (from the repository root, after dist)."""
import math
import os
import pathlib
import re
import subprocess
import sys

from conftest import ROOT

TARGET = (math.pi / 6, math.pi / 3, math.pi / 2)  # paper Section 6


def _python_blocks():
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)
    assert len(blocks) == 4, "README's python examples: the fmpy loop, the SSP in fmpy, the SSP in ecos, the interfaces"
    return blocks


def _run_as_a_user_would(code, fmu_dir):
    """Runs a README block literally, in a fresh interpreter of this venv, from the repository root,
    with no loader path or Python path of the test run's own (as a user pasting it would)."""
    # The examples name target/fmu; honour FMU_DIR when it points elsewhere.
    code = code.replace('"target/fmu/', f'"{fmu_dir}/')
    env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "LD_PRELOAD", "PYTHONPATH")}
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout


def _angles_printed(out, label, tolerance):
    """The three angles an example prints after `label`, each within `tolerance` of the target."""
    m = re.search(rf"{label}(-?[\d.]+), (?:theta = )?(-?[\d.]+), (?:psi = )?(-?[\d.]+) rad", out)
    assert m, out
    for got, want in zip(map(float, m.groups()), TARGET):
        assert abs(got - want) < tolerance, out


def test_readme_fmpy_loop_reaches_the_target(fmu_dir):
    # The example's promise: law 2 within the motor limits brings the robot to the paper's target.
    _angles_printed(_run_as_a_user_would(_python_blocks()[0], fmu_dir), r"t = 8\.000 s: phi = ", 0.01)


def test_readme_ssp_in_fmpy_runs(fmu_dir):
    out = _run_as_a_user_would(_python_blocks()[1], fmu_dir)
    assert re.search(r"^\d+ steps, roll at the end -?[\d.]+ rad$", out.strip()), out


def test_readme_ssp_in_ecos_reaches_the_target(fmu_dir):
    _angles_printed(_run_as_a_user_would(_python_blocks()[2], fmu_dir), "ecos at 2 s: phi, theta, psi = ", 0.02)


def test_readme_interfaces_example_agrees(fmu_dir):
    """The plant as Model Exchange (CVode), as Co-Simulation and as FMI 3.0 Co-Simulation: the
    same theta at 1 s (to CVode's tolerance; FMI 3.0 CS to the printed digits of FMI 2.0 CS)."""
    out = _run_as_a_user_would(_python_blocks()[3], fmu_dir)
    m = re.search(r"theta at 1 s: ME (-?[\d.]+), CS (-?[\d.]+) rad\nFMI 3.0 CS: theta at 1 s (-?[\d.]+) rad", out)
    assert m, out
    me, cs, cs3 = map(float, m.groups())
    assert abs(me - cs) < 1e-6 and cs3 == cs, out


def test_readme_lists_every_variable():
    """The README's variable tables say what the XML says (name, causality, variability, unit, start)."""
    import xml.etree.ElementTree as ET
    text = (ROOT / "README.md").read_text()
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 6 and cells[0].startswith("`"):
            rows.setdefault(cells[0].strip("`"), []).append(cells[1:5])
    for model in ("SphericalRobot", "HsmcController", "PlanarMotion", "ArcGuidance"):
        root = ET.parse(ROOT / "modelDescription" / f"{model}.xml").getroot()
        for v in root.iter("ScalarVariable"):
            e = list(v)[0]
            want = [v.get("causality", "local"), v.get("variability", "continuous"), e.get("unit", ""), e.get("start", "")]
            assert want in rows.get(v.get("name"), []), (model, v.get("name"), want, rows.get(v.get("name")))


def test_ecos_without_the_parameter_set_runs_law_0_as_the_readme_warns(fmu_dir):
    """The README's warning: ecos applies the SSP's parameter set only when init names it."""
    code = _python_blocks()[2].replace('sim.init(parameter_set="paper_target")', "sim.init()")
    assert code != _python_blocks()[2]
    out = _run_as_a_user_would(code, fmu_dir)
    phi = float(re.search(r"phi, theta, psi = (-?[\d.]+),", out).group(1))
    assert abs(phi) > 100, out  # the printed law, unbound: roll winds up (-1464 rad in the README)


def test_cargo_env_gives_bindgen_what_it_needs():
    """README, "Setting up": after `cargo xtask test`, `. target/cargo-env.sh` lets `cargo test
    --features importer` build the importer's bindings: libclang from the venv's wheel, the
    compiler's builtin headers."""
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    script = target / "cargo-env.sh"
    assert script.is_file(), "cargo xtask test writes it"
    out = subprocess.run(["bash", "-c", f'. "{script}" && printf "%s\\n%s\\n" "$LIBCLANG_PATH" "$BINDGEN_EXTRA_CLANG_ARGS"'],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    libclang, args = out
    assert (pathlib.Path(libclang) / "libclang.so").is_file(), libclang
    assert args.startswith("-isystem") and (pathlib.Path(args[len("-isystem"):]) / "stddef.h").is_file(), args
