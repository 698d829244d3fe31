//! target/fmu/AttitudeLoop.ssp: the closed attitude loop as an SSP 1.0 archive (a zip) holding
//! both FMUs under resources/ and SystemStructure.ssd with the connections by name, the paper's
//! reference attitude as an inline parameter binding and a default experiment.
//!
//! What the three masters the tests use read from it (found in their sources):
//! - fmpy 0.3.32 (`fmpy.ssp.simulation.simulate_ssp`) validates the SSD against the SSP 1.0 XSD,
//!   reads components, connectors and connections; it ignores DefaultExperiment and the SSD's
//!   parameter bindings (start/stop/step and a parameter set are arguments of simulate_ssp).
//! - libcosim (libcosimpy `CosimExecution.from_ssp_file`) reads the prefixed element names
//!   literally (`ssd:`, `ssc:`, `ssv:`, `osp:`), requires a type element on every connector,
//!   applies the first inline ParameterSet of a component by FMU variable name, and takes the
//!   step size from the OSP annotation of DefaultExperiment
//!   (`osp:Algorithm/osp:FixedStepAlgorithm baseStepSize`).
//! - ecos (ecospy `EcosSimulation(ssp_path=..., step_size=...)`) requires version="1.0", takes the
//!   step size as an argument and applies a parameter set by its name at `init(parameter_set=...)`.
//! - OMSimulator's SSP importer reads the system's master from an `org.openmodelica` annotation
//!   at the end of `ssd:System` (`oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster
//!   stepSize`, as OMSimulator's own exported SSDs place it); without it the import fails
//!   ("[NewSystem] internal error"). It also gives `absoluteTolerance` and `relativeTolerance`
//!   (OMSimulator's defaults, 1e-4, as its own exports write them): OMSimulator 2.1.3 passes the
//!   annotation's relativeTolerance to fmi2SetupExperiment with toleranceDefined = true, 0.0
//!   where it is absent (SystemWC::importFromSSD_SimulationInformation). The other masters
//!   ignore annotations of other types.
//!
//! The XML is written from a small template writer with full attribute/text escaping; the unit
//! test below parses the result back (roxmltree) and checks the structure.

use crate::fmu::write_zip;
use crate::root;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// The archive's file name in target/fmu/.
pub const SSP_NAME: &str = "AttitudeLoop.ssp";
/// Name of the inline parameter set (ecos applies parameter sets by name).
pub const PARAMETER_SET: &str = "paper_target";

pub(crate) const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub(crate) const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub(crate) const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
pub(crate) const NS_OSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";
/// OMSimulator's annotation namespace, as OMSimulator writes it into the SSDs it exports.
pub(crate) const NS_OMS: &str = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// (component name in the SSD, modelIdentifier / file stem)
const PLANT: (&str, &str) = ("plant", "SphericalRobot");
const CONTROLLER: (&str, &str) = ("controller", "HsmcController");

/// Plant outputs wired to the controller inputs of the same name.
pub const PLANT_TO_CONTROLLER: &[&str] = &["phi", "theta", "psi", "p", "q", "r", "alpha"];
/// Controller outputs wired to the plant inputs of the same name.
pub const CONTROLLER_TO_PLANT: &[&str] = &["tau1", "tau2"];

/// The reference attitude bound to the controller's inputs phi_ref, theta_ref, psi_ref:
/// the paper's desired attitude (phi_d, theta_d, psi_d) = (pi/6, pi/3, pi/2), Section 6.
fn reference() -> [(&'static str, f64); 3] {
    [("phi_ref", PI / 6.0), ("theta_ref", PI / 3.0), ("psi_ref", PI / 2.0)] // paper Section 6
}

/// The controller's law bound in the SSP: 2, the law that reaches the target (docs/law2.md). The
/// printed law (0) drives the loop to a refused step within 0.2 s under the Jacobi schedules of
/// libcosim and ecos; a master that wants it sets `law` back to 0.
const LAW: i32 = 2;

/// Default experiment: 0 to 2 s, fixed 1 ms communication step (the FMUs' own DefaultExperiment
/// step; the paper gives no sample time, findings.md "Missing data").
const START_TIME: f64 = 0.0;
const STOP_TIME: f64 = 2.0;
const STEP_SIZE: f64 = 1e-3;

/// Escapes text for use in an XML attribute value (double-quoted) or character data.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            '\t' => out.push_str("&#9;"),
            c => out.push(c),
        }
    }
    out
}

