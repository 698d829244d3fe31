//! The C-ABI suites under valgrind memcheck: no invalid access, nothing definitely or indirectly
//! lost. Run by `cargo xtask test`, which makes sure valgrind is there first (xtask/src/setup.rs).

use crate::{run, setup};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The test binaries that drive the FMUs through the C ABI.
const SUITES: &[&str] = &["abi_conformance", "abi_state", "abi_fuzz", "abi_me", "abi_fmi3", "state_tables", "replays"];

pub fn test_executables(py: &Path) -> Result<Vec<PathBuf>, String> {
    // --workspace and the features as in `cargo xtask test`, so the features unify alike and the
    // binaries are reused.
    suite_executables(setup::dev_cargo(py)?, &["--workspace", "--features", setup::TEST_FEATURES], SUITES)
}

/// Builds the test binaries `suites` with `cargo` (a cargo command with its environment) and
/// `options` after `test --no-run`, and returns their executables.
pub fn suite_executables(mut cmd: Command, options: &[&str], suites: &[&str]) -> Result<Vec<PathBuf>, String> {
    cmd.args(["test", "--no-run", "--message-format=json"]).args(options);
    for s in suites {
        cmd.args(["--test", s]);
    }
    let out = cmd.stderr(Stdio::inherit()).output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err("cargo test --no-run failed".into());
    }
    let mut exes = Vec::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(line) else { continue };
        let name = msg["target"]["name"].as_str().unwrap_or("");
        if let (Some(exe), true) = (msg["executable"].as_str(), suites.contains(&name)) {
            exes.push(PathBuf::from(exe));
        }
    }
    if exes.len() != suites.len() {
        return Err(format!("found {} of the {} ABI test binaries", exes.len(), suites.len()));
    }
    Ok(exes)
}

/// Runs the suites `exes` ([`test_executables`]) under valgrind against the FMUs in `fmu_dir`.
/// No cargo runs here, so another thread may build meanwhile.
pub fn memcheck(exes: &[PathBuf], fmu_dir: &Path) -> Result<(), String> {
    for exe in exes {
        let mut cmd = Command::new("valgrind");
        // "possibly lost" is left out: libtest's own main-thread handle shows up as one such
        // block (docs/guarantees.md); definite and indirect leaks and every access error count.
        // tests/valgrind.supp: glibc's own dlopen scope array, nothing of the FMUs (the file says why).
        let supp = format!("--suppressions={}", crate::root().join("tests").join("valgrind.supp").display());
        cmd.args(["-q", "--leak-check=full", "--show-leak-kinds=definite,indirect", "--errors-for-leak-kinds=definite,indirect", "--error-exitcode=1"])
            .arg(supp)
            .arg(exe)
            .args(["--test-threads=1", "-q"])
            .env("FMU_DIR", fmu_dir)
            .env("ABI_FUZZ_CASES", "300");
        run(&mut cmd)?;
    }
    eprintln!("xtask: memcheck: {} ABI suites clean under valgrind", SUITES.len());
    Ok(())
}
