//! FMI 2.0 Co-Simulation conformance and argument abuse, through the C functions of the built
//! FMUs (the checks that read an Integer parameter or a min/max: the plant and the controller;
//! the others: also the arc experiment's PlanarMotion and ArcGuidance): the calling-sequence
//! table of FMI 2.0 section 4.2.4 in every reachable state, every pointer, value-reference, value and step-size check, fmi2Instantiate's checks, the status
//! queries, the unsupported functions and the logging rules.

mod common;
use common::*;
use std::ffi::{c_char, c_int, CString};
use std::ptr::{null, null_mut};

// ---- states ---------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    InitMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}
use St::*;

/// One FMI call on an instance, as a test case (a closure, or a plain function).
type Call = Box<dyn Fn(&Instance) -> Status>;
type CallFn = fn(&Instance) -> Status;

const ALL_STATES: [St; 6] = [Instantiated, InitMode, StepComplete, StepFailed, Terminated, Error];

/// Reaches `st` on a fresh instance. None: the model cannot reach it (the controller's doStep is
/// static and is never discarded, so it has no stepFailed).
fn reach(fmu: &'static Fmu, st: St, name: &str) -> Option<Instance> {
    let i = fmu.instance(name);
    match st {
        Instantiated => {}
        InitMode => {
            assert_eq!(i.setup(0.0), OK);
            assert_eq!(i.enter_init(), OK);
        }
        StepComplete => i.init(),
        StepFailed => {
            if !fmu.is_plant() {
                return None;
            }
            i.init();
            enter_step_failed(&i);
        }
        Terminated => {
            i.init();
            assert_eq!(i.terminate(), OK);
        }
        Error => {
            i.init();
            // fmi2SetupExperiment is not allowed after initialization: fmi2Error, error state.
            assert_eq!(i.setup(0.0), ERROR);
        }
    }
    i.clear_logs();
    Some(i)
}

/// Plant at a communication point: a step of 1e6 s with tau1 = 1e3 N.m needs more substeps than
/// the plant allows, so it is discarded (stepFailed).
fn enter_step_failed(i: &Instance) {
    let t = i.get_real_status(LAST_SUCCESSFUL_TIME).1;
    assert_eq!(i.set_real(&[i.fmu.vr("tau1")], &[1e3]), OK);
    let n = i.log_len();
    assert_eq!(i.do_step(t, 1e6), DISCARD, "{:?}", i.logs());
    i.assert_logged_since(n, DISCARD, "fmi2DoStep");
}

/// Asserts that `i` is in the error state: only there are fmi2SetReal (instantiated,
/// initializationMode, stepComplete) and fmi2GetBooleanStatus (stepComplete, stepFailed,
/// terminated) both refused. A saved FMU state puts the instance back between the probes. Then
/// values are readable, and fmi2Reset brings it back to a usable instantiated state.
fn assert_error_state(i: &Instance) {
    let m = i.fmu.model;
    let input = i.fmu.first_input();
    let mut s = i.new_state();
    assert_eq!(i.set_real(&[input.vr], &[input.good_value()]), ERROR, "{m}: fmi2SetReal allowed: not in the error state");
    assert_eq!(i.set_state(s), OK, "{m}: fmi2SetFMUstate in the error state: {:?}", i.logs());
    assert_eq!(
        i.get_boolean_status(TERMINATED).0,
        ERROR,
        "{m}: fmi2GetBooleanStatus allowed: not in the error state"
    );
    assert_eq!(i.set_state(s), OK);
    assert_eq!(i.get_real(&[i.fmu.first_output().vr]).0, OK, "{m}: fmi2GetReal must work in the error state");
    assert_eq!(i.set_debug_logging(true, &[]), OK, "{m}: fmi2SetDebugLogging must work in the error state");
    assert_eq!(i.free_state(&mut s), OK);
    assert_eq!(i.reset(), OK, "{m}: fmi2Reset in the error state: {:?}", i.logs());
    i.init();
    assert_eq!(i.do_step(0.0, 1e-3), OK, "{m}: not usable after fmi2Reset: {:?}", i.logs());
    assert!(i.reals(&i.fmu.real_outputs()).iter().all(|x| x.is_finite()));
}

/// Asserts fmi2Error, an error message naming `func` under this instance's name, and the error
/// state.
fn assert_refused(i: &Instance, from: usize, status: Status, func: &str) {
    assert_eq!(status, ERROR, "{}: {func} should return fmi2Error; log {:?}", i.fmu.model, i.sink.since(from));
    i.assert_logged_since(from, ERROR, func);
    assert_error_state(i);
}

// ---- the functions --------------------------------------------------------------------------

/// Declares the functions once: the enum and the list of all of them.
macro_rules! functions {
    ($($f:ident),* $(,)?) => {
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        enum F {
            $($f),*
        }
        /// Every function that takes a component and may be called in some state (fmi2FreeInstance,
        /// the one other, is allowed in every state and is called when each instance is dropped).
        const FUNCTIONS: &[F] = &[$(F::$f),*];
    };
}

functions!(
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
);

impl F {
    fn c_name(self) -> String {
        format!("fmi2{self:?}")
    }

    /// FMI 2.0 section 4.2.4, the table of allowed calls in Co-Simulation.
    fn allowed_in(self, st: St) -> bool {
        use F::*;
        match self {
            SetDebugLogging | Reset => true,
            GetFMUstate | SetFMUstate | FreeFMUstate | SerializedFMUstateSize | SerializeFMUstate
            | DeSerializeFMUstate => true,
            SetupExperiment | EnterInitializationMode => st == Instantiated,
            ExitInitializationMode => st == InitMode,
            Terminate => matches!(st, StepComplete | StepFailed),
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => st != Instantiated,
            SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => {
                matches!(st, Instantiated | InitMode | StepComplete)
            }
            GetRealOutputDerivatives => matches!(st, StepComplete | StepFailed | Terminated | Error),
            DoStep => st == StepComplete,
            CancelStep => false, // stepInProgress only: doStep is synchronous
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                matches!(st, StepComplete | StepFailed | Terminated)
            }
        }
    }

    /// What a call where it is allowed returns (the unsupported functions always fail).
    fn expected_when_allowed(self) -> Status {
        use F::*;
        match self {
            GetDirectionalDerivative | SetRealInputDerivatives | GetRealOutputDerivatives => ERROR,
            GetStatus | GetIntegerStatus | GetStringStatus => DISCARD,
            _ => OK,
        }
    }

    /// Calls the function with arguments that are valid in `st` (so a refusal can only come from
    /// the state).
    fn call(self, i: &Instance, st: St) -> Status {
        use F::*;
        let fmu = i.fmu;
        let int_par = fmu.integer_parameter();
        match self {
            SetDebugLogging => i.set_debug_logging(true, &["logStatusError", "logAll"]),
            SetupExperiment => i.setup(0.0),
            EnterInitializationMode => i.enter_init(),
            ExitInitializationMode => i.exit_init(),
            Terminate => i.terminate(),
            Reset => i.reset(),
            GetReal => i.get_real(&[fmu.first_output().vr]).0,
            GetInteger => i.get_integer(&[int_par.vr]).0,
            GetBoolean => i.get_boolean(&[]).0, // no Boolean variables: nvr = 0
            GetString => i.get_string(&[]),     // no String variables: nvr = 0
            SetReal => i.set_real(&[fmu.first_input().vr], &[fmu.first_input().good_value()]),
            SetInteger => {
                // A fixed parameter: settable before initialization only; nvr = 0 after.
                if matches!(st, Instantiated | InitMode) {
                    i.set_integer(&[int_par.vr], &[int_par.good_value() as i32])
                } else {
                    i.set_integer(&[], &[])
                }
            }
            SetBoolean => i.set_boolean(&[], &[]),
            SetString => i.set_string(&[]),
            GetFMUstate => {
                let mut s = null_mut();
                let r = i.get_state(&mut s);
                if r == OK {
                    assert_eq!(i.free_state(&mut s), OK);
                }
                r
            }
            SetFMUstate => {
                let mut s = i.new_state();
                let r = i.set_state(s);
                i.free_state(&mut s);
                r
            }
            FreeFMUstate => {
                let mut s = i.new_state();
                i.free_state(&mut s)
            }
            SerializedFMUstateSize => {
                let mut s = i.new_state();
                let r = i.state_size(s).0;
                i.free_state(&mut s);
                r
            }
            SerializeFMUstate => {
                let mut s = i.new_state();
                let mut buf = vec![0u8; 1 << 16];
                let r = i.serialize_into(s, &mut buf);
                i.free_state(&mut s);
                r
            }
            DeSerializeFMUstate => {
                let mut s = i.new_state();
                let bytes = i.serialize(s);
                let mut t = null_mut();
                let r = i.deserialize(&bytes, &mut t);
                i.free_state(&mut s);
                if !t.is_null() {
                    i.free_state(&mut t);
                }
                r
            }
            GetDirectionalDerivative => i.get_directional_derivative(),
            SetRealInputDerivatives => i.set_real_input_derivatives(),
            GetRealOutputDerivatives => i.get_real_output_derivatives(),
            DoStep => i.do_step(0.0, 1e-3),
            CancelStep => i.cancel_step(),
            GetStatus => i.get_status(DO_STEP_STATUS).0,
            GetRealStatus => i.get_real_status(LAST_SUCCESSFUL_TIME).0,
            GetIntegerStatus => i.get_integer_status(DO_STEP_STATUS).0,
            GetBooleanStatus => i.get_boolean_status(TERMINATED).0,
            GetStringStatus => i.get_string_status(PENDING_STATUS).0,
        }
    }
}

