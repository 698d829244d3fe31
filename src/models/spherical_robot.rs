//! SphericalRobot: the plant of eq. (28) behind the FMI layer. Variables: modelDescription/SphericalRobot.xml.
//!
//! Co-Simulation integrates eq. (28) with the attitude as a quaternion (src/plant.rs, no
//! singularity); Model Exchange hands the master eq. (28) itself, in the paper's state z1..z8
//! (Euler angles), so a Modelica or Simulink user integrates and sees the paper's variables. The
//! Euler form is singular at theta = +-pi/2: an event indicator stops an ME simulation 1 mrad
//! before, and the derivatives are refused (fmi2Discard, never NaN) at the singularity itself.

use crate::fmi::{CoSimulation, EventUpdate, Failure, Logger, Model, ModelDescription, ModelExchange, ModelResult, Phase, Values};
use crate::plant::{eq28, euler_rates_sc, Gains, Inputs, SleeveModel, State, MAX_SUBSTEPS};
use serde::{Deserialize, Serialize};

/// Generated from modelDescription/SphericalRobot.xml.
pub mod md {
    #![allow(clippy::approx_constant)] // start values are the XML's decimals (pi/2, pi/4), as written there
    include!(concat!(env!("OUT_DIR"), "/SphericalRobot.rs"));
}
use md::vr;

/// Below this |cos(theta)| the Euler angles phi, psi and their rates are undefined.
const GIMBAL_LOCK: f64 = 1e-10;
/// Model Exchange's event indicator cos(theta)^2 - EULER_LIMIT^2 crosses zero where |cos(theta)|
/// = 1e-3, i.e. |theta| = pi/2 - 1 mrad (a choice, not from the paper): tan(theta) is 1e3 there,
/// still a well-conditioned right-hand side for a solver.
pub const EULER_LIMIT: f64 = 1e-3;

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

    /// The state z1..z8 of eq. (28) as the variables hold it.
    fn z(v: &Values) -> [f64; 8] {
        [v[vr::phi], v[vr::theta], v[vr::psi], v[vr::p], v[vr::q], v[vr::r], v[vr::omega_sleeve], v[vr::alpha]]
    }

    /// Writes z' = eq. (28) at the state and inputs the variables hold: phi_dot, theta_dot, psi_dot
    /// (z1'..z3', also eq. 5) and der_p .. der_alpha (z4'..z8'), and the event indicator
    /// euler_margin = cos(theta)^2 - EULER_LIMIT^2.
    fn write_derivatives(&self, v: &mut Values) {
        let dz = eq28(&Self::z(v), &Self::inputs(v), &self.gains);
        v[vr::phi_dot] = dz[0];
        v[vr::theta_dot] = dz[1];
        v[vr::psi_dot] = dz[2];
        v[vr::der_p] = dz[3];
        v[vr::der_q] = dz[4];
        v[vr::der_r] = dz[5];
        v[vr::der_omega_sleeve] = dz[6];
        v[vr::der_alpha] = dz[7];
        let c = v[vr::theta].cos();
        v[vr::euler_margin] = c * c - EULER_LIMIT * EULER_LIMIT;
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
            self.write_derivatives(v);
        }
        // After initialization the outputs are functions of the state alone (no direct
        // feedthrough from tau or d), and every change of the state writes them. The derivative
        // variables (which also depend on the inputs) come from `derivatives`: in Model Exchange
        // with every evaluation, in Co-Simulation only when a master reads one (the layer calls
        // it then), so a set of the torques stays cheap.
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

impl ModelExchange for SphericalRobot {
    fn derivatives(&mut self, v: &mut Values, _log: &Logger) -> ModelResult {
        let theta = v[vr::theta];
        if !(theta.cos().abs() >= GIMBAL_LOCK) {
            return Err(Failure::Discard(format!(
                "theta = {theta} is at the Euler singularity theta = +-pi/2: eq. (28) in Euler angles is undefined there \
                 (the event indicator ends a simulation at |cos(theta)| = {EULER_LIMIT}; Co-Simulation integrates a quaternion and goes on)"
            )));
        }
        self.write_derivatives(v);
        Ok(())
    }

    fn event_update(&mut self, v: &mut Values, log: &Logger) -> Result<EventUpdate, Failure> {
        let theta = v[vr::theta];
        if theta.cos().abs() > EULER_LIMIT {
            return Ok(EventUpdate::default());
        }
        log.warning(format_args!(
            "theta = {theta} is within 1 mrad of +-pi/2, where eq. (28) in Euler angles (the Model Exchange states) is singular: \
             the simulation ends here; the Co-Simulation interface integrates the attitude as a quaternion and passes through"
        ));
        Ok(EventUpdate { terminate: true })
    }
}
