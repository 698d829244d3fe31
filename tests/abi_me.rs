//! FMI 2.0 Model Exchange of SphericalRobot through the C functions of the built FMU, with the
//! rigour of the Co-Simulation suites: the calling-sequence table of FMI 2.0 section 3.2.3 in
//! every reachable state (the Co-Simulation-only functions refused throughout), every array,
//! size and value check, the Euler singularity (an event that ends the simulation, never a NaN),
//! FMU states (bit-identical rewinds; a state of the other interface refused) and random call
//! sequences.

mod common;
use common::*;
use std::f64::consts::FRAC_PI_2;
use std::ptr::{null, null_mut};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    InitMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
}
use St::*;

const ALL_STATES: [St; 6] = [Instantiated, InitMode, EventMode, ContinuousTimeMode, Terminated, Error];

fn reach(st: St, name: &str) -> Instance {
    let i = plant().me_instance(name);
    match st {
        Instantiated => {}
        InitMode => {
            assert_eq!(i.setup(0.0), OK);
            assert_eq!(i.enter_init(), OK);
        }
        EventMode => i.init(),
        ContinuousTimeMode => i.me_init(),
        Terminated => {
            i.init();
            assert_eq!(i.terminate(), OK);
        }
        Error => {
            i.init();
            assert_eq!(i.setup(0.0), ERROR); // not allowed after initialization
        }
    }
    i.clear_logs();
    i
}

