//! The FMUs' other platforms, checked from x86_64 Linux where `cargo xtask dist` builds them all:
//!
//! - binaries/linux64 references no glibc symbol version newer than 2.17 (Rust's own minimum),
//!   so it loads on RHEL 8, Ubuntu 20.04 or Debian 11 and not only where it was built;
//! - binaries/win64 exports exactly the FMI functions of linux64 (FMI 2.0 CS and ME, FMI 3.0;
//!   the 34 of FMI 2.0 CS among them) and nothing else, and imports only DLLs
//!   every Windows has (no libgcc, libwinpthread or Rust runtime DLL beside it);
//! - under wine, the C master tests/c/closed_loop.c (cross-compiled with MinGW-w64) runs the
//!   paper's scenario under law 2 through the win64 DLLs, and the same master built natively runs
//!   it through linux64: the angles agree within 1e-9 rad (the platforms' libm differ in the last
//!   bits), and the native run equals the Rust closed loop (src/closed_loop.rs) bit for bit.
//!
//! `cargo xtask test` installs wine64 and MinGW-w64 and sets WINE, WINEPREFIX and MINGW_CC.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod common;

use spherical_hsmc::closed_loop::Scenario;
use std::path::{Path, PathBuf};
use std::process::Command;

const MODELS: [&str; 2] = ["SphericalRobot", "HsmcController"];
/// Rust's minimum glibc for x86_64-unknown-linux-gnu.
const GLIBC_MAX: (u32, u32) = (2, 17);
/// The paper's scenario (Section 6) at 1 ms for 3 s, as xtask/src/reference.rs writes it.
const H: f64 = 1e-3;
const STEPS: usize = 3000;
/// How far the win64 angles may be from the linux64 ones [rad]: the two C libraries' sin, cos,
/// atan2 and hypot differ in the last bits, which the loop carries along.
const ANGLE_TOLERANCE: f64 = 1e-9;

/// binaries/<platform>/<Model>.<ext> of the packed FMU, written into `dir`.
fn unpack(model: &str, platform: &str, ext: &str, dir: &Path) -> PathBuf {
    let path = common::fmu_dir().join(format!("{model}.fmu"));
    let file = std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e} (run cargo xtask dist)", path.display()));
    let mut zip = zip::ZipArchive::new(file).expect("a zip archive");
    let bytes = common::archive_entry(&mut zip, &path, &format!("binaries/{platform}/{model}.{ext}"));
    let out = dir.join(format!("{model}.{ext}"));
    std::fs::write(&out, bytes).unwrap();
    out
}

fn output(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("{cmd:?}: {e}"));
    assert!(out.status.success(), "{cmd:?} failed ({}): {}", out.status, String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("utf-8 output")
}

fn objdump(args: &[&str], file: &Path) -> String {
    output(Command::new("objdump").args(args).arg(file))
}

/// The FMI functions (fmi2*, fmi3*) a library exports: the defined dynamic symbols of a .so, or
/// the export name table of a DLL.
fn fmi_exports(dump: &str) -> Vec<String> {
    let mut names: Vec<String> = dump
        .lines()
        .filter(|l| !l.contains("*UND*"))
        .filter_map(|l| l.split_whitespace().last())
        .filter(|w| w.starts_with("fmi2") || w.starts_with("fmi3"))
        .map(str::to_string)
        .collect();
    names.sort();
    names.dedup();
    names
}

#[test]
fn linux64_references_glibc_2_17_at_most() {
    let dir = tempfile::tempdir().unwrap();
    for model in MODELS {
        let so = unpack(model, "linux64", "so", dir.path());
        let dump = objdump(&["-T"], &so);
        let versions: Vec<(u32, u32)> = dump
            .split("GLIBC_")
            .skip(1)
            .filter_map(|rest| {
                let v: String = rest.chars().take_while(|c| c.is_ascii_digit() || *c == '.').collect();
                let mut parts = v.split('.').map(|p| p.parse::<u32>());
                Some((parts.next()?.ok()?, parts.next().and_then(Result::ok).unwrap_or(0)))
            })
            .collect();
        assert!(!versions.is_empty(), "{model}: no GLIBC_ symbol versions in objdump -T:\n{dump}");
        let newest = *versions.iter().max().unwrap();
        eprintln!("{model}: linux64 references GLIBC_{}.{} at most ({} versioned symbols)", newest.0, newest.1, versions.len());
        assert!(newest <= GLIBC_MAX, "{model}: linux64 needs GLIBC_{}.{} (newer than 2.17):\n{dump}", newest.0, newest.1);
    }
}

