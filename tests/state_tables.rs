//! Every cell of the FMI state tables (docs/state-tables.md, transcribed from FMI 2.0.5 and
//! FMI 3.0.2), through the C ABI of every packed FMU, on every interface it declares: FMI 2.0
//! Co-Simulation and Model Exchange, FMI 3.0 Co-Simulation and Model Exchange. Each function is
//! called in each state an instance can reach, with arguments that are valid there, so that only
//! the state decides: where the table allows it, the call returns OK (or, for a function the FMU
//! does not provide, Error with "not supported", and for FMI 2.0's status kinds it has none of,
//! Discard); where the table does not, Error with a log line naming the function, and fmi2Reset /
//! fmi3Reset brings the instance back. A function of the version's other interface is refused in
//! every state. The same document generates the layer's masks (build.rs); this test checks that
//! the calls really behave as its cells say.

mod common;
#[path = "../src/fmi/core/tables.rs"]
mod tables;

use common::fmi3::{self, Inst3};
use common::*;
use std::ffi::{c_int, c_void};
use std::ptr::{null, null_mut};

fn doc() -> Vec<tables::Table> {
    tables::parse(include_str!("../docs/state-tables.md")).expect("docs/state-tables.md parses")
}

fn table(tables: &[tables::Table], version: u8, interface: &str) -> tables::Table {
    tables.iter().find(|t| t.version == version && t.interface == interface).cloned().expect("table")
}

/// The rows of this interface's table and, as rows allowed nowhere, those only the version's
/// other interface has.
fn rows_with_other(t: &tables::Table, other: &tables::Table) -> Vec<tables::Row> {
    let mut rows = t.rows.clone();
    for r in &other.rows {
        if t.row(&r.op).is_none() {
            rows.push(tables::Row { cells: vec!["-".into(); t.states.len()], clause: format!("a function of the other interface: {}", r.clause), ..r.clone() });
        }
    }
    rows
}

/// Functions the FMUs do not provide (their XML says so): where allowed, Error with the reason.
const UNSUPPORTED: &[&str] = &[
    "GetDirectionalDerivative", "SetRealInputDerivatives", "GetRealOutputDerivatives", "CancelStep",
    "GetAdjointDerivative", "GetOutputDerivatives", "EnterConfigurationMode", "ExitConfigurationMode",
    "GetIntervalDecimal", "GetIntervalFraction", "GetShiftDecimal", "GetShiftFraction", "SetIntervalDecimal",
    "SetIntervalFraction", "SetShiftDecimal", "SetShiftFraction", "EvaluateDiscreteStates", "EnterStepMode",
    "ActivateModelPartition", "GetNumberOfVariableDependencies", "GetVariableDependencies",
];

fn expected_when_allowed(version: u8, op: &str) -> Status {
    if UNSUPPORTED.contains(&op) {
        ERROR
    } else if version == 2 && matches!(op, "GetStatus" | "GetIntegerStatus" | "GetStringStatus") {
        DISCARD // FMI 2.0.5 section 4.2.3: a status kind the FMU does not provide
    } else {
        OK
    }
}

struct Count {
    allowed: usize,
    refused: usize,
}

/// Checks one cell given the call's status and the log lines it wrote.
fn check(count: &mut Count, what: &str, allowed: bool, version: u8, op: &str, func: &str, r: Status, log: &[(Status, String)]) {
    if allowed {
        count.allowed += 1;
        let want = expected_when_allowed(version, op);
        assert_eq!(r, want, "{what}: allowed, returned {}; log {log:?}", status_name(r));
        if want == ERROR {
            assert!(log.iter().any(|(s, m)| *s == ERROR && m.contains(func) && m.contains("not supported")), "{what}: {log:?}");
        }
    } else {
        count.refused += 1;
        assert_eq!(r, ERROR, "{what}: not allowed, returned {}; log {log:?}", status_name(r));
        assert!(log.iter().any(|(s, m)| *s == ERROR && m.contains(func)), "{what}: no error naming {func}: {log:?}");
    }
}

// ---- FMI 2.0 --------------------------------------------------------------------------------

