//! The FMUs' other platforms, checked from x86_64 Linux where `cargo xtask dist` builds them all:
//!
//! - binaries/linux64 and aarch64-linux reference no glibc symbol version newer than 2.17
//!   (Rust's own minimum), so they load on RHEL 8, Ubuntu 20.04 or Debian 11 and not only where
//!   they were built;
//! - binaries/win64 exports exactly the FMI functions of linux64 (FMI 2.0 CS and ME, FMI 3.0;
//!   the 34 of FMI 2.0 CS among them) and nothing else, and imports only DLLs
//!   every Windows has (no libgcc, libwinpthread or Rust runtime DLL beside it);
//! - the macOS libraries, which cannot run here, are checked statically: darwin64 is a universal
//!   binary of x86_64 and arm64 whose two slices are the x86_64-darwin and aarch64-darwin
//!   libraries of the FMI 3.0 archive; each exports exactly the FMI functions of linux64, loads
//!   no library but libSystem and declares macOS 11.0 as its minimum;
//! - the C master tests/c/closed_loop.c runs the paper's scenario under law 2 natively through
//!   linux64, under wine through the win64 DLLs (cross-compiled with MinGW-w64) and under qemu
//!   through the aarch64 libraries (cross-compiled with gcc-aarch64-linux-gnu): the angles agree
//!   within 1e-9 rad (the platforms' libm differ in the last bits), and the native run equals
//!   the Rust closed loop (src/closed_loop.rs) bit for bit;
//! - an FMU state serialized on each of linux64, win64 and aarch64 restores on the other two,
//!   and the runs go on within 1e-9 rad of the uninterrupted one (docs/state-format.md).
//!
//! `cargo xtask test` installs wine64, MinGW-w64, qemu-user and gcc-aarch64-linux-gnu and sets
//! WINE, WINEPREFIX, MINGW_CC, QEMU_AARCH64, AARCH64_SYSROOT and AARCH64_CC.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod common;

use spherical_hsmc::closed_loop::Scenario;
use std::path::{Path, PathBuf};
use std::process::Command;

const MODELS: [&str; 2] = ["SphericalRobot", "HsmcController"];
/// Every FMU dist packs (the arc experiment's two beside them).
const ALL_MODELS: [&str; 4] = ["SphericalRobot", "HsmcController", "PlanarMotion", "ArcGuidance"];
/// Rust's minimum glibc for x86_64-unknown-linux-gnu.
const GLIBC_MAX: (u32, u32) = (2, 17);
/// The paper's scenario (Section 6) at 1 ms for 3 s, as xtask/src/reference.rs writes it.
const H: f64 = 1e-3;
const STEPS: usize = 3000;
/// How far the win64 angles may be from the linux64 ones [rad]: the two C libraries' sin, cos,
/// atan2 and hypot differ in the last bits, which the loop carries along.
const ANGLE_TOLERANCE: f64 = 1e-9;

/// The bytes of binaries/<platform>/<Model>.<ext> of the packed FMU: the FMI 2.0 archive for
/// its platform names (linux64, win64, darwin64), the FMI 3.0 one for its tuples (aarch64-linux,
/// x86_64-darwin, ...).
fn library(model: &str, platform: &str, ext: &str) -> Vec<u8> {
    let fmi3 = platform.contains('-');
    let dir = if fmi3 { common::fmu_dir().join("fmi3") } else { common::fmu_dir() };
    let path = dir.join(format!("{model}.fmu"));
    let file = std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e} (run cargo xtask dist)", path.display()));
    let mut zip = zip::ZipArchive::new(file).expect("a zip archive");
    common::archive_entry(&mut zip, &path, &format!("binaries/{platform}/{model}.{ext}"))
}

