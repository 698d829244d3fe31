//! Packs the release cdylibs into FMUs (zip archives): target/fmu/<Model>.fmu (FMI 2.0) and
//! target/fmu/fmi3/<Model>.fmu (FMI 3.0, its modelDescription generated from the FMI 2.0 source by
//! crate::fmi3). One library per platform serves both: it exports the FMI 2.0 and the FMI 3.0
//! functions; the archives differ in their modelDescription.xml and binary folder names.

use crate::cross::{self, Build};
use crate::{root, run, target_dir};
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;

/// (modelIdentifier, cargo package, library name)
pub const MODELS: &[(&str, &str, &str)] = &[
    ("SphericalRobot", "spherical_robot_fmu", "spherical_robot"),
    ("HsmcController", "hsmc_controller_fmu", "hsmc_controller"),
    ("PlanarMotion", "planar_motion_fmu", "planar_motion"),
    ("ArcGuidance", "arc_guidance_fmu", "arc_guidance"),
];

/// The FMI versions an archive is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi {
    V2,
    V3,
}

/// The binary folder of an archive for a library (`os`, `arch` as Rust's std::env::consts name
/// them; `arch` "universal" for a macOS universal binary of x86_64 and arm64): FMI 2.0's platform
/// names (linux64, win64, darwin64), FMI 3.0's platform tuples (x86_64-linux, aarch64-darwin, ...).
/// None where the version has no folder for it: FMI 2.0 names no aarch64 Linux platform, and FMI
/// 3.0 has a tuple per architecture and no place for a universal binary. FMI 2.0's one darwin64
/// folder takes the universal binary where there is one ([`pack`] keeps the first library for a
/// folder): fmpy on Apple silicon loads darwin64 into an arm64 process, on Intel into an x86_64
/// one, so a thin library there would fail on one of the two.
pub fn binary_folder(fmi: Fmi, os: &str, arch: &str) -> Result<Option<&'static str>, String> {
    Ok(Some(match (fmi, os, arch) {
        (Fmi::V2, "linux", "x86_64") => "linux64",
        (Fmi::V2, "linux", "x86") => "linux32",
        (Fmi::V2, "windows", "x86_64") => "win64",
        (Fmi::V2, "windows", "x86") => "win32",
        (Fmi::V2, "macos", "universal" | "x86_64" | "aarch64") => "darwin64",
        (Fmi::V2, "linux", "aarch64") | (Fmi::V3, "macos", "universal") => return Ok(None),
        (Fmi::V3, "linux", "x86_64") => "x86_64-linux",
        (Fmi::V3, "linux", "aarch64") => "aarch64-linux",
        (Fmi::V3, "linux", "x86") => "x86-linux",
        (Fmi::V3, "windows", "x86_64") => "x86_64-windows",
        (Fmi::V3, "windows", "x86") => "x86-windows",
        (Fmi::V3, "macos", "x86_64") => "x86_64-darwin",
        (Fmi::V3, "macos", "aarch64") => "aarch64-darwin",
        (fmi, os, arch) => return Err(format!("no {fmi:?} platform folder for {os}/{arch}")),
    }))
}

/// How cargo names a cdylib on `os`: (prefix, extension).
fn library_naming(os: &str) -> (&'static str, &'static str) {
    match os {
        "windows" => ("", "dll"),
        "macos" => ("lib", "dylib"),
        _ => ("lib", "so"),
    }
}

/// One built library of a model for one target.
pub struct Binary {
    pub os: &'static str,
    pub arch: &'static str,
    pub bytes: Vec<u8>,
}

/// The archive entries of `binaries` for an FMI `fmi` archive of `model`: each library under its
/// folder, the first one for a folder where several map to it, none where the version has no
/// folder for it.
fn binary_entries<'a>(fmi: Fmi, model: &str, binaries: &'a [Binary]) -> Result<Vec<(String, &'a Binary)>, String> {
    let mut names: Vec<(String, &Binary)> = Vec::new();
    for b in binaries {
        let (_, ext) = library_naming(b.os);
        if let Some(folder) = binary_folder(fmi, b.os, b.arch)? {
            let name = format!("binaries/{folder}/{model}.{ext}");
            if !names.iter().any(|(n, _)| *n == name) {
                names.push((name, b));
            }
        }
    }
    Ok(names)
}

/// Writes one archive: the model description, the binaries under the version's folder names (the
/// first of `binaries` for each folder), the documentation.
fn pack(path: &Path, fmi: Fmi, model: &str, md: &str, html: &str, binaries: &[Binary]) -> Result<(), String> {
    let names = binary_entries(fmi, model, binaries)?;
    let mut entries: Vec<(&str, &[u8])> = vec![("modelDescription.xml", md.as_bytes())];
    entries.extend(names.iter().map(|(n, b)| (n.as_str(), b.bytes.as_slice())));
    entries.push(("documentation/index.html", html.as_bytes()));
    write_zip(path, &entries)
}

