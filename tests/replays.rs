//! The call sequences of real FMI masters, read from their public sources (tests/replays/*.replay,
//! each citing the source file and function of every part; the format is tests/replays/README.md),
//! replayed through the C ABI of every packed FMU that declares the file's interface and FMI
//! version. Every call must return what the file expects (OK unless it says otherwise) and no
//! call may log an error the file does not expect.

mod common;

use common::fmi3::{self, Inst3};
use common::*;
use std::collections::HashMap;
use std::ffi::{c_void, CString};
use std::path::Path;
use std::ptr::null_mut;

#[derive(Debug, Clone)]
enum Line {
    Call { n: usize, name: String, args: HashMap<String, String>, expect: Status },
    Repeat(usize, Vec<Line>),
}

struct Script {
    master: String,
    version: u8,
    me: bool,
    lines: Vec<Line>,
}

fn parse(path: &Path) -> Script {
    let text = std::fs::read_to_string(path).unwrap();
    let file = path.file_name().unwrap().to_string_lossy().into_owned();
    let (mut master, mut version, mut me) = (String::new(), 0, None);
    let mut stack: Vec<(usize, Vec<Line>)> = vec![(1, Vec::new())];
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap().trim();
        if line.is_empty() {
            continue;
        }
        let expected = |e: &str| match e.trim() {
            "ok" => Some(OK),
            "warning" => Some(WARNING),
            "discard" => Some(DISCARD),
            "error" => Some(ERROR),
            _ => None,
        };
        let (body, expect) = match line.rsplit_once("->") {
            Some((b, e)) if !line.starts_with("master") => (b.trim(), expected(e).unwrap_or_else(|| panic!("{file}:{}: expect {e}", k + 1))),
            _ => (line, OK),
        };
        let mut words = body.split_whitespace();
        let name = words.next().unwrap().to_string();
        match name.as_str() {
            "master" => master = body["master".len()..].trim().to_string(),
            "fmi" => version = words.next().unwrap().parse().unwrap(),
            "interface" => me = Some(words.next() == Some("me")),
            "repeat" => stack.push((words.next().unwrap().parse().unwrap(), Vec::new())),
            "end" => {
                let (n, body) = stack.pop().unwrap();
                stack.last_mut().unwrap_or_else(|| panic!("{file}:{}: end without repeat", k + 1)).1.push(Line::Repeat(n, body));
            }
            _ => {
                let args = words
                    .map(|w| match w.split_once('=') {
                        Some((a, b)) => (a.to_string(), b.to_string()),
                        // `set inputs`, `get outputs type=real`: the selector is a bare word.
                        None if matches!(name.as_str(), "set" | "get") => ("selector".to_string(), w.to_string()),
                        None => panic!("{file}:{}: argument {w} is not key=value", k + 1),
                    })
                    .collect();
                stack.last_mut().unwrap().1.push(Line::Call { n: k + 1, name, args, expect });
            }
        }
    }
    assert_eq!(stack.len(), 1, "{file}: repeat without end");
    assert!(version == 2 || version == 3, "{file}: fmi 2 or fmi 3");
    Script { master, version, me: me.unwrap_or_else(|| panic!("{file}: no interface line")), lines: stack.pop().unwrap().1 }
}

/// `X` or `-` (not defined); `-:X` is "not defined", with X passed as the value.
fn optional(args: &HashMap<String, String>, key: &str) -> (bool, f64) {
    match args.get(key).map(String::as_str) {
        None | Some("-") => (false, 0.0),
        Some(v) => match v.strip_prefix("-:") {
            Some(x) => (false, x.parse().unwrap()),
            None => (true, v.parse().unwrap()),
        },
    }
}

fn num(args: &HashMap<String, String>, key: &str) -> Option<f64> {
    args.get(key).map(|v| v.parse().unwrap_or_else(|e| panic!("{key}={v}: {e}")))
}

fn flag(args: &HashMap<String, String>, key: &str) -> bool {
    args.get(key).is_some_and(|v| v == "1")
}