fn reach2(fmu: &'static Fmu, me: bool, state: &str, name: &str) -> Option<Instance> {
    let i = if me { fmu.me_instance(name) } else { fmu.instance(name) };
    match state {
        "Instantiated" => {}
        "InitializationMode" => {
            assert_eq!(i.setup(0.0), OK);
            assert_eq!(i.enter_init(), OK);
        }
        "StepComplete" | "EventMode" => i.init(),
        "ContinuousTimeMode" => i.me_init(),
        "StepFailed" => {
            if !fmu.is_plant() {
                return None; // only the plant's step can be discarded (too many substeps)
            }
            i.init();
            assert_eq!(i.set_real(&[fmu.vr("tau1")], &[1e3]), OK);
            assert_eq!(i.do_step(0.0, 1e6), DISCARD, "{:?}", i.logs());
        }
        "Terminated" => {
            i.init();
            assert_eq!(i.terminate(), OK);
        }
        "Error" => {
            i.init();
            assert_eq!(i.setup(0.0), ERROR);
        }
        other => panic!("state {other}"),
    }
    i.clear_logs();
    Some(i)
}

fn call2(i: &Instance, op: &str, state: &str) -> Status {
    let fmu = i.fmu;
    let int_par = fmu.vars.iter().find(|v| v.ty == Ty::Integer && v.is("parameter"));
    let before_init = matches!(state, "Instantiated" | "InitializationMode");
    let with_state = |f: &dyn Fn(FmuState) -> Status| {
        let mut s = i.new_state();
        let r = f(s);
        i.free_state(&mut s);
        r
    };
    let start_of = |vrs: &[u32]| -> Vec<f64> { vrs.iter().map(|&vr| fmu.vars[vr as usize].good_value()).collect() };
    match op {
        "SetDebugLogging" => i.set_debug_logging(true, &["logStatusError", "logAll"]),
        "SetupExperiment" => i.setup(0.0),
        "EnterInitializationMode" => i.enter_init(),
        "ExitInitializationMode" => i.exit_init(),
        "Terminate" => i.terminate(),
        "Reset" => i.reset(),
        "GetReal" => i.get_real(&[fmu.first_output().vr]).0,
        "GetInteger" => i.get_integer(&int_par.map(|v| v.vr).into_iter().collect::<Vec<_>>()).0,
        "GetBoolean" => i.get_boolean(&[]).0,
        "GetString" => i.get_string(&[]),
        "SetReal" => i.set_real(&[fmu.first_input().vr], &[fmu.first_input().good_value()]),
        "SetInteger" => match int_par {
            Some(v) if before_init => i.set_integer(&[v.vr], &[v.good_value() as i32]),
            _ => i.set_integer(&[], &[]), // a fixed parameter: nothing else to set after
        },
        "SetBoolean" => i.set_boolean(&[], &[]),
        "SetString" => i.set_string(&[]),
        "GetFMUState" => {
            let mut s = null_mut();
            let r = i.get_state(&mut s);
            if !s.is_null() {
                i.free_state(&mut s);
            }
            r
        }
        "SetFMUState" => with_state(&|s| i.set_state(s)),
        "FreeFMUState" => {
            let mut s = i.new_state();
            i.free_state(&mut s)
        }
        "SerializedFMUStateSize" => with_state(&|s| i.state_size(s).0),
        "SerializeFMUState" => with_state(&|s| i.serialize_into(s, &mut vec![0u8; 1 << 16])),
        "DeserializeFMUState" => {
            let bytes = with_state(&|s| {
                let b = i.serialize(s);
                let mut t = null_mut();
                let r = i.deserialize(&b, &mut t);
                if !t.is_null() {
                    i.free_state(&mut t);
                }
                r
            });
            bytes
        }
        "GetDirectionalDerivative" => i.get_directional_derivative(),
        "SetRealInputDerivatives" => i.set_real_input_derivatives(),
        "GetRealOutputDerivatives" => i.get_real_output_derivatives(),
        "DoStep" => i.do_step(0.0, 1e-3),
        "CancelStep" => i.cancel_step(),
        "GetStatus" => i.get_status(DO_STEP_STATUS).0,
        "GetRealStatus" => i.get_real_status(LAST_SUCCESSFUL_TIME).0,
        "GetIntegerStatus" => i.get_integer_status(DO_STEP_STATUS).0,
        "GetBooleanStatus" => i.get_boolean_status(TERMINATED).0,
        "GetStringStatus" => i.get_string_status(PENDING_STATUS).0,
        // Model Exchange functions, on an instance of either interface.
        _ if fmu.me.is_none() => panic!("{}: {op} needs the Model Exchange functions", fmu.model),
        "EnterEventMode" => i.enter_event_mode(),
        "NewDiscreteStates" => i.new_discrete_states().0,
        "EnterContinuousTimeMode" => i.enter_continuous_time_mode(),
        "CompletedIntegratorStep" => i.completed_integrator_step().0,
        "SetTime" => i.set_time(0.0),
        "SetContinuousStates" => i.set_states(&start_of(&fmu.states)),
        "GetEventIndicators" => i.get_event_indicators().0,
        "GetContinuousStates" => i.get_states().0,
        "GetDerivatives" => i.get_derivatives().0,
        "GetNominalsOfContinuousStates" => i.get_nominals().0,
        other => panic!("no call for {other}"),
    }
}

