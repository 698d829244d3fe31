//! The C-ABI suites (tests/abi_conformance.rs, abi_state.rs, abi_fuzz.rs, state_tables.rs,
//! replays.rs), cross-compiled for
//! x86_64-pc-windows-gnu and run under wine against the packed binaries/win64 DLLs (the suites
//! load win64 when built for Windows, tests/common/mod.rs). Run by `cargo xtask test`.
//!
//! wine 8.0 (Debian 12) has no bcryptprimitives.dll, which Rust's std imports for `ProcessPrng`
//! (the random keys of HashMap) in the test binaries; the FMU DLLs do not import it. A
//! one-function stand-in (tests/c/process_prng.c, over RtlGenRandom) is built beside them.

use crate::{cross, fmu, memcheck, run, setup};
use std::path::Path;
use std::process::Command;

/// The suites run under wine: those that load the binaries through tests/common (FMI 2.0's win64,
/// FMI 3.0's x86_64-windows): the conformance suites, every cell of the state tables and the
/// masters' call sequences.
const SUITES: &[&str] = &["abi_conformance", "abi_state", "abi_fuzz", "state_tables", "replays"];

pub fn abi_suites(py: &Path, fmus: &Path, prefix: &Path) -> Result<(), String> {
    let mut cargo = setup::dev_cargo(py)?;
    let mut options = vec!["--release".to_string()];
    options.extend(cross::build_std(&mut cargo, fmu::WIN64.triple));
    let options: Vec<&str> = options.iter().map(String::as_str).collect();
    let exes = memcheck::suite_executables(cargo, &options, SUITES)?;
    let deps = exes[0].parent().ok_or("test binary without a folder")?;
    let shim = crate::root().join("tests").join("c").join("process_prng.c");
    run(Command::new(cross::MINGW_GCC).args(["-shared", "-O2", "-o"]).arg(deps.join("bcryptprimitives.dll")).arg(&shim).arg("-ladvapi32"))?;
    // wine maps the Unix root to drive Z:, so the suites find the FMUs there.
    let fmu_dir = format!("Z:{}", fmus.display()).replace('/', "\\");
    for exe in &exes {
        let mut cmd = Command::new(cross::WINE);
        cmd.arg(exe).args(["--test-threads=1", "-q"]).env("WINEPREFIX", prefix).env("WINEDEBUG", "-all").env("FMU_DIR", &fmu_dir).env("ABI_FUZZ_CASES", "300");
        run(&mut cmd)?;
    }
    eprintln!("xtask: {} ABI suites pass under wine against the win64 DLLs", exes.len());
    Ok(())
}