/// [`library`], written into `dir` (under a folder of the platform's name: the platforms' files
/// share their names).
fn unpack(model: &str, platform: &str, ext: &str, dir: &Path) -> PathBuf {
    let out = dir.join(platform).join(format!("{model}.{ext}"));
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    std::fs::write(&out, library(model, platform, ext)).unwrap();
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
fn linux64_and_aarch64_reference_glibc_2_17_at_most() {
    let dir = tempfile::tempdir().unwrap();
    for (model, platform) in ALL_MODELS.iter().flat_map(|m| [(*m, "linux64"), (*m, "aarch64-linux")]) {
        let so = unpack(model, platform, "so", dir.path());
        let elf = std::fs::read(&so).unwrap();
        let arch = object::Object::architecture(&object::File::parse(&*elf).unwrap());
        let want = if platform == "linux64" { object::Architecture::X86_64 } else { object::Architecture::Aarch64 };
        assert_eq!(arch, want, "{model}: {platform} is built for another architecture");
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
        eprintln!("{model}: {platform} references GLIBC_{}.{} at most ({} versioned symbols)", newest.0, newest.1, versions.len());
        assert!(newest <= GLIBC_MAX, "{model}: {platform} needs GLIBC_{}.{} (newer than 2.17):\n{dump}", newest.0, newest.1);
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

/// The platforms the C master runs the libraries of here: natively, under wine, under qemu.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Platform {
    Linux64,
    Win64,
    Aarch64,
}

const PLATFORMS: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Aarch64];

fn env_or(var: &str, default: &str) -> String {
    std::env::var(var).unwrap_or_else(|_| default.into())
}

impl Platform {
    /// The binary folder of the archives (FMI 2.0's name, FMI 3.0's tuple for aarch64) and the
    /// library extension.
    fn folder(self) -> (&'static str, &'static str) {
        match self {
            Platform::Linux64 => ("linux64", "so"),
            Platform::Win64 => ("win64", "dll"),
            Platform::Aarch64 => ("aarch64-linux", "so"),
        }
    }

    /// The C compiler that builds the master for this platform, and the libraries it links.
    fn compiler(self) -> (String, &'static [&'static str]) {
        match self {
            Platform::Linux64 => ("cc".into(), &["-ldl"]),
            Platform::Win64 => (env_or("MINGW_CC", "x86_64-w64-mingw32-gcc"), &[]),
            Platform::Aarch64 => (env_or("AARCH64_CC", "aarch64-linux-gnu-gcc"), &["-ldl"]),
        }
    }

    /// The command that runs this platform's program `exe` here.
    fn command(self, exe: &Path) -> Command {
        match self {
            Platform::Linux64 => Command::new(exe),
            Platform::Win64 => {
                let wine = env_or("WINE", "/usr/lib/wine/wine64");
                assert!(Path::new(&wine).exists(), "no wine at {wine}: run cargo xtask test, which installs wine64 (or set WINE)");
                let prefix = std::env::var_os("WINEPREFIX")
                    .map(PathBuf::from)
                    .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target").join("wine"));
                let mut cmd = Command::new(wine);
                cmd.arg(exe).env("WINEPREFIX", prefix).env("WINEDEBUG", "-all");
                cmd
            }
            Platform::Aarch64 => {
                let qemu = env_or("QEMU_AARCH64", "/usr/bin/qemu-aarch64");
                assert!(Path::new(&qemu).exists(), "no qemu at {qemu}: run cargo xtask test, which installs qemu-user (or set QEMU_AARCH64)");
                let mut cmd = Command::new(qemu);
                cmd.arg("-L").arg(env_or("AARCH64_SYSROOT", "/usr/aarch64-linux-gnu")).arg(exe);
                cmd
            }
        }
    }
}

/// The C master built for one platform, with that platform's libraries of the two FMUs.
struct Master {
    platform: Platform,
    exe: PathBuf,
    libs: Vec<PathBuf>,
}

impl Master {
    fn new(platform: Platform, dir: &Path) -> Master {
        let (folder, ext) = platform.folder();
        let exe = dir.join(folder).join("closed_loop.exe");
        std::fs::create_dir_all(exe.parent().unwrap()).unwrap();
        let (cc, libs) = platform.compiler();
        output(Command::new(cc).args(["-O2", "-std=c99", "-Wall", "-Wextra", "-Werror", "-o"]).arg(&exe).arg(master_source()).args(libs));
        let libs = MODELS.iter().map(|m| unpack(m, folder, ext, dir)).collect();
        Master { platform, exe, libs }
    }