/// A minimal indenting XML writer: every attribute value goes through [`escape`] (also writes
/// the FMI 3.0 model descriptions, crate::fmi3).
pub struct Xml {
    out: String,
    depth: usize,
    open: Vec<String>,
}

impl Xml {
    pub fn new() -> Self {
        Xml { out: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"), depth: 0, open: Vec::new() }
    }

    fn tag(&mut self, name: &str, attrs: &[(&str, String)], empty: bool) {
        self.out.push_str(&"  ".repeat(self.depth));
        self.out.push('<');
        self.out.push_str(name);
        for (k, v) in attrs {
            self.out.push_str(&format!(" {k}=\"{}\"", escape(v)));
        }
        self.out.push_str(if empty { "/>\n" } else { ">\n" });
    }

    pub fn start(&mut self, name: &str, attrs: &[(&str, String)]) {
        self.tag(name, attrs, false);
        self.open.push(name.to_string());
        self.depth += 1;
    }

    pub fn empty(&mut self, name: &str, attrs: &[(&str, String)]) {
        self.tag(name, attrs, true);
    }

    pub fn end(&mut self) {
        let name = self.open.pop().expect("end() without start()");
        self.depth -= 1;
        self.out.push_str(&"  ".repeat(self.depth));
        self.out.push_str(&format!("</{name}>\n"));
    }

    /// A comment line (`text` must not contain "--").
    pub fn comment(&mut self, text: &str) {
        assert!(!text.contains("--"), "an XML comment cannot contain --");
        self.out.push_str(&"  ".repeat(self.depth));
        self.out.push_str(&format!("<!-- {text} -->\n"));
    }

    pub fn finish(self) -> String {
        assert!(self.open.is_empty(), "unclosed elements: {:?}", self.open);
        self.out
    }
}

pub(crate) fn s(v: impl ToString) -> String {
    v.to_string()
}

/// One variable of a model description: causality, SSP type element name, unit.
pub(crate) struct Var {
    pub(crate) causality: String,
    ty: String,
    pub(crate) unit: Option<String>,
}

pub(crate) fn variables(xml: &str) -> Result<Vec<(String, Var)>, String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| e.to_string())?;
    let mut vars = Vec::new();
    for v in doc.descendants().filter(|n| n.has_tag_name("ScalarVariable")) {
        let elem = v.children().find(|n| n.is_element()).ok_or("ScalarVariable without a type element")?;
        vars.push((
            v.attribute("name").unwrap_or("").to_string(),
            Var {
                causality: v.attribute("causality").unwrap_or("local").to_string(),
                ty: elem.tag_name().name().to_string(),
                unit: elem.attribute("unit").map(str::to_string),
            },
        ));
    }
    Ok(vars)
}

pub(crate) fn find<'a>(vars: &'a [(String, Var)], model: &str, name: &str, causality: &str) -> Result<&'a Var, String> {
    let v = vars
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v)
        .ok_or_else(|| format!("{model} has no variable {name:?}"))?;
    if v.causality != causality {
        return Err(format!("{model}.{name} has causality {:?}, the SSP needs {causality:?}", v.causality));
    }
    Ok(v)
}

/// Writes the connectors of one component.
pub(crate) fn connectors(x: &mut Xml, model: &str, vars: &[(String, Var)], list: &[(&str, &str)]) -> Result<(), String> {
    x.start("ssd:Connectors", &[]);
    for (name, kind) in list {
        let v = find(vars, model, name, kind)?;
        x.start("ssd:Connector", &[("name", s(name)), ("kind", s(kind))]);
        match v.unit.as_deref() {
            Some(u) if v.ty == "Real" => x.empty("ssc:Real", &[("unit", s(u))]),
            _ => x.empty(&format!("ssc:{}", v.ty), &[]),
        }
        x.end();
    }
    x.end();
    Ok(())
}

