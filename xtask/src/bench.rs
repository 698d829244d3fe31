//! `cargo xtask bench`: dist (the FMUs the benchmarks load), the Rust benchmarks through the C ABI
//! (benches/fmu.rs, criterion), then the fmpy closed loop (benches/fmpy_loop.py) in the venv,
//! which reads the Rust figures from target/criterion for the FMU share of its wall time.

use crate::{fmu, python, run, setup, target_dir};

pub fn bench(bench_args: &[String]) -> Result<(), String> {
    setup::ensure(&[&setup::C_COMPILER])?;
    let py = python::venv()?;
    let fmus = fmu::dist()?;
    run(setup::dev_cargo(&py)?.args(["bench", "--bench", "fmu", "--"]).args(bench_args))?;
    run(python::script(&py, "benches/fmpy_loop.py", &fmus).arg("--criterion").arg(target_dir().join("criterion")))
}
