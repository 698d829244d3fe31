//! Reads `modelDescription/*.xml`, the single source of each FMU's interface, checks it, and
//! generates `$OUT_DIR/<modelIdentifier>.rs`: the variable table the FMI layer enforces and one typed
//! value-reference constant per variable (`vr::tau1: RealVr`), named exactly as in the XML.

use std::collections::{BTreeSet, HashSet};
use std::fmt::Write as _;
use std::path::Path;

const MODELS: &[&str] = &["SphericalRobot", "HsmcController", "PlanarMotion", "ArcGuidance"];

fn main() {
    let out_dir = std::env::var("OUT_DIR").expect("OUT_DIR");
    for model in MODELS {
        let path = format!("modelDescription/{model}.xml");
        println!("cargo:rerun-if-changed={path}");
        let xml = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let code = generate(model, &xml).unwrap_or_else(|e| panic!("{path}: {e}"));
        std::fs::write(Path::new(&out_dir).join(format!("{model}.rs")), code).expect("write");
    }
    println!("cargo:rerun-if-changed=build.rs");
}

fn attr<'a>(node: roxmltree::Node<'a, 'a>, name: &str) -> Result<&'a str, String> {
    node.attribute(name)
        .ok_or_else(|| format!("<{}> lacks attribute {name}", node.tag_name().name()))
}

fn float(s: Option<&str>, default: f64) -> Result<f64, String> {
    match s {
        None => Ok(default),
        Some(s) => s.trim().parse::<f64>().map_err(|e| format!("'{s}': {e}")),
    }
}

fn lit(x: f64) -> String {
    if x == f64::INFINITY {
        "f64::INFINITY".into()
    } else if x == f64::NEG_INFINITY {
        "f64::NEG_INFINITY".into()
    } else {
        format!("{x:?}_f64")
    }
}