/// One platform build of the FMUs' libraries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Target {
    /// The Rust target triple (`universal2-apple-darwin` for macOS: x86_64-apple-darwin and
    /// aarch64-apple-darwin, merged into one universal binary, xtask/src/cross.rs).
    pub triple: &'static str,
    /// Its OS and architecture as std::env::consts names them ([`binary_folder`] maps them).
    pub os: &'static str,
    pub arch: &'static str,
    /// How it is built (xtask/src/cross.rs).
    pub build: Build,
}

pub const LINUX64: Target = Target { triple: "x86_64-unknown-linux-gnu", os: "linux", arch: "x86_64", build: Build::Zig };
pub const WIN64: Target = Target { triple: "x86_64-pc-windows-gnu", os: "windows", arch: "x86_64", build: Build::BuildStd };
pub const AARCH64_LINUX: Target = Target { triple: "aarch64-unknown-linux-gnu", os: "linux", arch: "aarch64", build: Build::ZigStd };
pub const DARWIN: Target = Target { triple: cross::UNIVERSAL_MACOS, os: "macos", arch: "universal", build: Build::ZigStd };

impl Target {
    /// The platform's name, as `--platform` takes it: its FMI 2.0 folder (linux64, win64,
    /// darwin64), or its FMI 3.0 tuple where FMI 2.0 has none (aarch64-linux).
    pub fn name(&self) -> &'static str {
        let folder = |fmi| binary_folder(fmi, self.os, self.arch).ok().flatten();
        folder(Fmi::V2).or_else(|| folder(Fmi::V3)).unwrap_or(self.triple)
    }

    /// The libraries one build leaves, as (architecture, folder): one, or for macOS the
    /// universal binary and the two thin ones it was merged from.
    pub fn slices(&self, dir: &Path) -> Vec<(&'static str, PathBuf)> {
        if *self == DARWIN {
            let release = |triple: &str| target_dir().join(triple).join("release");
            let [x86_64, aarch64] = cross::MACOS;
            vec![("universal", dir.to_path_buf()), ("x86_64", release(x86_64)), ("aarch64", release(aarch64))]
        } else {
            vec![(self.arch, dir.to_path_buf())]
        }
    }
}

/// The platforms dist builds here: on x86_64 Linux linux64 (against glibc 2.17) and, cross-built,
/// win64, aarch64 Linux and macOS; elsewhere the machine's own platform with plain cargo.
pub fn targets() -> Vec<Target> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => vec![LINUX64, WIN64, AARCH64_LINUX, DARWIN],
        (os, arch) => vec![Target { triple: "host", os, arch, build: Build::Host }],
    }
}

/// Builds both cdylibs in release mode for every platform of [`targets`] and writes
/// target/fmu/<Model>.fmu (FMI 2.0) and target/fmu/fmi3/<Model>.fmu with a binary per platform.
/// Returns target/fmu.
pub fn dist() -> Result<PathBuf, String> {
    dist_for(&targets())
}

/// As [`dist`], for the given platforms only.
pub fn dist_for(targets: &[Target]) -> Result<PathBuf, String> {
    let builds: Vec<Build> = targets.iter().map(|t| t.build).collect();
    crate::setup::ensure(&cross::needs(&builds))?;
    let packages = packages();
    let mut dirs = Vec::new();
    for t in targets {
        let (mut build, dir) = cross::command(t.build, t.triple, &packages)?;
        let started = std::time::Instant::now();
        run(&mut build)?;
        if *t == DARWIN {
            let (prefix, ext) = library_naming(t.os);
            cross::universal(&MODELS.iter().map(|(_, _, lib)| format!("{prefix}{lib}.{ext}")).collect::<Vec<_>>())?;
        }
        eprintln!("xtask: {} ({}) built in {:.0} s", t.name(), t.triple, started.elapsed().as_secs_f64());
        dirs.push(dir);
    }
    let out = target_dir().join("fmu");
    pack_all(&out, targets, &dirs)?;
    crate::ssp::write(&out)?;
    crate::ssp_arc::write(&out)?;
    Ok(out)
}

/// The cdylib packages of every model, as cargo names them.
pub fn packages() -> Vec<&'static str> {
    MODELS.iter().map(|(_, package, _)| *package).collect()
}

/// Packs every model into `out` (FMI 2.0) and `out`/fmi3 (FMI 3.0), with the libraries of each of
/// `targets` from the folder beside it in `dirs`.
pub fn pack_all(out: &Path, targets: &[Target], dirs: &[PathBuf]) -> Result<(), String> {
    let out3 = out.join("fmi3");
    std::fs::create_dir_all(&out3).map_err(|e| e.to_string())?;
    for (model, _, lib) in MODELS {
        let xml_path = root().join("modelDescription").join(format!("{model}.xml"));
        let xml = std::fs::read_to_string(&xml_path).map_err(|e| format!("{}: {e}", xml_path.display()))?;
        let mut binaries = Vec::new();
        for (t, dir) in targets.iter().zip(dirs) {
            let (prefix, ext) = library_naming(t.os);
            for (arch, dir) in t.slices(dir) {
                let so = dir.join(format!("{prefix}{lib}.{ext}"));
                let bytes = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
                binaries.push(Binary { os: t.os, arch, bytes });
            }
        }
        let html = documentation(model, &xml)?;
        let xml3 = crate::fmi3::model_description(&xml).map_err(|e| format!("{}: FMI 3.0: {e}", xml_path.display()))?;
        for (fmi, dir, md) in [(Fmi::V2, out, &xml), (Fmi::V3, &out3, &xml3)] {
            let fmu = dir.join(format!("{model}.fmu"));
            pack(&fmu, fmi, model, md, &html, &binaries)?;
        }
    }
    Ok(())
}

