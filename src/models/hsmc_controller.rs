//! HsmcController: the attitude laws behind the FMI layer. Variables: modelDescription/HsmcController.xml.

use crate::fmi2::{Failure, Logger, Model, ModelDescription, ModelResult, Phase, Values};
use crate::hsmc::{law, Measurement, Params, F2};
use serde::{Deserialize, Serialize};

/// Generated from modelDescription/HsmcController.xml.
pub mod md {
    include!(concat!(env!("OUT_DIR"), "/HsmcController.rs"));
}
use md::vr;

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct HsmcController {
    /// Inside a singular episode (regularized denominator): logged once when it starts.
    singular: bool,
    saturated: bool,
}

/// The law's parameters from the variable store.
pub fn params(v: &Values) -> Params {
    Params {
        c1: v[vr::c1],
        c2: v[vr::c2],
        c3: v[vr::c3],
        big_c: v[vr::C],
        p1: v[vr::p1],
        p2: v[vr::p2],
        p1_prime: v[vr::p1_prime],
        p2_prime: v[vr::p2_prime],
        d2: v[vr::D2],
        d3: v[vr::D3],
        k1: v[vr::k1],
        k2: v[vr::k2],
        boundary_layer: v[vr::boundary_layer],
        tau1_max: v[vr::tau1_max],
        tau2_max: v[vr::tau2_max],
        f2: if v[vr::law] == 1 { F2::Corrected } else { F2::Printed },
    }
}

pub fn measurement(v: &Values) -> Measurement {
    Measurement {
        phi: v[vr::phi],
        theta: v[vr::theta],
        psi: v[vr::psi],
        p: v[vr::p],
        q: v[vr::q],
        r: v[vr::r],
        alpha: v[vr::alpha],
    }
}

impl Model for HsmcController {
    const DESCRIPTION: &'static ModelDescription = &md::DESCRIPTION;

    fn new() -> Self {
        HsmcController::default()
    }

    fn calculate(&mut self, v: &mut Values, _phase: Phase, log: &Logger) -> ModelResult {
        let reference = [v[vr::phi_ref], v[vr::theta_ref], v[vr::psi_ref]];
        let out = law(&measurement(v), &reference, &params(v));
        if !(out.tau1.is_finite() && out.tau2.is_finite()) {
            return Err(Failure::Error(format!(
                "the law gave non-finite torques (tau1 = {}, tau2 = {}) at these inputs",
                out.tau1, out.tau2
            )));
        }
        if out.singular && !self.singular {
            log.warning(format_args!(
                "C F2 + F3 or cos(theta) is near zero at theta = {}, alpha = {}: the law is regularized and the torques clipped until it clears",
                v[vr::theta], v[vr::alpha]
            ));
        }
        if out.saturated && !self.saturated {
            log.event(format_args!("torque saturation (|tau1| <= {}, |tau2| <= {}) active", v[vr::tau1_max], v[vr::tau2_max]));
        }
        self.singular = out.singular;
        self.saturated = out.saturated;
        v[vr::tau1] = out.tau1;
        v[vr::tau2] = out.tau2;
        v[vr::s1] = out.s1;
        v[vr::s2] = out.s2;
        v[vr::s3] = out.s3;
        v[vr::S] = out.big_s;
        Ok(())
    }

    fn exit_initialization(&mut self, _v: &mut Values, _log: &Logger) -> ModelResult {
        Ok(())
    }

    fn do_step(&mut self, _v: &mut Values, _time: f64, _h: f64, _log: &Logger) -> ModelResult {
        // Laws 0 and 1 are static: outputs follow the inputs (direct feedthrough).
        Ok(())
    }
}
