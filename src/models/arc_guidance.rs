//! ArcGuidance: line-of-sight guidance on the quarter arc of Section 6 (docs/arc.md, section 4).
//! Variables: modelDescription/ArcGuidance.xml. The project's design, not the paper's.
//!
//! The arc: centre at the origin, radius R, x = R sin(theta), y = R cos(theta), theta = 0 .. pi/2,
//! travelled with the heading psi = theta (PlanarMotion's convention). At the measured position,
//! at the polar angle theta_p = atan2(x, y) and the distance rho from the centre, the heading
//! reference is the tangent there turned toward the arc by the line of sight over a lookahead D:
//!
//!   (G1)  psi_ref = theta_p + atan((rho - R) / D)
//!
//! fed forward with the arc's nominal turn rate V / R (G2) while the reference point is on the
//! arc (the LOS correction's own rate is not fed forward: it is small and slow). Roll and pitch
//! are held level. The reference point of the report moves along the arc at the speed V,
//! theta_d = min(V t / R, theta_end) (G3).

use crate::fmi::{CoSimulation, Logger, Model, ModelDescription, ModelResult, Phase, Values};
use serde::{Deserialize, Serialize};

/// Generated from modelDescription/ArcGuidance.xml.
pub mod md {
    #![allow(clippy::approx_constant)] // start values are the XML's decimals (pi/2), as written there
    include!(concat!(env!("OUT_DIR"), "/ArcGuidance.rs"));
}
use md::vr;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ArcGuidance {
    /// The time of the current communication point [s].
    clock: f64,
}

impl ArcGuidance {
    /// (G3) The reference point's angle on the arc at time t.
    pub fn theta_d(v: &Values, t: f64) -> f64 {
        (v[vr::speed] * t / v[vr::radius]).min(v[vr::theta_end])
    }

    fn write_outputs(&self, v: &mut Values) {
        let (x, y) = (v[vr::x], v[vr::y]);
        let rho = x.hypot(y);
        let td = Self::theta_d(v, self.clock);
        // at the centre the tangent is undefined (e.g. a master whose connectors all start at 0
        // before the first exchange): fall back to the time reference, with no LOS correction
        let (theta_p, rho) = if rho > 0.0 { (x.atan2(y), rho) } else { (td, v[vr::radius]) };
        let on_arc = td < v[vr::theta_end];
        v[vr::phi_ref] = 0.0;
        v[vr::theta_ref] = 0.0;
        v[vr::psi_ref] = theta_p + ((rho - v[vr::radius]) / v[vr::lookahead]).atan(); // (G1)
        v[vr::psi_ref_rate] = if on_arc { v[vr::speed] / v[vr::radius] } else { 0.0 }; // (G2)
        v[vr::psi_ref_acc] = 0.0;
        v[vr::x_ref] = v[vr::radius] * td.sin();
        v[vr::y_ref] = v[vr::radius] * td.cos();
        v[vr::heading_ref] = td;
    }
}

impl Model for ArcGuidance {
    const DESCRIPTION: &'static ModelDescription = &md::DESCRIPTION;

    fn new() -> Self {
        ArcGuidance { clock: 0.0 }
    }

    fn check_parameters(&self, v: &Values) -> ModelResult {
        for (name, value) in [("radius", v[vr::radius]), ("lookahead", v[vr::lookahead])] {
            if !(value > 0.0) {
                return Err(crate::fmi::Failure::Error(format!("{name} = {value} must be positive")));
            }
        }
        Ok(())
    }

    fn calculate(&mut self, v: &mut Values, phase: Phase, _log: &Logger) -> ModelResult {
        if phase == Phase::Initialization {
            self.clock = 0.0;
        }
        self.write_outputs(v);
        Ok(())
    }

    fn exit_initialization(&mut self, v: &mut Values, _log: &Logger) -> ModelResult {
        self.clock = 0.0;
        self.write_outputs(v);
        Ok(())
    }
}

impl CoSimulation for ArcGuidance {
    fn do_step(&mut self, v: &mut Values, time: f64, h: f64, _log: &Logger) -> ModelResult {
        self.clock = time + h;
        self.write_outputs(v);
        Ok(())
    }
}