/// The paper's start (Section 6) as the state x = z1..z8, with some rates.
fn a_state() -> Vec<f64> {
    vec![FRAC_PI_2, std::f64::consts::FRAC_PI_4, std::f64::consts::FRAC_PI_4, 0.3, -0.2, 0.1, 0.05, 0.4]
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum F {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    SetReal,
    GetFMUstate,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    // Co-Simulation only: refused in every state of a Model Exchange instance
    DoStep,
    GetRealStatus,
    GetBooleanStatus,
}

const FUNCTIONS: &[F] = &[
    F::SetDebugLogging,
    F::SetupExperiment,
    F::EnterInitializationMode,
    F::ExitInitializationMode,
    F::Terminate,
    F::Reset,
    F::GetReal,
    F::SetReal,
    F::GetFMUstate,
    F::EnterEventMode,
    F::NewDiscreteStates,
    F::EnterContinuousTimeMode,
    F::CompletedIntegratorStep,
    F::SetTime,
    F::SetContinuousStates,
    F::GetDerivatives,
    F::GetEventIndicators,
    F::GetContinuousStates,
    F::GetNominalsOfContinuousStates,
    F::DoStep,
    F::GetRealStatus,
    F::GetBooleanStatus,
];

impl F {
    /// FMI 2.0.5 section 3.2.3, the table of allowed calls in Model Exchange (every cell of it is
    /// also checked against docs/state-tables.md by tests/state_tables.rs).
    fn allowed_in(self, st: St) -> bool {
        use F::*;
        match self {
            SetDebugLogging | Reset | GetFMUstate => true,
            SetupExperiment | EnterInitializationMode => st == Instantiated,
            ExitInitializationMode => st == InitMode,
            Terminate => matches!(st, EventMode | ContinuousTimeMode),
            GetReal => st != Instantiated,
            // tau1 is a continuous input: settable in continuous-time mode too
            SetReal => matches!(st, Instantiated | InitMode | EventMode | ContinuousTimeMode),
            EnterEventMode => matches!(st, EventMode | ContinuousTimeMode),
            NewDiscreteStates | EnterContinuousTimeMode => st == EventMode,
            CompletedIntegratorStep | SetContinuousStates => st == ContinuousTimeMode,
            // Event Mode: footnote 8, pure discrete-time FMUs only; this one has states.
            SetTime => st == ContinuousTimeMode,
            // Initialization Mode: the FMI 2.0.1 bugfix.
            GetDerivatives => matches!(st, InitMode | EventMode | ContinuousTimeMode | Terminated | Error),
            GetEventIndicators | GetContinuousStates => matches!(st, InitMode | EventMode | ContinuousTimeMode | Terminated | Error),
            GetNominalsOfContinuousStates => true,
            DoStep | GetRealStatus | GetBooleanStatus => false,
        }
    }

    fn call(self, i: &Instance) -> Status {
        use F::*;
        let tau1 = i.fmu.vr("tau1");
        match self {
            SetDebugLogging => i.set_debug_logging(true, &["logAll"]),
            SetupExperiment => i.setup(0.0),
            EnterInitializationMode => i.enter_init(),
            ExitInitializationMode => i.exit_init(),
            Terminate => i.terminate(),
            Reset => i.reset(),
            GetReal => i.get_real(&[i.fmu.vr("theta"), i.fmu.vr("der_q")]).0,
            SetReal => i.set_real(&[tau1], &[0.5]),
            GetFMUstate => {
                let mut s = null_mut();
                let r = i.get_state(&mut s);
                if !s.is_null() {
                    assert_eq!(i.free_state(&mut s), OK);
                }
                r
            }
            EnterEventMode => i.enter_event_mode(),
            NewDiscreteStates => i.new_discrete_states().0,
            EnterContinuousTimeMode => i.enter_continuous_time_mode(),
            CompletedIntegratorStep => i.completed_integrator_step().0,
            SetTime => i.set_time(0.25),
            SetContinuousStates => i.set_states(&a_state()),
            GetDerivatives => i.get_derivatives().0,
            GetEventIndicators => i.get_event_indicators().0,
            GetContinuousStates => i.get_states().0,
            GetNominalsOfContinuousStates => i.get_nominals().0,
            DoStep => i.do_step(0.0, 1e-3),
            GetRealStatus => i.get_real_status(LAST_SUCCESSFUL_TIME).0,
            GetBooleanStatus => i.get_boolean_status(TERMINATED).0,
        }
    }
}

/// Asserts that an ME instance is in the error state: fmi2SetTime (event and continuous-time
/// mode) and fmi2SetReal (instantiated .. continuous-time mode) are both refused; values stay
/// readable; fmi2Reset brings it back to a usable instance.
fn assert_me_error_state(i: &Instance) {
    let mut s = i.new_state();
    assert_eq!(i.set_time(0.0), ERROR, "fmi2SetTime allowed: not in the error state");
    assert_eq!(i.set_state(s), OK);
    assert_eq!(i.set_real(&[i.fmu.vr("tau1")], &[0.0]), ERROR, "fmi2SetReal allowed: not in the error state");
    assert_eq!(i.set_state(s), OK);
    assert_eq!(i.get_real(&[i.fmu.vr("theta")]).0, OK);
    assert_eq!(i.free_state(&mut s), OK);
    assert_eq!(i.reset(), OK, "{:?}", i.logs());
    i.me_init();
    assert_eq!(i.get_derivatives().0, OK);
}

fn assert_refused(i: &Instance, from: usize, status: Status, func: &str) {
    assert_eq!(status, ERROR, "{func} should return fmi2Error; log {:?}", i.sink.since(from));
    i.assert_logged_since(from, ERROR, func);
    assert_me_error_state(i);
}

#[test]
fn me_calling_sequence_table() {
    let mut checked = 0;
    for &f in FUNCTIONS {
        for st in ALL_STATES {
            let i = reach(st, &format!("me-{f:?}-{st:?}"));
            let n = i.log_len();
            let r = f.call(&i);
            if f.allowed_in(st) {
                assert_eq!(r, OK, "fmi2{f:?} in {st:?} must be allowed: {:?}", i.logs());
            } else {
                assert_refused(&i, n, r, &format!("fmi2{f:?}"));
            }
            checked += 1;
        }
    }
    assert_eq!(checked, FUNCTIONS.len() * ALL_STATES.len());
}

/// The transitions: exit-initialization leads to event mode (FMI 2.0 ME), not to a communication
/// point, and event mode <-> continuous-time mode as the master asks.
#[test]
fn me_transitions() {
    let i = plant().me_instance("me-transitions");
    i.init();
    // In event mode: continuous-time-mode-only calls are refused...
    let p = i.me_instance_probe();
    assert_eq!(p, (ERROR, OK), "{:?}", i.logs());
    let i = reach(EventMode, "me-transitions-2");
    assert_eq!(i.enter_continuous_time_mode(), OK);
    assert_eq!(i.completed_integrator_step(), (OK, 0, 0));
    assert_eq!(i.enter_event_mode(), OK);
    assert_eq!(i.enter_event_mode(), OK); // allowed in event mode too
    assert_eq!(i.new_discrete_states().1.new_discrete_states_needed, 0);
    assert_eq!(i.enter_continuous_time_mode(), OK);
    assert_eq!(i.terminate(), OK);
}

trait Probe {
    /// (fmi2SetContinuousStates, fmi2GetContinuousStates) on a fresh copy of the situation.
    fn me_instance_probe(&self) -> (Status, Status);
}
impl Probe for Instance {
    fn me_instance_probe(&self) -> (Status, Status) {
        let mut s = self.new_state();
        let a = self.set_states(&a_state());
        assert_eq!(self.set_state(s), OK);
        let b = self.get_states().0;
        assert_eq!(self.free_state(&mut s), OK);
        (a, b)
    }
}

#[test]
fn co_simulation_instances_refuse_me_functions() {
    for (what, call) in [
        ("fmi2SetTime", (|i: &Instance| i.set_time(0.0)) as fn(&Instance) -> Status),
        ("fmi2EnterEventMode", |i| i.enter_event_mode()),
        ("fmi2GetContinuousStates", |i| i.get_states().0),
        ("fmi2GetNominalsOfContinuousStates", |i| i.get_nominals().0),
        ("fmi2GetDerivatives", |i| i.get_derivatives().0),
    ] {
        let i = plant().instance(&format!("cs-{what}"));
        i.init();
        let n = i.log_len();
        assert_eq!(call(&i), ERROR, "{what} on a CS instance");
        i.assert_logged_since(n, ERROR, what);
        assert!(i.sink.since(n).iter().any(|e| e.message.contains("ModelExchange function")), "{:?}", i.logs());
    }
    // The controller is Co-Simulation only: no ME symbols, no ME instance.
    assert!(controller().me.is_none());
}

#[test]
fn me_array_and_value_checks() {
    let i = reach(ContinuousTimeMode, "me-args");
    let n = plant().states.len();
    assert_eq!(n, 8, "z1..z8 of eq. (28)");
    let x = a_state();
    assert_eq!(i.set_states(&x), OK);
    // Wrong sizes, NULL arrays: fmi2Error, logged, nothing changed (checked on a restored copy).
    let mut s = i.new_state();
    let api = i.me_api();
    let mut buf = vec![0.0; 9];
    let cases: Vec<(&str, Box<dyn Fn(&Instance) -> Status>)> = vec![
        ("fmi2SetContinuousStates", Box::new(|i: &Instance| i.set_states(&a_state()[..7]))),
        ("fmi2SetContinuousStates", Box::new(|i: &Instance| unsafe { (i.me_api().set_continuous_states)(i.c, null(), 8) })),
        ("fmi2SetContinuousStates", Box::new(|i: &Instance| i.set_states(&[f64::NAN; 8]))),
        ("fmi2SetContinuousStates", Box::new(|i: &Instance| {
            let mut x = a_state();
            x[3] = f64::INFINITY;
            i.set_states(&x)
        })),
        ("fmi2SetTime", Box::new(|i: &Instance| i.set_time(f64::NAN))),
        ("fmi2SetTime", Box::new(|i: &Instance| i.set_time(f64::NEG_INFINITY))),
        ("fmi2NewDiscreteStates", Box::new(|i: &Instance| {
            assert_eq!(i.enter_event_mode(), OK);
            unsafe { (i.me_api().new_discrete_states)(i.c, null_mut()) }
        })),
        ("fmi2CompletedIntegratorStep", Box::new(|i: &Instance| {
            let mut e = 0;
            unsafe { (i.me_api().completed_integrator_step)(i.c, 1, &mut e, null_mut()) }
        })),
    ];
    for (func, case) in &cases {
        assert_eq!(i.set_state(s), OK);
        let k = i.log_len();
        assert_eq!(case(&i), ERROR, "{func}");
        i.assert_logged_since(k, ERROR, func);
    }
    for (func, f, want) in [
        ("fmi2GetDerivatives", api.get_derivatives, 8),
        ("fmi2GetContinuousStates", api.get_continuous_states, 8),
        ("fmi2GetNominalsOfContinuousStates", api.get_nominals_of_continuous_states, 8),
        ("fmi2GetEventIndicators", api.get_event_indicators, 1),
    ] {
        for bad in [want - 1, want + 1] {
            assert_eq!(i.set_state(s), OK);
            let k = i.log_len();
            assert_eq!(unsafe { f(i.c, buf.as_mut_ptr(), bad) }, ERROR, "{func} with {bad}");
            i.assert_logged_since(k, ERROR, func);
        }
        assert_eq!(i.set_state(s), OK);
        assert_eq!(unsafe { f(i.c, null_mut(), want) }, ERROR, "{func} NULL");
        assert_eq!(i.set_state(s), OK);
        assert_eq!(unsafe { f(i.c, buf.as_mut_ptr(), want) }, OK, "{func}");
    }
    // Nothing the refused calls did stuck: the states are those set before.
    assert_eq!(i.set_state(s), OK);
    assert_eq!(i.get_states(), (OK, x.clone()));
    assert_eq!(i.get_nominals(), (OK, vec![1.0; 8]));
    assert_eq!(i.free_state(&mut s), OK);
}

/// The states are the variables phi .. alpha, the derivatives phi_dot .. der_alpha: what
/// fmi2SetContinuousStates sets, fmi2GetReal reads, and fmi2GetDerivatives equals the derivative
/// variables; the derivatives move with the torques (no stale cache) and the outputs do not.
#[test]
fn me_states_are_the_variables_and_derivatives_follow_the_inputs() {
    let i = reach(ContinuousTimeMode, "me-vars");
    let x = a_state();
    assert_eq!(i.set_states(&x), OK);
    assert_eq!(i.reals(&plant().states), x);
    let (s, dx) = i.get_derivatives();
    assert_eq!(s, OK);
    assert_eq!(i.reals(&plant().derivatives), dx);
    let outputs = i.reals(&plant().real_outputs());
    let tau = [plant().vr("tau1"), plant().vr("tau2")];
    assert_eq!(i.set_real(&tau, &[0.7, -0.4]), OK);
    let (_, dx2) = i.get_derivatives();
    assert_eq!(dx2[..3], dx[..3], "z1'..z3' (eq. 5) do not depend on the torques");
    for k in [3, 4, 5, 6] {
        assert_ne!(dx2[k], dx[k], "z{}' must follow the torques", k + 1);
    }
    assert_eq!(dx2[7], dx[7], "z8' = z4 + z7");
    assert_eq!(dx2[7], x[3] + x[6]);
    assert_eq!(i.reals(&plant().real_outputs()), outputs, "outputs have no direct feedthrough");
    // In initialization mode the states are those of the start parameters (InitialUnknowns).
    let j = reach(InitMode, "me-vars-init");
    assert_eq!(j.set_real(&[plant().vr("theta0")], &[0.3]), OK);
    assert_eq!(j.get_states().1[1], 0.3);
}

/// Near theta = +-pi/2: the event indicator cos^2(theta) - 1e-6 changes sign 1 mrad before; at
/// the event fmi2NewDiscreteStates asks to terminate and says why; at the singularity itself the
/// derivatives are refused with fmi2Discard and a reason, never a NaN.
#[test]
fn me_euler_singularity_is_an_event_then_a_discard_never_a_nan() {
    let i = reach(ContinuousTimeMode, "me-singular");
    let at = |theta: f64| {
        let mut x = a_state();
        x[1] = theta;
        x
    };
    for sign in [1.0, -1.0] {
        let mut s = i.new_state();
        for (theta, indicator_positive) in [(sign * (FRAC_PI_2 - 0.1), true), (sign * (FRAC_PI_2 - 2e-3), true), (sign * (FRAC_PI_2 - 5e-4), false)] {
            assert_eq!(i.set_states(&at(theta)), OK);
            let (st, z) = i.get_event_indicators();
            assert_eq!(st, OK);
            assert_eq!(z[0] > 0.0, indicator_positive, "theta {theta}: indicator {}", z[0]);
            let (st, dx) = i.get_derivatives();
            assert_eq!(st, OK, "finite, if large, until the singularity itself: {:?}", i.logs());
            assert!(dx.iter().all(|d| d.is_finite()));
        }
        // The event: the master enters event mode; the FMU asks to terminate, with a warning.
        assert_eq!(i.enter_event_mode(), OK);
        let k = i.log_len();
        let (st, info) = i.new_discrete_states();
        assert_eq!((st, info.terminate_simulation, info.new_discrete_states_needed), (OK, 1, 0));
        assert!(i.sink.since(k).iter().any(|e| e.status == WARNING && e.message.contains("pi/2")), "{:?}", i.logs());
        // At the singularity (cos theta below 1e-10): fmi2Discard, a reason, no NaN handed out.
        assert_eq!(i.set_state(s), OK);
        for theta in [sign * FRAC_PI_2, sign * (FRAC_PI_2 + 1e-12)] {
            assert_eq!(i.set_states(&at(theta)), OK);
            let k = i.log_len();
            let (st, dx) = i.get_derivatives();
            assert_eq!(st, DISCARD, "theta {theta}");
            assert!(dx.iter().all(|d| d.is_nan()), "nothing written on a discard (the buffer's NaN)");
            i.assert_logged_since(k, DISCARD, "singularity");
            let (st, _) = i.get_real(&[plant().vr("psi_dot")]);
            assert_eq!(st, DISCARD);
            // Away again: usable.
            assert_eq!(i.set_states(&a_state()), OK);
            assert_eq!(i.get_derivatives().0, OK);
        }
        assert_eq!(i.free_state(&mut s), OK);
    }
}

/// An FMU state of an ME instance rewinds it bit-identically (states, inputs, mode); serialized
/// states do not cross interfaces either way.
#[test]
fn me_fmu_states_rewind_and_do_not_cross_interfaces() {
    let i = reach(ContinuousTimeMode, "me-state");
    let tau = [plant().vr("tau1"), plant().vr("tau2")];
    assert_eq!(i.set_real(&tau, &[0.2, 0.1]), OK);
    assert_eq!(i.set_time(0.5), OK);
    assert_eq!(i.set_states(&a_state()), OK);
    let mut s = i.new_state();
    let before = i.get_derivatives().1;
    let bytes = i.serialize(s);
    let mut moved = a_state();
    moved[0] += 1.0;
    assert_eq!(i.set_states(&moved), OK);
    assert_eq!(i.set_real(&tau, &[-3.0, 2.0]), OK);
    assert_eq!(i.enter_event_mode(), OK);
    assert_eq!(i.set_state(s), OK);
    assert_eq!(i.get_states().1, a_state());
    let after = i.get_derivatives().1;
    assert_eq!(before.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), after.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
    assert_eq!(i.set_states(&a_state()), OK, "back in continuous-time mode with the state");
    // The serialized form, read back in another ME instance, gives the same derivatives.
    let j = plant().me_instance("me-state-2");
    let mut t = null_mut();
    assert_eq!(j.deserialize(&bytes, &mut t), OK, "{:?}", j.logs());
    assert_eq!(j.set_state(t), OK);
    assert_eq!(j.get_derivatives().1, after);
    assert_eq!(j.free_state(&mut t), OK);
    // Not into a Co-Simulation instance, and a CS state not into this one.
    let cs = plant().instance("cs-state");
    cs.init();
    let mut u = null_mut();
    let k = cs.log_len();
    assert_eq!(cs.deserialize(&bytes, &mut u), ERROR);
    cs.assert_logged_since(k, ERROR, "fmi2DeSerializeFMUstate");
    let cs2 = plant().instance("cs-state-2");
    cs2.init();
    let cs_bytes = {
        let mut v = cs2.new_state();
        let b = cs2.serialize(v);
        assert_eq!(cs2.free_state(&mut v), OK);
        b
    };
    let mut w = null_mut();
    let k = i.log_len();
    assert_eq!(i.deserialize(&cs_bytes, &mut w), ERROR);
    assert!(i.sink.since(k).iter().any(|e| e.message.contains("CoSimulation")), "{:?}", i.logs());
    assert_eq!(i.reset(), OK);
    let _ = i.free_state(&mut s);
}

/// Random Model Exchange call sequences with random arguments: no crash, only legal statuses,
/// finite numbers after every fmi2OK get, a log line for every error and discard.
#[test]
fn me_random_call_sequences() {
    let seed = std::env::var("ABI_FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x5eed_0e11u64);
    let cases = std::env::var("ABI_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(400u64);
    let mut rng = Rng::new(seed);
    let mut stats = [0u64; 5];
    for case in 0..cases {
        let i = plant().me_instance(&format!("me-fuzz-{case}"));
        // Most cases start where a master integrates (continuous-time mode), the others anywhere.
        if rng.chance(75) {
            i.me_init();
        }
        for _ in 0..60 {
            let value = |rng: &mut Rng| match rng.below(10) {
                0 => f64::NAN,
                1 => *rng.pick(&[f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300]),
                2 => *rng.pick(&[FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2 - 1e-4]),
                _ => (rng.unit() - 0.5) * 6.0,
            };
            let n_states = *rng.pick(&[8usize, 8, 8, 8, 8, 8, 8, 8, 0, 7, 9]);
            let k = i.log_len();
            // The calls of continuous-time mode are drawn more often (8..13 twice as often).
            let op = match rng.below(22) {
                o @ 0..=15 => o,
                o => 8 + (o - 16),
            };
            let (s, got): (Status, Vec<f64>) = match op {
                0 => (i.setup(value(&mut rng)), vec![]),
                1 => (i.enter_init(), vec![]),
                2 => (i.exit_init(), vec![]),
                3 => (i.enter_event_mode(), vec![]),
                4 => (i.new_discrete_states().0, vec![]),
                5 => (i.enter_continuous_time_mode(), vec![]),
                6 => (i.completed_integrator_step().0, vec![]),
                7 => (i.set_time(value(&mut rng)), vec![]),
                8 => {
                    // Mostly a plausible state, sometimes at the singularity, sometimes with one
                    // bad entry, sometimes of the wrong length.
                    let mut x: Vec<f64> = (0..n_states).map(|_| (rng.unit() - 0.5) * 6.0).collect();
                    if n_states == 8 {
                        x[1] = match rng.below(5) {
                            0 => *rng.pick(&[FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2 - 1e-4, FRAC_PI_2 + 1e-13]),
                            _ => (rng.unit() - 0.5) * 3.0,
                        };
                        if rng.chance(10) {
                            let k = rng.below(8) as usize;
                            x[k] = value(&mut rng);
                        }
                    }
                    (i.set_states(&x), vec![])
                }
                9 => i.get_derivatives(),
                10 => i.get_event_indicators(),
                11 => i.get_states(),
                12 => {
                    let vr = rng.below(plant().n_vars() as u64 + 2) as u32;
                    (i.set_real(&[vr], &[value(&mut rng)]), vec![])
                }
                13 => {
                    let vr = rng.below(plant().n_vars() as u64 + 2) as u32;
                    i.get_real(&[vr])
                }
                14 => (if rng.chance(50) { i.reset() } else { i.terminate() }, vec![]),
                _ => (i.do_step(0.0, 1e-3), vec![]),
            };
            assert!(matches!(s, OK | WARNING | DISCARD | ERROR), "status {s}");
            if s == OK {
                assert!(got.iter().all(|x| x.is_finite()), "fmi2OK with a non-finite value: {got:?}");
            }
            if s == ERROR || s == DISCARD {
                assert!(i.sink.since(k).iter().any(|e| e.status == s), "status {s} without a log line");
            }
            stats[s as usize] += 1;
            // The error state refuses nearly everything: mostly start over, as a master would.
            if s == ERROR && rng.chance(60) {
                assert_eq!(i.reset(), OK, "fmi2Reset from the error state: {:?}", i.sink.since(k));
                if rng.chance(75) {
                    i.me_init();
                }
            }
            if i.log_len() > 2000 {
                i.clear_logs();
            }
        }
    }
    // The sequences reach every outcome (so they test something).
    eprintln!("me fuzz: OK {} warning {} discard {} error {}", stats[0], stats[1], stats[2], stats[3]);
    assert!(stats[OK as usize] > 1000 && stats[ERROR as usize] > 1000 && stats[DISCARD as usize] > 20, "{stats:?}");
}

/// Co-Simulation computes the local derivative variables and the event indicator only when they
/// are read: after steps and a change of the torques they are those Model Exchange gives at the
/// same state and inputs, bit for bit (a stale value would differ).
#[test]
fn co_simulation_reads_fresh_derivative_variables() {
    let fmu = plant();
    let cs = fmu.instance("cs-derivatives");
    cs.init();
    let tau = [fmu.vr("tau1"), fmu.vr("tau2")];
    let lazy: Vec<u32> = ["der_p", "der_q", "der_r", "der_omega_sleeve", "der_alpha", "euler_margin"].iter().map(|n| fmu.vr(n)).collect();
    let me = reach(ContinuousTimeMode, "me-derivatives");
    let mut t = 0.0;
    for (k, u) in [[0.3, -0.2], [0.0, 0.5], [-0.4, 0.1]].iter().enumerate() {
        assert_eq!(cs.set_real(&tau, u), OK);
        for _ in 0..50 {
            assert_eq!(cs.do_step(t, 1e-3), OK);
            t += 1e-3;
        }
        let next = [[0.7, 0.2], [-0.1, -0.3], [0.2, 0.0]][k];
        let before = cs.reals(&lazy);
        assert_eq!(cs.set_real(&tau, &next), OK);
        let got = cs.reals(&lazy);
        assert_ne!(got[..4], before[..4], "the torques moved, the derivatives must too");
        assert_eq!(me.set_real(&tau, &next), OK);
        assert_eq!(me.set_states(&cs.reals(&fmu.states)), OK);
        assert_eq!(me.reals(&lazy), got, "step {k}");
    }
}
