//! One FMU instance: the state machine and every argument check, generic over the model and
//! common to the FMI versions (the ABIs in `fmi2`/`fmi3` only convert C arguments and names; the
//! function names in messages are FMI 2.0's, which FMI 3.0 masters recognise as well). Every
//! method logs why it fails through the master's logger; a failure that returns an error puts the
//! instance in the error state, as FMI 2.0 section 2.1.3 requires (from there only get, reset,
//! free, debug logging and the FMU-state functions are allowed).

use super::description::*;
use super::logger::Logger;
use super::me::MeHooks;
use super::model::{CoSimulation, Failure, Model, Phase};
use super::snapshot::Snapshot;
use super::state::{rule, settable_in, Fsm, Interface, Op, Status, Version};

/// FNV-1a of the GUID and the FMI version: tags an instance so a pointer of another model, or of
/// the other version's functions of the same library, is refused.
const fn tag(guid: &str, version: Version) -> u64 {
    let b = guid.as_bytes();
    let mut h: u64 = match version {
        Version::Fmi2 => 0xcbf29ce484222325,
        Version::Fmi3 => 0x6c62272e07bb0142,
    };
    let mut i = 0;
    while i < b.len() {
        #[allow(clippy::indexing_slicing, reason = "i < b.len(), and a const fn has no iterators")]
        let byte = b[i];
        h ^= byte as u64;
        h = h.wrapping_mul(0x100000001b3);
        i += 1;
    }
    h
}

/// Is `x` a finite value within `v`'s [min, max]?
#[inline]
fn in_range(v: &Variable, x: f64) -> bool {
    x.is_finite() && x >= v.min && x <= v.max
}

#[repr(C)]
pub struct Instance<M: Model> {
    /// First field, so a component pointer can be checked before anything else is read.
    magic: u64,
    pub log: Logger,
    pub(super) interface: Interface,
    version: Version,
    /// The Model Exchange functions of the model (None: Co-Simulation only).
    pub(super) me: Option<MeHooks<M>>,
    pub(super) fsm: Fsm,
    pub(super) time: f64,
    pub(super) values: Values,
    /// Inputs, states or parameters changed since outputs were last calculated.
    pub(super) dirty: bool,
    /// Co-Simulation: the lazy variables (local derivatives, event indicators) are older than the
    /// last calculation. Not part of an FMU state: set again on restoring one.
    derived_stale: bool,
    /// Parameters may have changed since the model last derived from them
    /// ([`Model::parameters_changed`]). Not part of an FMU state: set again on restoring one.
    params_dirty: bool,
    pub(super) model: M,
    /// The experiment: startTime and, if the master defined one, stopTime (FMI 2.0.5 section
    /// 2.1.6, FMI 3.0.2 section 2.3.2: computing past it is an error). Not part of an FMU state:
    /// the experiment belongs to the instance, as its callbacks do.
    pub(super) start: f64,
    pub(super) stop: Option<f64>,
    /// Model Exchange: the times fmi3SetTime may not go back past (FMI 3.0.2 section 3.2.1): the
    /// last entry into event mode, and the second-last and last fmiCompletedIntegratorStep.
    pub(super) event_time: f64,
    pub(super) step_times: [f64; 2],
    /// FMU states handed out by this instance and not yet freed: a pointer not in this list is
    /// refused rather than dereferenced, and the rest are freed with the instance.
    states: Vec<*mut Snapshot<M>>,
}

impl<M: Model> Instance<M> {
    const fn magic(version: Version) -> u64 {
        tag(M::DESCRIPTION.guid, version)
    }

    /// A new instance for `interface`; `me` carries the model's Model Exchange functions (required
    /// for, and only used by, a Model Exchange instance).
    pub fn new(log: Logger, version: Version, interface: Interface, me: Option<MeHooks<M>>) -> Self {
        debug_assert!(interface == Interface::CoSimulation || me.is_some());
        Instance {
            magic: Self::magic(version),
            log,
            interface,
            version,
            me,
            fsm: Fsm::Instantiated,
            time: 0.0,
            values: Values::from_start(M::DESCRIPTION),
            dirty: true,
            derived_stale: true,
            params_dirty: true,
            model: M::new(),
            start: 0.0,
            stop: None,
            event_time: f64::NEG_INFINITY,
            step_times: [f64::NEG_INFINITY; 2],
            states: Vec::new(),
        }
    }