#[test]
fn version_and_types_platform() {
    for fmu in every_model() {
        let v = unsafe { std::ffi::CStr::from_ptr((fmu.api.get_version)()) };
        assert_eq!(v.to_str().unwrap(), "2.0", "{}", fmu.model);
        let p = unsafe { std::ffi::CStr::from_ptr((fmu.api.get_types_platform)()) };
        assert_eq!(p.to_str().unwrap(), "default", "{}", fmu.model);
    }
}

/// Every function in every reachable state: forbidden calls return fmi2Error, log a message
/// naming the function under the instance's name and leave the instance in the error state
/// (from which fmi2Reset recovers); allowed calls return what they should.
#[test]
fn calling_sequence_table_in_every_state() {
    let mut forbidden = 0;
    for fmu in both() {
        for st in ALL_STATES {
            for &f in FUNCTIONS {
                let name = format!("{}-{st:?}-{f:?}", fmu.model);
                let Some(i) = reach(fmu, st, &name) else { continue };
                let n = i.log_len();
                let r = f.call(&i, st);
                let func = f.c_name();
                if f.allowed_in(st) {
                    let want = f.expected_when_allowed();
                    assert_eq!(r, want, "{name}: {func} in {st:?} returned {}; log {:?}", status_name(r), i.sink.since(n));
                    if want == ERROR {
                        // Allowed but unsupported: refused with the reason.
                        i.assert_logged_since(n, ERROR, &func);
                        assert!(i.sink.since(n).iter().any(|e| e.message.contains("not supported")), "{name}");
                        assert_error_state(&i);
                    }
                    if want == DISCARD {
                        i.assert_logged_since(n, DISCARD, &func);
                    }
                } else {
                    forbidden += 1;
                    assert_eq!(r, ERROR, "{name}: {func} is forbidden in {st:?} but returned {}", status_name(r));
                    i.assert_logged_since(n, ERROR, &func);
                    assert_error_state(&i);
                }
            }
        }
    }
    // 30 functions x 6 states (5 for the controller): the table forbids this many.
    assert!(forbidden > 100, "only {forbidden} forbidden calls checked");
}

#[test]
fn error_state_allows_get_reset_free_logging_and_fmu_states_only() {
    for fmu in both() {
        let i = reach(fmu, Error, &format!("{}-err", fmu.model)).unwrap();
        let out = i.reals(&fmu.real_outputs());
        assert!(out.iter().all(|x| x.is_finite()));
        assert_eq!(i.get_integer(&[fmu.integer_parameter().vr]).0, OK);
        assert_eq!(i.set_debug_logging(false, &[]), OK);
        assert_eq!(i.set_debug_logging(true, &["logAll"]), OK);
        let mut s = i.new_state();
        let bytes = i.serialize(s);
        let mut t = null_mut();
        assert_eq!(i.deserialize(&bytes, &mut t), OK);
        assert_eq!(i.set_state(t), OK);
        assert_eq!(i.free_state(&mut t), OK);
        assert_eq!(i.free_state(&mut s), OK);
        // ... and nothing else.
        for (what, r) in [
            ("fmi2DoStep", i.do_step(0.0, 1e-3)),
            ("fmi2Terminate", i.terminate()),
            ("fmi2EnterInitializationMode", i.enter_init()),
            ("fmi2ExitInitializationMode", i.exit_init()),
            ("fmi2SetReal", i.set_real(&[fmu.first_input().vr], &[fmu.first_input().good_value()])),
            ("fmi2GetRealStatus", i.get_real_status(LAST_SUCCESSFUL_TIME).0),
        ] {
            assert_eq!(r, ERROR, "{}: {what} in the error state", fmu.model);
        }
        assert_error_state(&i);
    }
}

// ---- pointers -------------------------------------------------------------------------------

