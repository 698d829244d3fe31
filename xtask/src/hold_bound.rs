//! `cargo xtask hold-bound`: what any law could hold over the end of issue 5 (c)'s runs
//! (study/hold_bound.py; a model study, no FMU).

use crate::{python, target_dir};

#[derive(clap::Args)]
pub struct Options {
    /// Number of cases (the first N of the Monte Carlo sampler's seed).
    #[arg(long, default_value_t = 200)]
    runs: u32,
    /// Seed of the Monte Carlo sampler.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Window starts t0 [s], comma-separated; each window ends at 10 s.
    #[arg(long, default_value = "8,6,4,2")]
    starts: String,
    /// Bound on the acceleration across u [rad/s2] (default: law 2's dither at its default cap).
    #[arg(long, default_value_t = 0.021)]
    authority: f64,
    /// Disturbance amplitudes as a fraction of the paper's bounds.
    #[arg(long, default_value_t = 1.0)]
    disturbance_scale: f64,
    /// Each disturbance's amplitude: its bound or a uniform fraction of it.
    #[arg(long, default_value = "bound", value_parser = ["bound", "uniform"])]
    amplitudes: String,
}

pub fn run(o: &Options) -> Result<(), String> {
    let py = python::venv()?;
    let mut cmd = python::model_script(&py, "study/hold_bound.py");
    cmd.arg("--out")
        .arg(target_dir().join("study"))
        .args(["--runs", &o.runs.to_string(), "--seed", &o.seed.to_string(), "--starts", &o.starts])
        .args(["--authority", &o.authority.to_string(), "--disturbance-scale", &o.disturbance_scale.to_string()])
        .args(["--amplitudes", &o.amplitudes]);
    crate::run(&mut cmd)
}