/// The 34 functions of FMI 2.0 Co-Simulation (fmi2FunctionTypes.h).
const CO_SIMULATION_ONLY_OR_COMMON: [&str; 34] = [
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
    "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus",
    "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
];

/// DLLs every 64-bit Windows (and wine) has; the api-ms-win-* API sets are part of the OS.
fn system_dll(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    ["kernel32.dll", "ntdll.dll", "msvcrt.dll", "ws2_32.dll", "advapi32.dll", "bcrypt.dll", "userenv.dll", "bcryptprimitives.dll"]
        .contains(&n.as_str())
        || n.starts_with("api-ms-win-")
}

#[test]
fn win64_exports_the_fmi_functions_of_linux64_and_imports_only_system_dlls() {
    let dir = tempfile::tempdir().unwrap();
    for model in MODELS {
        let dll = unpack(model, "win64", "dll", dir.path());
        let so = unpack(model, "linux64", "so", dir.path());
        let pe = objdump(&["-p"], &dll);
        let exports_table = pe.split("[Ordinal/Name Pointer] Table").nth(1).expect("an export name table");
        let exports_table = exports_table.split("\n\n").next().unwrap();
        let all_exports: Vec<&str> = exports_table.lines().filter_map(|l| l.split_whitespace().last()).collect();
        let dll_fmi = fmi_exports(exports_table);
        let so_fmi = fmi_exports(&objdump(&["-T"], &so));
        let cs = so_fmi.iter().filter(|n| CO_SIMULATION_ONLY_OR_COMMON.contains(&n.as_str())).count();
        assert_eq!(cs, 34, "{model}: linux64 lacks some of the 34 FMI 2.0 CS functions: {so_fmi:?}");
        assert_eq!(dll_fmi, so_fmi, "{model}: win64 and linux64 export different FMI functions");
        let others: Vec<&&str> = all_exports.iter().filter(|n| !n.starts_with("fmi2") && !n.starts_with("fmi3")).collect();
        assert!(others.is_empty(), "{model}: win64 exports more than the FMI functions: {others:?}");
        let imports: Vec<&str> = pe.lines().filter_map(|l| l.trim().strip_prefix("DLL Name: ")).collect();
        assert!(!imports.is_empty(), "{model}: no import table in objdump -p");
        let foreign: Vec<&&str> = imports.iter().filter(|d| !system_dll(d)).collect();
        assert!(foreign.is_empty(), "{model}: win64 needs DLLs Windows does not ship: {foreign:?}");
    }
}

/// The closed loop's record: per communication point phi, theta, psi, tau1, tau2.
fn parse_loop(text: &str) -> Vec<[f64; 5]> {
    text.lines()
        .map(|l| {
            let words: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(words.len(), 6, "bad line {l:?}");
            let mut row = [0.0; 5];
            for (x, w) in row.iter_mut().zip(&words[1..]) {
                *x = f64::from_bits(u64::from_str_radix(w, 16).expect("hex bits"));
            }
            row
        })
        .collect()
}

/// The master's arguments after the two libraries: GUIDs, law, h, steps and the value references
/// from the packed model descriptions.
fn master_args() -> Vec<String> {
    let (plant, ctrl) = (common::plant(), common::controller());
    let vr = |fmu: &common::Fmu, name: &str| fmu.vars.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{}: no {name}", fmu.model)).vr.to_string();
    let mut args = vec![plant.guid.clone(), ctrl.guid.clone(), "2".into(), format!("{H}"), STEPS.to_string(), vr(ctrl, "law")];
    for name in ["phi", "theta", "psi", "p", "q", "r", "alpha"] {
        args.extend([vr(plant, name), vr(ctrl, name)]);
    }
    for name in ["tau1", "tau2"] {
        args.extend([vr(ctrl, name), vr(plant, name)]);
    }
    args
}