/// Every function with a NULL component: fmi2Error, no crash (nothing to log to).
#[test]
fn null_component_is_refused_by_every_function() {
    for fmu in every_model() {
        let a = &fmu.api;
        let c = null_mut();
        let vr = [0u32];
        let mut r = [0.0f64];
        let mut n = [0 as c_int];
        let mut sv: [*const c_char; 1] = [null()];
        let mut st = null_mut();
        let mut size = 0usize;
        let mut buf = [0 as c_char; 64];
        let mut v = 0 as c_int;
        let mut d = 0.0;
        let mut s = null();
        unsafe {
            let results = [
                (a.set_debug_logging)(c, 1, 0, null()),
                (a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
                (a.enter_initialization_mode)(c),
                (a.exit_initialization_mode)(c),
                (a.terminate)(c),
                (a.reset)(c),
                (a.get_real)(c, vr.as_ptr(), 1, r.as_mut_ptr()),
                (a.get_integer)(c, vr.as_ptr(), 1, n.as_mut_ptr()),
                (a.get_boolean)(c, vr.as_ptr(), 1, n.as_mut_ptr()),
                (a.get_string)(c, vr.as_ptr(), 1, sv.as_mut_ptr()),
                (a.set_real)(c, vr.as_ptr(), 1, r.as_ptr()),
                (a.set_integer)(c, vr.as_ptr(), 1, n.as_ptr()),
                (a.set_boolean)(c, vr.as_ptr(), 1, n.as_ptr()),
                (a.set_string)(c, vr.as_ptr(), 1, sv.as_ptr()),
                (a.get_fmu_state)(c, &mut st),
                (a.set_fmu_state)(c, st),
                (a.free_fmu_state)(c, &mut st),
                (a.serialized_fmu_state_size)(c, st, &mut size),
                (a.serialize_fmu_state)(c, st, buf.as_mut_ptr(), buf.len()),
                (a.deserialize_fmu_state)(c, buf.as_ptr(), buf.len(), &mut st),
                (a.get_directional_derivative)(c, vr.as_ptr(), 1, vr.as_ptr(), 1, r.as_ptr(), r.as_mut_ptr()),
                (a.set_real_input_derivatives)(c, vr.as_ptr(), 1, n.as_ptr(), r.as_ptr()),
                (a.get_real_output_derivatives)(c, vr.as_ptr(), 1, n.as_ptr(), r.as_mut_ptr()),
                (a.do_step)(c, 0.0, 1e-3, 1),
                (a.cancel_step)(c),
                (a.get_status)(c, DO_STEP_STATUS, &mut v),
                (a.get_real_status)(c, LAST_SUCCESSFUL_TIME, &mut d),
                (a.get_integer_status)(c, DO_STEP_STATUS, &mut v),
                (a.get_boolean_status)(c, TERMINATED, &mut v),
                (a.get_string_status)(c, DO_STEP_STATUS, &mut s),
            ];
            for (k, r) in results.iter().enumerate() {
                assert_eq!(*r, ERROR, "{}: function #{k} ({:?}) with a NULL component", fmu.model, FUNCTIONS[k]);
            }
            (a.free_instance)(c); // must not crash
        }
        assert!(st.is_null());
    }
}

/// A component of the other FMU passed to this one's functions is refused (its tag does not
/// match) and the other instance is left untouched.
#[test]
fn foreign_component_is_refused() {
    let (p, c) = (plant(), controller());
    let ctrl = c.instance("foreign-ctrl");
    ctrl.init();
    let before = ctrl.reals(&c.real_outputs());
    unsafe {
        let vr = [0u32];
        let mut x = [0.0];
        assert_eq!((p.api.get_real)(ctrl.c, vr.as_ptr(), 1, x.as_mut_ptr()), ERROR);
        assert_eq!((p.api.set_real)(ctrl.c, vr.as_ptr(), 1, x.as_ptr()), ERROR);
        assert_eq!((p.api.do_step)(ctrl.c, 0.0, 1e-3, 1), ERROR);
        assert_eq!((p.api.reset)(ctrl.c), ERROR);
        let mut s = null_mut();
        assert_eq!((p.api.get_fmu_state)(ctrl.c, &mut s), ERROR);
        assert!(s.is_null());
        (p.api.free_instance)(ctrl.c); // ignored: not a plant instance
    }
    assert_eq!(ctrl.reals(&c.real_outputs()), before);
    assert_eq!(ctrl.do_step(0.0, 1e-3), OK, "controller disturbed by foreign calls: {:?}", ctrl.logs());
}

#[test]
fn null_arrays_with_nvr_are_refused() {
    for fmu in both() {
        let out = fmu.first_output().vr;
        let inp = fmu.first_input().vr;
        let ip = fmu.integer_parameter().vr;
        let cases: Vec<(&str, Call)> = vec![
            ("fmi2GetReal", Box::new(|i: &Instance| unsafe { (i.api().get_real)(i.c, null(), 1, [0.0].as_mut_ptr()) })),
            ("fmi2GetReal", Box::new(move |i: &Instance| unsafe { (i.api().get_real)(i.c, [out].as_ptr(), 1, null_mut()) })),
            ("fmi2SetReal", Box::new(|i: &Instance| unsafe { (i.api().set_real)(i.c, null(), 1, [0.0].as_ptr()) })),
            ("fmi2SetReal", Box::new(move |i: &Instance| unsafe { (i.api().set_real)(i.c, [inp].as_ptr(), 1, null()) })),
            ("fmi2GetInteger", Box::new(move |i: &Instance| unsafe { (i.api().get_integer)(i.c, [ip].as_ptr(), 1, null_mut()) })),
            ("fmi2SetInteger", Box::new(|i: &Instance| unsafe { (i.api().set_integer)(i.c, null(), 2, [0, 0].as_ptr()) })),
            ("fmi2GetBoolean", Box::new(|i: &Instance| unsafe { (i.api().get_boolean)(i.c, null(), 3, null_mut()) })),
            ("fmi2SetBoolean", Box::new(|i: &Instance| unsafe { (i.api().set_boolean)(i.c, null(), 1, null()) })),
            ("fmi2GetString", Box::new(|i: &Instance| unsafe { (i.api().get_string)(i.c, null(), 1, null_mut()) })),
            ("fmi2SetString", Box::new(|i: &Instance| unsafe { (i.api().set_string)(i.c, null(), 1, null()) })),
            ("fmi2SetDebugLogging", Box::new(|i: &Instance| unsafe { (i.api().set_debug_logging)(i.c, 1, 2, null()) })),
            ("fmi2GetFMUstate", Box::new(|i: &Instance| unsafe { (i.api().get_fmu_state)(i.c, null_mut()) })),
            ("fmi2FreeFMUstate", Box::new(|i: &Instance| unsafe { (i.api().free_fmu_state)(i.c, null_mut()) })),
            ("fmi2SetFMUstate", Box::new(|i: &Instance| unsafe { (i.api().set_fmu_state)(i.c, null_mut()) })),
            ("fmi2SerializedFMUstateSize", Box::new(|i: &Instance| {
                let mut s = i.new_state();
                let r = unsafe { (i.api().serialized_fmu_state_size)(i.c, s, null_mut()) };
                i.free_state(&mut s);
                r
            })),
            ("fmi2SerializeFMUstate", Box::new(|i: &Instance| {
                let mut s = i.new_state();
                let r = unsafe { (i.api().serialize_fmu_state)(i.c, s, null_mut(), 100) };
                i.free_state(&mut s);
                r
            })),
            ("fmi2DeSerializeFMUstate", Box::new(|i: &Instance| {
                let mut s = null_mut();
                unsafe { (i.api().deserialize_fmu_state)(i.c, null(), 100, &mut s) }
            })),
            ("fmi2DeSerializeFMUstate", Box::new(|i: &Instance| {
                let mut s = i.new_state();
                let bytes = i.serialize(s);
                i.free_state(&mut s);
                unsafe { (i.api().deserialize_fmu_state)(i.c, bytes.as_ptr() as *const c_char, bytes.len(), null_mut()) }
            })),
            ("fmi2GetRealStatus", Box::new(|i: &Instance| unsafe { (i.api().get_real_status)(i.c, LAST_SUCCESSFUL_TIME, null_mut()) })),
            ("fmi2GetBooleanStatus", Box::new(|i: &Instance| unsafe { (i.api().get_boolean_status)(i.c, TERMINATED, null_mut()) })),
            ("fmi2GetStatus", Box::new(|i: &Instance| unsafe { (i.api().get_status)(i.c, DO_STEP_STATUS, null_mut()) })),
        ];
        for (k, (func, call)) in cases.iter().enumerate() {
            let i = fmu.instance(&format!("{}-null-{k}", fmu.model));
            i.init();
            i.clear_logs();
            let r = call(&i);
            assert_refused(&i, 0, r, func);
        }
    }
}

#[test]
fn nvr_zero_with_null_arrays_is_a_no_op() {
    for fmu in every_model() {
        for st in [Instantiated, InitMode, StepComplete] {
            let i = reach(fmu, st, &format!("{}-nvr0-{st:?}", fmu.model)).unwrap();
            unsafe {
                let a = i.api();
                let mut results = vec![
                    (a.set_real)(i.c, null(), 0, null()),
                    (a.set_integer)(i.c, null(), 0, null()),
                    (a.set_boolean)(i.c, null(), 0, null()),
                    (a.set_string)(i.c, null(), 0, null()),
                    (a.set_debug_logging)(i.c, 1, 0, null()),
                ];
                if st != Instantiated {
                    results.extend([
                        (a.get_real)(i.c, null(), 0, null_mut()),
                        (a.get_integer)(i.c, null(), 0, null_mut()),
                        (a.get_boolean)(i.c, null(), 0, null_mut()),
                        (a.get_string)(i.c, null(), 0, null_mut()),
                    ]);
                }
                for (k, r) in results.iter().enumerate() {
                    assert_eq!(*r, OK, "{}: nvr = 0 call #{k} in {st:?}: {:?}", fmu.model, i.logs());
                }
            }
            assert!(i.logs().iter().all(|e| e.status == OK), "{:?}", i.logs());
            // Still in the same, usable state.
            if st == StepComplete {
                assert_eq!(i.do_step(0.0, 1e-3), OK);
            } else {
                assert_eq!(i.reset(), OK);
                i.init();
            }
        }
    }
}

// ---- value references and values ------------------------------------------------------------

#[test]
fn unknown_value_references_are_refused() {
    for fmu in both() {
        for bad in [fmu.n_vars(), 9999, u32::MAX - 1, u32::MAX] {
            for (k, func) in ["fmi2GetReal", "fmi2SetReal", "fmi2GetInteger", "fmi2SetInteger", "fmi2GetBoolean", "fmi2SetBoolean", "fmi2GetString", "fmi2SetString"]
                .iter()
                .enumerate()
            {
                let i = fmu.instance(&format!("{}-vr{bad}-{k}", fmu.model));
                i.init();
                i.clear_logs();
                // A valid reference first: the bad one must be found anywhere in the array.
                let r = match k {
                    0 => i.get_real(&[fmu.first_output().vr, bad]).0,
                    1 => i.set_real(&[fmu.first_input().vr, bad], &[fmu.first_input().good_value(), 0.0]),
                    2 => i.get_integer(&[fmu.integer_parameter().vr, bad]).0,
                    3 => i.set_integer(&[bad], &[0]),
                    4 => i.get_boolean(&[bad]).0,
                    5 => i.set_boolean(&[bad], &[1]),
                    6 => i.get_string(&[bad]),
                    _ => i.set_string(&[bad]),
                };
                assert_refused(&i, 0, r, func);
                let bad_s = bad.to_string();
                assert!(i.logs().iter().any(|e| e.message.contains(&bad_s)), "{}: log names {bad}: {:?}", fmu.model, i.logs());
            }
        }
    }
}

#[test]
fn value_references_of_the_wrong_type_are_refused() {
    for fmu in both() {
        let real = fmu.first_output().vr;
        let int = fmu.integer_parameter().vr;
        let cases: [(&str, Call); 7] = [
            ("fmi2GetInteger", Box::new(move |i| i.get_integer(&[real]).0)),
            ("fmi2GetReal", Box::new(move |i| i.get_real(&[int]).0)),
            ("fmi2GetBoolean", Box::new(move |i| i.get_boolean(&[real]).0)),
            ("fmi2GetString", Box::new(move |i| i.get_string(&[real]))),
            ("fmi2SetReal", Box::new(move |i| i.set_real(&[int], &[0.0]))),
            ("fmi2SetInteger", Box::new(move |i| i.set_integer(&[fmu_input(i)], &[0]))),
            ("fmi2SetBoolean", Box::new(move |i| i.set_boolean(&[fmu_input(i)], &[0]))),
        ];
        for (k, (func, call)) in cases.iter().enumerate() {
            let i = fmu.instance(&format!("{}-type-{k}", fmu.model));
            i.init();
            i.clear_logs();
            let r = call(&i);
            assert_refused(&i, 0, r, func);
        }
    }
}

fn fmu_input(i: &Instance) -> u32 {
    i.fmu.first_input().vr
}

#[test]
fn outputs_and_calculated_parameters_are_not_settable() {
    for fmu in every_model() {
        let targets = fmu.vars_where(|v| v.is("output") || v.is("calculatedParameter"));
        assert!(!targets.is_empty());
        for v in targets {
            for st in [Instantiated, InitMode, StepComplete] {
                let i = reach(fmu, st, &format!("{}-set-{}-{st:?}", fmu.model, v.name)).unwrap();
                let r = i.set_real(&[v.vr], &[0.5]);
                assert_refused(&i, 0, r, "fmi2SetReal");
                assert!(i.logs().iter().any(|e| e.message.contains(&v.name)), "{:?}", i.logs());
            }
        }
    }
    assert!(!plant().vars_where(|v| v.is("calculatedParameter")).is_empty(), "the plant has calculated parameters");
}

#[test]
fn fixed_parameters_are_settable_before_initialization_only() {
    for fmu in every_model() {
        for v in fmu.vars_where(|v| v.is("parameter") && v.variability == "fixed") {
            let set = |i: &Instance| match v.ty {
                Ty::Real => i.set_real(&[v.vr], &[v.good_value()]),
                _ => i.set_integer(&[v.vr], &[v.good_value() as i32]),
            };
            let i = fmu.instance(&format!("{}-fixed-{}", fmu.model, v.name));
            assert_eq!(set(&i), OK, "{}: {} in instantiated: {:?}", fmu.model, v.name, i.logs());
            assert_eq!(i.setup(0.0), OK);
            assert_eq!(i.enter_init(), OK);
            assert_eq!(set(&i), OK, "{}: {} in initializationMode: {:?}", fmu.model, v.name, i.logs());
            assert_eq!(i.exit_init(), OK);
            let n = i.log_len();
            let r = set(&i);
            assert_refused(&i, n, r, if v.ty == Ty::Real { "fmi2SetReal" } else { "fmi2SetInteger" });
        }
    }
}

/// A fixed parameter set before initialization takes effect: plant theta0 sets the output theta.
#[test]
fn parameters_set_before_initialization_take_effect() {
    let p = plant();
    let i = p.instance("theta0");
    assert_eq!(i.set_real(&[p.vr("theta0")], &[0.3]), OK);
    i.init();
    assert_eq!(i.real(p.vr("theta")).to_bits(), 0.3f64.to_bits());
    assert!(i.real(p.vr("k1")).is_finite());
}

#[test]
fn tunable_controller_parameters_are_settable_after_initialization() {
    let c = controller();
    let tunables = c.vars_where(|v| v.is("parameter") && v.variability == "tunable");
    assert!(tunables.len() > 10);
    for v in &tunables {
        let i = c.instance(&format!("tunable-{}", v.name));
        i.init();
        assert_eq!(i.do_step(0.0, 1e-3), OK);
        // A different value, inside the variable's declared range.
        let x = (v.good_value() * 1.5 + 0.1).min(v.max);
        assert_ne!(x, v.good_value(), "{}", v.name);
        assert_eq!(i.set_real(&[v.vr], &[x]), OK, "{}: {:?}", v.name, i.logs());
        assert_eq!(i.do_step(1e-3, 1e-3), OK, "{}: {:?}", v.name, i.logs());
        assert!(i.reals(&c.real_outputs()).iter().all(|x| x.is_finite()));
    }
    // ... and they take effect: s1 = c1 e1 + phi_dot.
    let i = c.instance("tunable-c1-effect");
    i.init();
    let s1 = c.vr("s1");
    let before = i.real(s1);
    assert_eq!(i.set_real(&[c.vr("c1")], &[2.0 * c.var("c1").start.unwrap()]), OK);
    let after = i.real(s1);
    assert_ne!(before.to_bits(), after.to_bits(), "changing c1 after initialization did not change s1");
    // Inputs too.
    assert_eq!(i.set_real(&[c.vr("phi")], &[c.var("phi_ref").start.unwrap()]), OK);
    assert_ne!(i.real(s1).to_bits(), after.to_bits());
}

#[test]
fn non_finite_inputs_and_parameters_are_refused() {
    for fmu in every_model() {
        let settable = fmu.vars_where(|v| v.ty == Ty::Real && (v.is("input") || v.is("parameter")));
        for v in settable {
            for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN] {
                for st in [Instantiated, StepComplete] {
                    if st == StepComplete && !(v.is("input") || v.variability == "tunable") {
                        continue;
                    }
                    let i = reach(fmu, st, &format!("{}-{}-{x}-{st:?}", fmu.model, v.name)).unwrap();
                    let r = i.set_real(&[v.vr], &[x]);
                    let before_reset = i.get_real(&[v.vr]);
                    assert_refused(&i, 0, r, "fmi2SetReal");
                    assert!(i.logs().iter().any(|e| e.message.contains(&v.name)));
                    // The refused value was not stored.
                    assert_eq!(before_reset.0, OK, "values are readable in the error state");
                    assert!(before_reset.1[0].is_finite(), "{}: {} holds {}", fmu.model, v.name, before_reset.1[0]);
                }
            }
        }
    }
}