    /// The paper's scenario under law 2 (with `extra`: save or restore a state, closed_loop.c).
    fn run(&self, extra: &[&str]) -> Vec<[f64; 5]> {
        let started = std::time::Instant::now();
        let out = output(self.platform.command(&self.exe).args(&self.libs).args(master_args()).args(extra));
        eprintln!("{:?} loop {extra:?}: {:.2} s", self.platform, started.elapsed().as_secs_f64());
        // Windows' C runtime writes text-mode stdout: \r\n line ends.
        parse_loop(&out.replace('\r', ""))
    }
}

/// The largest angle difference between two records of the same points, where it is, and how
/// many points differ in any bit.
fn compare(a: &[[f64; 5]], b: &[[f64; 5]]) -> (f64, usize, usize) {
    assert_eq!(a.len(), b.len(), "the records cover different points");
    let (mut worst, mut at, mut differing) = (0.0f64, 0, 0);
    for (k, (l, w)) in a.iter().zip(b).enumerate() {
        differing += usize::from(l != w);
        for i in 0..3 {
            let d = (l[i] - w[i]).abs();
            assert!(d.is_finite(), "point {k}: angle {i} not finite: {l:?} against {w:?}");
            if d > worst {
                (worst, at) = (d, k);
            }
        }
    }
    (worst, at, differing)
}

/// The loop of `platform` agrees with linux64 within [`ANGLE_TOLERANCE`], and law 2 brings all
/// three angles to the target in it.
fn assert_matches_linux64(platform: Platform) {
    let dir = tempfile::tempdir().unwrap();
    let linux = Master::new(Platform::Linux64, dir.path()).run(&[]);
    let other = Master::new(platform, dir.path()).run(&[]);
    assert_eq!(linux.len(), STEPS + 1, "linux64 loop stopped early");
    assert_eq!(other.len(), STEPS + 1, "{platform:?} loop stopped early");
    let (worst, at, differing) = compare(&linux, &other);
    eprintln!("{platform:?} vs linux64: largest angle difference {worst:.3e} rad (step {at}), {differing} of {} points not bit-identical", STEPS + 1);
    assert!(worst <= ANGLE_TOLERANCE, "{platform:?} angles differ from linux64 by {worst:e} rad at step {at}");
    let last = other.last().unwrap();
    for (i, target) in [std::f64::consts::FRAC_PI_6, std::f64::consts::FRAC_PI_3, std::f64::consts::FRAC_PI_2].iter().enumerate() {
        assert!((last[i] - target).abs() < 0.02 * target, "{platform:?}: angle {i} ends at {} (target {target})", last[i]);
    }
}

#[test]
fn the_native_c_master_is_the_rust_closed_loop() {
    let dir = tempfile::tempdir().unwrap();
    let linux = Master::new(Platform::Linux64, dir.path()).run(&[]);
    // The native master is the Rust closed loop, through the C ABI: bit for bit.
    let rust = Scenario::paper(2, H, STEPS as f64 * H).run().expect("the Rust closed loop runs");
    assert_eq!(rust.len(), STEPS + 1);
    assert_eq!(linux.len(), STEPS + 1, "linux64 loop stopped early");
    for (k, (c, r)) in linux.iter().zip(&rust).enumerate() {
        let want = [r.x.phi, r.x.theta, r.x.psi, r.u.tau1, r.u.tau2];
        assert!(c.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits()), "step {k}: C master {c:?}, Rust loop {want:?}");
    }
}

#[test]
fn win64_closed_loop_under_wine_matches_linux64() {
    assert_matches_linux64(Platform::Win64);
}

#[test]
fn aarch64_closed_loop_under_qemu_matches_linux64() {
    assert_matches_linux64(Platform::Aarch64);
}

/// Where the loop is cut: a state taken mid-manoeuvre, with every part of both units' memory
/// (the plant's quaternion and sleeve, the controller's law state) away from its start.
const CUT: usize = STEPS / 2;