fn master_source() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("c").join("closed_loop.c")
}

fn compile(cc: &str, out: &Path, libs: &[&str]) {
    output(Command::new(cc).args(["-O2", "-std=c99", "-Wall", "-Wextra", "-Werror", "-o"]).arg(out).arg(master_source()).args(libs));
}

fn wine() -> (String, PathBuf) {
    let wine = std::env::var("WINE").unwrap_or_else(|_| "/usr/lib/wine/wine64".into());
    assert!(Path::new(&wine).exists(), "no wine at {wine}: run cargo xtask test, which installs wine64 (or set WINE)");
    let prefix = std::env::var_os("WINEPREFIX")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target").join("wine"));
    (wine, prefix)
}

#[test]
fn win64_closed_loop_under_wine_matches_linux64_and_the_rust_loop() {
    let dir = tempfile::tempdir().unwrap();
    let args = master_args();

    let native = dir.path().join("closed_loop");
    compile("cc", &native, &["-ldl"]);
    let libs: Vec<PathBuf> = MODELS.iter().map(|m| unpack(m, "linux64", "so", dir.path())).collect();
    let linux = parse_loop(&output(Command::new(&native).args(&libs).args(&args)));

    let mingw = std::env::var("MINGW_CC").unwrap_or_else(|_| "x86_64-w64-mingw32-gcc".into());
    let exe = dir.path().join("closed_loop.exe");
    compile(&mingw, &exe, &[]);
    let dlls: Vec<PathBuf> = MODELS.iter().map(|m| unpack(m, "win64", "dll", dir.path())).collect();
    let (wine, prefix) = wine();
    let started = std::time::Instant::now();
    let win_out = output(Command::new(&wine).arg(&exe).args(&dlls).args(&args).env("WINEPREFIX", &prefix).env("WINEDEBUG", "-all"));
    eprintln!("win64 loop under wine: {:.2} s", started.elapsed().as_secs_f64());
    // Windows' C runtime writes text-mode stdout: \r\n line ends.
    let windows = parse_loop(&win_out.replace('\r', ""));

    assert_eq!(linux.len(), STEPS + 1, "linux64 loop stopped early");
    assert_eq!(windows.len(), STEPS + 1, "win64 loop stopped early");

    // The native master is the Rust closed loop, through the C ABI: bit for bit.
    let rust = Scenario::paper(2, H, STEPS as f64 * H).run().expect("the Rust closed loop runs");
    assert_eq!(rust.len(), STEPS + 1);
    for (k, (c, r)) in linux.iter().zip(&rust).enumerate() {
        let want = [r.x.phi, r.x.theta, r.x.psi, r.u.tau1, r.u.tau2];
        assert!(c.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "step {k}: C master {c:?}, Rust loop {want:?}");
    }

    let (mut worst, mut at, mut differing) = (0.0f64, 0, 0);
    for (k, (l, w)) in linux.iter().zip(&windows).enumerate() {
        differing += usize::from(l != w);
        for i in 0..3 {
            let d = (l[i] - w[i]).abs();
            assert!(d.is_finite(), "step {k}: angle {i} not finite: linux64 {l:?}, win64 {w:?}");
            if d > worst {
                (worst, at) = (d, k);
            }
        }
    }
    eprintln!("win64 vs linux64: largest angle difference {worst:.3e} rad (step {at}), {differing} of {} points not bit-identical", STEPS + 1);
    assert!(worst <= ANGLE_TOLERANCE, "win64 angles differ from linux64 by {worst:e} rad at step {at}");
    // And the loop is the one that matters: law 2 brings all three angles to the target.
    let last = windows.last().unwrap();
    for (i, target) in [std::f64::consts::FRAC_PI_6, std::f64::consts::FRAC_PI_3, std::f64::consts::FRAC_PI_2].iter().enumerate() {
        assert!((last[i] - target).abs() < 0.02 * target, "win64: angle {i} ends at {} (target {target})", last[i]);
    }
}