    pub fn magic_ok(&self, version: Version) -> bool {
        self.magic == Self::magic(version)
    }

    pub fn fsm(&self) -> Fsm {
        self.fsm
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    /// Logs an error, enters the error state and returns Status::Error. FMI 3.0 has no error
    /// state: "If any function called in super state FMU State Settable returns fmi3Error, the
    /// FMU enters state Terminated" (FMI 3.0.2 section 2.3.1).
    pub fn fail(&mut self, args: std::fmt::Arguments) -> Status {
        self.log.error(args);
        self.fsm = match self.version {
            Version::Fmi2 => Fsm::Error,
            Version::Fmi3 => Fsm::Terminated,
        };
        Status::Error
    }

    /// The name of `op`'s function in this instance's FMI version (messages name the function the
    /// master called).
    pub fn name(&self, op: Op) -> &'static str {
        rule(self.version, op).name
    }

    pub fn version(&self) -> Version {
        self.version
    }

    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// Is `op` allowed in the current state, by the state table of this instance's version and
    /// interface (docs/state-tables.md)? If not: log, error state, false.
    pub fn check(&mut self, op: Op) -> bool {
        let r = rule(self.version, op);
        let mine = self.interface;
        if self.fsm.bit() & r.mask(mine) != 0 {
            return true;
        }
        let func = r.name;
        let other = match mine {
            Interface::CoSimulation => Interface::ModelExchange,
            Interface::ModelExchange => Interface::CoSimulation,
        };
        if r.mask(mine) == 0 && r.mask(other) != 0 {
            self.fail(format_args!("{func}: Illegal call: a {other:?} function, and this is a {mine:?} instance"));
        } else {
            let state = self.fsm;
            self.fail(format_args!("{func}: Illegal call sequence ({func} is not allowed in state {state:?})"));
        }
        false
    }

    pub(super) fn apply_failure(&mut self, func: &str, f: Failure) -> Status {
        match f {
            Failure::Discard(msg) => {
                self.log.discard(format_args!("{func}: {msg}"));
                Status::Discard
            }
            Failure::Error(msg) => self.fail(format_args!("{func}: {msg}")),
        }
    }

    fn phase(&self) -> Phase {
        match self.fsm {
            Fsm::Instantiated | Fsm::InitializationMode => Phase::Initialization,
            _ => Phase::Stepping,
        }
    }

    /// Brings calculated variables up to date: the model's `calculate`, and in a Model Exchange
    /// instance its derivatives from the states (which the outputs may need).
    pub(super) fn refresh(&mut self, func: &str) -> Status {
        if self.dirty {
            if self.params_dirty {
                self.model.parameters_changed(&self.values);
                self.params_dirty = false;
            }
            let phase = self.phase();
            let mut result = self.model.calculate(&mut self.values, phase, &self.log);
            if let (Ok(()), Some(me), Interface::ModelExchange) = (&result, self.me, self.interface) {
                result = (me.derivatives)(&mut self.model, &mut self.values, &self.log);
            }
            if let Err(f) = result {
                return self.apply_failure(func, f);
            }
            self.dirty = false;
            self.derived_stale = self.interface == Interface::CoSimulation;
        }
        Status::Ok
    }

