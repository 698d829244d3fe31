//! target/fmu/ArcExperiment.ssp: the arc experiment of Section 6 (Figs. 8-11) as a system of four
//! FMUs (docs/arc.md): ArcGuidance -> HsmcController (law 3) -> SphericalRobot, with PlanarMotion
//! turning the plant's heading into the position and the current into the plant's d3. Written
//! with the same XML writer, connector and unit code as AttitudeLoop.ssp (ssp.rs), which
//! documents what each master reads.

use crate::fmu::write_zip;
use crate::root;
use crate::ssp::{connectors, default_experiment, find, master_annotation, open_ssd, s, units, variables, Var, Xml};
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};

pub const SSP_NAME: &str = "ArcExperiment.ssp";
/// Every component's inline parameter set has this name (ecos applies sets by name).
pub const PARAMETER_SET: &str = "arc";

/// (component, modelIdentifier)
const COMPONENTS: [(&str, &str); 4] = [("guidance", "ArcGuidance"), ("controller", "HsmcController"), ("plant", "SphericalRobot"), ("motion", "PlanarMotion")];

/// (from component, from output, to component, to input); same names at both ends except none.
const CONNECTIONS: &[(&str, &str, &str, &str)] = &[
    ("plant", "phi", "controller", "phi"),
    ("plant", "theta", "controller", "theta"),
    ("plant", "psi", "controller", "psi"),
    ("plant", "p", "controller", "p"),
    ("plant", "q", "controller", "q"),
    ("plant", "r", "controller", "r"),
    ("plant", "alpha", "controller", "alpha"),
    ("controller", "tau1", "plant", "tau1"),
    ("controller", "tau2", "plant", "tau2"),
    ("plant", "psi", "motion", "psi"),
    ("motion", "d3", "plant", "d3"),
    ("motion", "x", "guidance", "x"),
    ("motion", "y", "guidance", "y"),
    ("guidance", "phi_ref", "controller", "phi_ref"),
    ("guidance", "theta_ref", "controller", "theta_ref"),
    ("guidance", "psi_ref", "controller", "psi_ref"),
    ("guidance", "psi_ref_rate", "controller", "psi_ref_rate"),
    ("guidance", "psi_ref_acc", "controller", "psi_ref_acc"),
];

/// Outputs declared as connectors without a connection, so that masters can record them.
const RECORDED: &[(&str, &str)] = &[("guidance", "x_ref"), ("guidance", "y_ref"), ("guidance", "heading_ref"), ("motion", "tau_w")];

