//! The toolchains behind each platform of the FMUs (xtask/src/fmu.rs lists the platforms), set up
//! by the commands themselves:
//!
//! - linux64 is linked by zig against glibc 2.17 (Rust's own minimum), so the library loads on
//!   every distribution Rust runs on, not only on glibc 2.35 and later like a library linked
//!   against this machine's glibc. zig comes from PyPI's `ziglang` wheel (into target/tools/zig),
//!   cargo-zigbuild from crates.io (`cargo install --locked`, into target/tools/cargo-zigbuild);
//!   both pinned here, no root needed.
//! - win64 is cross-built for x86_64-pc-windows-gnu with Debian's `rustc-web` (a current rustc)
//!   and `rust-web-src` (the std sources, where `-Z build-std` looks for them), linked by MinGW-w64
//!   (`gcc-mingw-w64-x86-64`). std is built from source because no prebuilt Windows std for a
//!   current rustc installs from Debian (`libstd-rust-dev-windows` is 1.63, too old for the
//!   edition-2024 dependencies). Debian packages: installed as root, else one line saying how.
//! - aarch64 Linux and macOS (x86_64 and arm64) are linked by zig too (against glibc 2.17 for
//!   Linux; against zig's own stubs of libSystem for macOS, with no Apple SDK), with Debian's
//!   rustc-web building std from its sources (`-Z build-std`): rustup has no std for these targets
//!   here. For macOS both architectures are built in one cargo run and merged into one
//!   universal binary by [`universal`] (with the `fat-macho` crate). Not by cargo-zigbuild's own
//!   `universal2-apple-darwin`: it pairs the two architectures' libraries in the order cargo
//!   finishes them, so with several packages a slice can be another package's library (seen
//!   here with 0.25.0: SphericalRobot's arm64 slice was ArcGuidance's).
//! - wine64 runs the win64 DLLs in the tests (a prefix under target/wine, headless); qemu-user
//!   runs the aarch64 libraries in the tests, over Debian's aarch64 glibc (libc6-arm64-cross,
//!   which gcc-aarch64-linux-gnu, the tests' cross linker, brings).

use crate::setup::SystemNeed;
use crate::{cargo, run, target_dir};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The zig release cargo-zigbuild links with (PyPI `ziglang`).
const ZIGLANG: &str = "ziglang==0.16.0";
/// cargo-zigbuild, installed from crates.io with its lock file.
const CARGO_ZIGBUILD: (&str, &str) = ("cargo-zigbuild", "0.25.0");
/// The oldest glibc the Linux libraries are linked against (Rust's minimum for x86_64 and aarch64
/// Linux).
pub const GLIBC: &str = "2.17";
/// The oldest macOS the macOS libraries load on: 11.0 (Big Sur), the first release for Apple
/// silicon, for both architectures, so the universal binary has one minimum.
pub const MACOS_MIN: &str = "11.0";

/// The name of the macOS build: the two architectures of [`MACOS`], merged by [`universal`]
/// into target/universal2-apple-darwin/release (the folder name cargo-zigbuild uses).
pub const UNIVERSAL_MACOS: &str = "universal2-apple-darwin";
/// The macOS targets the universal binary is made of.
pub const MACOS: [&str; 2] = ["x86_64-apple-darwin", "aarch64-apple-darwin"];

/// Merges the macOS libraries `names` (file names, e.g. libspherical_robot.dylib) of the two
/// [`MACOS`] builds into universal binaries under target/universal2-apple-darwin/release, pairing
/// them by name.
pub fn universal(names: &[String]) -> Result<(), String> {
    let out = target_dir().join(UNIVERSAL_MACOS).join("release");
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    for name in names {
        let mut fat = fat_macho::FatWriter::new();
        for triple in MACOS {
            let thin = target_dir().join(triple).join("release").join(name);
            let bytes = std::fs::read(&thin).map_err(|e| format!("{}: {e}", thin.display()))?;
            fat.add(bytes).map_err(|e| format!("{}: {e}", thin.display()))?;
        }
        fat.write_to_file(out.join(name)).map_err(|e| format!("{}: {e}", out.join(name).display()))?;
    }
    Ok(())
}

/// How a platform's libraries are built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Build {
    /// Plain `cargo build --release` for the machine's own platform.
    Host,
    /// cargo-zigbuild for a Linux target, against glibc [`GLIBC`].
    Zig,
    /// Debian's rustc-web with `-Z build-std`, linked by MinGW-w64.
    BuildStd,
    /// cargo-zigbuild with Debian's rustc-web and `-Z build-std` (aarch64 Linux, macOS).
    ZigStd,
}

/// Debian's rustc (the `rustc-web` package) as `-Z build-std` needs it: new enough for the
/// project, with the std sources beside it.
const DEBIAN_RUSTC: &str = "/usr/bin/rustc";

fn version_of(program: &str) -> Option<(u32, u32)> {
    let out = Command::new(program).arg("--version").stderr(Stdio::null()).output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let mut parts = text.split_whitespace().nth(1)?.split('.');
    Some((parts.next()?.parse().ok()?, parts.next()?.parse().ok()?))
}