/// The units the connectors use, with their SI exponents from the model descriptions.
pub(crate) fn units(x: &mut Xml, mds: &[&str], used: &[String]) -> Result<(), String> {
    let mut done: Vec<String> = Vec::new();
    x.start("ssd:Units", &[]);
    for md in mds {
        let doc = roxmltree::Document::parse(md).map_err(|e| e.to_string())?;
        for u in doc.descendants().filter(|n| n.has_tag_name("Unit") && n.parent().is_some_and(|p| p.has_tag_name("UnitDefinitions"))) {
            let name = u.attribute("name").unwrap_or("").to_string();
            if !used.contains(&name) || done.contains(&name) {
                continue;
            }
            x.start("ssc:Unit", &[("name", name.clone())]);
            let attrs: Vec<(&str, String)> = u
                .children()
                .find(|n| n.has_tag_name("BaseUnit"))
                .map(|b| b.attributes().map(|a| (a.name(), a.value().to_string())).collect())
                .unwrap_or_default();
            x.empty("ssc:BaseUnit", &attrs);
            x.end();
            done.push(name);
        }
    }
    x.end();
    if let Some(missing) = used.iter().find(|u| !done.contains(u)) {
        return Err(format!("unit {missing:?} is not defined in the model descriptions"));
    }
    Ok(())
}

/// SystemStructure.ssd from the two model descriptions (the single source of the variables).
pub fn ssd(plant_md: &str, controller_md: &str) -> Result<String, String> {
    let pv = variables(plant_md)?;
    let cv = variables(controller_md)?;
    let mut plant_conn: Vec<(&str, &str)> = PLANT_TO_CONTROLLER.iter().map(|n| (*n, "output")).collect();
    plant_conn.extend(CONTROLLER_TO_PLANT.iter().map(|n| (*n, "input")));
    let mut ctrl_conn: Vec<(&str, &str)> = PLANT_TO_CONTROLLER.iter().map(|n| (*n, "input")).collect();
    ctrl_conn.extend(CONTROLLER_TO_PLANT.iter().map(|n| (*n, "output")));
    for (name, _) in reference() {
        find(&cv, CONTROLLER.1, name, "input")?;
    }
    find(&cv, CONTROLLER.1, "law", "parameter")?;
    let mut used: Vec<String> = Vec::new();
    for (vars, list) in [(&pv, &plant_conn), (&cv, &ctrl_conn)] {
        for (n, _) in list.iter() {
            if let Some(u) = vars.iter().find(|(m, _)| m == n).and_then(|(_, v)| v.unit.clone()) {
                if !used.contains(&u) {
                    used.push(u);
                }
            }
        }
    }
    if !used.contains(&"rad".to_string()) {
        used.push("rad".into()); // the unit of the bound reference angles
    }

    let mut x = Xml::new();
    open_ssd(
        &mut x,
        "AttitudeLoop",
        "Liu (2020): spherical underwater robot, eq. (28), under HsmcController law 2 (docs/law2.md); law 0 is eqs. (50) & (57) as printed",
        "xtask/src/ssp.rs",
    );
    x.start("ssd:System", &[("name", s("AttitudeLoop")), ("description", s("plant <-> controller, 1 ms fixed step"))]);
    x.start("ssd:Elements", &[]);
    for ((comp, model), vars, list) in [(PLANT, &pv, &plant_conn), (CONTROLLER, &cv, &ctrl_conn)] {
        x.start(
            "ssd:Component",
            &[("name", s(comp)), ("type", s("application/x-fmu-sharedlibrary")), ("source", format!("resources/{model}.fmu"))],
        );
        connectors(&mut x, model, vars, list)?;
        if comp == CONTROLLER.0 {
            x.start("ssd:ParameterBindings", &[]);
            x.start("ssd:ParameterBinding", &[]);
            x.start("ssd:ParameterValues", &[]);
            x.start("ssv:ParameterSet", &[("version", s("1.0")), ("name", s(PARAMETER_SET))]);
            x.start("ssv:Parameters", &[]);
            for (name, value) in reference() {
                x.start("ssv:Parameter", &[("name", s(name))]);
                // `{}` of an f64 is the shortest string that reads back to the same double.
                x.empty("ssv:Real", &[("value", format!("{value}")), ("unit", s("rad"))]);
                x.end();
            }
            x.start("ssv:Parameter", &[("name", s("law"))]);
            x.empty("ssv:Integer", &[("value", format!("{LAW}"))]);
            x.end();
            x.end();
            x.end();
            x.end();
            x.end();
            x.end();
        }
        x.end();
    }
    x.end(); // Elements
    x.start("ssd:Connections", &[]);
    for name in PLANT_TO_CONTROLLER {
        x.empty(
            "ssd:Connection",
            &[("startElement", s(PLANT.0)), ("startConnector", s(name)), ("endElement", s(CONTROLLER.0)), ("endConnector", s(name))],
        );
    }
    for name in CONTROLLER_TO_PLANT {
        x.empty(
            "ssd:Connection",
            &[("startElement", s(CONTROLLER.0)), ("startConnector", s(name)), ("endElement", s(PLANT.0)), ("endConnector", s(name))],
        );
    }
    x.end(); // Connections
    master_annotation(&mut x);
    x.end(); // System
    units(&mut x, &[plant_md, controller_md], &used)?;
    default_experiment(&mut x, STOP_TIME);
    x.end(); // SystemStructureDescription
    Ok(x.finish())
}