#[test]
fn values_outside_min_max_are_refused_and_bounds_accepted() {
    for fmu in both() {
        let bounded = fmu.vars_where(|v| (v.min.is_finite() || v.max.is_finite()) && (v.is("input") || v.is("parameter")));
        assert!(!bounded.is_empty());
        for v in bounded {
            for (edge, outside) in [(v.min, v.min.next_down()), (v.max, v.max.next_up())] {
                if !edge.is_finite() {
                    continue;
                }
                let (edge_ok, out_r) = match v.ty {
                    Ty::Real => {
                        let i = fmu.instance(&format!("{}-{}-edge", fmu.model, v.name));
                        let ok = i.set_real(&[v.vr], &[edge]);
                        assert_eq!(ok, OK, "{}: {} = {edge} (the bound itself): {:?}", fmu.model, v.name, i.logs());
                        let j = fmu.instance(&format!("{}-{}-out", fmu.model, v.name));
                        let r = j.set_real(&[v.vr], &[outside]);
                        assert_refused(&j, 0, r, "fmi2SetReal");
                        (ok, r)
                    }
                    _ => {
                        let i = fmu.instance(&format!("{}-{}-edge", fmu.model, v.name));
                        let ok = i.set_integer(&[v.vr], &[edge as i32]);
                        assert_eq!(ok, OK, "{}: {} = {edge}: {:?}", fmu.model, v.name, i.logs());
                        let out = if outside < edge { edge as i32 - 1 } else { edge as i32 + 1 };
                        let j = fmu.instance(&format!("{}-{}-out", fmu.model, v.name));
                        let r = j.set_integer(&[v.vr], &[out]);
                        assert_refused(&j, 0, r, "fmi2SetInteger");
                        (ok, r)
                    }
                };
                assert_eq!((edge_ok, out_r), (OK, ERROR));
            }
        }
        // Integer extremes.
        let ip = fmu.integer_parameter();
        for x in [i32::MIN, i32::MAX] {
            let j = fmu.instance(&format!("{}-int-{x}", fmu.model));
            let r = j.set_integer(&[ip.vr], &[x]);
            assert_refused(&j, 0, r, "fmi2SetInteger");
        }
    }
}

