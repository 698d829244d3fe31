//! What `cargo xtask test` and `cargo xtask study` need beyond Rust and Python, set up by the
//! commands themselves so that a fresh machine needs nothing by hand.
//!
//! - From PyPI, into the venv (python/requirements.txt): libclang (the `libclang` wheel) for
//!   bindgen in the `fmi` importer, and TBB (the `tbb` wheel) for ecospy. No root needed.
//! - System packages only where nothing else will do (valgrind for the memcheck run, Python's venv
//!   module on a Debian Python): checked first, before any long build. Missing ones are installed
//!   with apt-get when the command runs as root; otherwise the command stops at once with one line
//!   that says exactly what to run.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A system package the commands cannot get from cargo or pip.
pub struct SystemNeed {
    /// What it is for, in the one-line message.
    pub what: &'static str,
    /// The Debian packages that bring it.
    pub debian: &'static [&'static str],
    /// Whether it is present on this machine.
    pub present: fn() -> bool,
}

pub fn runs(program: &str, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn base_python() -> String {
    std::env::var("PYTHON").unwrap_or_else(|_| "python3".into())
}

/// valgrind, for the memcheck run of the C-ABI suites (xtask/src/memcheck.rs).
pub const VALGRIND: SystemNeed = SystemNeed {
    what: "valgrind (memcheck of the C-ABI suites)",
    debian: &["valgrind"],
    present: || runs("valgrind", &["--version"]),
};

/// Python 3 with its venv module and ensurepip (Debian splits them into python3-venv).
pub const PYTHON_VENV: SystemNeed = SystemNeed {
    what: "Python 3 with the venv module (the pinned packages go into target/venv)",
    debian: &["python3", "python3-venv"],
    present: || runs(&base_python(), &["-c", "import venv, ensurepip"]),
};

/// A C compiler and the C library's headers: the `fmi` importer's build script compiles a small
/// C file, and bindgen reads the FMI headers against them.
pub const C_COMPILER: SystemNeed = SystemNeed {
    what: "a C compiler with the C library headers (cc, libc6-dev)",
    debian: &["gcc", "libc6-dev"],
    present: || runs("cc", &["-print-file-name=include"]) && Path::new("/usr/include/stdlib.h").exists(),
};

/// A C++ compiler: libFuzzer, which cargo xtask test's fuzzer links, is C++ built from source
/// (libfuzzer-sys).
pub const CXX_COMPILER: SystemNeed = SystemNeed {
    what: "a C++ compiler (c++; the fuzzer's libFuzzer is built from source)",
    debian: &["g++"],
    present: || runs("c++", &["--version"]),
};

/// What to do about the missing needs: nothing, install these Debian packages, or stop with this line.
#[derive(Debug, PartialEq)]
enum Plan {
    Nothing,
    Install(Vec<&'static str>),
    Stop(String),
}

fn plan(missing: &[&SystemNeed], is_root: bool, has_apt: bool) -> Plan {
    if missing.is_empty() {
        return Plan::Nothing;
    }
    let mut packages: Vec<&'static str> = Vec::new();
    for p in missing.iter().flat_map(|n| n.debian.iter().copied()) {
        if !packages.contains(&p) {
            packages.push(p);
        }
    }
    if is_root && has_apt {
        return Plan::Install(packages);
    }
    let what: Vec<&str> = missing.iter().map(|n| n.what).collect();
    let sudo = if is_root { "" } else { "sudo " };
    Plan::Stop(format!(
        "missing {}: run `{sudo}apt-get install -y {}` (or your system's equivalent), then run this command again",
        what.join(" and "),
        packages.join(" ")
    ))
}

#[cfg(unix)]
fn is_root() -> bool {
    // SAFETY: geteuid has no preconditions and cannot fail.
    unsafe { libc::geteuid() == 0 }
}

/// Elsewhere (Windows) there is no apt-get to run as root: a missing need is one line to act on.
#[cfg(not(unix))]
fn is_root() -> bool {
    false
}

/// Makes sure every need is present: installs the missing ones as root with apt-get, or fails
/// with one line naming the command to run. Call it before any long build.
pub fn ensure(needs: &[&SystemNeed]) -> Result<(), String> {
    let missing: Vec<&SystemNeed> = needs.iter().copied().filter(|n| !(n.present)()).collect();
    match plan(&missing, is_root(), runs("apt-get", &["--version"])) {
        Plan::Nothing => Ok(()),
        Plan::Stop(line) => Err(line),
        Plan::Install(packages) => {
            eprintln!("xtask: installing the system packages {} (running as root)", packages.join(" "));
            let quiet = |c: &mut Command| {
                c.env("DEBIAN_FRONTEND", "noninteractive");
            };
            let mut update = Command::new("apt-get");
            update.args(["update", "-qq"]);
            quiet(&mut update);
            crate::run(&mut update)?;
            let mut install = Command::new("apt-get");
            install.args(["install", "-y", "-qq", "--no-install-recommends"]).args(&packages);
            quiet(&mut install);
            crate::run(&mut install)?;
            match missing.iter().find(|n| !(n.present)()) {
                Some(n) => Err(format!("{} is still missing after `apt-get install {}`", n.what, packages.join(" "))),
                None => Ok(()),
            }
        }
    }
}

/// What bindgen (in the `fmi` dev-dependency) needs to build: libclang from the venv's `libclang`
/// wheel, and the C compiler's own include folder for the builtin headers (stddef.h) that the
/// wheel does not carry.
pub fn bindgen_env(py: &Path) -> Result<[(&'static str, String); 2], String> {
    Ok([
        ("LIBCLANG_PATH", libclang_dir(py)?.display().to_string()),
        ("BINDGEN_EXTRA_CLANG_ARGS", format!("-isystem{}", compiler_include()?.display())),
    ])
}

/// `cargo` with [`bindgen_env`]. Every cargo call that builds the tests goes through here, so the
/// build script sees the same environment each time and is not rerun.
/// The root package's features of the native test run: the independent importer's test and the
/// benchmarks (Cargo.toml, [features]).
pub const TEST_FEATURES: &str = "spherical-hsmc/importer,spherical-hsmc/bench";

pub fn dev_cargo(py: &Path) -> Result<Command, String> {
    let mut cmd = crate::cargo();
    cmd.envs(bindgen_env(py)?);
    Ok(cmd)
}

/// target/cargo-env.sh: the same environment for a shell, so that plain `cargo test` works
/// after `. target/cargo-env.sh` (README, "Setting up").
pub fn write_cargo_env(py: &Path) -> Result<PathBuf, String> {
    let path = crate::target_dir().join("cargo-env.sh");
    let mut text = String::from("# Written by cargo xtask test (xtask/src/setup.rs): what bindgen needs for plain `cargo test`.\n");
    for (k, v) in bindgen_env(py)? {
        text += &format!("export {k}='{v}'\n");
    }
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

fn stdout_of(cmd: &mut Command) -> Result<String, String> {
    let out = cmd.stderr(Stdio::inherit()).output().map_err(|e| format!("{:?}: {e}", cmd.get_program()))?;
    if !out.status.success() {
        return Err(format!("{:?} failed ({})", cmd, out.status));
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn libclang_dir(py: &Path) -> Result<PathBuf, String> {
    let code = "import clang, os; print(os.path.join(os.path.dirname(clang.__file__), 'native'))";
    let dir = PathBuf::from(stdout_of(Command::new(py).args(["-c", code]))?);
    if !dir.is_dir() {
        return Err(format!("the venv's libclang wheel has no {}", dir.display()));
    }
    Ok(dir)
}

/// The C compiler's multiarch name (x86_64-linux-gnu on Debian's x86_64): the folder of
/// /usr/include with the platform's own headers.
pub fn multiarch() -> Result<String, String> {
    stdout_of(Command::new("cc").arg("-print-multiarch"))
}

fn compiler_include() -> Result<PathBuf, String> {
    let dir = PathBuf::from(stdout_of(Command::new("cc").arg("-print-file-name=include"))?);
    if !dir.join("stddef.h").exists() {
        return Err(format!("the C compiler's include folder {} has no stddef.h", dir.display()));
    }
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: SystemNeed = SystemNeed { what: "a tool", debian: &["pkg-a"], present: || false };
    const B: SystemNeed = SystemNeed { what: "b tool", debian: &["pkg-a", "pkg-b"], present: || false };

    #[test]
    fn nothing_missing_needs_nothing() {
        assert_eq!(plan(&[], false, false), Plan::Nothing);
    }

    #[test]
    fn root_with_apt_installs_each_package_once() {
        assert_eq!(plan(&[&A, &B], true, true), Plan::Install(vec!["pkg-a", "pkg-b"]));
    }

    #[test]
    fn a_user_without_root_gets_one_line_with_the_command() {
        let Plan::Stop(line) = plan(&[&A, &B], false, true) else { panic!("expected a stop") };
        assert!(!line.contains('\n'), "{line}");
        assert!(line.contains("sudo apt-get install -y pkg-a pkg-b"), "{line}");
        assert!(line.contains("a tool and b tool"), "{line}");
    }

    #[test]
    fn root_without_apt_stops_too() {
        let Plan::Stop(line) = plan(&[&A], true, false) else { panic!("expected a stop") };
        assert!(line.contains("`apt-get install -y pkg-a`"), "{line}");
    }
}
