//! `cargo xtask bench`: dist (the FMUs the benchmarks load), the Rust benchmarks through the C ABI
//! (benches/fmu.rs, criterion), then the fmpy closed loop (benches/fmpy_loop.py) in the venv,
//! which reads the Rust figures from target/criterion for the FMU share of its wall time, then
//! the study's cases through the native batch master and through fmpy (benches/batch_master.py).

use crate::{batch, fmu, python, run, setup, target_dir};

pub fn bench(bench_args: &[String]) -> Result<(), String> {
    setup::ensure(&[&setup::C_COMPILER])?;
    let py = python::venv()?;
    let fmus = fmu::dist()?;
    run(setup::dev_cargo(&py)?.args(["bench", "--bench", "fmu", "--features", "bench", "--"]).args(bench_args))?;
    run(python::script(&py, "benches/fmpy_loop.py", &fmus).arg("--criterion").arg(target_dir().join("criterion")))?;
    let master = batch::build(&py)?;
    run(python::script(&py, "benches/batch_master.py", &fmus).arg("--batch-master").arg(master))
}
