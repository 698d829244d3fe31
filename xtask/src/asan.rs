//! The ABI suites under AddressSanitizer (issue 37), beside valgrind (memcheck.rs) and wine.
//!
//! rustup's stable toolchain takes `-Zsanitizer=address` under `RUSTC_BOOTSTRAP=1` and ships the
//! ASan runtime (the fuzzers use the same, xtask/src/fuzz.rs). The four FMU libraries are built
//! instrumented into target/asan (for the machine's own triple, so that build scripts and proc
//! macros stay plain), packed into target/asan/fmu as dist packs them (linux64 only), and the ABI
//! suites are built instrumented and run against them. std is not rebuilt with ASan (no
//! `-Z build-std`: rustup has no rust-src here), so its own code is not checked; every line of the
//! layer and the models is. An instrumented library needs the runtime's symbols from the test
//! executable, which is linked with --export-dynamic for it (without, dlopen fails on
//! `__asan_option_detect_stack_use_after_return`). LeakSanitizer runs with it, on by default.

use crate::{fmu, run, setup, target_dir};
use std::path::Path;

/// The suites valgrind runs (memcheck.rs): the packed FMUs through the C ABI, every cell of the
/// state tables, the real masters' call sequences.
const SUITES: [&str; 7] = ["abi_conformance", "abi_state", "abi_me", "abi_fmi3", "abi_fuzz", "state_tables", "replays"];

const TRIPLE: &str = "x86_64-unknown-linux-gnu";

pub fn abi_suites(py: &Path) -> Result<(), String> {
    let dir = target_dir().join("asan");
    // cargo, instrumented, for the machine's own triple, into target/asan; the same environment
    // for both builds, so that they share every dependency
    let instrumented = |subcommand: &str| -> Result<std::process::Command, String> {
        let mut cmd = setup::dev_cargo(py)?;
        cmd.args([subcommand, "--quiet", "--target", TRIPLE])
            .env("RUSTC_BOOTSTRAP", "1")
            .env("RUSTFLAGS", "-Zsanitizer=address -Clink-arg=-Wl,--export-dynamic")
            .env("CARGO_TARGET_DIR", &dir);
        Ok(cmd)
    };
    // the dev profile, as the suites are built: the libraries keep their debug assertions and
    // overflow checks (a panic there fails the suites)
    let mut build = instrumented("build")?;
    for p in fmu::packages() {
        build.args(["-p", p]);
    }
    let started = std::time::Instant::now();
    run(&mut build)?;
    let fmus = dir.join("fmu");
    fmu::pack_all(&fmus, &[fmu::LINUX64], &[dir.join(TRIPLE).join("debug")])?;
    let mut tests = instrumented("test")?;
    for s in SUITES {
        tests.args(["--test", s]);
    }
    run(tests.env("FMU_DIR", &fmus))?;
    eprintln!("xtask: {} C-ABI suites pass under AddressSanitizer ({:.0} s)", SUITES.len(), started.elapsed().as_secs_f64());
    Ok(())
}