/// A refused multi-value set changes none of the values, not even those before the bad one.
#[test]
fn refused_set_changes_no_value() {
    for fmu in every_model() {
        let inputs: Vec<&Var> = fmu.vars_where(|v| v.ty == Ty::Real && v.is("input"));
        let i = fmu.instance(&format!("{}-atomic", fmu.model));
        i.init();
        let vrs: Vec<u32> = inputs.iter().map(|v| v.vr).collect();
        let before = i.reals(&vrs);
        let mut new: Vec<f64> = before.iter().map(|x| x + 0.125).collect();
        *new.last_mut().unwrap() = f64::NAN;
        assert_eq!(i.set_real(&vrs, &new), ERROR);
        let (s, after) = i.get_real(&vrs);
        assert_eq!(s, OK, "values stay readable in the error state");
        assert_eq!(
            before.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            after.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            "{}: a refused fmi2SetReal changed values",
            fmu.model
        );
    }
}

// ---- steps ----------------------------------------------------------------------------------

#[test]
fn invalid_step_sizes_are_refused() {
    for fmu in every_model() {
        for h in [0.0, -0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::MIN_POSITIVE] {
            let i = fmu.instance(&format!("{}-h{h:e}", fmu.model));
            i.init();
            i.clear_logs();
            let r = i.do_step(0.0, h);
            assert_refused(&i, 0, r, "fmi2DoStep");
        }
    }
}

/// Law 2 is made for steps up to 10 ms (docs/law2.md (L19)): a longer step is computed with
/// stretched gains, and the log says so once per instance, as a warning under its name.
#[test]
fn law2_logs_once_that_a_step_is_longer_than_it_is_made_for() {
    let c = controller();
    for (h, warnings) in [(0.01, 0), (0.02, 1)] {
        let i = c.instance(&format!("law2-h{h}"));
        assert_eq!(i.set_integer(&[c.vr("law")], &[2]), OK);
        i.init();
        let mut t = 0.0;
        for _ in 0..3 {
            assert_eq!(i.do_step(t, h), OK);
            t += h;
        }
        let logged: Vec<_> = i.logs().into_iter().filter(|e| e.status == WARNING).collect();
        assert_eq!(logged.len(), warnings, "h = {h}: {logged:?}");
        for e in &logged {
            assert!(e.instance == format!("law2-h{h}") && e.message.contains("law 2") && e.message.contains("0.02"), "{e:?}");
        }
        assert!(i.reals(&c.real_outputs()).iter().all(|x| x.is_finite()));
    }
}

/// A step of 1e6 s: either fmi2OK with finite outputs or fmi2Discard, never NaN after fmi2OK.
#[test]
fn huge_steps_are_computed_or_discarded() {
    for fmu in every_model() {
        for torque in [0.0, 1.0, 1e3] {
            let i = fmu.instance(&format!("{}-huge-{torque}", fmu.model));
            i.init();
            if fmu.is_plant() {
                assert_eq!(i.set_real(&[fmu.vr("tau1"), fmu.vr("tau2")], &[torque, -torque]), OK);
            }
            let before = i.reals(&fmu.real_outputs());
            let r = i.do_step(0.0, 1e6);
            let (s, out) = i.get_real(&fmu.real_outputs());
            assert_eq!(s, OK);
            match r {
                OK => {
                    assert!(out.iter().all(|x| x.is_finite()), "{}: fmi2OK but outputs {out:?}", fmu.model);
                    assert_eq!(i.get_real_status(LAST_SUCCESSFUL_TIME), (OK, 1e6));
                }
                DISCARD => {
                    i.assert_logged_since(0, DISCARD, "fmi2DoStep");
                    assert_eq!(
                        before.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                        out.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                        "{}: a discarded step changed the outputs",
                        fmu.model
                    );
                }
                other => panic!("{}: doStep(h = 1e6) returned {}", fmu.model, status_name(other)),
            }
            if fmu.is_plant() && torque == 1e3 {
                assert_eq!(r, DISCARD, "the plant cannot take 1e6 s at 1e3 N.m in bounded substeps");
            }
        }
    }
}

/// After fmi2Discard: stepFailed, outputs of the last communication point, its time as
/// fmi2LastSuccessfulTime, fmi2Terminated false; fmi2Terminate and fmi2Reset work.
#[test]
fn discarded_step_keeps_the_last_communication_point() {
    let p = plant();
    let i = p.instance("discard");
    i.init();
    for k in 0..10 {
        assert_eq!(i.do_step(k as f64 * 1e-3, 1e-3), OK);
    }
    let t = i.get_real_status(LAST_SUCCESSFUL_TIME);
    assert_eq!(t.0, OK);
    assert!((t.1 - 0.01).abs() < 1e-12, "{t:?}");
    let before: Vec<u64> = i.reals(&p.real_outputs()).iter().map(|x| x.to_bits()).collect();
    enter_step_failed(&i);
    let after: Vec<u64> = i.reals(&p.real_outputs()).iter().map(|x| x.to_bits()).collect();
    assert_eq!(before, after);
    assert_eq!(i.get_real_status(LAST_SUCCESSFUL_TIME).1.to_bits(), t.1.to_bits());
    assert_eq!(i.get_boolean_status(TERMINATED), (OK, 0));
    assert_eq!(i.get_status(DO_STEP_STATUS).0, DISCARD);
    assert_eq!(i.terminate(), OK);
    assert_eq!(i.reset(), OK);
    i.init();
    assert_eq!(i.do_step(0.0, 1e-3), OK);
}

#[test]
fn communication_point_must_match_the_fmu_time() {
    for fmu in every_model() {
        for (k, t) in [1e-3, -1e-3, 1.0, f64::NAN, f64::INFINITY, 1e-6].into_iter().enumerate() {
            let i = fmu.instance(&format!("{}-t{k}", fmu.model));
            i.init();
            let r = i.do_step(t, 1e-3);
            assert_refused(&i, 0, r, "fmi2DoStep");
        }
        // After steps: the old time, and a time slightly off, are refused; the right one works.
        let i = fmu.instance(&format!("{}-t-after", fmu.model));
        i.init();
        assert_eq!(i.do_step(0.0, 1e-3), OK);
        assert_eq!(i.do_step(1e-3, 1e-3), OK);
        let n = i.log_len();
        let r = i.do_step(0.0, 1e-3);
        assert_refused(&i, n, r, "fmi2DoStep");
        let j = fmu.instance(&format!("{}-t-off", fmu.model));
        j.init();
        assert_eq!(j.do_step(0.0, 1e-3), OK);
        let r = j.do_step(1e-3 + 1e-6, 1e-3);
        assert_refused(&j, 0, r, "fmi2DoStep");
    }
}