/// The variables a selector names (tests/replays/README.md).
fn select<'a>(fmu: &'a Fmu, selector: &str) -> Vec<&'a Var> {
    let parameter = |v: &Var| v.is("parameter");
    let exact = |v: &Var| v.initial == "exact" || (v.initial.is_empty() && parameter(v));
    match selector {
        "inputs" => fmu.vars_where(|v| v.is("input")),
        "outputs" => fmu.vars_where(|v| v.is("output")),
        "parameters" => fmu.vars_where(parameter),
        "tunable" => fmu.vars_where(|v| parameter(v) && v.variability == "tunable"),
        "start_instantiated" => fmu.vars_where(|v| v.is("input") || (v.variability != "constant" && (exact(v) || v.initial == "approx"))),
        "start_init" => fmu.vars_where(|v| v.is("input") || (v.variability != "constant" && exact(v))),
        "all" => fmu.vars.iter().collect(),
        "states" => fmu.states.iter().map(|&vr| &fmu.vars[vr as usize]).collect(),
        "derivatives" => fmu.derivatives.iter().map(|&vr| &fmu.vars[vr as usize]).collect(),
        "none" => Vec::new(),
        other => panic!("selector {other}"),
    }
}

enum Session {
    V2(Instance),
    V3(Inst3),
}

struct Run {
    fmu: &'static Fmu,
    fmu3: Option<&'static fmi3::Fmu3>,
    me: bool,
    session: Option<Session>,
    /// Co-Simulation: the communication point; Model Exchange: the time last set.
    t_cs: f64,
    start: f64,
    t_me: f64,
    steps: usize,
    x: Vec<f64>,
    t_x: f64,
    dx: Vec<f64>,
    slots: HashMap<String, *mut c_void>,
    buffer: Vec<u8>,
    expected_errors: usize,
    errors_logged: Vec<String>,
}

impl Run {
    fn v2(&self) -> &Instance {
        match &self.session {
            Some(Session::V2(i)) => i,
            _ => panic!("no FMI 2.0 instance"),
        }
    }
    fn v3(&self) -> &Inst3 {
        match &self.session {
            Some(Session::V3(i)) => i,
            _ => panic!("no FMI 3.0 instance"),
        }
    }

    /// Values and value references of the selected variables of one type (start values).
    fn by_type(&self, args: &HashMap<String, String>, selector: &str) -> Vec<(Ty, Vec<u32>, Vec<f64>)> {
        let vars = select(self.fmu, selector);
        let wanted = args.get("type").map(String::as_str).unwrap_or("any");
        let mut out = Vec::new();
        for (ty, name) in [(Ty::Real, "real"), (Ty::Integer, "integer"), (Ty::Boolean, "boolean")] {
            if wanted != "any" && wanted != name {
                continue;
            }
            let of: Vec<&&Var> = vars.iter().filter(|v| v.ty == ty).collect();
            if of.is_empty() && !(selector == "none" && (wanted == name || ty == Ty::Real)) {
                continue; // the masters make no call for a type with nothing selected
            }
            out.push((ty, of.iter().map(|v| v.vr).collect(), of.iter().map(|v| v.good_value()).collect()));
        }
        out
    }