fn fmi2_interface(me: bool) -> Count {
    let all = doc();
    let (mine, other) = if me { ("me", "cs") } else { ("cs", "me") };
    let t = table(&all, 2, mine);
    let rows = rows_with_other(&t, &table(&all, 2, other));
    let mut count = Count { allowed: 0, refused: 0 };
    for fmu in every_model() {
        if me && fmu.me.is_none() {
            continue;
        }
        for (k, state) in t.states.iter().enumerate() {
            for row in &rows {
                // A CS-only FMU exports no Model Exchange functions to call.
                if fmu.me.is_none() && table(&all, 2, "cs").row(&row.op).is_none() {
                    continue;
                }
                let what = format!("FMI 2.0 {mine} {} in {state}: {}", fmu.model, row.function);
                let Some(i) = reach2(fmu, me, state, &format!("{}-{state}-{}", fmu.model, row.op)) else { continue };
                let n = i.log_len();
                let r = call2(&i, &row.op, state);
                let log: Vec<(Status, String)> = i.sink.since(n).into_iter().map(|e| (e.status, e.message)).collect();
                check(&mut count, &what, row.allowed(k), 2, &row.op, &row.function, r, &log);
                if r == ERROR {
                    assert_eq!(i.reset(), OK, "{what}: fmi2Reset after the error: {:?}", i.logs());
                }
            }
        }
    }
    count
}

#[test]
fn fmi2_co_simulation_every_cell() {
    let c = fmi2_interface(false);
    // 30 functions (and the 10 Model Exchange ones, refused) in 6 states, on 4 models.
    assert!(c.allowed > 300 && c.refused > 250, "{} allowed, {} refused cells checked", c.allowed, c.refused);
}

#[test]
fn fmi2_model_exchange_every_cell() {
    let c = fmi2_interface(true);
    assert!(c.allowed > 100 && c.refused > 100, "{} allowed, {} refused cells checked", c.allowed, c.refused);
}

// ---- FMI 3.0 --------------------------------------------------------------------------------

fn reach3(fmu: &'static fmi3::Fmu3, me: bool, state: &str, name: &str) -> Inst3 {
    let i = fmu.instantiate(name, me);
    match state {
        "Instantiated" => {}
        "InitializationMode" => assert_eq!(i.enter_init(None, 0.0, None), OK),
        "StepComplete" | "EventMode" => i.init(),
        "ContinuousTimeMode" => {
            i.init();
            assert_eq!(i.update_discrete_states(), OK);
            assert_eq!(i.simple("fmi3EnterContinuousTimeMode"), OK, "{:?}", i.sink.all());
        }
        "Terminated" => {
            i.init();
            assert_eq!(i.simple("fmi3Terminate"), OK);
        }
        other => panic!("state {other}"),
    }
    i
}

/// The FMI 3.0 types these FMUs have no variables of (Get/Set with nvr = 0).
const TYPES: &[&str] = &["Float32", "Int8", "UInt8", "Int16", "UInt16", "UInt32", "Int64", "UInt64", "Boolean", "String"];