/// Opens the root element with the namespaces every master needs (see the module's comment).
pub(crate) fn open_ssd(x: &mut Xml, name: &str, description: &str, source: &str) {
    x.start(
        "ssd:SystemStructureDescription",
        &[
            ("xmlns:ssd", s(NS_SSD)),
            ("xmlns:ssc", s(NS_SSC)),
            ("xmlns:ssv", s(NS_SSV)),
            ("xmlns:osp", s(NS_OSP)),
            ("xmlns:oms", s(NS_OMS)),
            ("version", s("1.0")),
            ("name", s(name)),
            ("description", s(description)),
            ("generationTool", format!("cargo xtask dist ({source})")),
        ],
    );
}

/// The tolerances OMSimulator reads from its master annotation (its own defaults).
pub(crate) const OMS_TOLERANCE: &str = "0.0001";

/// OMSimulator's fixed-step master, the last child of `ssd:System` (see the module's comment).
pub(crate) fn master_annotation(x: &mut Xml) {
    x.start("ssd:Annotations", &[]);
    x.start("ssc:Annotation", &[("type", s("org.openmodelica"))]);
    x.start("oms:Annotations", &[]);
    x.start("oms:SimulationInformation", &[]);
    x.empty(
        "oms:FixedStepMaster",
        &[
            ("description", s("oms-ma")),
            ("stepSize", format!("{STEP_SIZE}")),
            ("absoluteTolerance", s(OMS_TOLERANCE)),
            ("relativeTolerance", s(OMS_TOLERANCE)),
        ],
    );
    x.end();
    x.end();
    x.end();
    x.end(); // Annotations
}

/// DefaultExperiment from START_TIME to `stop` with libcosim's fixed step (OSP annotation).
pub(crate) fn default_experiment(x: &mut Xml, stop: f64) {
    x.start("ssd:DefaultExperiment", &[("startTime", format!("{START_TIME}")), ("stopTime", format!("{stop}"))]);
    x.start("ssd:Annotations", &[]);
    x.start("ssc:Annotation", &[("type", s("com.opensimulationplatform"))]);
    x.start("osp:Algorithm", &[]);
    x.empty("osp:FixedStepAlgorithm", &[("baseStepSize", format!("{STEP_SIZE}"))]);
    x.end();
    x.end();
    x.end();
    x.end(); // DefaultExperiment
}