    fn call(&mut self, name: &str, args: &HashMap<String, String>) -> Status {
        let fmu = self.fmu;
        match (name, self.fmu3) {
            ("get_version", None) => {
                let v = unsafe { std::ffi::CStr::from_ptr((fmu.api.get_version)()) };
                assert_eq!(v.to_str().unwrap(), "2.0");
                OK
            }
            ("get_version", Some(_)) => OK,
            ("get_types_platform", _) => {
                let p = unsafe { std::ffi::CStr::from_ptr((fmu.api.get_types_platform)()) };
                assert_eq!(p.to_str().unwrap(), "default");
                OK
            }
            ("instantiate", None) => {
                let name = CString::new(fmu.model).unwrap();
                let ty = if self.me { MODEL_EXCHANGE } else { CO_SIMULATION };
                match fmu.instantiate_raw(Some(&name), ty, Some(&fmu.guid_c), true, true, flag(args, "logging")) {
                    Ok(i) => {
                        self.session = Some(Session::V2(i));
                        OK
                    }
                    Err(log) => panic!("fmi2Instantiate returned NULL: {:?}", log.all()),
                }
            }
            ("instantiate", Some(f3)) => {
                self.session = Some(Session::V3(f3.instantiate_with(fmu.model, self.me, flag(args, "logging"))));
                OK
            }
            ("free", _) => {
                self.collect_errors();
                self.session = None;
                OK
            }
            ("debug_logging", _) => {
                let on = flag(args, "on");
                let cats: Vec<&str> = match args.get("categories").map(String::as_str) {
                    None | Some("none") | Some("") => Vec::new(),
                    Some("all") => fmu.categories.iter().map(String::as_str).collect(),
                    Some(list) => list.split(',').collect(),
                };
                match &self.session {
                    Some(Session::V2(i)) => i.set_debug_logging(on, &cats),
                    Some(Session::V3(i)) => i.set_debug_logging(on, &cats),
                    None => panic!("debug_logging before instantiate"),
                }
            }
            ("setup_experiment", None) => {
                let ((td, tol), start, (sd, stop)) = self.experiment(args);
                unsafe { (fmu.api.setup_experiment)(self.v2().c, td as i32, tol, start, sd as i32, stop) }
            }
            ("enter_init", None) => self.v2().enter_init(),
            ("enter_init", Some(_)) => {
                let ((td, tol), start, (sd, stop)) = self.experiment(args);
                self.v3().enter_init(td.then_some(tol), start, sd.then_some(stop))
            }
            ("exit_init", None) => self.v2().exit_init(),
            ("exit_init", Some(_)) => self.v3().simple("fmi3ExitInitializationMode"),
            ("terminate", None) => self.v2().terminate(),
            ("terminate", Some(_)) => self.v3().simple("fmi3Terminate"),
            ("reset", _) => {
                self.t_cs = 0.0;
                self.t_me = 0.0;
                self.steps = 0;
                match &self.session {
                    Some(Session::V2(i)) => i.reset(),
                    Some(Session::V3(i)) => i.simple("fmi3Reset"),
                    None => panic!("reset before instantiate"),
                }
            }
            ("set" | "get", _) => {
                let selector = args.get("selector").cloned().unwrap_or_default();
                let mut worst = OK;
                for (ty, vrs, vals) in self.by_type(args, &selector) {
                    let s = self.values(name == "set", ty, &vrs, &vals);
                    worst = worst.max(s);
                }
                worst
            }
            ("do_step", _) => {
                let h = num(args, "h").expect("do_step h=");
                let t = if args.get("clock").map(String::as_str) == Some("product") { self.start + self.steps as f64 * h } else { num(args, "t").unwrap_or(self.t_cs) };
                let no_prior = flag(args, "no_prior");
                let s = match &self.session {
                    Some(Session::V2(i)) => unsafe { (fmu.api.do_step)(i.c, t, h, no_prior as i32) },
                    Some(Session::V3(i)) => i.do_step_with(t, h, no_prior),
                    None => panic!("do_step before instantiate"),
                };
                if s == OK {
                    self.t_cs = t + h;
                    self.steps += 1;
                }
                s
            }
            ("get_status", None) => {
                let kind = num(args, "kind").unwrap_or(0.0) as i32;
                let i = self.v2();
                match args.get("type").map(String::as_str).unwrap_or("status") {
                    "status" => i.get_status(kind).0,
                    "real" => i.get_real_status(kind).0,
                    "integer" => i.get_integer_status(kind).0,
                    "boolean" => i.get_boolean_status(kind).0,
                    "string" => i.get_string_status(kind).0,
                    o => panic!("get_status type={o}"),
                }
            }
            ("enter_event_mode", None) => self.v2().enter_event_mode(),
            ("enter_event_mode", Some(_)) => self.v3().simple("fmi3EnterEventMode"),
            ("new_discrete_states", None) => self.v2().new_discrete_states().0,
            ("new_discrete_states", Some(_)) => self.v3().update_discrete_states(),
            ("enter_continuous_time_mode", None) => self.v2().enter_continuous_time_mode(),
            ("enter_continuous_time_mode", Some(_)) => self.v3().simple("fmi3EnterContinuousTimeMode"),
            ("completed_integrator_step", None) => {
                let (mut e, mut t) = (7, 7);
                unsafe { (self.v2().me_api().completed_integrator_step)(self.v2().c, flag(args, "no_prior") as i32, &mut e, &mut t) }
            }
            ("completed_integrator_step", Some(_)) => self.v3().completed_integrator_step(flag(args, "no_prior")),
            ("set_time", _) => {
                let t = match (num(args, "t"), num(args, "dt")) {
                    (Some(t), _) => t,
                    (None, Some(dt)) => self.t_me + dt,
                    _ => panic!("set_time t= or dt="),
                };
                self.t_me = t;
                match &self.session {
                    Some(Session::V2(i)) => i.set_time(t),
                    Some(Session::V3(i)) => i.set_time(t),
                    None => panic!("set_time before instantiate"),
                }
            }
            ("get_states" | "get_derivatives" | "get_event_indicators" | "get_nominals", _) => {
                let (s, v) = match (&self.session, name) {
                    (Some(Session::V2(i)), "get_states") => i.get_states(),
                    (Some(Session::V2(i)), "get_derivatives") => i.get_derivatives(),
                    (Some(Session::V2(i)), "get_event_indicators") => i.get_event_indicators(),
                    (Some(Session::V2(i)), _) => i.get_nominals(),
                    (Some(Session::V3(i)), "get_states") => i.array("fmi3GetContinuousStates", fmu.states.len()),
                    (Some(Session::V3(i)), "get_derivatives") => i.array("fmi3GetContinuousStateDerivatives", fmu.states.len()),
                    (Some(Session::V3(i)), "get_event_indicators") => i.array("fmi3GetEventIndicators", fmu.n_event_indicators),
                    (Some(Session::V3(i)), _) => i.array("fmi3GetNominalsOfContinuousStates", fmu.states.len()),
                    (None, _) => panic!("{name} before instantiate"),
                };
                if s == OK {
                    assert!(v.iter().all(|x| x.is_finite()), "{name} returned OK with {v:?}");
                    match name {
                        "get_states" => (self.x, self.t_x) = (v, self.t_me),
                        "get_derivatives" => self.dx = v,
                        _ => {}
                    }
                }
                s
            }
            ("set_states", _) => {
                if self.x.is_empty() {
                    self.x = fmu.states.iter().map(|&vr| fmu.vars[vr as usize].good_value()).collect();
                    self.t_x = self.t_me;
                }
                let dt = num(args, "dt").unwrap_or(self.t_me - self.t_x);
                for (k, x) in self.x.iter_mut().enumerate() {
                    *x += dt * self.dx.get(k).copied().unwrap_or(0.0);
                }
                self.t_x = self.t_me;
                match &self.session {
                    Some(Session::V2(i)) => i.set_states(&self.x),
                    Some(Session::V3(i)) => i.set_states(&self.x),
                    None => panic!("set_states before instantiate"),
                }
            }
            ("get_number_of_states", Some(_)) => self.v3().number("fmi3GetNumberOfContinuousStates").0,
            ("get_number_of_event_indicators", Some(_)) => self.v3().number("fmi3GetNumberOfEventIndicators").0,
            ("get_fmu_state" | "set_fmu_state" | "free_fmu_state" | "serialize" | "deserialize", _) => self.fmu_state(name, args),
            (other, v) => panic!("no replay of {other} for FMI {}", if v.is_some() { 3 } else { 2 }),
        }
    }