#[test]
fn setup_experiment_arguments_are_checked() {
    for fmu in every_model() {
        let cases: [(&str, c_int, f64, f64, c_int, f64); 4] = [
            ("start NaN", 0, 0.0, f64::NAN, 0, 0.0),
            ("start inf", 0, 0.0, f64::INFINITY, 0, 0.0),
            ("stop < start", 0, 0.0, 1.0, 1, 0.5),
            ("stop NaN", 0, 0.0, 0.0, 1, f64::NAN),
        ];
        for (what, td, tol, start, sd, stop) in cases {
            let i = fmu.instance(&format!("{}-setup-{what}", fmu.model));
            let r = unsafe { (i.api().setup_experiment)(i.c, td, tol, start, sd, stop) };
            assert_refused(&i, 0, r, "fmi2SetupExperiment");
        }
        // A defined tolerance is accepted whatever its value, and logged when it is no tolerance:
        // these FMUs use none (FMI 2.0.5 section 2.1.6: a Co-Simulation FMU "might ignore this
        // argument"), and OMSimulator 2.1.3 always passes toleranceDefined with 0.0.
        for tol in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
            let i = fmu.instance(&format!("{}-setup-tol-{tol}", fmu.model));
            assert_eq!(unsafe { (i.api().setup_experiment)(i.c, 1, tol, 0.0, 0, 0.0) }, OK, "tolerance {tol}: {:?}", i.logs());
            assert!(i.logs().iter().any(|e| e.status == OK && e.message.contains("tolerance") && e.message.contains("ignored")), "{:?}", i.logs());
            assert_eq!(i.enter_init(), OK);
            assert_eq!(i.exit_init(), OK);
            assert_eq!(i.do_step(0.0, 1e-3), OK, "{:?}", i.logs());
        }
        // Undefined tolerance / stop are ignored whatever their value; a start time is honored.
        let i = fmu.instance(&format!("{}-setup-ok", fmu.model));
        assert_eq!(unsafe { (i.api().setup_experiment)(i.c, 0, f64::NAN, 2.5, 0, f64::NAN) }, OK, "{:?}", i.logs());
        assert_eq!(i.enter_init(), OK);
        assert_eq!(i.exit_init(), OK);
        assert_eq!(i.do_step(2.5, 1e-3), OK, "{:?}", i.logs());
        assert_eq!(i.get_real_status(LAST_SUCCESSFUL_TIME), (OK, 2.5 + 1e-3));
        let r = i.do_step(0.0, 1e-3);
        assert_refused(&i, 0, r, "fmi2DoStep");
    }
}

/// A defined stopTime is enforced (FMI 2.0.5 section 2.1.6, FMI 3.0.2 section 2.3.2: "if the
/// environment tries to compute past stopTime the FMU has to return fmi2Error"), with a margin of
/// 1e-9 of the time for the rounding of masters that sum their steps: 100 summed steps of 1 ms
/// reach 0.1 (0.10000000000000007), one more is refused. Both versions. Model Exchange's setTime
/// past stopTime is accepted and logged: integrators step past their output time and
/// interpolate back (fmpy's CVODE does on the last interval).
#[test]
fn stop_time_is_enforced_with_a_margin_for_summed_steps() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-stop", fmu.model));
        assert_eq!(unsafe { (i.api().setup_experiment)(i.c, 0, 0.0, 0.0, 1, 0.1) }, OK);
        assert_eq!(i.enter_init(), OK);
        assert_eq!(i.exit_init(), OK);
        let mut t = 0.0;
        for _ in 0..100 {
            assert_eq!(i.do_step(t, 1e-3), OK, "{} at {t}: {:?}", fmu.model, i.logs());
            t += 1e-3;
        }
        assert!(t > 0.1, "the summed clock ends past 0.1 by rounding: {t}");
        let n = i.log_len();
        let r = i.do_step(t, 1e-3);
        assert_eq!(r, ERROR, "{}: a step past stopTime", fmu.model);
        i.assert_logged_since(n, ERROR, "stopTime");

        let f3 = &common::fmi3::every_model().iter().find(|f| f.base.model == fmu.model).unwrap();
        let j = f3.instantiate(&format!("{}-stop3", fmu.model), false);
        assert_eq!(j.enter_init(None, 0.0, Some(0.1)), OK);
        assert_eq!(j.simple("fmi3ExitInitializationMode"), OK);
        let mut t = 0.0;
        for _ in 0..100 {
            assert_eq!(j.do_step(t, 1e-3), OK, "{} FMI 3.0 at {t}: {:?}", fmu.model, j.sink.all());
            t += 1e-3;
        }
        assert_eq!(j.do_step(t, 1e-3), ERROR);
        assert!(j.sink.all().iter().any(|(s, _, m)| *s == ERROR && m.contains("stopTime")));
    }
    let p = plant();
    let i = p.me_instance("stop-me");
    assert_eq!(unsafe { (i.api().setup_experiment)(i.c, 0, 0.0, 0.0, 1, 0.1) }, OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.new_discrete_states().0, OK);
    assert_eq!(i.enter_continuous_time_mode(), OK);
    // Model Exchange: an integrator's own steps past stopTime (CVODE interpolating back to it)
    // are accepted, logged under logAll.
    assert_eq!(i.set_time(0.1 + 1e-12), OK, "{:?}", i.logs());
    assert_eq!(i.set_time(0.1 + 1e-3), OK, "{:?}", i.logs());
    assert!(i.logs().iter().any(|e| e.status == OK && e.message.contains("past stopTime")), "{:?}", i.logs());
    let f3 = common::fmi3::every_model().iter().find(|f| f.has_me).unwrap();
    let j = f3.instantiate("stop-me3", true);
    assert_eq!(j.enter_init(None, 0.0, Some(0.1)), OK);
    assert_eq!(j.simple("fmi3ExitInitializationMode"), OK);
    assert_eq!(j.update_discrete_states(), OK);
    assert_eq!(j.simple("fmi3EnterContinuousTimeMode"), OK);
    assert_eq!(j.set_time(0.05), OK);
    assert_eq!(j.set_time(0.1 + 1e-3), OK, "{:?}", j.sink.all());
}

/// fmi3SetTime may not go back before startTime, the last event or the second-last completed
/// integrator step (FMI 3.0.2 section 3.2.1); FMI 2.0 before startTime or the last event (FMI
/// 2.0.5 section 3.2.3). Going back within those bounds is allowed.
#[test]
fn set_time_does_not_go_back_past_the_last_event() {
    let f3 = common::fmi3::every_model().iter().find(|f| f.has_me).unwrap();
    let j = f3.instantiate("back3", true);
    assert_eq!(j.enter_init(None, 1.0, None), OK);
    assert_eq!(j.simple("fmi3ExitInitializationMode"), OK);
    assert_eq!(j.update_discrete_states(), OK);
    assert_eq!(j.simple("fmi3EnterContinuousTimeMode"), OK);
    assert_eq!(j.set_time(1.1), OK);
    assert_eq!(j.completed_integrator_step(false), OK);
    assert_eq!(j.set_time(1.2), OK);
    assert_eq!(j.completed_integrator_step(false), OK);
    assert_eq!(j.set_time(1.15), OK, "after the second-last step: {:?}", j.sink.all());
    assert_eq!(j.set_time(1.05), ERROR, "before the second-last completed integrator step");
    assert_eq!(j.simple("fmi3Reset"), OK);
    assert_eq!(j.enter_init(None, 1.0, None), OK);
    assert_eq!(j.simple("fmi3ExitInitializationMode"), OK);
    assert_eq!(j.update_discrete_states(), OK);
    assert_eq!(j.simple("fmi3EnterContinuousTimeMode"), OK);
    assert_eq!(j.set_time(0.5), ERROR, "before startTime");

    let i = plant().me_instance("back2");
    assert_eq!(unsafe { (i.api().setup_experiment)(i.c, 0, 0.0, 1.0, 0, 0.0) }, OK);
    assert_eq!(i.enter_init(), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.new_discrete_states().0, OK);
    assert_eq!(i.enter_continuous_time_mode(), OK);
    assert_eq!(i.set_time(1.2), OK);
    assert_eq!(i.enter_event_mode(), OK);
    assert_eq!(i.new_discrete_states().0, OK);
    assert_eq!(i.enter_continuous_time_mode(), OK);
    assert_eq!(i.set_time(1.3), OK);
    assert_eq!(i.set_time(1.25), OK, "back within continuous time");
    let n = i.log_len();
    assert_eq!(i.set_time(1.1), ERROR, "before the last event");
    i.assert_logged_since(n, ERROR, "fmi2SetTime");
}

// ---- fmi2Instantiate ------------------------------------------------------------------------