/// Writes `<fmu_dir>/AttitudeLoop.ssp` from the FMUs already packed in `fmu_dir`.
pub fn write(fmu_dir: &Path) -> Result<PathBuf, String> {
    let read = |p: PathBuf| std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()));
    let md = |m: &str| {
        let p = root().join("modelDescription").join(format!("{m}.xml"));
        std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))
    };
    let ssd = ssd(&md(PLANT.1)?, &md(CONTROLLER.1)?)?;
    let plant = read(fmu_dir.join(format!("{}.fmu", PLANT.1)))?;
    let ctrl = read(fmu_dir.join(format!("{}.fmu", CONTROLLER.1)))?;
    let path = fmu_dir.join(SSP_NAME);
    write_zip(
        &path,
        &[
            ("SystemStructure.ssd", ssd.as_bytes()),
            (&format!("resources/{}.fmu", PLANT.1), &plant),
            (&format!("resources/{}.fmu", CONTROLLER.1), &ctrl),
        ],
    )?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn md(m: &str) -> String {
        std::fs::read_to_string(root().join("modelDescription").join(format!("{m}.xml"))).unwrap()
    }

    #[test]
    fn escape_covers_markup_and_quotes() {
        assert_eq!(escape(r#"a<b & "c" 'd'>"#), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;");
        let xml = format!("<x a=\"{}\"/>", escape("<&>\"'\n"));
        let doc = roxmltree::Document::parse(&xml).unwrap();
        assert_eq!(doc.root_element().attribute("a"), Some("<&>\"'\n"));
    }

    #[test]
    fn ssd_parses_and_wires_every_connection() {
        let text = ssd(&md(PLANT.1), &md(CONTROLLER.1)).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let conns: Vec<_> = doc.descendants().filter(|n| n.has_tag_name((NS_SSD, "Connection"))).collect();
        assert_eq!(conns.len(), PLANT_TO_CONTROLLER.len() + CONTROLLER_TO_PLANT.len());
        for c in &conns {
            let (se, sc) = (c.attribute("startElement").unwrap(), c.attribute("startConnector").unwrap());
            let (ee, ec) = (c.attribute("endElement").unwrap(), c.attribute("endConnector").unwrap());
            assert_eq!(sc, ec);
            assert_ne!(se, ee);
            // Both ends are declared connectors of their components with the right kind.
            for (elem, conn, kind) in [(se, sc, "output"), (ee, ec, "input")] {
                let comp = doc
                    .descendants()
                    .find(|n| n.has_tag_name((NS_SSD, "Component")) && n.attribute("name") == Some(elem))
                    .unwrap();
                assert!(comp
                    .descendants()
                    .any(|n| n.has_tag_name((NS_SSD, "Connector")) && n.attribute("name") == Some(conn) && n.attribute("kind") == Some(kind)));
            }
        }
        let values: Vec<f64> = doc
            .descendants()
            .filter(|n| n.has_tag_name((NS_SSV, "Real")))
            .map(|n| n.attribute("value").unwrap().parse().unwrap())
            .collect();
        assert_eq!(values, vec![PI / 6.0, PI / 3.0, PI / 2.0]);
        let laws: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name((NS_SSV, "Integer")))
            .map(|n| n.attribute("value").unwrap())
            .collect();
        assert_eq!(laws, vec!["2"]);
        let fsa = doc.descendants().find(|n| n.has_tag_name((NS_OSP, "FixedStepAlgorithm"))).unwrap();
        assert_eq!(fsa.attribute("baseStepSize"), Some("0.001"));
        // OMSimulator's master: an org.openmodelica annotation, last child of the system
        let system = doc.descendants().find(|n| n.has_tag_name((NS_SSD, "System"))).unwrap();
        let last = system.children().filter(|n| n.is_element()).last().unwrap();
        assert!(last.has_tag_name((NS_SSD, "Annotations")));
        let ann = last.children().find(|n| n.has_tag_name((NS_SSC, "Annotation"))).unwrap();
        assert_eq!(ann.attribute("type"), Some("org.openmodelica"));
        let master = ann.descendants().find(|n| n.has_tag_name((NS_OMS, "FixedStepMaster"))).unwrap();
        assert!(master.parent().unwrap().has_tag_name((NS_OMS, "SimulationInformation")));
        assert_eq!(master.attribute("stepSize"), Some("0.001"));
        assert_eq!(master.attribute("absoluteTolerance"), Some(OMS_TOLERANCE));
        assert_eq!(master.attribute("relativeTolerance"), Some(OMS_TOLERANCE));
    }

    #[test]
    fn unknown_variable_is_an_error() {
        let broken = md(PLANT.1).replace("name=\"alpha\"", "name=\"alpha_renamed\"");
        assert!(ssd(&broken, &md(CONTROLLER.1)).unwrap_err().contains("alpha"));
    }
}
