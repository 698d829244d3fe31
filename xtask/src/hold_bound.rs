//! `cargo xtask hold-bound`: what any law could hold over the end of issue 5 (c)'s runs
//! (study/hold_bound.py; a model study, no FMU).

use crate::{python, target_dir};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Options {
    /// Number of cases (the first N of the Monte Carlo sampler's seed).
    #[arg(long, default_value_t = 200)]
    runs: u32,
    /// Seed of the Monte Carlo sampler.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Window starts t0 [s], comma-separated; each window ends at --end.
    #[arg(long, default_value = "8,6,4,2")]
    starts: String,
    /// End of every window [s]: the Monte Carlo's 10 s, or later for a hold that must last.
    #[arg(long, default_value_t = 10.0)]
    end: f64,
    /// Bound on the acceleration across u [rad/s2] (default: law 2's dither at its base cap, |kappa| A b / 2).
    #[arg(long, default_value_t = 0.051)]
    authority: f64,
    /// Buy the authority across u with band, as a roll/push dither does, instead of --authority.
    #[arg(long)]
    dither: bool,
    /// Disturbance amplitudes as a fraction of the paper's bounds.
    #[arg(long, default_value_t = 1.0)]
    disturbance_scale: f64,
    /// Each disturbance's amplitude: its bound or a uniform fraction of it.
    #[arg(long, default_value = "bound", value_parser = ["bound", "uniform"])]
    amplitudes: String,
    /// Judge 8-10 s from the state each run of a Monte Carlo had reached at 8 s instead of a free
    /// start: what a better hold could still save (default: target/study/montecarlo.csv).
    #[arg(long, value_name = "CSV", num_args = 0..=1)]
    arrivals: Option<Option<PathBuf>>,
}

pub fn run(o: &Options) -> Result<(), String> {
    let py = python::venv()?;
    let mut cmd = python::model_script(&py, "study/hold_bound.py");
    cmd.arg("--out")
        .arg(target_dir().join("study"))
        .args(["--runs", &o.runs.to_string(), "--seed", &o.seed.to_string(), "--starts", &o.starts])
        .args(["--authority", &o.authority.to_string(), "--disturbance-scale", &o.disturbance_scale.to_string()])
        .args(["--amplitudes", &o.amplitudes, "--end", &o.end.to_string()]);
    if o.dither {
        cmd.arg("--dither");
    }
    if let Some(path) = &o.arrivals {
        let csv = path.clone().unwrap_or_else(|| target_dir().join("study").join("montecarlo.csv"));
        cmd.arg("--arrivals").arg(csv);
    }
    crate::run(&mut cmd)
}
