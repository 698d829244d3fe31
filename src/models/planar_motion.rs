//! PlanarMotion: the arc experiment's motion model (docs/arc.md, section 2). Variables:
//! modelDescription/PlanarMotion.xml. The project's model, not the paper's: the robot moves at a
//! constant speed along its body x axis in the plane normal to the yaw axis, x' = V cos(psi),
//! y' = -V sin(psi) (so the heading psi = 0 .. pi/2 turns from +x to -y, the paper's theta of
//! Section 6 along x = 0.5 sin(theta), y = 0.5 cos(theta)); the current of Section 6 is a torque
//! tau_w about that axis, handed to the plant as eq. (31)'s d3 = k_w tau_w.

use crate::fmi::{CoSimulation, Failure, Logger, Model, ModelDescription, ModelResult, Phase, Values};
use serde::{Deserialize, Serialize};

/// Generated from modelDescription/PlanarMotion.xml.
pub mod md {
    #![allow(clippy::approx_constant)] // start values are the XML's decimals (pi/4), as written there
    include!(concat!(env!("OUT_DIR"), "/PlanarMotion.rs"));
}
use md::vr;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlanarMotion {
    /// Position [m] and the time of the current communication point [s].
    x: f64,
    y: f64,
    clock: f64,
}

impl PlanarMotion {
    /// The current's torque tau_w = 0.6 + 0.8 sin(0.8 t + pi/4) N.m with the XML's defaults (Section 6).
    pub fn current(v: &Values, t: f64) -> f64 {
        v[vr::tau_w0] + v[vr::tau_w1] * (v[vr::w_w] * t + v[vr::phase_w]).sin()
    }

    fn write_outputs(&self, v: &mut Values) {
        let tau_w = Self::current(v, self.clock);
        v[vr::x] = self.x;
        v[vr::y] = self.y;
        v[vr::tau_w] = tau_w;
        v[vr::d3] = v[vr::k_w] * tau_w;
    }
}

impl Model for PlanarMotion {
    const DESCRIPTION: &'static ModelDescription = &md::DESCRIPTION;

    fn new() -> Self {
        let v = Values::from_start(&md::DESCRIPTION);
        PlanarMotion { x: v[vr::x0], y: v[vr::y0], clock: 0.0 }
    }

    fn calculate(&mut self, v: &mut Values, phase: Phase, _log: &Logger) -> ModelResult {
        // the outputs are functions of the state and time only (no feedthrough from psi)
        if phase == Phase::Initialization {
            (self.x, self.y, self.clock) = (v[vr::x0], v[vr::y0], 0.0);
        }
        self.write_outputs(v);
        Ok(())
    }

    fn exit_initialization(&mut self, v: &mut Values, _log: &Logger) -> ModelResult {
        (self.x, self.y, self.clock) = (v[vr::x0], v[vr::y0], 0.0);
        self.write_outputs(v);
        Ok(())
    }
}

impl CoSimulation for PlanarMotion {
    /// The heading is held over the step (the master's zero-order hold), so the step is exact.
    fn do_step(&mut self, v: &mut Values, time: f64, h: f64, _log: &Logger) -> ModelResult {
        let (s, c) = v[vr::psi].sin_cos();
        let (x, y) = (self.x + v[vr::speed] * h * c, self.y - v[vr::speed] * h * s);
        if !(x.is_finite() && y.is_finite()) {
            return Err(Failure::Discard(format!("the position would become non-finite (psi = {}, speed = {})", v[vr::psi], v[vr::speed])));
        }
        (self.x, self.y, self.clock) = (x, y, time + h);
        self.write_outputs(v);
        Ok(())
    }
}