    /// The experiment's arguments (tolerance, start, stop; each flag and value) of fmi2SetupExperiment
    /// and fmi3EnterInitializationMode; the replay's clocks start at the start time.
    fn experiment(&mut self, args: &HashMap<String, String>) -> ((bool, f64), f64, (bool, f64)) {
        let start = num(args, "start").unwrap_or(0.0);
        (self.start, self.t_cs, self.t_me) = (start, start, start);
        (optional(args, "tol"), start, optional(args, "stop"))
    }

    fn values(&self, set: bool, ty: Ty, vrs: &[u32], vals: &[f64]) -> Status {
        match &self.session {
            Some(Session::V2(i)) => match (set, ty) {
                (true, Ty::Real) => i.set_real(vrs, vals),
                (false, Ty::Real) => {
                    let (s, v) = i.get_real(vrs);
                    assert!(s != OK || v.iter().all(|x| x.is_finite()), "fmi2GetReal OK with {v:?}");
                    s
                }
                (true, Ty::Integer) => i.set_integer(vrs, &vals.iter().map(|&x| x as i32).collect::<Vec<_>>()),
                (false, Ty::Integer) => i.get_integer(vrs).0,
                (true, _) => i.set_boolean(vrs, &vals.iter().map(|&x| (x != 0.0) as i32).collect::<Vec<_>>()),
                (false, _) => i.get_boolean(vrs).0,
            },
            Some(Session::V3(i)) => match (set, ty) {
                (true, Ty::Real) => i.set_real(vrs, vals),
                (false, Ty::Real) => i.get_real(vrs).0,
                (true, Ty::Integer) => i.set_integer(vrs, &vals.iter().map(|&x| x as i32).collect::<Vec<_>>()),
                (false, Ty::Integer) => i.get_integer(vrs).0,
                (s, _) => {
                    let mut b: Vec<u8> = vals.iter().map(|&x| (x != 0.0) as u8).collect();
                    i.values(if s { "fmi3SetBoolean" } else { "fmi3GetBoolean" }, vrs, b.as_mut_ptr() as *mut c_void)
                }
            },
            None => panic!("values before instantiate"),
        }
    }

