//! The plant and the controller wired directly in Rust (no C ABI): the project's own closed loop,
//! the reference the FMU round trips are checked against. Sampled-data, Gauss-Seidel order as a
//! co-simulation master runs it: at each communication point the controller reads the plant's
//! outputs, the plant takes the controller's torques, then both step by h.

use crate::fmi::{CoSimulation, Failure, Logger, Model, Phase, Values};
use crate::hsmc::{Measurement, Output};
use crate::models::hsmc_controller::{self, md::vr as cv};
use crate::models::spherical_robot;
use crate::models::{HsmcController, SphericalRobot};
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

/// What the controller measures of the plant's state: its Euler angles, body rates and sleeve
/// angle.
pub fn measure(x: &State) -> Measurement {
    Measurement { phi: x.euler[0], theta: x.euler[1], psi: x.euler[2], p: x.omega[0], q: x.omega[1], r: x.omega[2], alpha: x.alpha }
}

/// A closed-loop scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub start: State,
    pub plant: Gains,
    /// The controller's variables (its XML start values with any changes): law, gains, references.
    pub controller: Values,
    pub h: f64,
    pub t_end: f64,
    /// Disturbance accelerations d1..d3 (eq. 31) held over each step.
    pub disturbance: fn(f64) -> [f64; 3],
    /// A moving reference: [angles, their rates, their second derivatives] at each communication
    /// point, written to the controller's phi_ref.. inputs (law 3 uses the derivatives); None:
    /// the controller's reference variables stay as set.
    pub reference: Option<fn(f64) -> [[f64; 3]; 3]>,
}

fn no_disturbance(_: f64) -> [f64; 3] {
    [0.0; 3]
}

impl Scenario {
    /// The paper's scenario (Section 6) under `law`: the plant's and the controller's start values
    /// from their XML, i.e. start (pi/2, pi/4, pi/4) at rest, target (pi/6, pi/3, pi/2), the
    /// published gains, and the estimated inertias of findings.md.
    pub fn paper(law: i32, h: f64, t_end: f64) -> Self {
        let pv = Values::from_start(&spherical_robot::md::DESCRIPTION);
        let mut controller = Values::from_start(&hsmc_controller::md::DESCRIPTION);
        controller[cv::law] = law;
        Scenario {
            start: SphericalRobot::initial_state(&pv),
            plant: SphericalRobot::gains(&pv),
            controller,
            h,
            t_end,
            disturbance: no_disturbance,
            reference: None,
        }
    }

    /// Runs until t_end (or until the state stops being finite). Samples at every communication
    /// point. The controller runs as the FMU runs it (its Model implementation, in process).
    pub fn run(&self) -> Result<Vec<Sample>, Failure> {
        let log = Logger::silent();
        let n = (self.t_end / self.h).round() as u64;
        let mut out = Vec::with_capacity(n as usize + 1);
        let mut x = self.start;
        let mut c = self.controller.clone();
        let mut ctrl = HsmcController::new();
        let sense = |c: &mut Values, x: &State| {
            let m = measure(x);
            (c[cv::phi], c[cv::theta], c[cv::psi], c[cv::p], c[cv::q], c[cv::r], c[cv::alpha]) = (m.phi, m.theta, m.psi, m.p, m.q, m.r, m.alpha);
            m
        };
        sense(&mut c, &x);
        ctrl.exit_initialization(&mut c, &log)?;
        for i in 0..=n {
            let t = i as f64 * self.h;
            let m = sense(&mut c, &x);
            if let Some(f) = self.reference {
                let [a, d, dd] = f(t);
                (c[cv::phi_ref], c[cv::theta_ref], c[cv::psi_ref]) = (a[0], a[1], a[2]);
                (c[cv::phi_ref_rate], c[cv::theta_ref_rate], c[cv::psi_ref_rate]) = (d[0], d[1], d[2]);
                (c[cv::phi_ref_acc], c[cv::theta_ref_acc], c[cv::psi_ref_acc]) = (dd[0], dd[1], dd[2]);
            }
            ctrl.calculate(&mut c, Phase::Stepping, &log)?;
            let u = Output { tau1: c[cv::tau1], tau2: c[cv::tau2], s1: c[cv::s1], s2: c[cv::s2], s3: c[cv::s3], big_s: c[cv::S], ..Default::default() };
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
            ctrl.do_step(&mut c, t, self.h, &log)?;
        }
        Ok(out)
    }
}
