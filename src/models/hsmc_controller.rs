//! HsmcController: the attitude laws behind the FMI layer. Variables: modelDescription/HsmcController.xml.
//!
//! Laws 0 and 1 (eqs. 50, 57) are static: the outputs follow the inputs. Law 2 (src/law2.rs) is
//! sampled-data with memory: at each communication point the law is evaluated with the time since
//! the previous point, and its new memory is committed by fmi2DoStep, which also shows the
//! disturbance identifier (src/identifier.rs) the point's measurement and torques.

use crate::fmi::{CoSimulation, Failure, Logger, Model, ModelDescription, ModelResult, Phase, Values};
use crate::hsmc::{law, Measurement, Params, F2};
use crate::identifier::{self, Identifier};
use crate::law2;
use crate::tracking;
use serde::{Deserialize, Serialize};

/// Generated from modelDescription/HsmcController.xml.
pub mod md {
    #![allow(clippy::approx_constant)] // start values are the XML's decimals (pi/6, pi/3, pi/2), as written there
    include!(concat!(env!("OUT_DIR"), "/HsmcController.rs"));
}
use md::vr;

/// The time law 2 assumes since a previous sample before the first step (the XML's stepSize);
/// the first evaluation does not depend on it (nothing to predict, zero innovation).
const FIRST_STEP: f64 = 1e-3;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HsmcController {
    /// Inside a singular episode (regularized denominator): logged once when it starts.
    singular: bool,
    saturated: bool,
    /// Law 2's memory at the last communication point (None before initialization ends).
    law2: Option<law2::Internal>,
    /// Law 2's memory after the evaluation at the current point, committed by doStep.
    law2_next: Option<law2::Internal>,
    /// Time since the previous communication point.
    h_prev: f64,
    /// Law 2's disturbance identifier (None under laws 0 and 1), and the time of the current
    /// communication point as the last fmi2DoStep left it.
    identifier: Option<Identifier>,
    clock: f64,
    /// Both laws' parameter sets, derived from the variables when a parameter changes.
    #[serde(skip)]
    derived: Option<(Params, law2::Params)>,
    /// Law 2 has run a step longer than it is made for, and the log has said so (once).
    #[serde(skip)]
    coarse_step_logged: bool,
}

/// The paper law's parameters from the variable store.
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

/// Law 2's parameters: the exposed ones from the variable store, the thresholds as defaults.
pub fn law2_params(v: &Values) -> law2::Params {
    law2::Params {
        k1: v[vr::k1],
        k2: v[vr::k2],
        k4: v[vr::law2_k4],
        tau1_max: v[vr::tau1_max],
        tau2_max: v[vr::tau2_max],
        acc_cap: v[vr::law2_acc_cap],
        rho: v[vr::law2_rho],
        c_t: v[vr::law2_c_tilt],
        c_a: v[vr::law2_c_orient],
        c_r: v[vr::law2_c_roll],
        c_m: v[vr::law2_c_trim],
        k_s: v[vr::law2_k_reach],
        k_hold: v[vr::law2_k_hold],
        dither_acc: v[vr::law2_dither_acc],
        swing_gate: v[vr::law2_swing_gate],
        ..law2::Params::default()
    }
}

/// Laws 2 and 3 (law 2 with reference rates fed forward) share law 2's memory and identifier.
fn sequenced(v: &Values) -> bool {
    v[vr::law] == 2 || v[vr::law] == 3
}

#[inline]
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

fn reference(v: &Values) -> [f64; 3] {
    [v[vr::phi_ref], v[vr::theta_ref], v[vr::psi_ref]]
}

impl HsmcController {
    fn derived(&mut self, v: &Values) -> &(Params, law2::Params) {
        self.derived.get_or_insert_with(|| (params(v), law2_params(v)))
    }

    fn paper_law(&mut self, v: &mut Values, log: &Logger) {
        let out = law(&measurement(v), &reference(v), &self.derived(v).0);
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
        v[vr::mode] = -1;
        v[vr::tilt] = 0.0;
        v[vr::roll_error] = 0.0;
    }

    fn sequenced_law(&mut self, v: &mut Values) {
        let m = measurement(v);
        let memory = self.law2.unwrap_or_else(|| law2::Internal::new(m.alpha));
        let h_prev = self.h_prev;
        let seen = self.identifier.as_ref().and_then(|id| id.prediction(self.clock));
        let pr = &self.derived(v).1;
        let (out, next) = if v[vr::law] == 3 {
            let rates = tracking::Rates {
                rate: [v[vr::phi_ref_rate], v[vr::theta_ref_rate], v[vr::psi_ref_rate]],
                acc: [v[vr::phi_ref_acc], v[vr::theta_ref_acc], v[vr::psi_ref_acc]],
            };
            tracking::step(pr, &memory, &m, &reference(v), &rates, h_prev, seen.as_ref())
        } else {
            law2::step(pr, &memory, &m, &reference(v), h_prev, seen.as_ref())
        };
        self.law2_next = Some(next);
        v[vr::tau1] = out.tau1;
        v[vr::tau2] = out.tau2;
        v[vr::s1] = out.s1;
        v[vr::s2] = out.sy;
        v[vr::s3] = out.sz;
        v[vr::S] = out.sy.hypot(out.sz);
        v[vr::mode] = out.mode;
        v[vr::tilt] = out.gamma;
        v[vr::roll_error] = out.chi;
    }
}

impl Model for HsmcController {
    const DESCRIPTION: &'static ModelDescription = &md::DESCRIPTION;

