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
        assert abs(got - want) < 0.01, out


def test_readme_lists_every_variable():
    """The README's variable tables say what the XML says (name, causality, variability, unit, start)."""
    import xml.etree.ElementTree as ET
    text = (ROOT / "README.md").read_text()
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 6 and cells[0].startswith("`"):
            rows.setdefault(cells[0].strip("`"), []).append(cells[1:5])
    for model in ("SphericalRobot", "HsmcController"):
        root = ET.parse(ROOT / "modelDescription" / f"{model}.xml").getroot()
        for v in root.iter("ScalarVariable"):
            e = list(v)[0]
            want = [v.get("causality", "local"), v.get("variability", "continuous"), e.get("unit", ""), e.get("start", "")]
            assert want in rows.get(v.get("name"), []), (model, v.get("name"), want, rows.get(v.get("name")))
