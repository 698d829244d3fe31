//! The plant and the controller wired directly in Rust (no FMI): the project's own closed loop,
//! the reference the FMU round trips are checked against. Sampled-data, Gauss-Seidel order as a
//! co-simulation master runs it: at each communication point the controller reads the plant's
//! outputs, the plant takes the controller's torques, then both step by h.

use crate::hsmc::{law, Measurement, Output, Params};
use crate::plant::{Gains, Inputs, State};

/// One communication point: what the controller measured and what it commanded.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    pub t: f64,
    pub x: Measurement,
    pub u: Output,
}

impl Sample {
    /// Column names, as the FMUs call the variables.
    pub const HEADER: [&'static str; 14] =
        ["time", "phi", "theta", "psi", "p", "q", "r", "alpha", "tau1", "tau2", "s1", "s2", "s3", "S"];

    pub fn row(&self) -> [f64; 14] {
        let (x, u) = (&self.x, &self.u);
        [self.t, x.phi, x.theta, x.psi, x.p, x.q, x.r, x.alpha, u.tau1, u.tau2, u.s1, u.s2, u.s3, u.big_s]
    }
}

/// A closed-loop scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub start: State,
    pub plant: Gains,
    pub law: Params,
    pub reference: [f64; 3],
    pub h: f64,
    pub t_end: f64,
    /// Disturbance accelerations d1..d3 (eq. 31) held over each step.
    pub disturbance: fn(f64) -> [f64; 3],
}

fn no_disturbance(_: f64) -> [f64; 3] {
    [0.0; 3]
}

impl Scenario {
    /// The paper's scenario (Section 6): start (pi/2, pi/4, pi/4) at rest, target (pi/6, pi/3,
    /// pi/2), the published gains, plant with the estimated inertias of findings.md.
    pub fn paper(law: Params, plant: Gains, h: f64, t_end: f64) -> Self {
        use std::f64::consts::PI;
        Scenario {
            start: State::new([PI / 2.0, PI / 4.0, PI / 4.0], [0.0; 3], 0.0, 0.0), // Section 6
            plant,
            law,
            reference: [PI / 6.0, PI / 3.0, PI / 2.0], // Section 6
            h,
            t_end,
            disturbance: no_disturbance,
        }
    }

    /// Runs until t_end (or until the state stops being finite). Samples at every communication point.
    pub fn run(&self) -> Vec<Sample> {
        let n = (self.t_end / self.h).round() as u64;
        let mut out = Vec::with_capacity(n as usize + 1);
        let mut x = self.start;
        for i in 0..=n {
            let t = i as f64 * self.h;
            let [phi, theta, psi] = x.euler;
            let [p, q, r] = x.omega;
            let m = Measurement { phi, theta, psi, p, q, r, alpha: x.alpha };
            let u = law(&m, &self.reference, &self.law);
            out.push(Sample { t, x: m, u });
            if i == n {
                break;
            }
            let inputs = Inputs { tau1: u.tau1, tau2: u.tau2, d: (self.disturbance)(t) };
            let steps = x.substeps(&inputs, &self.plant, self.h);
            let next = x.advance(&inputs, &self.plant, self.h, steps);
            if !next.is_finite() {
                break;
            }
            x = next;
        }
        out
    }
}