    fn lookup(&mut self, func: &str, vr: u32, ty: VarType) -> Result<&'static Variable, Status> {
        match M::DESCRIPTION.variable(vr) {
            None => Err(self.fail(format_args!("{func}: unknown value reference {vr}"))),
            Some(v) if v.var_type != ty => Err(self.fail(format_args!(
                "{func}: value reference {vr} ({}) is a {:?} variable, not {ty:?}",
                v.name, v.var_type
            ))),
            Some(v) => Ok(v),
        }
    }

    /// The common part of every fmi2GetXXX: state, value references, types, fresh outputs.
    fn prepare_get(&mut self, op: Op, vrs: &[u32], ty: VarType) -> Status {
        let func = self.name(op);
        if !self.check(op) {
            return Status::Error;
        }
        let mut lazy = false;
        for &vr in vrs {
            match self.lookup(func, vr, ty) {
                Ok(v) => lazy |= v.lazy,
                Err(s) => return s,
            }
        }
        if let Some(t) = M::DESCRIPTION.time {
            self.values.set_real_at(t, self.time);
        }
        if self.fsm == Fsm::Error {
            // Values stay readable for diagnosis; nothing is recalculated in the error state.
            return Status::Ok;
        }
        let s = self.refresh(func);
        if s != Status::Ok || !(lazy && self.derived_stale) {
            return s;
        }
        // Co-Simulation reads a local derivative or indicator: the model's derivatives now.
        if let Some(me) = self.me {
            if let Err(e) = (me.derivatives)(&mut self.model, &mut self.values, &self.log) {
                return self.apply_failure(func, e);
            }
        }
        self.derived_stale = false;
        Status::Ok
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        let f = self.name(Op::GetReal);
        let s = self.prepare_get(Op::GetReal, vrs, VarType::Real);
        if s == Status::Ok {
            // Status::Ok promises usable numbers: a model that evaluated to inf or NaN at finite
            // inputs and parameters (e.g. an overflow) is refused rather than passed on.
            if let Some(&vr) = vrs.iter().find(|&&vr| !self.values.real_at(vr).is_finite()) {
                let (name, x) = (M::DESCRIPTION.variable(vr).map_or("?", |v| v.name), self.values.real_at(vr));
                return self.fail(format_args!("{f}: {name} = {x} is not finite at these inputs and parameters"));
            }
            for (o, &vr) in out.iter_mut().zip(vrs) {
                *o = self.values.real_at(vr);
            }
        }
        s
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        let s = self.prepare_get(Op::GetInteger, vrs, VarType::Integer);
        if s == Status::Ok {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                *o = self.values.integer_at(vr);
            }
        }
        s
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        let s = self.prepare_get(Op::GetBoolean, vrs, VarType::Boolean);
        if s == Status::Ok {
            for (o, &vr) in out.iter_mut().zip(vrs) {
                *o = self.values.boolean_at(vr) as i32;
            }
        }
        s
    }

    /// No variables of type `ty`: any value reference is unknown, none is fine.
    pub fn none_of_type(&mut self, op: Op, ty: &str, vrs: &[u32]) -> Status {
        let func = self.name(op);
        if !self.check(op) {
            return Status::Error;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => self.fail(format_args!("{func}: unknown value reference {vr} (this FMU has no {ty} variables)")),
        }
    }

    /// May `v` be set now? [`settable_in`]'s rules, and in Model Exchange a continuous-time state
    /// in continuous-time mode (FMI 2.0.5 section 3.2.3 footnote 5; FMI 3.0.2 section 3.2.1) and,
    /// in FMI 3.0, in event mode (section 2.3.5): the same as fmiSetContinuousStates of that one.
    fn settable(&self, v: &Variable) -> bool {
        settable_in(v, self.fsm)
            || (self.interface == Interface::ModelExchange
                && (self.fsm == Fsm::ContinuousTimeMode || (self.fsm == Fsm::EventMode && self.version == Version::Fmi3))
                && M::DESCRIPTION.states.iter().any(|s| s.state == v.value_reference))
    }

    fn check_settable(&mut self, func: &str, v: &Variable) -> Status {
        if self.settable(v) {
            return Status::Ok;
        }
        let why = match (v.causality, v.variability) {
            (Causality::Output, _) => "it is an output",
            (Causality::CalculatedParameter, _) => "it is a calculated parameter",
            (Causality::Parameter, Variability::Fixed) => "it is a fixed parameter and the FMU is initialized",
            _ => "it is not settable in this state",
        };
        self.fail(format_args!("{func}: cannot set {} (value reference {}): {why}", v.name, v.value_reference))
    }

    fn check_range(&mut self, func: &str, v: &Variable, x: f64) -> Status {
        if !x.is_finite() {
            return self.fail(format_args!("{func}: {} = {x} refused: not a finite number", v.name));
        }
        if x < v.min || x > v.max {
            return self.fail(format_args!(
                "{func}: {} = {x} refused: outside [{}, {}]",
                v.name, v.min, v.max
            ));
        }
        Status::Ok
    }

    fn prepare_set(&mut self, op: Op, vrs: &[u32], ty: VarType, value: impl Fn(usize) -> f64) -> Status {
        let func = self.name(op);
        if !self.check(op) {
            return Status::Error;
        }
        // Everything is checked before anything is written: a refused call changes no value.
        // The common case, every value acceptable, is one pass of plain comparisons; only a
        // refused call goes through the checks below, which say why.
        let mut parameter = false;
        let acceptable = vrs.iter().enumerate().all(|(i, &vr)| {
            M::DESCRIPTION.variable(vr).is_some_and(|v| {
                parameter |= v.causality == Causality::Parameter;
                v.var_type == ty && self.settable(v) && (ty == VarType::Boolean || in_range(v, value(i)))
            })
        });
        if acceptable {
            if !vrs.is_empty() {
                self.dirty = true;
                self.params_dirty |= parameter;
            }
            return Status::Ok;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let v = match self.lookup(func, vr, ty) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let s = self.check_settable(func, v);
            if s != Status::Ok {
                return s;
            }
            if ty != VarType::Boolean {
                let s = self.check_range(func, v, value(i));
                if s != Status::Ok {
                    return s;
                }
            }
        }
        // Not reached unless the two passes disagree; then take the conservative way.
        if !vrs.is_empty() {
            self.dirty = true;
            self.params_dirty = true;
        }
        Status::Ok
    }

    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        // the ABI passes both with the master's one count; a shorter `vals` reads as NaN, refused
        let s = self.prepare_set(Op::SetReal, vrs, VarType::Real, |i| vals.get(i).copied().unwrap_or(f64::NAN));
        if s == Status::Ok {
            for (&vr, &x) in vrs.iter().zip(vals) {
                self.values.set_real_at(vr, x);
            }
        }
        s
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Status {
        let s = self.prepare_set(Op::SetInteger, vrs, VarType::Integer, |i| vals.get(i).map_or(f64::NAN, |&x| x as f64));
        if s == Status::Ok {
            for (&vr, &x) in vrs.iter().zip(vals) {
                self.values.set_integer_at(vr, x);
            }
        }
        s
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[i32]) -> Status {
        let s = self.prepare_set(Op::SetBoolean, vrs, VarType::Boolean, |_| 0.0);
        if s == Status::Ok {
            for (&vr, &x) in vrs.iter().zip(vals) {
                self.values.set_boolean_at(vr, x != 0);
            }
        }
        s
    }

    /// fmi2SetupExperiment (FMI 3.0: the experiment part of fmi3EnterInitializationMode).
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        let f = self.name(Op::SetupExperiment);
        if !self.check(Op::SetupExperiment) {
            return Status::Error;
        }
        self.experiment(f, tolerance, start, stop)
    }

    /// The experiment's arguments, for fmi2SetupExperiment and fmi3EnterInitializationMode (`f`
    /// names the function called). startTime and stopTime must be finite with stop >= start
    /// (anything else has no meaning as an interval of time); the tolerance is taken whatever it
    /// is: the FMUs integrate with fixed substeps and use none, so no value of it can give a wrong
    /// result ("An FMU for Co-Simulation might ignore this argument", FMI 2.0.5 section 2.1.6;
    /// OMSimulator always passes toleranceDefined with 0.0). An unusable one is logged.
    pub fn experiment(&mut self, f: &str, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        if !start.is_finite() {
            return self.fail(format_args!("{f}: startTime {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return self.fail(format_args!("{f}: stopTime {stop} must be finite and >= startTime {start}"));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                self.log.trace(format_args!("{f}: tolerance {tol} accepted and ignored (this FMU integrates with fixed substeps and uses no tolerance)"));
            }
        }
        self.time = start;
        self.start = start;
        self.stop = stop;
        Status::Ok
    }

    /// Is `t` past stopTime? A master that sums its steps reaches stopTime with rounding, so the
    /// margin is 1e-9 of the time (at least 1e-9).
    pub(super) fn past_stop(&self, t: f64) -> Option<f64> {
        self.stop.filter(|&stop| t - stop > 1e-9 * stop.abs().max(1.0))
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if !self.check(Op::EnterInitializationMode) {
            return Status::Error;
        }
        self.fsm = Fsm::InitializationMode;
        self.dirty = true;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        let f = self.name(Op::ExitInitializationMode);
        if !self.check(Op::ExitInitializationMode) {
            return Status::Error;
        }
        let result = self
            .model
            .check_parameters(&self.values)
            .and_then(|_| self.model.exit_initialization(&mut self.values, &self.log));
        if let Err(e) = result {
            let e = match e {
                Failure::Discard(m) | Failure::Error(m) => Failure::Error(m),
            };
            return self.apply_failure(f, e);
        }
        // Co-Simulation is then at its first communication point (FMI 3.0: Step Mode), Model
        // Exchange in event mode: the first event.
        self.fsm = match self.interface {
            Interface::CoSimulation => Fsm::StepComplete,
            Interface::ModelExchange => Fsm::EventMode,
        };
        self.event_time = self.time;
        self.dirty = true;
        self.refresh(f)
    }

    pub fn terminate(&mut self) -> Status {
        if !self.check(Op::Terminate) {
            return Status::Error;
        }
        self.fsm = Fsm::Terminated;
        Status::Ok
    }

    /// Back to the state after instantiation: start values, time 0, no experiment. Debug logging
    /// settings and FMU states handed out stay as they are.
    pub fn reset(&mut self) -> Status {
        if !self.check(Op::Reset) {
            return Status::Error;
        }
        self.values.reset_to_start(M::DESCRIPTION);
        self.model = M::new();
        self.time = 0.0;
        self.start = 0.0;
        self.stop = None;
        self.event_time = f64::NEG_INFINITY;
        self.step_times = [f64::NEG_INFINITY; 2];
        self.dirty = true;
        self.params_dirty = true;
        self.fsm = Fsm::Instantiated;
        Status::Ok
    }

    // ---- FMU states -------------------------------------------------------------------------

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            interface: self.interface,
            fsm: self.fsm,
            time: self.time,
            event_time: self.event_time,
            step_times: self.step_times,
            dirty: self.dirty,
            values: self.values.clone(),
            model: self.model.clone(),
        }
    }

    fn owns(&self, p: *mut Snapshot<M>) -> bool {
        !p.is_null() && self.states.contains(&p)
    }

    /// fmi2GetFMUstate: `*slot` is NULL (allocate) or a state of this instance (overwrite).
    pub fn get_fmu_state(&mut self, slot: &mut *mut Snapshot<M>) -> Status {
        let f = self.name(Op::GetFMUState);
        if !self.check(Op::GetFMUState) {
            return Status::Error;
        }
        let snap = self.snapshot();
        if slot.is_null() {
            let p = Box::into_raw(Box::new(snap));
            self.states.push(p);
            *slot = p;
        } else if self.owns(*slot) {
            // SAFETY: p is a live Box this instance allocated and has not freed.
            unsafe { **slot = snap };
        } else {
            return self.fail(format_args!("{f}: *FMUstate is neither NULL nor a state of this instance"));
        }
        Status::Ok
    }

    // p is dereferenced only after owns(p) has found it among the live Boxes this instance made.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_fmu_state(&mut self, p: *mut Snapshot<M>) -> Status {
        let f = self.name(Op::SetFMUState);
        if !self.check(Op::SetFMUState) {
            return Status::Error;
        }
        if !self.owns(p) {
            return self.fail(format_args!("{f}: not a state of this instance (NULL, freed or foreign)"));
        }
        // SAFETY: owned, live.
        let snap = unsafe { &*p };
        if snap.interface != self.interface {
            let (theirs, mine) = (snap.interface, self.interface);
            return self.fail(format_args!("{f}: a state of a {theirs:?} instance cannot be set into a {mine:?} instance"));
        }
        self.fsm = snap.fsm;
        self.time = snap.time;
        self.event_time = snap.event_time;
        self.step_times = snap.step_times;
        self.dirty = snap.dirty;
        self.values.clone_from(&snap.values);
        self.model = snap.model.clone();
        self.params_dirty = true;
        self.derived_stale = true;
        Status::Ok
    }

    pub fn free_fmu_state(&mut self, slot: &mut *mut Snapshot<M>) -> Status {
        let f = self.name(Op::FreeFMUState);
        if !self.check(Op::FreeFMUState) {
            return Status::Error;
        }
        if slot.is_null() {
            return Status::Ok;
        }
        let Some(i) = self.states.iter().position(|q| *q == *slot) else {
            return self.fail(format_args!("{f}: not a state of this instance (already freed or foreign)"));
        };
        let p = self.states.swap_remove(i);
        // SAFETY: allocated by Box::into_raw in get/deserialize, removed from the list once.
        drop(unsafe { Box::from_raw(p) });
        *slot = std::ptr::null_mut();
        Status::Ok
    }

    fn encode(&mut self, op: Op, p: *mut Snapshot<M>) -> Result<Vec<u8>, Status> {
        let func = self.name(op);
        if !self.check(op) {
            return Err(Status::Error);
        }
        if !self.owns(p) {
            return Err(self.fail(format_args!("{func}: not a state of this instance")));
        }
        // SAFETY: owned, live.
        unsafe { &*p }.encode().map_err(|e| self.fail(format_args!("{func}: {e}")))
    }

    pub fn serialized_size(&mut self, p: *mut Snapshot<M>, size: &mut usize) -> Status {
        match self.encode(Op::SerializedFMUStateSize, p) {
            Ok(bytes) => {
                *size = bytes.len();
                Status::Ok
            }
            Err(s) => s,
        }
    }

    pub fn serialize(&mut self, p: *mut Snapshot<M>, out: &mut [u8]) -> Status {
        let f = self.name(Op::SerializeFMUState);
        match self.encode(Op::SerializeFMUState, p) {
            Ok(bytes) if bytes.len() <= out.len() => {
                out.iter_mut().zip(&bytes).for_each(|(o, b)| *o = *b);
                Status::Ok
            }
            Ok(bytes) => self.fail(format_args!(
                "{f}: buffer of {} bytes, the state needs {} (ask {})",
                out.len(),
                bytes.len(),
                self.name(Op::SerializedFMUStateSize)
            )),
            Err(s) => s,
        }
    }

    pub fn deserialize(&mut self, buf: &[u8], slot: &mut *mut Snapshot<M>) -> Status {
        let f = self.name(Op::DeserializeFMUState);
        if !self.check(Op::DeserializeFMUState) {
            return Status::Error;
        }
        if !slot.is_null() && !self.owns(*slot) {
            return self.fail(format_args!("{f}: *FMUstate is neither NULL nor a state of this instance"));
        }
        let snap = match Snapshot::<M>::decode(buf) {
            Ok(s) => s,
            Err(e) => return self.fail(format_args!("{f}: {e}")),
        };
        if snap.interface != self.interface {
            let (theirs, mine) = (snap.interface, self.interface);
            return self.fail(format_args!("{f}: the buffer holds a state of a {theirs:?} instance, this is a {mine:?} instance"));
        }
        if self.version == Version::Fmi3 && matches!(snap.fsm, Fsm::Error | Fsm::StepFailed) {
            // FMI 3.0 has neither state: an FMI 2.0 instance's state in an error or stepFailed.
            return self.fail(format_args!("{f}: the buffer holds a state in {:?}, which FMI 3.0 has not", snap.fsm));
        }
        if slot.is_null() {
            let p = Box::into_raw(Box::new(snap));
            self.states.push(p);
            *slot = p;
        } else {
            // SAFETY: owned, live.
            unsafe { **slot = snap };
        }
        Status::Ok
    }
}

