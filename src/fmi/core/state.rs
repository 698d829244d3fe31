//! The state machine every FMI interface of this layer shares: one superset of the states of
//! FMI 2.0 and 3.0, Co-Simulation and Model Exchange, a status that both versions return with
//! the same numbers, and the one table of which call is allowed in which state.
//!
//! The interface (CS or ME) is chosen at instantiation and is a field of the instance; the states
//! of the two never mix (an ME instance never is in `StepComplete`, a CS one never in
//! `EventMode`), so one mask per operation serves both. Where FMI 2.0 and 3.0 differ (names, which
//! calls exist), each ABI composes these operations; the rules themselves live here only.

use serde::{Deserialize, Serialize};

/// The states an instance can be in. doStep is synchronous, so FMI 2.0's stepInProgress and
/// stepCanceled never occur; fatal is never returned. The numbers are stable bits: an FMU state
/// stores the variant (postcard encodes its index, so variants are only ever appended).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Fsm {
    Instantiated = 1,
    InitializationMode = 2,
    /// CS: at a communication point (FMI 3.0: step mode).
    StepComplete = 4,
    /// CS: the last doStep was discarded (FMI 2.0 stepFailed).
    StepFailed = 8,
    Terminated = 16,
    Error = 32,
    /// ME: event mode (after initialization and at events).
    EventMode = 64,
    /// ME: continuous-time mode (the master integrates the states).
    ContinuousTimeMode = 128,
}

/// A set of [`Fsm`] states, as bits.
pub type Mask = u16;

impl Fsm {
    #[inline]
    pub const fn bit(self) -> Mask {
        self as Mask
    }
}

/// Which interface an instance serves, fixed at instantiation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

/// The status of a call. FMI 2.0 and 3.0 number these alike (fmi2OK = fmi3OK = 0, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
}

/// The states in which each operation is allowed (FMI 2.0 sections 3.2.3 and 4.2.4; FMI 3.0
/// section 3.1 agrees for every call both versions have).
pub mod allowed {
    use super::Fsm::*;
    use super::Mask;
    const fn m(states: &[super::Fsm]) -> Mask {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i].bit();
            i += 1;
        }
        bits
    }
    pub const ANY: Mask = m(&[Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error, EventMode, ContinuousTimeMode]);
    pub const INSTANTIATED: Mask = Instantiated.bit();
    pub const INIT_MODE: Mask = InitializationMode.bit();
    pub const GET: Mask = m(&[InitializationMode, StepComplete, StepFailed, Terminated, Error, EventMode, ContinuousTimeMode]);
    /// Which variables may be set in which of these states is [`super::settable_in`]'s business.
    pub const SET: Mask = m(&[Instantiated, InitializationMode, StepComplete, EventMode, ContinuousTimeMode]);
    pub const TERMINATE: Mask = m(&[StepComplete, StepFailed, EventMode, ContinuousTimeMode]);
    pub const NONE: Mask = 0;
    // Co-Simulation
    pub const STEP_COMPLETE: Mask = StepComplete.bit();
    pub const STATUS: Mask = m(&[StepComplete, StepFailed, Terminated]);
    pub const OUTPUT_DERIVATIVES: Mask = m(&[StepComplete, StepFailed, Terminated, Error]);
    // Model Exchange
    pub const ENTER_EVENT_MODE: Mask = m(&[EventMode, ContinuousTimeMode]);
    pub const EVENT_MODE: Mask = EventMode.bit();
    pub const CONTINUOUS_TIME_MODE: Mask = ContinuousTimeMode.bit();
    pub const SET_TIME: Mask = m(&[EventMode, ContinuousTimeMode]);
    pub const GET_EVENT_INDICATORS: Mask = m(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error]);
    pub const GET_STATES: Mask = GET_EVENT_INDICATORS;
    pub const GET_DERIVATIVES: Mask = m(&[EventMode, ContinuousTimeMode, Terminated, Error]);
    pub const GET_NOMINALS: Mask = m(&[Instantiated, EventMode, ContinuousTimeMode, Terminated, Error]);
}

use super::description::{Causality, Initial, Variability, Variable};

/// May the master set `v` in state `fsm`? FMI 2.0 sections 2.2.7 and 3.2.3 (FMI 3.0 alike):
/// before initialization ends, inputs and variables with a start value (initial exact or approx)
/// that are parameters; at a communication point and in event mode, inputs and tunable
/// parameters; in continuous-time mode, continuous inputs only.
#[inline]
pub fn settable_in(v: &Variable, fsm: Fsm) -> bool {
    let input = v.causality == Causality::Input;
    match fsm {
        Fsm::Instantiated | Fsm::InitializationMode => {
            v.variability != Variability::Constant
                && (input || (v.causality == Causality::Parameter && matches!(v.initial, Initial::Exact | Initial::Approx)))
        }
        Fsm::StepComplete | Fsm::EventMode => {
            input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        Fsm::ContinuousTimeMode => input && v.variability == Variability::Continuous,
        _ => false,
    }
}

/// The FMI version of the ABI an instance was made by: part of its tag, so a pointer from the
/// other version's functions of the same library is refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

/// The FMI 3.0 name of an FMI 2.0 function the core implements (FMI 3.0's
/// fmi3EnterInitializationMode does what fmi2SetupExperiment and fmi2EnterInitializationMode do).
pub fn fmi3_name(fmi2: &'static str) -> &'static str {
    match fmi2 {
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => "fmi3EnterInitializationMode",
        "fmi2ExitInitializationMode" => "fmi3ExitInitializationMode",
        "fmi2Terminate" => "fmi3Terminate",
        "fmi2Reset" => "fmi3Reset",
        "fmi2SetDebugLogging" => "fmi3SetDebugLogging",
        "fmi2GetReal" => "fmi3GetFloat64",
        "fmi2SetReal" => "fmi3SetFloat64",
        "fmi2GetInteger" => "fmi3GetInt32",
        "fmi2SetInteger" => "fmi3SetInt32",
        "fmi2GetBoolean" => "fmi3GetBoolean",
        "fmi2SetBoolean" => "fmi3SetBoolean",
        "fmi2DoStep" => "fmi3DoStep",
        "fmi2GetFMUstate" => "fmi3GetFMUState",
        "fmi2SetFMUstate" => "fmi3SetFMUState",
        "fmi2FreeFMUstate" => "fmi3FreeFMUState",
        "fmi2SerializedFMUstateSize" => "fmi3SerializedFMUStateSize",
        "fmi2SerializeFMUstate" => "fmi3SerializeFMUState",
        "fmi2DeSerializeFMUstate" => "fmi3DeserializeFMUState",
        "fmi2EnterEventMode" => "fmi3EnterEventMode",
        "fmi2NewDiscreteStates" => "fmi3UpdateDiscreteStates",
        "fmi2EnterContinuousTimeMode" => "fmi3EnterContinuousTimeMode",
        "fmi2CompletedIntegratorStep" => "fmi3CompletedIntegratorStep",
        "fmi2SetTime" => "fmi3SetTime",
        "fmi2SetContinuousStates" => "fmi3SetContinuousStates",
        "fmi2GetDerivatives" => "fmi3GetContinuousStateDerivatives",
        "fmi2GetEventIndicators" => "fmi3GetEventIndicators",
        "fmi2GetContinuousStates" => "fmi3GetContinuousStates",
        "fmi2GetNominalsOfContinuousStates" => "fmi3GetNominalsOfContinuousStates",
        other => other,
    }
}