fn call3(i: &Inst3, op: &str, func: &str, state: &str) -> Status {
    let fmu = i.fmu.base;
    let f = i.fmu;
    let before_init = matches!(state, "Instantiated" | "InitializationMode");
    let int_par = fmu.vars.iter().find(|v| v.ty == Ty::Integer && v.is("parameter"));
    let none: &[u32] = &[];
    let mut scratch = [0u64; 4];
    let buf = scratch.as_mut_ptr() as *mut c_void;
    let with_state = |g: &dyn Fn(*mut c_void) -> Status| {
        let mut s = i.new_state();
        let r = g(s);
        i.free_state(&mut s);
        r
    };
    let n = fmu.states.len();
    type P4 = unsafe extern "C" fn(fmi3::Inst, *const u32, usize, *mut c_void) -> c_int;
    type P5 = unsafe extern "C" fn(fmi3::Inst, *const u32, usize, *mut c_void, *mut c_void) -> c_int;
    type P6 = unsafe extern "C" fn(fmi3::Inst, *const u32, usize, *mut c_void, *mut c_void, *mut c_void) -> c_int;
    type Bin = unsafe extern "C" fn(fmi3::Inst, *const u32, usize, *mut c_void, *mut c_void, usize) -> c_int;
    type Deriv = unsafe extern "C" fn(fmi3::Inst, *const u32, usize, *const u32, usize, *const f64, usize, *mut f64, usize) -> c_int;
    type OutDer = unsafe extern "C" fn(fmi3::Inst, *const u32, usize, *const i32, *mut f64, usize) -> c_int;
    // SAFETY: each type is the function's signature in fmi3FunctionTypes.h; every array holds
    // what its count says (nothing where the count is 0).
    unsafe {
        match op {
            "SetDebugLogging" => i.set_debug_logging(true, &["logStatusError", "logAll"]),
            "Reset" | "ExitInitializationMode" | "Terminate" | "EnterEventMode" | "EnterContinuousTimeMode" | "EnterStepMode"
            | "EnterConfigurationMode" | "ExitConfigurationMode" | "EvaluateDiscreteStates" => i.simple(func),
            "EnterInitializationMode" => i.enter_init(None, 0.0, None),
            "GetFMUState" => {
                let mut s = null_mut();
                let r = i.get_state(&mut s);
                if !s.is_null() {
                    i.free_state(&mut s);
                }
                r
            }
            "SetFMUState" => with_state(&|s| i.set_state(s)),
            "FreeFMUState" => {
                let mut s = i.new_state();
                i.free_state(&mut s)
            }
            "SerializedFMUStateSize" => with_state(&|s| i.state_size(s).0),
            "SerializeFMUState" => with_state(&|s| i.serialize(s, &mut vec![0u8; 1 << 16])),
            "DeserializeFMUState" => with_state(&|s| {
                let (_, size) = i.state_size(s);
                let mut b = vec![0u8; size];
                assert_eq!(i.serialize(s, &mut b), OK);
                let mut t = null_mut();
                let r = i.deserialize(&b, &mut t);
                if !t.is_null() {
                    i.free_state(&mut t);
                }
                r
            }),
            "GetNumberOfContinuousStates" | "GetNumberOfEventIndicators" => i.number(func).0,
            "GetReal" => i.get_real(&[fmu.first_output().vr]).0,
            "SetReal" => i.set_real(&[fmu.first_input().vr], &[fmu.first_input().good_value()]),
            "GetInteger" => i.get_integer(&int_par.map(|v| v.vr).into_iter().collect::<Vec<_>>()).0,
            "SetInteger" => match int_par {
                Some(v) if before_init => i.set_integer(&[v.vr], &[v.good_value() as i32]),
                _ => i.set_integer(&[], &[]),
            },
            "GetBinary" | "SetBinary" => f.f::<Bin>(func)(i.c, null(), 0, buf, buf, 0),
            "GetClock" | "SetClock" | "GetShiftDecimal" | "SetIntervalDecimal" | "SetShiftDecimal" => f.f::<P4>(func)(i.c, null(), 0, buf),
            "GetIntervalDecimal" | "GetShiftFraction" | "SetIntervalFraction" | "SetShiftFraction" => f.f::<P5>(func)(i.c, null(), 0, buf, buf),
            "GetIntervalFraction" => f.f::<P6>(func)(i.c, null(), 0, buf, buf, buf),
            o if TYPES.iter().any(|t| o.len() == 3 + t.len() && o.ends_with(t)) => i.values(func, none, buf),
            "NewDiscreteStates" => i.update_discrete_states(),
            "CompletedIntegratorStep" => i.completed_integrator_step(true),
            "SetTime" => i.set_time(0.0),
            "SetContinuousStates" => i.set_states(&fmu.states.iter().map(|&vr| fmu.vars[vr as usize].good_value()).collect::<Vec<_>>()),
            "GetContinuousStates" | "GetDerivatives" | "GetNominalsOfContinuousStates" => i.array(func, n).0,
            "GetEventIndicators" => i.array(func, fmu.n_event_indicators).0,
            "GetDirectionalDerivative" | "GetAdjointDerivative" => f.f::<Deriv>(func)(i.c, null(), 0, null(), 0, null(), 0, null_mut(), 0),
            "GetOutputDerivatives" => f.f::<OutDer>(func)(i.c, null(), 0, null(), null_mut(), 0),
            "DoStep" => i.do_step(0.0, 1e-3),
            "ActivateModelPartition" => f.f::<unsafe extern "C" fn(fmi3::Inst, u32, f64) -> c_int>(func)(i.c, 0, 0.0),
            "GetNumberOfVariableDependencies" => {
                let mut k = 0usize;
                f.f::<unsafe extern "C" fn(fmi3::Inst, u32, *mut usize) -> c_int>(func)(i.c, 0, &mut k)
            }
            "GetVariableDependencies" => {
                type F = unsafe extern "C" fn(fmi3::Inst, u32, *mut usize, *mut u32, *mut usize, *mut c_int, usize) -> c_int;
                f.f::<F>(func)(i.c, 0, null_mut(), null_mut(), null_mut(), null_mut(), 0)
            }
            other => panic!("no call for {other}"),
        }
    }
}