    fn new() -> Self {
        HsmcController {
            singular: false,
            saturated: false,
            law2: None,
            law2_next: None,
            h_prev: FIRST_STEP,
            identifier: None,
            clock: 0.0,
            derived: None,
            coarse_step_logged: false,
        }
    }

    fn state_is_plausible(&self) -> bool {
        // a forged buffer (with a matching CRC) must not hand the identifier an unbounded window
        let cfg = identifier::Config::default();
        self.identifier.as_ref().is_none_or(|id| id.is_plausible(&cfg)) && self.clock.is_finite() && self.h_prev.is_finite()
    }

    fn parameters_changed(&mut self, v: &Values) {
        self.derived = Some((params(v), law2_params(v)));
    }

    fn calculate(&mut self, v: &mut Values, _phase: Phase, log: &Logger) -> ModelResult {
        if sequenced(v) {
            self.sequenced_law(v);
        } else {
            self.paper_law(v, log);
        }
        if !(v[vr::tau1].is_finite() && v[vr::tau2].is_finite()) {
            return Err(Failure::Error(format!(
                "the law gave non-finite torques (tau1 = {}, tau2 = {}) at these inputs",
                v[vr::tau1], v[vr::tau2]
            )));
        }
        Ok(())
    }

    fn exit_initialization(&mut self, v: &mut Values, _log: &Logger) -> ModelResult {
        self.law2 = sequenced(v).then(|| law2::Internal::new(v[vr::alpha]));
        self.identifier = sequenced(v).then(|| Identifier::new(&identifier::Config::default()));
        self.h_prev = FIRST_STEP;
        Ok(())
    }
}

impl CoSimulation for HsmcController {
    fn do_step(&mut self, v: &mut Values, time: f64, h: f64, log: &Logger) -> ModelResult {
        // The layer has evaluated the law at this point's inputs (outputs are fresh before a step).
        if sequenced(v) {
            self.law2 = self.law2_next;
            let (stretched, h_design, k1, k2, follow) = {
                let pr = &self.derived(v).1;
                (pr.stretches(h), pr.h_design, pr.k1, pr.k2, pr.swing_gate > 0.0)
            };
            // (L20) the identifier sees this point's measurement and the torques held from it;
            // with nothing to follow (law2_swing_gate = 0) it is idle, and starts afresh when the
            // gate is opened again (its window would otherwise span the pause)
            if let Some(id) = self.identifier.as_mut() {
                if follow {
                    id.observe(&identifier::Config::default(), [k1, k2], time, &measurement(v), [v[vr::tau1], v[vr::tau2]]);
                } else if id.has_started() {
                    id.reset();
                }
            }
            self.clock = time + h;
            if !self.coarse_step_logged && stretched {
                self.coarse_step_logged = true;
                log.warning(format_args!(
                    "law 2 is made for communication steps up to {h_design} s; at {h} s its gains are stretched by {:.3} (docs/law2.md (L19)): it stays smooth, but rejects disturbances less well",
                    h_design / h
                ));
            }
        }
        self.h_prev = h;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The XML's start values of law 2's tuning are `law2::Params::default()`, which the
    /// in-process tests and benchmarks use: the FMU and they run the same law.
    #[test]
    fn the_xml_start_values_are_law2s_defaults() {
        let v = Values::from_start(&md::DESCRIPTION);
        let plant_and_limits = law2::Params {
            k1: v[vr::k1],
            k2: v[vr::k2],
            k4: v[vr::law2_k4],
            tau1_max: v[vr::tau1_max],
            tau2_max: v[vr::tau2_max],
            ..law2::Params::default()
        };
        assert_eq!(law2_params(&v), plant_and_limits);
    }

    /// A state read back with an identifier window longer than the identifier ever keeps (a
    /// forged buffer with a matching CRC) is refused by fmi2DeSerializeFMUstate's decoder; the
    /// same state with a window it could hold is read.
    #[test]
    fn a_state_with_an_overlong_identifier_window_is_refused() {
        use crate::fmi::core::snapshot::{Fsm, Interface, Snapshot};
        let values = Values::from_start(&md::DESCRIPTION);
        let m = Measurement { phi: 0.1, theta: 0.2, psi: 0.0, p: 0.0, q: 0.01, r: 0.0, alpha: 0.0 };
        let fill = |cfg: &identifier::Config, steps: usize| {
            let mut id = Identifier::new(cfg);
            for i in 0..steps {
                id.observe(cfg, [3.7, 2.67], i as f64 * 1e-3, &m, [0.0, 0.0]);
            }
            id
        };
        let snapshot = |id: Identifier| {
            let mut model = HsmcController::new();
            model.identifier = Some(id);
            Snapshot { interface: Interface::CoSimulation, fsm: Fsm::StepComplete, time: 1.0, event_time: f64::NEG_INFINITY, step_times: [f64::NEG_INFINITY; 2], dirty: false, values: values.clone(), model }.encode().unwrap()
        };
        let cfg = identifier::Config::default();
        assert!(Snapshot::<HsmcController>::decode(&snapshot(fill(&cfg, 6000))).is_ok());
        // 1 ms blocks: 1000 samples in 1 s, where the default keeps at most 202
        let forged = fill(&identifier::Config { block: 1e-3, ..cfg }, 1000);
        assert!(forged.len() > 900);
        let err = Snapshot::<HsmcController>::decode(&snapshot(forged)).err().expect("refused");
        assert!(err.contains("model memory of HsmcController is not plausible"), "{err}");
    }
}