enum Value {
    Real(f64, &'static str),
    Integer(i32),
}

/// The bindings (docs/arc.md, section 5): the plant starts level at rest at heading 0 with the
/// sleeve at alpha = pi/2, so that u, where tau2 pushes, lies on the body z axis, the heading
/// axis; the controller runs law 3 under |tau1| <= 5, |tau2| <= 10 N.m. Guidance and motion keep their XML defaults.
fn bindings(component: &str) -> Vec<(&'static str, Value)> {
    match component {
        "plant" => vec![
            ("phi0", Value::Real(0.0, "rad")),
            ("theta0", Value::Real(0.0, "rad")),
            ("psi0", Value::Real(0.0, "rad")),
            ("alpha0", Value::Real(FRAC_PI_2, "rad")),
        ],
        // the estimated motor limits (findings.md, estimates): the XML's defaults are unlimited
        "controller" => vec![("law", Value::Integer(3)), ("tau1_max", Value::Real(5.0, "N.m")), ("tau2_max", Value::Real(10.0, "N.m"))],
        _ => vec![],
    }
}

/// The run: the arc's length at the guidance's default speed, (pi/2) 0.5 m / 0.1 m/s.
pub const STOP_TIME: f64 = PI / 2.0 * 0.5 / 0.1;

/// SystemStructure.ssd from the four model descriptions, in COMPONENTS' order.
pub fn ssd(mds: &[String; 4]) -> Result<String, String> {
    let vars: Vec<Vec<(String, Var)>> = mds.iter().map(|m| variables(m)).collect::<Result<_, _>>()?;
    let index = |comp: &str| COMPONENTS.iter().position(|(c, _)| *c == comp).ok_or_else(|| format!("no component {comp}"));
    // every component's connectors, each once
    let mut lists: Vec<Vec<(&str, &str)>> = vec![Vec::new(); 4];
    let mut add = |comp: &str, name: &'static str, kind: &'static str| -> Result<(), String> {
        let l = &mut lists[index(comp)?];
        if !l.contains(&(name, kind)) {
            l.push((name, kind));
        }
        Ok(())
    };
    for (a, out, b, inp) in CONNECTIONS {
        add(a, out, "output")?;
        add(b, inp, "input")?;
    }
    for (c, out) in RECORDED {
        add(c, out, "output")?;
    }
    let mut used: Vec<String> = Vec::new();
    for (i, list) in lists.iter().enumerate() {
        for (n, kind) in list {
            let v = find(&vars[i], COMPONENTS[i].1, n, kind)?;
            if let Some(u) = &v.unit {
                if !used.contains(u) {
                    used.push(u.clone());
                }
            }
        }
        for (n, value) in bindings(COMPONENTS[i].0) {
            find(&vars[i], COMPONENTS[i].1, n, "parameter")?;
            if let Value::Real(_, u) = value {
                if !used.iter().any(|x| x == u) {
                    used.push(u.to_string());
                }
            }
        }
    }

    let mut x = Xml::new();
    open_ssd(
        &mut x,
        "ArcExperiment",
        "Liu (2020) Section 6, Figs. 8-11: the quarter arc under a current, with the project's guidance and motion models (docs/arc.md)",
        "xtask/src/ssp_arc.rs",
    );
    x.start("ssd:System", &[("name", s("ArcExperiment")), ("description", s("guidance -> controller <-> plant <-> motion, 1 ms fixed step"))]);
    x.start("ssd:Elements", &[]);
    for (i, (comp, model)) in COMPONENTS.iter().enumerate() {
        x.start("ssd:Component", &[("name", s(comp)), ("type", s("application/x-fmu-sharedlibrary")), ("source", format!("resources/{model}.fmu"))]);
        connectors(&mut x, model, &vars[i], &lists[i])?;
        let b = bindings(comp);
        if !b.is_empty() {
            x.start("ssd:ParameterBindings", &[]);
            x.start("ssd:ParameterBinding", &[]);
            x.start("ssd:ParameterValues", &[]);
            x.start("ssv:ParameterSet", &[("version", s("1.0")), ("name", s(PARAMETER_SET))]);
            x.start("ssv:Parameters", &[]);
            for (name, value) in b {
                x.start("ssv:Parameter", &[("name", s(name))]);
                match value {
                    Value::Real(v, u) => x.empty("ssv:Real", &[("value", format!("{v}")), ("unit", s(u))]),
                    Value::Integer(v) => x.empty("ssv:Integer", &[("value", format!("{v}"))]),
                }
                x.end();
            }
            for _ in 0..5 {
                x.end();
            }
        }
        x.end();
    }
    x.end(); // Elements
    x.start("ssd:Connections", &[]);
    for (a, out, b, inp) in CONNECTIONS {
        x.empty("ssd:Connection", &[("startElement", s(a)), ("startConnector", s(out)), ("endElement", s(b)), ("endConnector", s(inp))]);
    }
    x.end();
    master_annotation(&mut x);
    x.end(); // System
    let refs: Vec<&str> = mds.iter().map(String::as_str).collect();
    units(&mut x, &refs, &used)?;
    default_experiment(&mut x, STOP_TIME);
    x.end();
    Ok(x.finish())
}

/// Writes `<fmu_dir>/ArcExperiment.ssp` from the FMUs already packed in `fmu_dir`.
pub fn write(fmu_dir: &Path) -> Result<PathBuf, String> {
    let md = |m: &str| {
        let p = root().join("modelDescription").join(format!("{m}.xml"));
        std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))
    };
    let mds = [md(COMPONENTS[0].1)?, md(COMPONENTS[1].1)?, md(COMPONENTS[2].1)?, md(COMPONENTS[3].1)?];
    let ssd = ssd(&mds)?;
    let fmus: Vec<(String, Vec<u8>)> = COMPONENTS
        .iter()
        .map(|(_, m)| {
            let p = fmu_dir.join(format!("{m}.fmu"));
            std::fs::read(&p).map(|b| (format!("resources/{m}.fmu"), b)).map_err(|e| format!("{}: {e}", p.display()))
        })
        .collect::<Result<_, _>>()?;
    let mut files: Vec<(&str, &[u8])> = vec![("SystemStructure.ssd", ssd.as_bytes())];
    files.extend(fmus.iter().map(|(n, b)| (n.as_str(), b.as_slice())));
    let path = fmu_dir.join(SSP_NAME);
    write_zip(&path, &files)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ssp::{NS_SSD, NS_SSV};

    fn mds() -> [String; 4] {
        COMPONENTS.map(|(_, m)| std::fs::read_to_string(root().join("modelDescription").join(format!("{m}.xml"))).unwrap())
    }

    #[test]
    fn arc_ssd_wires_every_connection_to_declared_connectors() {
        let text = ssd(&mds()).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let conns: Vec<_> = doc.descendants().filter(|n| n.has_tag_name((NS_SSD, "Connection"))).collect();
        assert_eq!(conns.len(), CONNECTIONS.len());
        for c in &conns {
            for (elem, conn, kind) in [(c.attribute("startElement").unwrap(), c.attribute("startConnector").unwrap(), "output"), (c.attribute("endElement").unwrap(), c.attribute("endConnector").unwrap(), "input")] {
                let comp = doc.descendants().find(|n| n.has_tag_name((NS_SSD, "Component")) && n.attribute("name") == Some(elem)).unwrap();
                assert!(comp.descendants().any(|n| n.has_tag_name((NS_SSD, "Connector")) && n.attribute("name") == Some(conn) && n.attribute("kind") == Some(kind)), "{elem}.{conn}");
            }
        }
        // every input of the chain is driven exactly once
        let mut ends: Vec<(&str, &str)> = conns.iter().map(|c| (c.attribute("endElement").unwrap(), c.attribute("endConnector").unwrap())).collect();
        ends.sort();
        let n = ends.len();
        ends.dedup();
        assert_eq!(ends.len(), n);
        let laws: Vec<&str> = doc.descendants().filter(|n| n.has_tag_name((NS_SSV, "Integer"))).map(|n| n.attribute("value").unwrap()).collect();
        assert_eq!(laws, vec!["3"]);
    }

    #[test]
    fn a_missing_variable_is_an_error() {
        let mut m = mds();
        m[0] = m[0].replace("name=\"psi_ref_rate\"", "name=\"renamed\"");
        assert!(ssd(&m).unwrap_err().contains("psi_ref_rate"));
    }
}
