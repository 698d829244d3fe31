//! Packs the release cdylibs into FMI 2.0 FMUs (zip archives).

use crate::{cargo, root, run, target_dir};
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;

/// (modelIdentifier, cargo package, library name)
pub const MODELS: &[(&str, &str, &str)] = &[
    ("SphericalRobot", "spherical_robot_fmu", "spherical_robot"),
    ("HsmcController", "hsmc_controller_fmu", "hsmc_controller"),
];

/// The FMI platform folder and shared-library naming of the build host.
fn platform() -> Result<(&'static str, &'static str, &'static str), String> {
    // (FMI 2.0 platform, library prefix cargo uses, extension)
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Ok(("linux64", "lib", "so")),
        ("linux", "x86") => Ok(("linux32", "lib", "so")),
        ("windows", "x86_64") => Ok(("win64", "", "dll")),
        ("windows", "x86") => Ok(("win32", "", "dll")),
        ("macos", _) => Ok(("darwin64", "lib", "dylib")),
        (os, arch) => Err(format!("no FMI 2.0 platform name for {os}/{arch}")),
    }
}

/// Builds both cdylibs in release mode and writes target/fmu/<Model>.fmu. Returns target/fmu.
pub fn dist() -> Result<PathBuf, String> {
    let mut build = cargo();
    build.args(["build", "--release"]);
    for (_, package, _) in MODELS {
        build.args(["-p", package]);
    }
    run(&mut build)?;
    let (plat, prefix, ext) = platform()?;
    let out = target_dir().join("fmu");
    std::fs::create_dir_all(&out).map_err(|e| e.to_string())?;
    for (model, _, lib) in MODELS {
        let so = target_dir().join("release").join(format!("{prefix}{lib}.{ext}"));
        let xml_path = root().join("modelDescription").join(format!("{model}.xml"));
        let xml = std::fs::read_to_string(&xml_path).map_err(|e| format!("{}: {e}", xml_path.display()))?;
        let binary = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
        let html = documentation(model, &xml)?;
        let fmu = out.join(format!("{model}.fmu"));
        write_zip(
            &fmu,
            &[
                ("modelDescription.xml", xml.as_bytes()),
                (&format!("binaries/{plat}/{model}.{ext}"), &binary),
                ("documentation/index.html", html.as_bytes()),
            ],
        )?;
        eprintln!("xtask: wrote {}", fmu.display());
    }
    crate::ssp::write(&out)?;
    Ok(out)
}

pub fn write_zip(path: &Path, entries: &[(&str, &[u8])]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, data) in entries {
        zip.start_file(*name, opts).map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// documentation/index.html, generated from the model description (the single source).
pub fn documentation(model: &str, xml: &str) -> Result<String, String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| e.to_string())?;
    let root = doc.root_element();
    let description = root.attribute("description").unwrap_or("");
    let mut rows = String::new();
    for v in root.descendants().filter(|n| n.has_tag_name("ScalarVariable")) {
        let elem = v.children().find(|n| n.is_element());
        let ty = elem.map(|e| e.tag_name().name()).unwrap_or("");
        let attr = |n: &str| elem.and_then(|e| e.attribute(n)).unwrap_or("");
        rows += &format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(v.attribute("name").unwrap_or("")),
            v.attribute("valueReference").unwrap_or(""),
            ty,
            v.attribute("causality").unwrap_or("local"),
            v.attribute("variability").unwrap_or("continuous"),
            esc(attr("unit")),
            esc(attr("start")),
            esc(v.attribute("description").unwrap_or("")),
        );
    }
    Ok(format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{model}</title></head><body>\n\
         <h1>{model}</h1>\n<p>{}</p>\n\
         <p>From Z. Liu, \"Hierarchical sliding mode attitude control of a spherical underwater exploring robot\", \
         Mathematical Models in Engineering, 2020 (doi:10.21595/mme.2020.21252). FMI 2.0 Co-Simulation; \
         see the project README for the errata and the measured behaviour of the printed law.</p>\n\
         <table border=\"1\" cellspacing=\"0\" cellpadding=\"3\">\n\
         <tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n\
         {rows}</table>\n</body></html>\n",
        esc(description)
    ))
}