#[test]
fn instantiate_refuses_bad_arguments() {
    for fmu in every_model() {
        let name = CString::new(format!("{}-inst", fmu.model)).unwrap();
        let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let other = if fmu.is_plant() { &controller().guid_c } else { &plant().guid_c };
        // The plant also is a Model Exchange FMU (tests/abi_me.rs); the controller is not.
        let me_type = if fmu.is_plant() { 7 } else { MODEL_EXCHANGE };
        let cases: [(&str, Option<&std::ffi::CStr>, c_int, Option<&std::ffi::CStr>); 8] = [
            ("wrong GUID", Some(&name), CO_SIMULATION, Some(&wrong)),
            ("other FMU's GUID", Some(&name), CO_SIMULATION, Some(other)),
            ("empty GUID", Some(&name), CO_SIMULATION, Some(c"")),
            ("NULL GUID", Some(&name), CO_SIMULATION, None),
            ("ModelExchange (controller) / fmuType 7 (plant)", Some(&name), me_type, Some(&fmu.guid_c)),
            ("fmuType 7", Some(&name), 7, Some(&fmu.guid_c)),
            ("NULL name", None, CO_SIMULATION, Some(&fmu.guid_c)),
            ("empty name", Some(c""), CO_SIMULATION, Some(&fmu.guid_c)),
        ];
        for (what, n, ty, g) in cases {
            for logging in [true, false] {
                match fmu.instantiate_raw(n, ty, g, true, true, logging) {
                    Ok(_) => panic!("{}: fmi2Instantiate with {what} returned an instance", fmu.model),
                    Err(sink) => {
                        let log = sink.all();
                        assert!(
                            log.iter().any(|e| e.status == ERROR && e.message.contains("fmi2Instantiate")),
                            "{}: {what}: no error logged: {log:?}",
                            fmu.model
                        );
                        check_log_invariants(fmu, &n.map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(), &log);
                    }
                }
            }
        }
        // NULL functions: NULL, nothing to log to, no crash; NULL logger: NULL, no crash.
        assert!(fmu.instantiate_raw(Some(&name), CO_SIMULATION, Some(&fmu.guid_c), false, true, true).is_err());
        assert!(fmu.instantiate_raw(Some(&name), CO_SIMULATION, Some(&wrong), true, false, true).is_err());
        // The good call works, and two instances of one FMU coexist.
        let a = fmu.instance("a");
        let b = fmu.instance("b");
        a.init();
        b.init();
        assert_ne!(a.c, b.c);
    }
}

// ---- unsupported functions and status queries -----------------------------------------------

#[test]
fn unsupported_functions_return_error_with_a_log_line() {
    for fmu in every_model() {
        let calls: [(&str, CallFn); 4] = [
            ("fmi2GetDirectionalDerivative", |i| i.get_directional_derivative()),
            ("fmi2SetRealInputDerivatives", |i| i.set_real_input_derivatives()),
            ("fmi2GetRealOutputDerivatives", |i| i.get_real_output_derivatives()),
            ("fmi2CancelStep", |i| i.cancel_step()),
        ];
        for (func, call) in calls {
            let i = fmu.instance(&format!("{}-{func}", fmu.model));
            i.init();
            i.clear_logs();
            let r = call(&i);
            assert_refused(&i, 0, r, func);
        }
    }
}

#[test]
fn status_queries() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-status", fmu.model));
        i.init();
        assert_eq!(i.do_step(0.0, 0.25), OK);
        for kind in [DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED, 99, -1] {
            let n = i.log_len();
            assert_eq!(i.get_status(kind).0, DISCARD, "{}: fmi2GetStatus({kind})", fmu.model);
            i.assert_logged_since(n, DISCARD, "fmi2GetStatus");
            assert_eq!(i.get_integer_status(kind).0, DISCARD, "fmi2GetIntegerStatus({kind})");
            let (s, p) = i.get_string_status(kind);
            assert_eq!(s, DISCARD, "fmi2GetStringStatus({kind})");
            assert!(p.is_null());
            if kind != LAST_SUCCESSFUL_TIME {
                assert_eq!(i.get_real_status(kind).0, DISCARD, "fmi2GetRealStatus({kind})");
            }
            if kind != TERMINATED {
                assert_eq!(i.get_boolean_status(kind).0, DISCARD, "fmi2GetBooleanStatus({kind})");
            }
        }
        assert_eq!(i.get_real_status(LAST_SUCCESSFUL_TIME), (OK, 0.25));
        assert_eq!(i.get_boolean_status(TERMINATED), (OK, 0));
        // fmi2Discard from a status query does not change the state.
        assert_eq!(i.do_step(0.25, 0.25), OK, "{:?}", i.logs());
        assert_eq!(i.get_real_status(LAST_SUCCESSFUL_TIME), (OK, 0.5));
        assert_eq!(i.terminate(), OK);
        assert_eq!(i.get_real_status(LAST_SUCCESSFUL_TIME), (OK, 0.5));
        assert_eq!(i.get_boolean_status(TERMINATED), (OK, 0));
    }
}

// ---- logging --------------------------------------------------------------------------------

#[test]
fn unknown_log_category_is_refused() {
    for fmu in every_model() {
        for cats in [&["nonsense"][..], &["logAll", "LOGALL"], &[""]] {
            let i = fmu.instance(&format!("{}-cat", fmu.model));
            let r = i.set_debug_logging(true, cats);
            assert_refused(&i, 0, r, "fmi2SetDebugLogging");
        }
        let i = fmu.instance(&format!("{}-cat-null", fmu.model));
        let cats = [null()];
        let r = unsafe { (i.api().set_debug_logging)(i.c, 1, 1, cats.as_ptr()) };
        assert_refused(&i, 0, r, "fmi2SetDebugLogging");
        // Every declared category is accepted.
        let all: Vec<&str> = fmu.categories.iter().map(|s| s.as_str()).collect();
        let j = fmu.instance(&format!("{}-cat-all", fmu.model));
        assert_eq!(j.set_debug_logging(true, &all), OK);
    }
}

fn traces(i: &Instance) -> Vec<LogEntry> {
    i.logs().into_iter().filter(|e| e.category == "logAll").collect()
}

#[test]
fn log_categories_filter_messages() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-filter", fmu.model));
        // Only logStatusError: no logAll trace.
        assert_eq!(i.set_debug_logging(true, &["logStatusError"]), OK);
        i.clear_logs();
        i.init();
        let _ = i.reals(&fmu.real_outputs());
        assert!(traces(&i).is_empty(), "{}: logAll traces with only logStatusError on: {:?}", fmu.model, traces(&i));
        // All on: every call is traced under logAll.
        assert_eq!(i.set_debug_logging(true, &[]), OK);
        i.clear_logs();
        let _ = i.reals(&fmu.real_outputs());
        assert_eq!(i.do_step(0.0, 1e-3), OK);
        let t = traces(&i);
        assert!(t.iter().any(|e| e.message.contains("fmi2GetReal")), "{}: {t:?}", fmu.model);
        assert!(t.iter().any(|e| e.message.contains("fmi2DoStep")), "{}: {t:?}", fmu.model);
        assert!(t.iter().all(|e| e.status == OK));
        // Only logAll.
        assert_eq!(i.set_debug_logging(true, &["logAll"]), OK);
        i.clear_logs();
        assert_eq!(i.do_step(1e-3, 1e-3), OK);
        assert!(traces(&i).iter().any(|e| e.message.contains("fmi2DoStep")));
        // Off.
        assert_eq!(i.set_debug_logging(false, &[]), OK);
        i.clear_logs();
        assert_eq!(i.do_step(2e-3, 1e-3), OK);
        assert!(i.logs().is_empty(), "{}: logging off but {:?}", fmu.model, i.logs());
        // Errors are reported whatever the filter.
        let r = i.enter_init();
        assert_refused(&i, 0, r, "fmi2EnterInitializationMode");
    }
}

#[test]
fn errors_are_reported_with_logging_off() {
    for fmu in every_model() {
        let i = Instance::new(fmu, &format!("{}-quiet", fmu.model), false);
        i.init();
        assert_eq!(i.do_step(0.0, 1e-3), OK);
        assert!(i.logs().is_empty(), "{}: loggingOn = false but {:?}", fmu.model, i.logs());
        let r = i.do_step(0.0, 1e-3);
        assert_refused(&i, 0, r, "fmi2DoStep");
        // Discards too.
        if fmu.is_plant() {
            let j = Instance::new(fmu, "plant-quiet-discard", false);
            j.init();
            enter_step_failed(&j);
        }
        // ... and with only a category that errors do not belong to.
        let k = fmu.instance(&format!("{}-events-only", fmu.model));
        assert_eq!(k.set_debug_logging(true, &["logEvents"]), OK);
        let r = k.exit_init();
        assert_refused(&k, 0, r, "fmi2ExitInitializationMode");
    }
}