impl<M: CoSimulation> Instance<M> {
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        let f = self.name(Op::DoStep);
        if !self.check(Op::DoStep) {
            return Status::Error;
        }
        if !(h.is_finite() && h > 0.0) {
            return self.fail(format_args!("{f}: communicationStepSize {h} must be finite and positive"));
        }
        if !t.is_finite() || (t - self.time).abs() > 1e-9 * self.time.abs().max(1.0) {
            let now = self.time;
            return self.fail(format_args!(
                "{f}: currentCommunicationPoint {t} is not the FMU's time {now}"
            ));
        }
        if let Some(stop) = self.past_stop(t + h) {
            // FMI 2.0.5 section 2.1.6, FMI 3.0.2 section 2.3.2: "if the environment tries to
            // compute past stopTime the FMU has to return fmi2Error".
            return self.fail(format_args!("{f}: the step from {t} by {h} ends past stopTime {stop}"));
        }
        let s = self.refresh(f);
        if s != Status::Ok {
            return s;
        }
        match self.model.do_step(&mut self.values, t, h, &self.log) {
            Ok(()) => {
                self.time = t + h;
                self.dirty = true;
                Status::Ok
            }
            Err(e) => {
                let s = self.apply_failure(f, e);
                // FMI 2.0: a discarded step leaves the slave in stepFailed; FMI 3.0 has no such
                // state, a discard leaves the FMU "in the same state as before the call"
                // (section 4.2.1), Step Mode.
                if s == Status::Discard && self.version == Version::Fmi2 {
                    self.fsm = Fsm::StepFailed;
                }
                s
            }
        }
    }
}

impl<M: Model> Drop for Instance<M> {
    fn drop(&mut self) {
        for p in self.states.drain(..) {
            // SAFETY: every pointer in the list is a live Box of this instance.
            drop(unsafe { Box::from_raw(p) });
        }
        self.magic = 0;
    }
}
