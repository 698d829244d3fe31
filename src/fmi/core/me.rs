//! Model Exchange over the core instance: the master owns time and the continuous states; the
//! layer copies its x[] into the state variables the XML declares (`derivative=`), asks the model
//! for the derivative variables (and the event indicators' variables) and reads them back, and
//! runs the event-mode calls. The checks
//! are the same as for Co-Simulation: state masks (FMI 2.0 section 3.2.3), array sizes, finite
//! numbers, and a failure that says why.

use super::description::Values;
use super::instance::Instance;
use super::logger::Logger;
use super::model::{EventUpdate, Failure, Model, ModelExchange, ModelResult};
use super::state::{allowed, Fsm, Interface, Mask, Status};

/// A model's Model Exchange functions, taken at instantiation so that the generic instance needs
/// no `ModelExchange` bound (a Co-Simulation-only model has none).
pub struct MeHooks<M> {
    pub derivatives: fn(&mut M, &mut Values, &Logger) -> ModelResult,
    pub event_update: fn(&mut M, &mut Values, &Logger) -> Result<EventUpdate, Failure>,
}

impl<M> Clone for MeHooks<M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M> Copy for MeHooks<M> {}

impl<M: ModelExchange> MeHooks<M> {
    pub fn of() -> Self {
        MeHooks { derivatives: M::derivatives, event_update: M::event_update }
    }
}

impl<M: Model> Instance<M> {
    fn me_check(&mut self, func: &str, mask: Mask) -> bool {
        self.check_for(func, Interface::ModelExchange, mask)
    }

    fn hooks(&self) -> MeHooks<M> {
        // An ME instance is only ever made with its hooks (Instance::new).
        self.me.expect("Model Exchange instance without its hooks")
    }

    /// The array of the master has as many elements as the model has states (or indicators).
    fn check_len(&mut self, func: &str, what: &str, given: usize, want: usize) -> bool {
        if given == want {
            return true;
        }
        self.fail(format_args!("{func}: {given} {what} passed, this model has {want}"));
        false
    }

    pub fn enter_event_mode(&mut self) -> Status {
        if !self.me_check(self.fname("fmi2EnterEventMode"), allowed::ENTER_EVENT_MODE) {
            return Status::Error;
        }
        self.fsm = Fsm::EventMode;
        Status::Ok
    }

    /// fmi2NewDiscreteStates: the model's event update at the current values. This layer's models
    /// have no discrete states, so no further iteration and no time event is ever requested.
    pub fn new_discrete_states(&mut self, out: &mut EventUpdate) -> Status {
        let f = self.fname("fmi2NewDiscreteStates");
        if !self.me_check(f, allowed::EVENT_MODE) {
            return Status::Error;
        }
        let s = self.refresh(f);
        if s != Status::Ok {
            return s;
        }
        match (self.hooks().event_update)(&mut self.model, &mut self.values, &self.log) {
            Ok(u) => {
                *out = u;
                Status::Ok
            }
            Err(e) => self.apply_failure(f, e),
        }
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        if !self.me_check(self.fname("fmi2EnterContinuousTimeMode"), allowed::EVENT_MODE) {
            return Status::Error;
        }
        self.fsm = Fsm::ContinuousTimeMode;
        Status::Ok
    }

    /// fmi2CompletedIntegratorStep: nothing to do (completedIntegratorStepNotNeeded); never asks
    /// for event mode or termination (the event indicators do).
    pub fn completed_integrator_step(&mut self) -> Status {
        if !self.me_check(self.fname("fmi2CompletedIntegratorStep"), allowed::CONTINUOUS_TIME_MODE) {
            return Status::Error;
        }
        Status::Ok
    }

    pub fn set_time(&mut self, t: f64) -> Status {
        let f = self.fname("fmi2SetTime");
        if !self.me_check(f, allowed::SET_TIME) {
            return Status::Error;
        }
        if !t.is_finite() {
            return self.fail(format_args!("{f}: time {t} is not finite"));
        }
        self.time = t;
        self.dirty = true;
        Status::Ok
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        let f = self.fname("fmi2SetContinuousStates");
        let states = M::DESCRIPTION.states;
        if !self.me_check(f, allowed::CONTINUOUS_TIME_MODE) || !self.check_len(f, "states", x.len(), states.len()) {
            return Status::Error;
        }
        // Checked before anything is written: a refused call changes no state.
        if let Some((k, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let name = M::DESCRIPTION.variables[states[k].state as usize].name;
            return self.fail(format_args!("{f}: x[{k}] ({name}) = {v} refused: not a finite number"));
        }
        for (s, &v) in states.iter().zip(x) {
            self.values.set_real_at(s.state, v);
        }
        self.dirty = true;
        Status::Ok
    }

    /// Reads the variables `vr(state)` of every state after bringing them up to date (in the
    /// error state, as they are).
    fn read_states(&mut self, func: &str, mask: Mask, out: &mut [f64], vr: impl Fn(&super::description::ContinuousState) -> u32) -> Status {
        let states = M::DESCRIPTION.states;
        if !self.me_check(func, mask) || !self.check_len(func, "states", out.len(), states.len()) {
            return Status::Error;
        }
        if self.fsm != Fsm::Error {
            let s = self.refresh(func);
            if s != Status::Ok {
                return s;
            }
        }
        for (o, st) in out.iter_mut().zip(states) {
            *o = self.values.real_at(vr(st));
        }
        Status::Ok
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        let s = self.read_states(self.fname("fmi2GetDerivatives"), allowed::GET_DERIVATIVES, dx, |st| st.derivative);
        if s == Status::Ok {
            if let Some(k) = dx.iter().position(|v| !v.is_finite()) {
                let name = M::DESCRIPTION.variables[M::DESCRIPTION.states[k].derivative as usize].name;
                let f = self.fname("fmi2GetDerivatives");
                return self.fail(format_args!("{f}: {name} = {} is not finite at these states and inputs", dx[k]));
            }
        }
        s
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        self.read_states(self.fname("fmi2GetContinuousStates"), allowed::GET_STATES, x, |st| st.state)
    }

    /// All states are of order one (angles and rates in rad, rad/s).
    pub fn get_nominals(&mut self, x: &mut [f64]) -> Status {
        let f = self.fname("fmi2GetNominalsOfContinuousStates");
        if !self.me_check(f, allowed::GET_NOMINALS) || !self.check_len(f, "states", x.len(), M::DESCRIPTION.states.len()) {
            return Status::Error;
        }
        x.fill(1.0);
        Status::Ok
    }

    /// The event indicators are variables the model computes with the others (the XML names them).
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> Status {
        let f = self.fname("fmi2GetEventIndicators");
        let vrs = M::DESCRIPTION.event_indicators;
        if !self.me_check(f, allowed::GET_EVENT_INDICATORS) || !self.check_len(f, "event indicators", out.len(), vrs.len()) {
            return Status::Error;
        }
        if self.fsm != Fsm::Error {
            let s = self.refresh(f);
            if s != Status::Ok {
                return s;
            }
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.values.real_at(vr);
        }
        if let Some(k) = out.iter().position(|v| !v.is_finite()) {
            return self.fail(format_args!("{f}: event indicator {k} = {} is not finite", out[k]));
        }
        Status::Ok
    }
}