#[test]
fn messages_are_bounded() {
    for fmu in every_model() {
        // A 5000-character GUID is echoed in the refusal: the message is cut at 500 bytes.
        let long = CString::new("G".repeat(5000)).unwrap();
        let name = CString::new("long-guid").unwrap();
        let sink = fmu.instantiate_raw(Some(&name), CO_SIMULATION, Some(&long), true, true, true).err().unwrap();
        let log = sink.all();
        assert!(!log.is_empty());
        for e in &log {
            assert!(e.len <= MAX_MESSAGE, "{}: {} bytes", fmu.model, e.len);
        }
        assert!(log.iter().any(|e| e.len >= MAX_MESSAGE - 8), "{}: the long message was not cut near the bound: {log:?}", fmu.model);
        // Multi-byte characters are cut at a character boundary (valid UTF-8).
        let wide = CString::new("\u{00e9}".repeat(3000)).unwrap();
        let sink = fmu.instantiate_raw(Some(&name), CO_SIMULATION, Some(&wide), true, true, true).err().unwrap();
        for e in sink.all() {
            assert!(e.len <= MAX_MESSAGE && !e.message.contains('\u{fffd}'), "{e:?}");
        }
        // A very long instance name: kept bounded; the instance works.
        let big = "N".repeat(4000);
        let i = Instance::new(fmu, &big, true);
        i.init();
        let r = i.setup(0.0);
        assert_eq!(r, ERROR);
        let logged: Vec<LogEntry> = i.sink.take();
        assert!(!logged.is_empty());
        for e in &logged {
            assert!(e.len <= MAX_MESSAGE);
            assert!(!e.instance.is_empty() && e.instance.len() <= MAX_MESSAGE && big.starts_with(&e.instance), "{}", e.instance.len());
        }
    }
}

#[test]
fn null_logger_callback_is_handled() {
    for fmu in every_model() {
        let name = CString::new("no-logger").unwrap();
        let i = fmu
            .instantiate_raw(Some(&name), CO_SIMULATION, Some(&fmu.guid_c), true, false, true)
            .unwrap_or_else(|_| panic!("{}: a NULL logger is allowed", fmu.model));
        assert_eq!(i.set_debug_logging(true, &[]), OK);
        i.init();
        assert_eq!(i.do_step(0.0, 1e-3), OK);
        assert_eq!(i.do_step(0.0, 1e-3), ERROR); // wrong time: refused, nothing to log to
        assert_eq!(i.do_step(1e-3, 1e-3), ERROR); // error state
        assert_eq!(i.reset(), OK);
        i.init();
        if fmu.is_plant() {
            assert_eq!(i.set_real(&[fmu.vr("tau1")], &[1e3]), OK);
            assert_eq!(i.do_step(0.0, 1e6), DISCARD);
        }
        assert_eq!(i.set_debug_logging(true, &["bogus"]), ERROR);
        assert!(i.logs().is_empty());
    }
}

/// Finite inputs and parameters whose results overflow: fmi2GetReal never answers fmi2OK with
/// inf or NaN (found by abi_fuzz: the controller gave s1 = inf at phi = f64::MAX with fmi2OK).
#[test]
fn overflowing_results_are_never_returned_as_ok() {
    let c = controller();
    let p = plant();
    type Setup = Box<dyn Fn(&Instance)>;
    let cases: Vec<(&'static Fmu, &str, Setup)> = vec![
        (c, "phi = MAX", Box::new(|i: &Instance| assert_eq!(i.set_real(&[i.fmu.vr("phi")], &[f64::MAX]), OK))),
        (c, "c1 = MAX", Box::new(|i: &Instance| assert_eq!(i.set_real(&[i.fmu.vr("c1")], &[f64::MAX]), OK))),
        (
            p,
            "q0 = r0 = 1e308",
            Box::new(|i: &Instance| assert_eq!(i.set_real(&[i.fmu.vr("q0"), i.fmu.vr("r0")], &[1e308, 1e308]), OK)),
        ),
    ];
    for (fmu, what, setup) in cases {
        let i = fmu.instance(&format!("{}-overflow", fmu.model));
        setup(&i);
        let _ = i.setup(0.0);
        let _ = i.enter_init();
        let _ = i.exit_init();
        for vr in fmu.real_outputs() {
            let n = i.log_len();
            let (s, v) = i.get_real(&[vr]);
            match s {
                OK => assert!(v[0].is_finite(), "{}: {what}: fmi2GetReal({}) = {} with fmi2OK", fmu.model, fmu.vars[vr as usize].name, v[0]),
                ERROR => i.assert_logged_since(n, ERROR, "fmi2GetReal"),
                other => panic!("{}: {what}: fmi2GetReal returned {}", fmu.model, status_name(other)),
            }
        }
        assert_eq!(i.reset(), OK);
    }
}

#[test]
fn singular_law_is_logged_once_per_episode_with_finite_bounded_torques() {
    // Eq. (50) divides by C F2 + F3 = k2 (C cos(beta) + sin(beta)/cos(theta)), beta = phi + alpha:
    // zero at tan(beta) = -C cos(theta). Through the C ABI: finite torques within tau_max, one
    // warning when the episode starts, none while it lasts, one more when a new one starts.
    let c = controller();
    let i = c.instance("singular-episodes");
    i.init();
    assert_eq!(i.set_debug_logging(true, &["logStatusWarning"]), OK);
    let big_c = c.var("C").start.unwrap();
    let theta: f64 = 0.5;
    let beta = (-big_c * theta.cos()).atan();
    let (phi, th, alpha, tau1, tau2) = (c.vr("phi"), c.vr("theta"), c.vr("alpha"), c.vr("tau1"), c.vr("tau2"));
    let warnings = |i: &Instance| i.logs().iter().filter(|e| e.status == WARNING).count();
    let mut t = 0.0;
    for (episode, phis) in [(1, [beta, beta + 1e-12, beta - 1e-12]), (2, [beta, beta, beta])] {
        for &x in &phis {
            assert_eq!(i.set_real(&[phi, th, alpha], &[x, theta, 0.0]), OK);
            let (s, u) = i.get_real(&[tau1, tau2]);
            assert_eq!(s, OK);
            assert!(u.iter().all(|v| v.is_finite() && v.abs() <= c.var("tau1_max").start.unwrap()), "{u:?}");
            assert_eq!(i.do_step(t, 1e-3), OK);
            t += 1e-3;
        }
        assert_eq!(warnings(&i), episode, "{:?}", i.logs());
        // Leave the singular set: no new warning.
        assert_eq!(i.set_real(&[phi], &[beta + 0.5]), OK);
        assert_eq!(i.get_real(&[tau1]).0, OK);
        assert_eq!(warnings(&i), episode);
    }
}

/// A continuous-time state may be set with fmi2SetReal in continuous-time mode (FMI 2.0.5
/// section 3.2.3, footnote 5, the 2.0.1 clarification) and with fmi3SetFloat64 in continuous-time
/// and event mode (FMI 3.0.2 sections 3.2.1, 2.3.5), as fmiSetContinuousStates would set it; FMI
/// 2.0's event mode allows inputs and tunable parameters only.
#[test]
fn model_exchange_states_are_settable_as_the_tables_say() {
    let p = plant();
    let k = p.states.iter().position(|&vr| vr == p.vr("theta")).expect("theta is a state");
    let i = p.me_instance("set-state");
    i.me_init();
    assert_eq!(i.set_real(&[p.vr("theta")], &[0.3]), OK, "{:?}", i.logs());
    assert_eq!(i.get_states().1[k], 0.3);
    assert_eq!(i.enter_event_mode(), OK);
    let n = i.log_len();
    assert_eq!(i.set_real(&[p.vr("theta")], &[0.4]), ERROR, "FMI 2.0 event mode: inputs and tunable parameters only");
    i.assert_logged_since(n, ERROR, "theta");

    let f3 = common::fmi3::every_model().iter().find(|f| f.has_me).unwrap();
    let j = f3.instantiate("set-state3", true);
    j.init();
    assert_eq!(j.set_real(&[p.vr("theta")], &[0.25]), OK, "FMI 3.0 event mode: {:?}", j.sink.all());
    assert_eq!(j.update_discrete_states(), OK);
    assert_eq!(j.simple("fmi3EnterContinuousTimeMode"), OK);
    assert_eq!(j.set_real(&[p.vr("theta")], &[0.35]), OK, "{:?}", j.sink.all());
    assert_eq!(j.array("fmi3GetContinuousStates", p.states.len()).1[k], 0.35);
    // A Co-Simulation instance integrates its states itself: not settable there.
    let c = p.instance("set-state-cs");
    c.init();
    assert_eq!(c.set_real(&[p.vr("theta")], &[0.3]), ERROR);
}