#[test]
fn fmu_states_move_between_linux64_win64_and_aarch64() {
    let dir = tempfile::tempdir().unwrap();
    let masters: Vec<Master> = PLATFORMS.iter().map(|&p| Master::new(p, dir.path())).collect();
    let reference = masters[0].run(&[]);
    assert_eq!(reference.len(), STEPS + 1);
    let cut = CUT.to_string();
    for saver in &masters {
        let file = dir.path().join(format!("{:?}.state", saver.platform));
        let file = file.to_str().unwrap();
        // Taking and serializing the states leaves the run as it was.
        let saved = saver.run(&["save", &cut, file]);
        let (worst, at, _) = compare(&reference, &saved);
        assert!(worst <= ANGLE_TOLERANCE, "{:?}: the run that saved its state is {worst:e} rad from linux64 at {at}", saver.platform);
        eprintln!("{:?} serialized its states at point {CUT}: {} bytes", saver.platform, std::fs::metadata(file).unwrap().len());
        for restorer in &masters {
            let resumed = restorer.run(&["restore", &cut, file]);
            assert_eq!(resumed.len(), STEPS + 1 - CUT, "{:?} did not go on from point {CUT} to the end", restorer.platform);
            if restorer.platform == saver.platform {
                // Restored where it was saved: the run goes on exactly as it went.
                assert!(resumed == saved[CUT..], "{:?}: its own state does not resume its run bit for bit", saver.platform);
            }
            let (worst, at, differing) = compare(&reference[CUT..], &resumed);
            eprintln!(
                "state of {:?} restored in {:?}: largest angle difference to linux64's uninterrupted run {worst:.3e} rad (point {}), {differing} of {} points not bit-identical",
                saver.platform,
                restorer.platform,
                CUT + at,
                resumed.len()
            );
            assert!(worst <= ANGLE_TOLERANCE, "state of {:?} restored in {:?}: {worst:e} rad from linux64 at point {}", saver.platform, restorer.platform, CUT + at);
        }
    }
}

// ---- macOS: built, and checked here without running --------------------------------------

/// The one library the macOS builds may load: the C library, libm, pthreads and the rest of the
/// system's API in one (zig links against its stubs of it).
const LIBSYSTEM: &str = "/usr/lib/libSystem.B.dylib";
/// What the linker itself defines in a dylib (with C's underscore taken off): `__mh_dylib_header`
/// and `___dso_handle`.
const LINKER_DEFINED: [&str; 2] = ["mh_dylib_header", "dso_handle"];
/// macOS 11.0 (Big Sur, the first for Apple silicon), as Mach-O encodes versions: xxxx.yy.zz.
const MACOS_MIN: u32 = 11 << 16;

/// The FMI functions the linux64 library of `model` exports.
fn linux64_fmi_exports(model: &str, dir: &Path) -> Vec<String> {
    fmi_exports(&objdump(&["-T"], &unpack(model, "linux64", "so", dir)))
}

