//! SphericalRobot: the plant of eq. (28) behind the FMI layer. Variables: modelDescription/SphericalRobot.xml.

use crate::fmi::{CoSimulation, Failure, Logger, Model, ModelDescription, ModelResult, Phase, Values};
use crate::plant::{euler_rates_sc, Gains, Inputs, SleeveModel, State, MAX_SUBSTEPS};
use serde::{Deserialize, Serialize};

/// Generated from modelDescription/SphericalRobot.xml.
pub mod md {
    #![allow(clippy::approx_constant)] // start values are the XML's decimals (pi/2, pi/4), as written there
    include!(concat!(env!("OUT_DIR"), "/SphericalRobot.rs"));
}
use md::vr;

/// Below this |cos(theta)| the Euler angles phi, psi and their rates are undefined.
const GIMBAL_LOCK: f64 = 1e-10;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SphericalRobot {
    state: State,
    gains: Gains,
    /// Number of RK4 substeps the last doStep took (for benchmarks and diagnostics).
    pub last_substeps: u64,
}

impl SphericalRobot {
    /// Eq. (26) from the inertia parameters, and the chosen sleeve equation.
    pub fn gains(v: &Values) -> Gains {
        let sleeve = if v[vr::sleeve_model] == 1 { SleeveModel::TorqueBalance } else { SleeveModel::Published };
        Gains::from_inertias(v[vr::I1x], v[vr::I1y], v[vr::I2x], v[vr::I2y], v[vr::I3x], sleeve)
    }

    /// The initial state from the parameters phi0 .. alpha0.
    pub fn initial_state(v: &Values) -> State {
        State::new([v[vr::phi0], v[vr::theta0], v[vr::psi0]], [v[vr::p0], v[vr::q0], v[vr::r0]], v[vr::omega_sleeve0], v[vr::alpha0])
    }

    fn inputs(v: &Values) -> Inputs {
        Inputs { tau1: v[vr::tau1], tau2: v[vr::tau2], d: [v[vr::d1], v[vr::d2], v[vr::d3]] }
    }

    /// Writes the outputs from the state; `(st, ct)` = (sin, cos) of theta.
    fn write_outputs(&self, v: &mut Values, (st, ct): (f64, f64)) {
        let [phi, theta, psi] = self.state.euler;
        let [p, q, r] = self.state.omega;
        let rates = euler_rates_sc(phi.sin_cos(), st, ct, p, q, r); // eq. (5)
        v[vr::phi] = phi;
        v[vr::theta] = theta;
        v[vr::psi] = psi;
        v[vr::p] = p;
        v[vr::q] = q;
        v[vr::r] = r;
        v[vr::omega_sleeve] = self.state.z7;
        v[vr::alpha] = self.state.alpha;
        v[vr::phi_dot] = rates[0];
        v[vr::theta_dot] = rates[1];
        v[vr::psi_dot] = rates[2];
        v[vr::k1] = self.gains.k1;
        v[vr::k2] = self.gains.k2;
        v[vr::k4] = self.gains.k4;
    }
}

impl Model for SphericalRobot {
    const DESCRIPTION: &'static ModelDescription = &md::DESCRIPTION;

    fn new() -> Self {
        let v = Values::from_start(&md::DESCRIPTION);
        SphericalRobot { state: Self::initial_state(&v), gains: Self::gains(&v), last_substeps: 0 }
    }

    fn check_parameters(&self, v: &Values) -> ModelResult {
        let sleeve_and_pendulum = v[vr::I2x] + v[vr::I3x];
        if sleeve_and_pendulum.is_nan() || sleeve_and_pendulum <= 0.0 {
            return Err(Failure::Error(format!(
                "I2x + I3x = {sleeve_and_pendulum} must be positive (k4 = 1/(I2x + I3x), eq. 26)"
            )));
        }
        if v[vr::theta0].cos().abs() < GIMBAL_LOCK {
            return Err(Failure::Error(format!("theta0 = {} is at the Euler singularity", v[vr::theta0])));
        }
        Ok(())
    }

    fn calculate(&mut self, v: &mut Values, phase: Phase, _log: &Logger) -> ModelResult {
        if phase == Phase::Initialization {
            self.check_parameters(v)?;
            self.gains = Self::gains(v);
            self.state = Self::initial_state(v);
            self.write_outputs(v, self.state.euler[1].sin_cos());
        }
        // After initialization the outputs are functions of the state alone (no direct
        // feedthrough from tau or d), and every change of the state writes them.
        Ok(())
    }

    fn exit_initialization(&mut self, v: &mut Values, _log: &Logger) -> ModelResult {
        self.gains = Self::gains(v);
        self.state = Self::initial_state(v);
        self.write_outputs(v, self.state.euler[1].sin_cos());
        Ok(())
    }
}

impl CoSimulation for SphericalRobot {
    fn do_step(&mut self, v: &mut Values, _time: f64, h: f64, log: &Logger) -> ModelResult {
        let u = Self::inputs(v);
        let n = self.state.substeps(&u, &self.gains, h);
        if n > MAX_SUBSTEPS {
            return Err(Failure::Discard(format!(
                "a step of {h} s at these rates and torques needs more than {MAX_SUBSTEPS} substeps; use shorter steps"
            )));
        }
        let next = self.state.advance(&u, &self.gains, h, n);
        if !next.is_finite() {
            return Err(Failure::Discard(format!(
                "the state would become non-finite within this step (tau1 = {}, tau2 = {})",
                u.tau1, u.tau2
            )));
        }
        let sc_theta = next.euler[1].sin_cos();
        if sc_theta.1.abs() < GIMBAL_LOCK {
            return Err(Failure::Discard(format!(
                "theta = {} reaches the Euler singularity: phi, psi and their rates are undefined there",
                next.euler[1]
            )));
        }
        if n > 1 {
            log.event(format_args!("doStep h = {h}: {n} substeps"));
        }
        self.state = next;
        self.last_substeps = n;
        self.write_outputs(v, sc_theta);
        Ok(())
    }
}