    fn fmu_state(&mut self, name: &str, args: &HashMap<String, String>) -> Status {
        let slot = args.get("slot").cloned().unwrap_or_else(|| "A".into());
        let mut p = self.slots.get(&slot).copied().unwrap_or(null_mut());
        let s = match (&self.session, name) {
            (Some(Session::V2(i)), "get_fmu_state") => i.get_state(&mut p),
            (Some(Session::V3(i)), "get_fmu_state") => i.get_state(&mut p),
            (Some(Session::V2(i)), "set_fmu_state") => i.set_state(p),
            (Some(Session::V3(i)), "set_fmu_state") => i.set_state(p),
            (Some(Session::V2(i)), "free_fmu_state") => i.free_state(&mut p),
            (Some(Session::V3(i)), "free_fmu_state") => i.free_state(&mut p),
            (Some(Session::V2(i)), "serialize") => {
                let (s, n) = i.state_size(p);
                self.buffer = vec![0; n];
                s.max(i.serialize_into(p, &mut self.buffer))
            }
            (Some(Session::V3(i)), "serialize") => {
                let (s, n) = i.state_size(p);
                self.buffer = vec![0; n];
                s.max(i.serialize(p, &mut self.buffer))
            }
            (Some(Session::V2(i)), _) => i.deserialize(&self.buffer, &mut p),
            (Some(Session::V3(i)), _) => i.deserialize(&self.buffer, &mut p),
            (None, _) => panic!("{name} before instantiate"),
        };
        self.slots.insert(slot, p);
        s
    }

    fn collect_errors(&mut self) {
        let errors: Vec<String> = match &self.session {
            Some(Session::V2(i)) => i.logs().into_iter().filter(|e| e.status == ERROR).map(|e| e.message).collect(),
            Some(Session::V3(i)) => i.sink.all().into_iter().filter(|(s, _, _)| *s == ERROR).map(|(_, _, m)| m).collect(),
            None => Vec::new(),
        };
        self.errors_logged.extend(errors);
    }

    fn run(&mut self, file: &str, lines: &[Line]) {
        for line in lines {
            match line {
                Line::Repeat(n, body) => {
                    for _ in 0..*n {
                        self.run(file, body);
                    }
                }
                Line::Call { n, name, args, expect } => {
                    let s = self.call(name, args);
                    if *expect == ERROR {
                        self.expected_errors += 1;
                    }
                    assert_eq!(s, *expect, "{file}:{n}: {name} on {} returned {}, the file expects {}; log {:?}", self.fmu.model, status_name(s), status_name(*expect), self.log_tail());
                }
            }
        }
    }

    fn log_tail(&self) -> Vec<String> {
        match &self.session {
            Some(Session::V2(i)) => i.logs().into_iter().rev().take(5).map(|e| format!("{}: {}", status_name(e.status), e.message)).collect(),
            Some(Session::V3(i)) => i.sink.all().into_iter().rev().take(5).map(|(s, _, m)| format!("{s}: {m}")).collect(),
            None => Vec::new(),
        }
    }
}

#[test]
fn every_master_replay_passes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("replays");
    let mut files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "replay")).collect();
    files.sort();
    assert!(files.len() >= 20, "{} replay files", files.len());
    let mut runs = 0;
    for path in &files {
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let script = parse(path);
        for (k, fmu) in every_model().into_iter().enumerate() {
            if script.me && fmu.me.is_none() {
                continue;
            }
            let fmu3 = (script.version == 3).then(|| &fmi3::every_model()[k]);
            let mut run = Run {
                fmu,
                fmu3,
                me: script.me,
                session: None,
                t_cs: 0.0,
                start: 0.0,
                t_me: 0.0,
                steps: 0,
                x: Vec::new(),
                t_x: 0.0,
                dx: Vec::new(),
                slots: HashMap::new(),
                buffer: Vec::new(),
                expected_errors: 0,
                errors_logged: Vec::new(),
            };
            run.run(&file, &script.lines);
            run.collect_errors();
            // FMU states still held are freed with the instance.
            run.session = None;
            assert!(
                run.errors_logged.len() <= run.expected_errors,
                "{file} ({}) on {}: errors logged that the file does not expect: {:?}",
                script.master,
                fmu.model,
                run.errors_logged
            );
            runs += 1;
        }
    }
    eprintln!("{runs} replays of {} masters' call sequences passed", files.len());
}
