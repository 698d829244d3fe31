//! `cargo xtask montecarlo`: the Monte Carlo robustness study (study/montecarlo.py), on the
//! native batch master (batch/) by default, on fmpy with `--master fmpy`; on a Dask cluster with
//! `--scheduler`.

use crate::{batch, fmu, python, target_dir};

#[derive(clap::Args)]
pub struct Options {
    /// Number of sampled cases.
    #[arg(long, default_value_t = 1000)]
    runs: u32,
    /// Seed of the case sampler (same seed, same cases).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Controller law (the `law` parameter of HsmcController).
    #[arg(long, default_value_t = 2)]
    law: i32,
    /// Torque limit |tau1| [N.m].
    #[arg(long, default_value_t = 5.0)]
    tau1_max: f64,
    /// Torque limit |tau2| [N.m].
    #[arg(long, default_value_t = 10.0)]
    tau2_max: f64,
    /// Communication step [s].
    #[arg(long, default_value_t = 1e-3)]
    step: f64,
    /// Disturbance amplitudes as a fraction of the paper's bounds (1: D1, D2, D3 of Section 6; 0: none).
    #[arg(long, default_value_t = 1.0)]
    disturbance_scale: f64,
    /// Law 2's k4 off by up to this fraction (uniform), like k1 and k2 (0: exact).
    #[arg(long, default_value_t = 0.0)]
    k4_error: f64,
    /// Lowest disturbance frequency [Hz] (each d_i's frequency is uniform in the band; 0 with
    /// --freq-max 0: constant biases d_i = s D_i sin(phase_i)).
    #[arg(long, default_value_t = 0.1)]
    freq_min: f64,
    /// Highest disturbance frequency [Hz].
    #[arg(long, default_value_t = 2.0)]
    freq_max: f64,
    /// Each disturbance's amplitude: its bound (the worst case) or a uniform fraction of it.
    #[arg(long, default_value = "bound", value_parser = ["bound", "uniform"])]
    amplitudes: String,
    /// A controller parameter for every run, NAME=VALUE (e.g. law2_dither_acc=20); repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Length of each run [s].
    #[arg(long, default_value_t = 10.0)]
    stop_time: f64,
    /// Address of a running Dask scheduler (e.g. tcp://10.0.0.5:8786); default: a LocalCluster.
    #[arg(long)]
    scheduler: Option<String>,
    /// Workers: the native master's threads, or the LocalCluster's processes with --master fmpy
    /// (default: one per core).
    #[arg(long)]
    workers: Option<u32>,
    /// The co-simulation master: the native batch master (batch/, the FMUs' own speed) or fmpy
    /// (python/cosim.py); both give the same numbers bit for bit.
    #[arg(long, default_value = "native", value_parser = ["native", "fmpy"])]
    master: String,
}

pub fn run_study(o: &Options) -> Result<(), String> {
    let fmus = fmu::dist()?;
    let py = python::venv()?;
    let out = target_dir().join("study");
    let mut cmd = python::script(&py, "study/montecarlo.py", &fmus);
    cmd.args(["--master", &o.master]);
    if o.master == "native" {
        cmd.arg("--batch-master").arg(batch::build(&py)?);
    }
    cmd.arg("--out")
        .arg(&out)
        .args(["--runs", &o.runs.to_string(), "--seed", &o.seed.to_string(), "--law", &o.law.to_string()])
        .args(["--tau1-max", &o.tau1_max.to_string(), "--tau2-max", &o.tau2_max.to_string()])
        .args(["--step", &o.step.to_string(), "--stop-time", &o.stop_time.to_string()])
        .args(["--disturbance-scale", &o.disturbance_scale.to_string(), "--k4-error", &o.k4_error.to_string()])
        .args(["--freq-min", &o.freq_min.to_string(), "--freq-max", &o.freq_max.to_string()])
        .args(["--amplitudes", &o.amplitudes]);
    for s in &o.set {
        cmd.args(["--set", s]);
    }
    if let Some(s) = &o.scheduler {
        cmd.args(["--scheduler", s]);
    }
    if let Some(w) = o.workers {
        cmd.args(["--workers", &w.to_string()]);
    }
    crate::run(&mut cmd)
}