fn fmi3_interface(me: bool) -> Count {
    let all = doc();
    let (mine, other) = if me { ("me", "cs") } else { ("cs", "me") };
    let t = table(&all, 3, mine);
    let rows = rows_with_other(&t, &table(&all, 3, other));
    let mut count = Count { allowed: 0, refused: 0 };
    for fmu in fmi3::every_model() {
        if me && !fmu.has_me {
            continue;
        }
        for (k, state) in t.states.iter().enumerate() {
            for row in &rows {
                let what = format!("FMI 3.0 {mine} {} in {state}: {}", fmu.base.model, row.function);
                let i = reach3(fmu, me, state, &format!("{}-{state}-{}", fmu.base.model, row.op));
                let n = i.sink.len();
                let r = call3(&i, &row.op, &row.function, state);
                let log: Vec<(Status, String)> = i.sink.since(n).into_iter().map(|(s, _, m)| (s, m)).collect();
                check(&mut count, &what, row.allowed(k), 3, &row.op, &row.function, r, &log);
                if r == ERROR {
                    assert_eq!(i.simple("fmi3Reset"), OK, "{what}: fmi3Reset after the error: {:?}", i.sink.all());
                }
            }
        }
    }
    count
}

#[test]
fn fmi3_co_simulation_every_cell() {
    let c = fmi3_interface(false);
    // 73 functions in 4 states, on 4 models.
    assert!(c.allowed > 400 && c.refused > 500, "{} allowed, {} refused cells checked", c.allowed, c.refused);
}

#[test]
fn fmi3_model_exchange_every_cell() {
    let c = fmi3_interface(true);
    assert!(c.allowed > 150 && c.refused > 100, "{} allowed, {} refused cells checked", c.allowed, c.refused);
}

/// An FMI 3.0 instance that fails is in Terminated (section 2.3.1: there is no error state):
/// values stay readable, fmi3Terminate is refused, fmi3Reset recovers.
#[test]
fn fmi3_errors_lead_to_terminated() {
    for fmu in fmi3::every_model() {
        let i = reach3(fmu, false, "StepComplete", "err");
        assert_eq!(i.do_step(0.0, -1.0), ERROR);
        assert_eq!(i.get_real(&[fmu.base.first_output().vr]).0, OK, "{:?}", i.sink.all());
        let n = i.sink.len();
        assert_eq!(i.simple("fmi3Terminate"), ERROR);
        assert!(i.sink.since(n).iter().any(|(_, _, m)| m.contains("not allowed in state Terminated")), "{:?}", i.sink.all());
        assert_eq!(i.simple("fmi3Reset"), OK);
        i.init();
        assert_eq!(i.do_step(0.0, 1e-3), OK, "{:?}", i.sink.all());
    }
}