/// One thin macOS library: a dylib for `cpu` that exports exactly `want` (the linux64 library's
/// FMI functions), loads only libSystem (every symbol it imports comes from there) and needs
/// macOS 11.0 at most.
fn check_macos_dylib(what: &str, bytes: &[u8], cpu: u32, want: &[String]) {
    use object::read::macho::{MachHeader, MachOFile64};
    use object::{macho, Endianness, Object};
    let file = MachOFile64::<Endianness>::parse(bytes).unwrap_or_else(|e| panic!("{what}: not a 64-bit Mach-O file: {e}"));
    let endian = file.endian();
    let header = file.macho_header();
    assert_eq!(header.cputype(endian), cpu, "{what}: built for another CPU");
    assert_eq!(header.filetype(endian), macho::MH_DYLIB, "{what}: not a dylib");
    // Mach-O symbol names carry C's leading underscore.
    let mut exports: Vec<String> = file
        .exports()
        .unwrap()
        .iter()
        .map(|e| String::from_utf8_lossy(e.name()).trim_start_matches('_').to_string())
        .collect();
    exports.sort();
    exports.dedup();
    // Every Mach-O dylib's linker defines these two: the image's own header, and the handle
    // C++ runtimes pass to __cxa_atexit. They are data, not functions.
    exports.retain(|name| !LINKER_DEFINED.contains(&name.as_str()));
    assert_eq!(exports, want, "{what}: exports other functions than linux64's FMI functions");
    let (mut dylibs, mut minimum) = (Vec::new(), None);
    let mut commands = file.macho_load_commands().unwrap();
    while let Some(command) = commands.next().unwrap() {
        if let Some(dylib) = command.dylib().unwrap() {
            dylibs.push(String::from_utf8_lossy(command.string(endian, dylib.dylib.name).unwrap()).into_owned());
        }
        if let Some(build) = command.build_version().unwrap() {
            assert_eq!(build.platform.get(endian), macho::PLATFORM_MACOS, "{what}: built for another Apple platform");
            minimum = Some(build.minos.get(endian));
        }
        if let object::read::macho::LoadCommandVariant::VersionMin(v) = command.variant().unwrap() {
            assert_eq!(v.cmd.get(endian), macho::LC_VERSION_MIN_MACOSX, "{what}: built for another Apple platform");
            minimum = Some(v.version.get(endian));
        }
    }
    assert_eq!(dylibs, [LIBSYSTEM], "{what}: loads other libraries than libSystem");
    let imports = file.imports().unwrap();
    assert!(!imports.is_empty(), "{what}: imports nothing (no C library?)");
    let foreign: Vec<String> = imports
        .iter()
        .filter(|i| i.library() != LIBSYSTEM.as_bytes())
        .map(|i| format!("{} from {:?}", String::from_utf8_lossy(i.name()), String::from_utf8_lossy(i.library())))
        .collect();
    assert!(foreign.is_empty(), "{what}: imports from elsewhere than libSystem: {foreign:?}");
    let minimum = minimum.unwrap_or_else(|| panic!("{what}: declares no minimum macOS version"));
    let version = format!("{}.{}.{}", minimum >> 16, (minimum >> 8) & 0xff, minimum & 0xff);
    eprintln!("{what}: {} FMI exports, loads {LIBSYSTEM} only ({} imports), needs macOS {version}", exports.len(), imports.len());
    assert_eq!(minimum, MACOS_MIN, "{what}: declares macOS {version} as its minimum, not 11.0");
}

#[test]
fn macos_libraries_are_universal_export_the_fmi_functions_and_load_only_libsystem() {
    use object::macho;
    use object::read::macho::{FatArch, MachOFatFile32};
    let dir = tempfile::tempdir().unwrap();
    for model in ALL_MODELS {
        let want = linux64_fmi_exports(model, dir.path());
        let fat = library(model, "darwin64", "dylib");
        let universal = MachOFatFile32::parse(&*fat).unwrap_or_else(|e| panic!("{model}: darwin64 is not a universal binary: {e}"));
        let mut arches = Vec::new();
        for arch in universal.arches() {
            let (name, tuple) = match arch.cputype() {
                macho::CPU_TYPE_X86_64 => ("x86_64", "x86_64-darwin"),
                macho::CPU_TYPE_ARM64 => ("arm64", "aarch64-darwin"),
                other => panic!("{model}: darwin64 has a slice for CPU type {other:#x}"),
            };
            arches.push(name);
            // FMI 2.0's universal binary and FMI 3.0's thin ones are the same code.
            let slice = arch.data(&*fat).unwrap();
            let thin = library(model, tuple, "dylib");
            assert!(slice == thin.as_slice(), "{model}: the {name} slice of darwin64 is not the {tuple} library");
            check_macos_dylib(&format!("{model} {tuple}"), &thin, arch.cputype(), &want);
        }
        arches.sort_unstable();
        assert_eq!(arches, ["arm64", "x86_64"], "{model}: darwin64 is not a universal binary of x86_64 and arm64");
    }
}
