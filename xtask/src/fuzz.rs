//! Coverage-guided fuzzing of the FMI layer (issue 37): cargo-fuzz (libFuzzer) with
//! AddressSanitizer on the rustup toolchain, two targets: `state` (crafted FMU states) and
//! `calls` (random call sequences with random arguments, FMI 2.0 and 3.0, every interface). Its `-Z` flags (`-Zsanitizer=address` and the
//! coverage passes) are nightly-only; `RUSTC_BOOTSTRAP=1` lets the stable compiler take them, and
//! rustup's stable std ships the ASan runtime (librustc-stable_rt.asan.a): measured here, an
//! out-of-bounds read is reported. The target (fuzz/fuzz_targets/state.rs) feeds crafted FMU states
//! behind a valid frame to every model; the seed corpus is real states of every model and law,
//! written by fuzz/seeds.py through fmpy from the packed FMUs. `cargo xtask test` runs it for a
//! bounded time; `cargo xtask fuzz --seconds N` for as long as wanted.

use crate::{cross, root, run, target_dir};
use std::path::Path;
use std::process::Command;

/// cargo-fuzz, installed from crates.io with its lock file.
const CARGO_FUZZ: (&str, &str) = ("cargo-fuzz", "0.13.2");

/// Fuzzes each target for `seconds`: `state` from the seed corpus of real states, `calls` from
/// nothing. The corpora are kept in target/fuzz/corpus, so what a run finds seeds the next. A
/// finding fails with the path of its reproducer.
pub fn all(py: &Path, fmus: &Path, seconds: u64) -> Result<(), String> {
    let tool = cross::cargo_tool(CARGO_FUZZ)?;
    let dir = target_dir().join("fuzz");
    run(Command::new(py).current_dir(root()).arg("fuzz/seeds.py").arg(fmus).arg(dir.join("corpus").join("state")))?;
    for target in ["state", "calls"] {
        one(&tool, &dir, target, seconds)?;
    }
    Ok(())
}

fn one(tool: &Path, dir: &Path, target: &str, seconds: u64) -> Result<(), String> {
    let corpus = dir.join("corpus").join(target);
    let artifacts = dir.join("artifacts").join(target);
    std::fs::create_dir_all(&artifacts).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(&corpus).map_err(|e| e.to_string())?;
    let log = dir.join(format!("{target}.log"));
    let out = std::fs::File::create(&log).map_err(|e| format!("{}: {e}", log.display()))?;
    let mut cmd = Command::new(tool);
    cmd.current_dir(root().join("fuzz"))
        .args(["fuzz", "run", target])
        .arg(&corpus)
        .arg("--")
        .arg(format!("-max_total_time={seconds}"))
        .arg(format!("-artifact_prefix={}/", artifacts.display()))
        .arg("-print_final_stats=1")
        .env("RUSTC_BOOTSTRAP", "1")
        .env("CARGO_TARGET_DIR", dir.join("build"))
        .stdout(out.try_clone().map_err(|e| e.to_string())?)
        .stderr(out);
    eprintln!("xtask: fuzzing the {target} target for {seconds} s (log: {})", log.display());
    let status = cmd.status().map_err(|e| format!("{}: {e}", tool.display()))?;
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    let done = text.lines().filter(|l| l.contains("DONE") || l.starts_with("stat::number_of_executed_units") || l.starts_with("stat::new_units_added")).collect::<Vec<_>>().join("; ");
    if !status.success() {
        let tail: Vec<&str> = text.lines().rev().take(40).collect();
        eprintln!("{}", tail.into_iter().rev().collect::<Vec<_>>().join("\n"));
        return Err(format!("the fuzzer found an input that fails (reproducers in {}; log {})", artifacts.display(), log.display()));
    }
    println!("xtask: fuzz ({target} target, {seconds} s): no finding; {done}");
    Ok(())
}