/// Debian's rustc-web and rust-web-src: rustc 1.85 or later (edition 2024) at /usr/bin/rustc,
/// and the std sources under its sysroot.
pub const RUSTC_WEB: SystemNeed = SystemNeed {
    what: "Debian's current rustc with the std sources (the win64, aarch64 Linux and macOS cross builds use -Z build-std)",
    debian: &["rustc-web", "rust-web-src"],
    present: || {
        version_of(DEBIAN_RUSTC).is_some_and(|v| v >= (1, 85))
            && Path::new("/usr/lib/rustlib/src/rust/library/std/Cargo.toml").exists()
    },
};

/// The MinGW-w64 linker for x86_64-pc-windows-gnu.
pub const MINGW: SystemNeed = SystemNeed {
    what: "the MinGW-w64 cross linker x86_64-w64-mingw32-gcc (win64 binaries)",
    debian: &["gcc-mingw-w64-x86-64"],
    present: || crate::setup::runs(MINGW_GCC, &["--version"]),
};

pub const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";

/// wine64, which runs the win64 DLLs under the tests.
pub const WINE64: SystemNeed = SystemNeed {
    what: "wine64 (the tests run the win64 DLLs under it)",
    debian: &["wine64"],
    present: || crate::setup::runs(WINE, &["--version"]),
};

pub const WINE: &str = "/usr/lib/wine/wine64";

/// The GNU cross toolchain for aarch64 Linux: it links the aarch64 test programs and brings
/// Debian's aarch64 glibc (libc6-arm64-cross, under [`AARCH64_SYSROOT`]) that qemu runs them on.
pub const AARCH64_GCC_NEED: SystemNeed = SystemNeed {
    what: "the aarch64 cross linker aarch64-linux-gnu-gcc and its glibc (the tests run the aarch64 libraries under qemu)",
    debian: &["gcc-aarch64-linux-gnu"],
    present: || crate::setup::runs(AARCH64_GCC, &["--version"]) && Path::new(AARCH64_SYSROOT).join("lib").join("ld-linux-aarch64.so.1").exists(),
};

pub const AARCH64_GCC: &str = "aarch64-linux-gnu-gcc";
pub const AARCH64_SYSROOT: &str = "/usr/aarch64-linux-gnu";

/// qemu-user, which runs aarch64 Linux programs on x86_64.
pub const QEMU_USER: SystemNeed = SystemNeed {
    what: "qemu-user (the tests run the aarch64 libraries under qemu-aarch64)",
    debian: &["qemu-user"],
    present: || crate::setup::runs(QEMU_AARCH64, &["--version"]),
};

pub const QEMU_AARCH64: &str = "/usr/bin/qemu-aarch64";

/// The system packages the builds in `builds` need.
pub fn needs(builds: &[Build]) -> Vec<&'static SystemNeed> {
    let mut needs = Vec::new();
    if builds.iter().any(|b| matches!(b, Build::Zig | Build::ZigStd)) {
        needs.push(&crate::setup::PYTHON_VENV);
    }
    if builds.iter().any(|b| matches!(b, Build::BuildStd | Build::ZigStd)) {
        needs.push(&RUSTC_WEB);
    }
    if builds.contains(&Build::BuildStd) {
        needs.push(&MINGW);
    }
    needs
}

fn tools() -> PathBuf {
    target_dir().join("tools")
}

