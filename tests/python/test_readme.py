"""The README's fmpy example runs as written (from the repository root, after dist)."""
import math
import os
import re

from conftest import ROOT


def test_readme_python_example_runs(fmu_dir, capsys):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "README has no python example"
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        for code in blocks:
            # The example names target/fmu; honour FMU_DIR when it points elsewhere.
            code = code.replace('"target/fmu/', f'"{fmu_dir}/')
            exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    out = capsys.readouterr().out
    m = re.search(r"t = 8\.000 s: phi = (-?[\d.]+), theta = (-?[\d.]+), psi = (-?[\d.]+) rad", out)
    assert m, out
    # The example's promise: law 2 within the motor limits brings the robot to the paper's target.
    for got, want in zip(map(float, m.groups()), (math.pi / 6, math.pi / 3, math.pi / 2)):
        assert abs(got - want) < 0.05, out


def test_readme_lists_every_variable():
    import xml.etree.ElementTree as ET
    text = (ROOT / "README.md").read_text()
    for model in ("SphericalRobot", "HsmcController"):
        root = ET.parse(ROOT / "modelDescription" / f"{model}.xml").getroot()
        for v in root.iter("ScalarVariable"):
            assert f"| `{v.get('name')}` |" in text, (model, v.get("name"))
