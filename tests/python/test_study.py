"""The paper reproduction study (what `cargo xtask study` runs) writes its report, figures and
CSVs, with every law the controller declares, and its verdicts follow from its own numbers."""
import csv
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import pytest

from conftest import ROOT


@pytest.fixture(scope="module")
def study(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    subprocess.run([sys.executable, str(ROOT / "study" / "study.py"), "--fmu-dir", str(fmu_dir), "--out", str(out)],
                   check=True, capture_output=True)
    return out


def declared_laws(fmu_dir):
    md = ET.fromstring(zipfile.ZipFile(fmu_dir / "HsmcController.fmu").read("modelDescription.xml"))
    law = next(v for v in md.iter("ScalarVariable") if v.get("name") == "law").find("Integer")
    return range(int(law.get("min")), int(law.get("max")) + 1)


def test_report_lists_every_law_and_claim(study, fmu_dir):
    report = (study / "report.md").read_text()
    for law in declared_laws(fmu_dir):
        rows = re.findall(rf"^\| ([^|]+) \| {law} \| [^|]+ \| \*\*(holds|fails)\*\* \|$", report, re.M)
        assert len(rows) == 5, (law, rows)  # rise, settling, oscillation, two chattering claims
    assert "Errata" in report


def test_figures_and_csvs(study, fmu_dir):
    for law in declared_laws(fmu_dir):
        figs = [p for p in study.glob(f"law{law}_*.png")]
        assert len(figs) >= 2 and all(p.stat().st_size > 10_000 for p in figs), figs
        csvs = list(study.glob(f"law{law}_*.csv"))
        assert csvs
        for c in csvs:
            header = next(csv.reader(open(c)))
            assert header[0] == "time" and open(c).readline().startswith('"time"')


def test_printed_law_fails_and_law2_reaches_the_target(study):
    """The headline, from the study's own CSV: law 0 misses the target, law 2 meets it."""
    import numpy as np
    target = {"phi": np.pi / 6, "theta": np.pi / 3, "psi": np.pi / 2}  # paper Section 6
    for law, ok in ((0, False), (2, True)):
        data = np.genfromtxt(next(study.glob(f"law{law}_nominal*.csv")), delimiter=",", names=True)
        err = max(abs(data[n][-1] - t) for n, t in target.items())
        assert (err < 0.02) == ok, (law, err)


def test_law2_requirements_check_prints_and_writes_its_table(fmu_dir, tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "study" / "law2_requirements.py"), "--fmu-dir", str(fmu_dir),
                          "--out", str(tmp_path)], check=True, capture_output=True, text=True).stdout
    table = (tmp_path / "law2.md").read_text()
    rows = [l for l in table.splitlines() if l.startswith("| (")]
    assert len(rows) == 4 and all(r in out for r in rows)
    assert all(r.count("|") == 10 for r in rows)  # nothing in a cell breaks the table


def test_readme_findings_table_is_what_the_study_measures(study):
    """The README's first-screen table (the paper's claims against laws 0, 1, 2) says what the
    study's report and CSVs say: the same verdict per claim and law, and the angles at 3 s to the
    printed digits."""
    import numpy as np
    readme = (ROOT / "README.md").read_text()
    table = readme[readme.index("| the paper's claim (Section 6) |"):].split("\n\n")[0].splitlines()[2:]
    report = (study / "report.md").read_text()
    claims = {"rise time < 0.6 s": "rise time", "transition time < 1 s": "transition",
              "no oscillation": "no oscillation", "small chattering of tau1": "small chattering of tau1",
              "no chattering of tau2": "no chattering of tau2"}
    seen = set()
    for row in table:
        cells = [c.strip() for c in row.strip().strip("|").split("|")]
        name, by_law = cells[0], cells[1:]
        assert len(by_law) == 3, row
        if name.startswith("angles at 3 s"):
            for law, cell in enumerate(by_law):
                data = np.genfromtxt(next(study.glob(f"law{law}_nominal.csv")), delimiter=",", names=True)
                want = [f"{data[n][-1]:.3f}" for n in ("phi", "theta", "psi")]
                assert [c.strip() for c in cell.split(",")] == want, (law, cell, want)
            seen.add("angles")
            continue
        for law, cell in enumerate(by_law):
            m = re.search(rf"^\| {re.escape(claims[name])}[^|]* \| {law} \| [^|]+ \| \*\*(holds|fails)\*\* \|$", report, re.M)
            assert m, (name, law)
            assert cell == m.group(1), (name, law, cell, m.group(1))
        seen.add(name)
    assert seen == set(claims) | {"angles"}, seen