/// The zig binary of the pinned `ziglang` wheel, installed into its own small venv on first use.
fn zig() -> Result<PathBuf, String> {
    let venv = tools().join("zig");
    let python = venv.join("bin").join("python");
    let stamp = venv.join("installed");
    if !python.exists() || std::fs::read_to_string(&stamp).ok().as_deref() != Some(ZIGLANG) {
        let base = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
        run(Command::new(&base).args(["-m", "venv", "--clear"]).arg(&venv))?;
        run(Command::new(&python).args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", ZIGLANG]))?;
        std::fs::write(&stamp, ZIGLANG).map_err(|e| e.to_string())?;
    }
    let code = "import ziglang, os; print(os.path.join(os.path.dirname(ziglang.__file__), 'zig'))";
    let out = Command::new(&python).args(["-c", code]).output().map_err(|e| e.to_string())?;
    let zig = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    if !zig.is_file() {
        return Err(format!("the ziglang wheel in {} has no zig binary", venv.display()));
    }
    Ok(zig)
}

/// target/tools/cargo-zigbuild/bin/cargo-zigbuild at the pinned version, installed on first use.
fn cargo_zigbuild() -> Result<PathBuf, String> {
    cargo_tool(CARGO_ZIGBUILD)
}

/// target/tools/NAME/bin/NAME: a cargo tool from crates.io at the pinned version (`cargo install
/// --locked`), installed on first use.
pub fn cargo_tool((name, version): (&str, &str)) -> Result<PathBuf, String> {
    let root = tools().join(name);
    let bin = root.join("bin").join(name);
    let installed = Command::new(&bin).arg("--version").output().ok();
    if !installed.is_some_and(|o| String::from_utf8_lossy(&o.stdout).contains(version)) {
        run(cargo().args(["install", "--locked", "--quiet", "--root"]).arg(&root).arg(format!("{name}@{version}")))?;
    }
    Ok(bin)
}

/// The cargo command that builds `packages` for `triple` as `build` says, and the folder the
/// libraries land in.
pub fn command(build: Build, triple: &str, packages: &[&str]) -> Result<(Command, PathBuf), String> {
    let (mut cmd, dir) = match build {
        Build::Host => {
            let mut cmd = cargo();
            cmd.args(["build", "--release"]);
            (cmd, target_dir().join("release"))
        }
        Build::Zig | Build::ZigStd => {
            let mut cmd = Command::new(cargo_zigbuild()?);
            cmd.current_dir(crate::root()).env("CARGO_ZIGBUILD_ZIG_PATH", zig()?).args(["zigbuild", "--release"]);
            if triple == UNIVERSAL_MACOS {
                cmd.args(["--target", MACOS[0], "--target", MACOS[1]]);
                // For Apple targets rustc strips with rust-objcopy, which Debian's rustc does not
                // ship; a std built from source has no debuginfo to strip.
                cmd.env("CARGO_PROFILE_RELEASE_STRIP", "none").env("MACOSX_DEPLOYMENT_TARGET", MACOS_MIN);
                // zig's Mach-O linker ignores the -exported_symbols_list rustc hands it (zig
                // 0.16 and 0.17 measured), so a macOS dylib would export every Rust symbol of
                // std and the crates: hidden visibility by default leaves only the #[no_mangle]
                // FMI functions exported. And the libc crate links libiconv for std, which
                // nothing here calls: -dead_strip_dylibs leaves libSystem the only library
                // loaded. tests/platforms.rs checks both.
                for arch in ["X86_64", "AARCH64"] {
                    cmd.env(format!("CARGO_TARGET_{arch}_APPLE_DARWIN_RUSTFLAGS"), "-Zdefault-visibility=hidden -Clink-arg=-Wl,-dead_strip_dylibs");
                }
            } else if triple.contains("-linux-gnu") {
                // cargo-zigbuild reads the glibc version to link against from the triple's suffix
                cmd.args(["--target", &format!("{triple}.{GLIBC}")]);
            } else {
                cmd.args(["--target", triple]);
            }
            if build == Build::ZigStd {
                cmd.env("RUSTC", DEBIAN_RUSTC)
                    // -Z build-std is unstable; Debian's rustc is a stable release built from source.
                    .env("RUSTC_BOOTSTRAP", "1")
                    .args(["-Z", "build-std=std,panic_abort"]);
            }
            (cmd, target_dir().join(triple).join("release"))
        }
        Build::BuildStd => {
            let mut cmd = cargo();
            let options = build_std(&mut cmd, triple, MINGW_GCC);
            cmd.args(["build", "--release"]).args(options);
            (cmd, target_dir().join(triple).join("release"))
        }
    };
    for p in packages {
        cmd.args(["-p", p]);
    }
    Ok((cmd, dir))
}

/// Sets up `cmd` (cargo) to build for `triple` with Debian's rustc, linked by the GNU cross
/// toolchain `cc` (MinGW-w64 for Windows, gcc-aarch64-linux-gnu for aarch64 Linux), and returns the
/// options that go after its subcommand.
pub fn build_std(cmd: &mut Command, triple: &str, cc: &str) -> [String; 4] {
    let var = triple.to_uppercase().replace('-', "_");
    cmd.env("RUSTC", DEBIAN_RUSTC)
        // -Z build-std is unstable; Debian's rustc is a stable release built from source.
        .env("RUSTC_BOOTSTRAP", "1")
        .env(format!("CARGO_TARGET_{var}_LINKER"), cc)
        // C code of dependencies (the tests' `fmi` importer) is compiled by the same toolchain.
        .env(format!("CC_{}", triple.replace('-', "_")), cc);
    ["-Z".into(), "build-std=std,panic_abort".into(), "--target".into(), triple.into()]
}

/// The wine prefix of the tests (target/wine), made once with `wineboot --init`, headless.
pub fn wine_prefix() -> Result<PathBuf, String> {
    let prefix = target_dir().join("wine");
    if !prefix.join("system.reg").exists() {
        std::fs::create_dir_all(&prefix).map_err(|e| e.to_string())?;
        let started = std::time::Instant::now();
        run(Command::new(WINE).args(["wineboot", "--init"]).env("WINEPREFIX", &prefix).env("WINEDEBUG", "-all"))?;
        // wineboot returns before its wineserver has written the registry; wait for it.
        run(Command::new("/usr/lib/wine/wineserver").arg("-w").env("WINEPREFIX", &prefix))?;
        eprintln!("xtask: wine prefix {} made in {:.1} s", prefix.display(), started.elapsed().as_secs_f64());
    }
    Ok(prefix)
}
