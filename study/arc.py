#!/usr/bin/env python3
"""The paper's second experiment (Liu 2020, Section 6, Figs. 8-11): the quarter arc under a
current, as the system of FMUs target/fmu/ArcExperiment.ssp (ArcGuidance, HsmcController law 3,
SphericalRobot, PlanarMotion; docs/arc.md), run in fmpy's SSP master. Writes <out>/arc.md,
<out>/arc.csv (time, x, y, heading, x_ref, y_ref, heading_ref; SI units, heading in rad) and the
figures arc_heading.png, arc_y.png, arc_x.png, arc_trajectory.png in the style of Figs. 8-11.

    arc.py --fmu-dir target/fmu --out target/study
"""
import argparse
import math
import pathlib
import zipfile

import numpy as np
from lxml import etree

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}

#: The paper's claims on Figs. 8-11 (Section 6).
CLAIM_HEADING = 0.2  # rad, "the absolute value of heading angle error is less than 0.2 rad"
CLAIM_X = 0.10  # m, "the absolute value of horizontal position error is less than 0.10 m"
CLAIM_Y = 0.08  # m, "the absolute value of vertical position error is less than 0.08 m"
RADIUS = 0.5  # m, "an arc with a radius of 0.5 m"
#: What "an arc with an approximate radius of 0.5 m" is taken to mean here (the paper gives no
#: tolerance): the distance from the arc's centre stays within 10 % of 0.5 m. The project's reading.
RADIUS_TOL = 0.05  # m

#: The CSV's columns: (column, SSP component, variable).
COLUMNS = [
    ("x", "motion", "x"),
    ("y", "motion", "y"),
    ("heading", "plant", "psi"),
    ("x_ref", "guidance", "x_ref"),
    ("y_ref", "guidance", "y_ref"),
    ("heading_ref", "guidance", "heading_ref"),
]
#: Also read, for the report: the controller's own reference (the LOS heading) and the current.
EXTRA = [("psi_ref", "guidance", "psi_ref"), ("tau_w", "motion", "tau_w"), ("theta", "plant", "theta"), ("phi", "plant", "phi"),
         ("tau1", "controller", "tau1"), ("tau2", "controller", "tau2")]


def ssd_info(ssp):
    """(start, stop, step, {component: {parameter: value}}) from the SSD."""
    with zipfile.ZipFile(ssp) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    bound = {}
    for c in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
        values = {}
        for p in c.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS):
            real, integer = p.find("ssv:Real", NS), p.find("ssv:Integer", NS)
            values[p.get("name")] = float(real.get("value")) if real is not None else int(integer.get("value"))
        bound[c.get("name")] = values
    de = root.find("ssd:DefaultExperiment", NS)
    fsa = de.find("ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    return float(de.get("startTime", "0")), float(de.get("stopTime")), float(fsa.get("baseStepSize")), bound


def run_fmpy(ssp):
    """The SSP in fmpy's master with the SSD's bindings; a dict of arrays by column name, at the
    communication points after each step (fmpy records under t_k the values at t_k + h)."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet

    start, stop, step, bound = ssd_info(ssp)
    ps = ParameterSet(name="ssd")
    for comp, values in bound.items():
        for name, value in values.items():
            ps.parameters.append(Parameter(name=f"{comp}.{name}", type="Integer" if isinstance(value, int) else "Real", value=value))
    res = simulate_ssp(ssp, start_time=start, stop_time=stop, step_size=step, parameter_set=ps)
    out = {"time": np.asarray(res["time"], dtype=float) + step}
    for col, comp, var in COLUMNS + EXTRA:
        out[col] = np.asarray(res[f"{comp}.{var}"], dtype=float)
    return out


def metrics(r):
    """The measured maxima the paper's claims are about (docs/arc.md, section 6)."""
    rho = np.hypot(r["x"], r["y"])
    return {
        "heading": float(np.max(np.abs(r["heading"] - r["heading_ref"]))),
        "heading_los": float(np.max(np.abs(r["heading"] - r["psi_ref"]))),
        "x": float(np.max(np.abs(r["x"] - r["x_ref"]))),
        "y": float(np.max(np.abs(r["y"] - r["y_ref"]))),
        "radius_min": float(rho.min()),
        "radius_max": float(rho.max()),
        "radius_mean": float(rho.mean()),
        "tilt": float(np.max(np.hypot(r["phi"], r["theta"]))),
        "end_heading": float(r["heading"][-1]),
        "tau1": float(np.max(np.abs(r["tau1"]))),
        "tau2": float(np.max(np.abs(r["tau2"]))),
        "t_end": float(r["time"][-1]),
    }


def write_csv(r, path):
    cols = ["time"] + [c for c, _, _ in COLUMNS]
    data = np.column_stack([r[c] for c in cols])
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")


def figures(r, out):
    t = r["time"]
    names = []
    for fname, title, ylab, a, b in [
        ("arc_heading.png", "Fig. 8 (reproduced): heading", "heading [rad]", "heading", "heading_ref"),
        ("arc_y.png", "Fig. 9 (reproduced): y", "y [m]", "y", "y_ref"),
        ("arc_x.png", "Fig. 10 (reproduced): x", "x [m]", "x", "x_ref"),
    ]:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ax.plot(t, r[b], "r--", label="reference")
        ax.plot(t, r[a], "b-", label="robot")
        ax.set_xlabel("t [s]")
        ax.set_ylabel(ylab)
        ax.set_title(title)
        ax.grid(True)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / fname, dpi=110)
        plt.close(fig)
        names.append(fname)
    fig, ax = plt.subplots(figsize=(5, 5))
    th = np.linspace(0, math.pi / 2, 200)
    ax.plot(RADIUS * np.sin(th), RADIUS * np.cos(th), "r--", label="reference arc, R = 0.5 m")
    ax.plot(r["x"], r["y"], "b-", label="robot")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Fig. 11 (reproduced): trajectory")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "arc_trajectory.png", dpi=110)
    plt.close(fig)
    names.append("arc_trajectory.png")
    return names


