//! `cargo xtask bench`: dist (the FMUs the benchmarks load), the Rust benchmarks through the C ABI
//! (benches/fmu.rs, criterion), then the fmpy closed loop (benches/fmpy_loop.py) in the venv,
//! which reads the Rust figures from target/criterion for the FMU share of its wall time.

use crate::{cargo, fmu, python, root, run, target_dir};
use std::process::Command;

pub fn bench(bench_args: &[String]) -> Result<(), String> {
    let fmus = fmu::dist()?;
    run(cargo().args(["bench", "--bench", "fmu", "--"]).args(bench_args))?;
    let py = python::venv()?;
    let mut cmd = Command::new(&py);
    cmd.current_dir(root())
        .arg("benches/fmpy_loop.py")
        .arg("--fmu-dir")
        .arg(&fmus)
        .arg("--criterion")
        .arg(target_dir().join("criterion"));
    run(&mut cmd)
}
