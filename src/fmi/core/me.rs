//! Model Exchange over the core instance: the master owns time and the continuous states; the
//! layer copies its x[] into the state variables the XML declares (`derivative=`), asks the model
//! for the derivative variables (and the event indicators' variables) and reads them back, and
//! runs the event-mode calls. The checks
//! are the same as for Co-Simulation: state masks (FMI 2.0 section 3.2.3), array sizes, finite
//! numbers, and a failure that says why. Which call is allowed when: docs/state-tables.md.

use super::description::Values;
use super::instance::Instance;
use super::logger::Logger;
use super::model::{EventUpdate, Failure, Model, ModelExchange, ModelResult};
use super::state::{Fsm, Op, Status, Version};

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
    /// The array of the master has as many elements as the model has states (or indicators).
    fn check_len(&mut self, func: &str, what: &str, given: usize, want: usize) -> bool {
        if given == want {
            return true;
        }
        self.fail(format_args!("{func}: {given} {what} passed, this model has {want}"));
        false
    }

    pub fn enter_event_mode(&mut self) -> Status {
        if !self.check(Op::EnterEventMode) {
            return Status::Error;
        }
        self.fsm = Fsm::EventMode;
        self.event_time = self.time;
        Status::Ok
    }

    /// fmi2NewDiscreteStates: the model's event update at the current values. This layer's models
    /// have no discrete states, so no further iteration and no time event is ever requested.
    pub fn new_discrete_states(&mut self, out: &mut EventUpdate) -> Status {
        let f = self.name(Op::NewDiscreteStates);
        if !self.check(Op::NewDiscreteStates) {
            return Status::Error;
        }
        let s = self.refresh(f);
        if s != Status::Ok {
            return s;
        }
        // An ME instance is only ever made with its hooks (Instance::new), and check() refuses
        // this function on a Co-Simulation one; should that ever fail, it is an error, not a panic
        let Some(hooks) = self.me else {
            return self.fail(format_args!("{f}: this instance has no Model Exchange functions"));
        };
        match (hooks.event_update)(&mut self.model, &mut self.values, &self.log) {
            Ok(u) => {
                *out = u;
                Status::Ok
            }
            Err(e) => self.apply_failure(f, e),
        }
    }

    pub fn enter_continuous_time_mode(&mut self) -> Status {
        if !self.check(Op::EnterContinuousTimeMode) {
            return Status::Error;
        }
        self.fsm = Fsm::ContinuousTimeMode;
        Status::Ok
    }

    /// fmi2CompletedIntegratorStep: nothing to compute (completedIntegratorStepNotNeeded); never
    /// asks for event mode or termination (the event indicators do). Its time is kept: FMI 3.0's
    /// fmi3SetTime may not go back past the second-last one.
    pub fn completed_integrator_step(&mut self) -> Status {
        if !self.check(Op::CompletedIntegratorStep) {
            return Status::Error;
        }
        self.step_times = [self.step_times[1], self.time];
        Status::Ok
    }

    pub fn set_time(&mut self, t: f64) -> Status {
        let f = self.name(Op::SetTime);
        if !self.check(Op::SetTime) {
            return Status::Error;
        }
        if !t.is_finite() {
            return self.fail(format_args!("{f}: time {t} is not finite"));
        }
        // Back in time only over continuous time: never before the start or the last event
        // (FMI 2.0.5 section 3.2.3: "As soon as an event occurred, going back in time is
        // forbidden"), and in FMI 3.0 never before the second-last completed integrator step
        // (FMI 3.0.2 section 3.2.1).
        let (floor, what) = match self.version() {
            Version::Fmi3 if self.step_times[0] > self.event_time.max(self.start) => (self.step_times[0], "the second-last fmi3CompletedIntegratorStep"),
            _ if self.event_time > self.start => (self.event_time, "the last event"),
            _ => (self.start, "startTime"),
        };
        if t < floor {
            return self.fail(format_args!("{f}: time {t} is before {what} at {floor}"));
        }
        if let Some(stop) = self.past_stop(t) {
            // Accepted: an integrator that steps past its output time and interpolates back
            // (CVODE in CV_NORMAL mode, as fmpy and PyFMI run it) evaluates the derivatives
            // beyond stopTime on the last interval; the derivatives there are well defined and
            // the master reports nothing past stopTime. Co-Simulation, where the FMU itself
            // would compute past it, refuses (fmi2DoStep).
            self.log.trace(format_args!("{f}: time {t} is past stopTime {stop}: accepted for the integrator's own steps"));
        }
        self.time = t;
        self.dirty = true;
        Status::Ok
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        let f = self.name(Op::SetContinuousStates);
        let states = M::DESCRIPTION.states;
        if !self.check(Op::SetContinuousStates) || !self.check_len(f, "states", x.len(), states.len()) {
            return Status::Error;
        }
        // Checked before anything is written: a refused call changes no state.
        if let Some((k, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let name = states.get(k).and_then(|s| M::DESCRIPTION.variable(s.state)).map_or("?", |v| v.name);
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
    fn read_states(&mut self, op: Op, out: &mut [f64], vr: impl Fn(&super::description::ContinuousState) -> u32) -> Status {
        let func = self.name(op);
        let states = M::DESCRIPTION.states;
        if !self.check(op) || !self.check_len(func, "states", out.len(), states.len()) {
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
        let s = self.read_states(Op::GetDerivatives, dx, |st| st.derivative);
        if s == Status::Ok {
            if let Some((k, x)) = dx.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                let name = M::DESCRIPTION.states.get(k).and_then(|s| M::DESCRIPTION.variable(s.derivative)).map_or("?", |v| v.name);
                let f = self.name(Op::GetDerivatives);
                return self.fail(format_args!("{f}: {name} = {x} is not finite at these states and inputs"));
            }
        }
        s
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        self.read_states(Op::GetContinuousStates, x, |st| st.state)
    }

    /// All states are of order one (angles and rates in rad, rad/s).
    pub fn get_nominals(&mut self, x: &mut [f64]) -> Status {
        let f = self.name(Op::GetNominalsOfContinuousStates);
        if !self.check(Op::GetNominalsOfContinuousStates) || !self.check_len(f, "states", x.len(), M::DESCRIPTION.states.len()) {
            return Status::Error;
        }
        x.fill(1.0);
        Status::Ok
    }

    /// The event indicators are variables the model computes with the others (the XML names them).
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> Status {
        let f = self.name(Op::GetEventIndicators);
        let vrs = M::DESCRIPTION.event_indicators;
        if !self.check(Op::GetEventIndicators) || !self.check_len(f, "event indicators", out.len(), vrs.len()) {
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
        if let Some((k, x)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return self.fail(format_args!("{f}: event indicator {k} = {x} is not finite"));
        }
        Status::Ok
    }
}