def verdict(measured, bound):
    return "holds" if measured < bound else "does not hold"


def report(m, figs, path):
    radius_ok = abs(m["radius_min"] - RADIUS) <= RADIUS_TOL and abs(m["radius_max"] - RADIUS) <= RADIUS_TOL
    lines = [
        "# The arc experiment (paper Section 6, Figs. 8-11), reproduced with the project's models",
        "",
        "The paper gives no model for the motion along the arc, no speed, no duration and not what the",
        "current acts on. Everything below rests on the project's choices, stated in docs/arc.md: a",
        "constant-speed (0.1 m/s) kinematic motion along the body x axis in the plane normal to the yaw",
        "axis (heading = psi of the plant), the current tau_w = 0.6 + 0.8 sin(0.8 t + pi/4) N.m as a torque",
        "about that axis (d3 = k2 tau_w), line-of-sight guidance (lookahead 0.25 m) with the arc's turn rate",
        "fed forward, and HsmcController's law 3 (law 2 plus that feed-forward, src/tracking.rs) under the",
        "estimated limits |tau1| <= 5, |tau2| <= 10 N.m. The system is target/fmu/ArcExperiment.ssp in",
        f"fmpy's SSP master, 1 ms steps, 0 to {m['t_end']:.3f} s (the arc's length at 0.1 m/s).",
        "",
        "| paper's claim (Figs. 8-11) | bound | measured maximum | verdict |",
        "|---|---|---|---|",
        f"| abs(heading error) (vs the tangent at the reference point) | < {CLAIM_HEADING} rad | {m['heading']:.4f} rad | {verdict(m['heading'], CLAIM_HEADING)} |",
        f"| abs(horizontal position error) abs(x - x_ref) | < {CLAIM_X} m | {m['x']:.4f} m | {verdict(m['x'], CLAIM_X)} |",
        f"| abs(vertical position error) abs(y - y_ref) | < {CLAIM_Y} m | {m['y']:.4f} m | {verdict(m['y'], CLAIM_Y)} |",
        f"| an arc of approximate radius 0.5 m (read: distance from the centre within {RADIUS_TOL} m) | 0.5 m | "
        f"{m['radius_min']:.4f} .. {m['radius_max']:.4f} m (mean {m['radius_mean']:.4f}) | {'holds' if radius_ok else 'does not hold'} |",
        "",
        f"Also measured: the heading against the controller's own (line-of-sight) reference: at most {m['heading_los']:.4f} rad;",
        f"roll and pitch stay within {m['tilt']:.2e} rad of level; the heading at the end is {m['end_heading']:.4f} rad (pi/2 = {math.pi / 2:.4f});",
        f"the torques peak at abs(tau1) = {m['tau1']:.3g} N.m and abs(tau2) = {m['tau2']:.3g} N.m (limits 5 and 10 N.m).",
        "",
        "The verdicts hold for this model only: with a sphere's real translational dynamics (added mass,",
        "quadratic drag, no side force) a 0.5 m arc needs the thrust pointed far inside the tangent",
        "(docs/arc.md, section 2), and the heading error against the tangent could not stay under 0.2 rad.",
        "",
        "Figures (the style of Figs. 8-11): " + ", ".join(f"[{f}]({f})" for f in figs) + ".",
        "Data: [arc.csv](arc.csv) (time, x, y, heading, x_ref, y_ref, heading_ref; m, rad).",
        "",
    ]
    path.write_text("\n".join(lines))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fmu-dir", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    r = run_fmpy(str(pathlib.Path(a.fmu_dir) / "ArcExperiment.ssp"))
    m = metrics(r)
    write_csv(r, out / "arc.csv")
    figs = figures(r, out)
    report(m, figs, out / "arc.md")
    print(f"arc: heading {m['heading']:.4f} rad, x {m['x']:.4f} m, y {m['y']:.4f} m, radius {m['radius_min']:.4f}..{m['radius_max']:.4f} m")


if __name__ == "__main__":
    main()