fn camel(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

fn generate(model: &str, xml: &str) -> Result<String, String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| e.to_string())?;
    let root = doc.root_element();
    if root.tag_name().name() != "fmiModelDescription" || attr(root, "fmiVersion")? != "2.0" {
        return Err("not an FMI 2.0 model description".into());
    }
    let guid = attr(root, "guid")?;
    let model_name = attr(root, "modelName")?;
    let cs = root
        .children()
        .find(|n| n.has_tag_name("CoSimulation"))
        .ok_or("no <CoSimulation>")?;
    let identifier = attr(cs, "modelIdentifier")?;
    if identifier != model {
        return Err(format!("modelIdentifier {identifier} != file name {model}"));
    }
    let me = root.children().find(|n| n.has_tag_name("ModelExchange"));
    if let Some(me) = me {
        if attr(me, "modelIdentifier")? != identifier {
            return Err("ModelExchange and CoSimulation must share the modelIdentifier (one library)".into());
        }
    }
    let event_indicators: usize = root
        .attribute("numberOfEventIndicators")
        .unwrap_or("0")
        .parse()
        .map_err(|e| format!("numberOfEventIndicators: {e}"))?;
    // Which variables they are: the vendor annotation (FMI 3.0 names them, FMI 2.0 only counts).
    let indicator_names: Vec<&str> = root
        .descendants()
        .filter(|n| n.has_tag_name("EventIndicators"))
        .flat_map(|n| n.children().filter(|c| c.has_tag_name("Variable")))
        .map(|v| attr(v, "name"))
        .collect::<Result<_, _>>()?;
    if indicator_names.len() != event_indicators {
        return Err(format!("numberOfEventIndicators {event_indicators}, but {} named in VendorAnnotations", indicator_names.len()));
    }
    if me.is_none() && event_indicators != 0 {
        return Err("event indicators without <ModelExchange>".into());
    }

    let categories: Vec<&str> = root
        .descendants()
        .filter(|n| n.has_tag_name("Category"))
        .map(|n| attr(n, "name"))
        .collect::<Result<_, _>>()?;
    for required in ["logStatusError", "logStatusWarning", "logAll"] {
        if !categories.contains(&required) {
            return Err(format!("log category {required} missing"));
        }
    }

    let vars: Vec<_> = root
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .collect();
    let mut table = String::new();
    let mut consts = String::new();
    let mut names = HashSet::new();
    let mut outputs = BTreeSet::new();
    // (1-based index of the derivative, 1-based index of its state) from `derivative=`
    let mut derivatives = Vec::new();
    let mut time = "None".to_string();
    let mut indicators = vec![String::new(); indicator_names.len()];
    for (i, v) in vars.iter().enumerate() {
        let name = attr(*v, "name")?;
        let vr: usize = attr(*v, "valueReference")?.parse().map_err(|e| format!("{name}: {e}"))?;
        if vr != i {
            return Err(format!("{name}: valueReference {vr}, expected {i} (dense and in order)"));
        }
        if !names.insert(name) {
            return Err(format!("duplicate variable name {name}"));
        }
        if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            || name.starts_with(|c: char| c.is_ascii_digit())
        {
            return Err(format!("{name}: not usable as a Rust identifier"));
        }
        let causality = v.attribute("causality").unwrap_or("local");
        let variability = v.attribute("variability").unwrap_or("continuous");
        let initial = v.attribute("initial");
        if causality == "output" {
            outputs.insert(i + 1);
        }
        if causality == "independent" {
            if time != "None" {
                return Err("more than one independent variable".into());
            }
            time = format!("Some({vr})");
        }
        if let Some(k) = indicator_names.iter().position(|n| *n == name) {
            if causality != "local" {
                return Err(format!("{name}: an event indicator must be a local variable"));
            }
            indicators[k] = vr.to_string();
        }
        let elem = v
            .children()
            .find(|n| n.is_element())
            .ok_or_else(|| format!("{name}: no type element"))?;
        let (ty, vr_ty, start) = match elem.tag_name().name() {
            "Real" => {
                let start = match elem.attribute("start") {
                    Some(s) => format!("Start::Real({})", lit(float(Some(s), 0.0)?)),
                    None => "Start::None".into(),
                };
                ("Real", "RealVr", start)
            }
            "Integer" => {
                let start = match elem.attribute("start") {
                    Some(s) => format!("Start::Integer({})", s.parse::<i32>().map_err(|e| e.to_string())?),
                    None => "Start::None".into(),
                };
                ("Integer", "IntegerVr", start)
            }
            "Boolean" => {
                let start = match elem.attribute("start") {
                    Some(s) => format!("Start::Boolean({})", s == "true" || s == "1"),
                    None => "Start::None".into(),
                };
                ("Boolean", "BooleanVr", start)
            }
            other => return Err(format!("{name}: type {other} not supported by this layer")),
        };
        let needs_start = matches!(initial, Some("exact") | Some("approx")) || causality == "input";
        if needs_start && start == "Start::None" {
            return Err(format!("{name}: needs a start value"));
        }
        if let Some(state) = elem.attribute("derivative") {
            let state: usize = state.parse().map_err(|e| format!("{name}: derivative: {e}"))?;
            let sv = state.checked_sub(1).and_then(|k| vars.get(k)).ok_or(format!("{name}: derivative {state}: no such variable"))?;
            let sv_elem = sv.children().find(|n| n.is_element()).map(|n| n.tag_name().name());
            if sv_elem != Some("Real") || sv.attribute("variability").unwrap_or("continuous") != "continuous" {
                return Err(format!("{name}: derivative {state} is not a continuous Real"));
            }
            derivatives.push((i + 1, state));
        }
        let min = float(elem.attribute("min"), f64::NEG_INFINITY)?;
        let max = float(elem.attribute("max"), f64::INFINITY)?;
        // A local derivative or event indicator: Co-Simulation computes it only when it is read.
        let lazy = causality == "local" && (elem.attribute("derivative").is_some() || indicator_names.contains(&name));
        let initial = match initial {
            None => "Unspecified".to_string(),
            Some(s) => camel(s),
        };
        writeln!(
            table,
            "    Variable {{ name: {name:?}, value_reference: {vr}, var_type: VarType::{ty}, \
             causality: Causality::{}, variability: Variability::{}, initial: Initial::{initial}, \
             start: {start}, min: {}, max: {}, lazy: {lazy} }},",
            camel(causality),
            camel(variability),
            lit(min),
            lit(max)
        )
        .unwrap();
        let desc = v.attribute("description").unwrap_or("");
        writeln!(consts, "    /// `{name}` (value reference {vr}): {desc}").unwrap();
        writeln!(consts, "    pub const {name}: {vr_ty} = {vr_ty}({vr});").unwrap();
    }

    let listed: BTreeSet<usize> = root
        .descendants()
        .filter(|n| n.has_tag_name("Outputs"))
        .flat_map(|n| n.children().filter(|c| c.has_tag_name("Unknown")))
        .map(|u| attr(u, "index").and_then(|s| s.parse().map_err(|e| format!("{e}"))))
        .collect::<Result<_, _>>()?;
    if listed != outputs {
        return Err(format!("ModelStructure/Outputs {listed:?} != outputs {outputs:?}"));
    }

    // ModelStructure/Derivatives lists exactly the variables with `derivative=`; its order is the
    // order of the state vector.
    let listed_derivatives: Vec<usize> = root
        .descendants()
        .filter(|n| n.has_tag_name("Derivatives"))
        .flat_map(|n| n.children().filter(|c| c.has_tag_name("Unknown")))
        .map(|u| attr(u, "index").and_then(|s| s.parse().map_err(|e| format!("{e}"))))
        .collect::<Result<_, _>>()?;
    let mut states = String::new();
    for &d in &listed_derivatives {
        let (_, state) = derivatives
            .iter()
            .find(|(dv, _)| *dv == d)
            .ok_or(format!("ModelStructure/Derivatives: index {d} has no derivative attribute"))?;
        write!(states, "ContinuousState {{ state: {}, derivative: {} }}, ", state - 1, d - 1).unwrap();
    }
    if listed_derivatives.len() != derivatives.len() {
        return Err(format!("ModelStructure/Derivatives lists {} of the {} derivatives", listed_derivatives.len(), derivatives.len()));
    }
    if me.is_some() && derivatives.is_empty() {
        return Err("<ModelExchange> without continuous states".into());
    }

    // InitialUnknowns may only depend on what is known in initialization mode: inputs and
    // parameters with a start value (FMI 2.0 section 2.2.8). No `dependencies` means all knowns.
    for u in root
        .descendants()
        .filter(|n| n.has_tag_name("InitialUnknowns"))
        .flat_map(|n| n.children().filter(|c| c.has_tag_name("Unknown")))
    {
        for dep in u.attribute("dependencies").unwrap_or("").split_whitespace() {
            let i: usize = dep.parse().map_err(|e| format!("InitialUnknowns dependency {dep}: {e}"))?;
            let v = i.checked_sub(1).and_then(|i| vars.get(i)).ok_or(format!("InitialUnknowns dependency {i}: no such variable"))?;
            let known = match v.attribute("causality") {
                Some("input") => true,
                Some("parameter") => matches!(v.attribute("initial"), Some("exact") | Some("approx")),
                _ => false,
            };
            if !known {
                return Err(format!("InitialUnknowns: index {i} ({}) is not known at initialization", attr(*v, "name")?));
            }
        }
    }

    if let Some(k) = indicators.iter().position(|s| s.is_empty()) {
        return Err(format!("event indicator {} is not a variable", indicator_names[k]));
    }
    let indicators = indicators.join(", ");
    let has_me = me.is_some();
    let n = vars.len();
    let cats = categories.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(", ");
    Ok(format!(
        "// @generated by build.rs from modelDescription/{model}.xml. Do not edit.\n\
         use crate::fmi::core::description::*;\n\n\
         /// Value references of {model}, named as in modelDescription/{model}.xml.\n\
         #[allow(non_upper_case_globals, dead_code, unused_imports)]\n\
         pub mod vr {{\n    use crate::fmi::core::description::{{RealVr, IntegerVr, BooleanVr}};\n{consts}}}\n\n\
         static VARIABLES: [Variable; {n}] = [\n{table}];\n\n\
         pub static DESCRIPTION: ModelDescription = ModelDescription {{\n    \
         model_name: {model_name:?},\n    model_identifier: {identifier:?},\n    guid: {guid:?},\n    \
         variables: &VARIABLES,\n    log_categories: &[{cats}],\n    \
         model_exchange: {has_me},\n    states: &[{states}],\n    event_indicators: &[{indicators}],\n    time: {time},\n}};\n\n\
         /// The model description itself, as shipped in the FMU.\n\
         pub const XML: &str = include_str!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/modelDescription/{model}.xml\"));\n"
    ))
}