/// Writes a zip archive of `entries`, unless the archive at `path` was written from the very same
/// entries and is unchanged since (a stamp under target/pack-stamps records the entries' digest
/// and the archive's size): deflating the archives is most of an up-to-date `dist`'s time.
pub fn write_zip(path: &Path, entries: &[(&str, &[u8])]) -> Result<(), String> {
    use std::hash::{Hash, Hasher};
    let mut h = std::hash::DefaultHasher::new();
    entries.hash(&mut h);
    let digest = format!("{:016x}", h.finish());
    // one stamp per archive path (target/fmu/X.fmu and target/asan/fmu/X.fmu are two archives)
    let key: String = path.to_string_lossy().chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' { c } else { '_' }).collect();
    let stamp = target_dir().join("pack-stamps").join(key);
    let size = |p: &Path| std::fs::metadata(p).map(|m| m.len()).ok();
    if let (Some(len), Ok(text)) = (size(path), std::fs::read_to_string(&stamp)) {
        if text == format!("{digest} {len}") {
            eprintln!("xtask: {} is up to date", path.display());
            return Ok(());
        }
    }
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, data) in entries {
        zip.start_file(*name, opts).map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    let len = size(path).ok_or_else(|| format!("{}: written, and gone", path.display()))?;
    std::fs::create_dir_all(stamp.parent().expect("a stamp has a folder")).map_err(|e| e.to_string())?;
    std::fs::write(&stamp, format!("{digest} {len}")).map_err(|e| format!("{}: {e}", stamp.display()))?;
    eprintln!("xtask: wrote {}", path.display());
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
         Mathematical Models in Engineering, 2020 (doi:10.21595/mme.2020.21252). FMI 2.0 and 3.0 \
         (Co-Simulation; the plant also Model Exchange); see the project README for the errata and the measured behaviour of the printed law.</p>\n\
         <table border=\"1\" cellspacing=\"0\" cellpadding=\"3\">\n\
         <tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n\
         {rows}</table>\n</body></html>\n",
        esc(description)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the x86_64 Linux dist packs: the libraries of [`targets`] in the order
    /// [`Target::slices`] gives them.
    fn built() -> Vec<Binary> {
        let lib = |os, arch, byte| Binary { os, arch, bytes: vec![byte] };
        vec![lib("linux", "x86_64", 1), lib("windows", "x86_64", 2), lib("linux", "aarch64", 3), lib("macos", "universal", 4), lib("macos", "x86_64", 5), lib("macos", "aarch64", 6)]
    }

    fn entries(fmi: Fmi) -> Vec<(String, u8)> {
        let binaries = built();
        binary_entries(fmi, "M", &binaries).unwrap().into_iter().map(|(n, b)| (n, b.bytes[0])).collect()
    }

    #[test]
    fn fmi2_archives_carry_the_universal_macos_binary_and_no_aarch64_linux() {
        let want = [("binaries/linux64/M.so", 1), ("binaries/win64/M.dll", 2), ("binaries/darwin64/M.dylib", 4)];
        assert_eq!(entries(Fmi::V2), want.map(|(n, b)| (n.to_string(), b)));
    }

    #[test]
    fn fmi3_archives_carry_a_library_per_tuple_and_no_universal_binary() {
        let want = [
            ("binaries/x86_64-linux/M.so", 1),
            ("binaries/x86_64-windows/M.dll", 2),
            ("binaries/aarch64-linux/M.so", 3),
            ("binaries/x86_64-darwin/M.dylib", 5),
            ("binaries/aarch64-darwin/M.dylib", 6),
        ];
        assert_eq!(entries(Fmi::V3), want.map(|(n, b)| (n.to_string(), b)));
    }

    #[test]
    fn a_native_macos_build_fills_darwin64_with_its_thin_library() {
        let binaries = [Binary { os: "macos", arch: "aarch64", bytes: vec![7] }];
        let names: Vec<String> = binary_entries(Fmi::V2, "M", &binaries).unwrap().into_iter().map(|(n, _)| n).collect();
        assert_eq!(names, ["binaries/darwin64/M.dylib"]);
    }

    #[test]
    fn platform_names_are_the_fmi2_folder_or_else_the_fmi3_tuple() {
        let names: Vec<&str> = [LINUX64, WIN64, AARCH64_LINUX, DARWIN].iter().map(Target::name).collect();
        assert_eq!(names, ["linux64", "win64", "aarch64-linux", "darwin64"]);
    }
}
