//! The job a batch runs: two archives, how they are wired (by variable name, as
//! `python/cosim.py` lists them) and the cases.

use serde::Deserialize;
use std::path::PathBuf;

/// The wiring and the records, by variable name. The records start with the wired variables
/// (`closed_loop` asserts the same), so one GetReal per FMU and step serves both.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wiring {
    /// plant output -> controller input (the same names on both sides)
    pub plant_to_controller: Vec<String>,
    /// controller output -> plant input
    pub controller_to_plant: Vec<String>,
    /// the plant's Real variables a run records
    pub plant_record: Vec<String>,
    /// the controller's Real variables a run records
    pub controller_record: Vec<String>,
    /// the controller's Integer variables a run records (as f64 columns)
    pub controller_record_int: Vec<String>,
    /// the plant's inputs the cases' sinusoids feed, in order
    pub disturbance_inputs: Vec<String>,
}

/// One disturbance term, `amplitude * sin(2 pi frequency t + phase)`.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct Sinusoid(pub f64, pub f64, pub f64);

impl Sinusoid {
    /// The value at `t`, in the order of operations of study/montecarlo.py's
    /// `D[j] * math.sin(2 * math.pi * f[j] * t + ph[j])`: the same doubles, and `sin` is the C
    /// library's in both (Rust's f64::sin calls libm's sin, as CPython's math.sin does).
    pub fn at(self, t: f64) -> f64 {
        let Sinusoid(amplitude, frequency, phase) = self;
        amplitude * (2.0 * std::f64::consts::PI * frequency * t + phase).sin()
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// start values set on the plant before initialization, by name (Real, or Integer if integral)
    #[serde(default)]
    pub plant_start: Vec<(String, f64)>,
    /// the same for the controller (the law and its parameters)
    #[serde(default)]
    pub controller_start: Vec<(String, f64)>,
    /// one term per disturbance input, or none: the disturbance inputs are then never set
    pub sinusoids: Option<Vec<Sinusoid>>,
    pub stop_time: f64,
    pub step: f64,
}

impl Case {
    /// The communication points 0..=n, n = round(stop_time / step) with ties to even as Python's
    /// `int(round(stop_time / step))`.
    pub fn steps(&self) -> usize {
        (self.stop_time / self.step).round_ties_even() as usize
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Job {
    pub plant: PathBuf,
    pub controller: PathBuf,
    pub wiring: Wiring,
    pub cases: Vec<Case>,
}

/// The most communication points a case may ask for: 100 million rows is 20 GB of records.
const MAX_STEPS: f64 = 1e8;

impl Job {
    /// Parses and checks a job: each case's step and stop time, its sinusoids against the
    /// disturbance inputs, the records starting with the wired names.
    pub fn parse(text: &str) -> Result<Job, String> {
        let job: Job = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let w = &job.wiring;
        if !w.plant_record.starts_with(&w.plant_to_controller) {
            return Err("plant_record must start with plant_to_controller".into());
        }
        if !w.controller_record.starts_with(&w.controller_to_plant) {
            return Err("controller_record must start with controller_to_plant".into());
        }
        for (i, c) in job.cases.iter().enumerate() {
            if !(c.step > 0.0 && c.step.is_finite()) {
                return Err(format!("case {i}: step {} is not a positive number", c.step));
            }
            if !(c.stop_time >= 0.0 && (c.stop_time / c.step) <= MAX_STEPS) {
                return Err(format!("case {i}: stop time {} is negative, not a number or more than {MAX_STEPS} steps", c.stop_time));
            }
            if let Some(s) = &c.sinusoids {
                if s.len() != w.disturbance_inputs.len() {
                    return Err(format!("case {i}: {} sinusoids for {} disturbance inputs", s.len(), w.disturbance_inputs.len()));
                }
                if s.iter().any(|s| !(s.0.is_finite() && s.1.is_finite() && s.2.is_finite())) {
                    return Err(format!("case {i}: a sinusoid is not finite"));
                }
            }
        }
        Ok(job)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(cases: &str) -> String {
        format!(
            r#"{{"plant": "p.fmu", "controller": "c.fmu", "wiring": {{"plant_to_controller": ["x"],
            "controller_to_plant": ["u"], "plant_record": ["x", "y"], "controller_record": ["u"],
            "controller_record_int": [], "disturbance_inputs": ["d"]}}, "cases": [{cases}]}}"#
        )
    }

    #[test]
    fn steps_round_as_python_does() {
        let j = Job::parse(&job(r#"{"stop_time": 10.0, "step": 0.001, "sinusoids": [[1, 2, 3]]}"#)).unwrap();
        assert_eq!(j.cases[0].steps(), 10000);
        // 0.5 / 0.2 is 2.5 in doubles: Python's round() goes to the even 2
        let c = Case { plant_start: vec![], controller_start: vec![], sinusoids: None, stop_time: 0.5, step: 0.2 };
        assert_eq!(c.steps(), 2);
    }

    #[test]
    fn bad_cases_are_refused_with_their_reason() {
        for (case, why) in [
            (r#"{"stop_time": 1.0, "step": 0.0, "sinusoids": null}"#, "step"),
            (r#"{"stop_time": 1.0, "step": -1e-3, "sinusoids": null}"#, "step"),
            (r#"{"stop_time": -1.0, "step": 1e-3, "sinusoids": null}"#, "stop time"),
            (r#"{"stop_time": 1e9, "step": 1e-3, "sinusoids": null}"#, "steps"),
            (r#"{"stop_time": 1.0, "step": 1e-3, "sinusoids": [[1, 2, 3], [1, 2, 3]]}"#, "2 sinusoids for 1"),
            (r#"{"stop_time": 1.0, "step": 1e-3, "sinusoids": null, "extra": 1}"#, "unknown field"),
        ] {
            let e = Job::parse(&job(case)).unwrap_err();
            assert!(e.contains(why), "{case}: {e}");
        }
    }

    #[test]
    fn the_disturbance_is_computed_as_python_computes_it() {
        // CPython 3.11 on glibc: 0.3 * math.sin(2 * math.pi * 0.7 * 1.234 + 0.5) == -0.10449362965431963
        assert_eq!(Sinusoid(0.3, 0.7, 0.5).at(1.234), -0.10449362965431963);
    }
}
