//! Random sequences of FMI calls with random arguments on both FMUs, through the C ABI: random
//! states, value references (valid, out of range, wrong type), values (in range, out of range,
//! NaN, +-inf, huge), step sizes, communication points, FMU-state pointers (own, freed, of
//! another instance) and buffers (valid, damaged, random).
//!
//! Checked after every call: no crash; only legal status codes (0..=4, never fmi2Pending);
//! Real values finite after any fmi2OK fmi2GetReal; every fmi2Error and fmi2Discard comes with a
//! log line of that status. Seeded and reproducible: ABI_FUZZ_SEED (default fixed),
//! ABI_FUZZ_CASES (default 1500 instances per FMU), ABI_FUZZ_CALLS (default 80 calls each).

mod common;
use common::*;
use std::ffi::{c_char, c_int};
use std::ptr::{null, null_mut};

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

struct Case<'f> {
    fmu: &'static Fmu,
    rng: Rng,
    /// The instance under test and a second one of the same FMU (foreign states).
    a: Instance,
    b: Instance,
    /// States of `a` handed out and not freed, with the time they were taken at (if known).
    live: Vec<(FmuState, f64)>,
    /// Pointers `a` freed (stale), and states of `b`.
    stale: Vec<FmuState>,
    foreign: Vec<FmuState>,
    /// Pick freed pointers too. Off where exact reproducibility is checked: the allocator may
    /// hand a freed address out again, and whether it does depends on the heap's history.
    use_stale: bool,
    buffers: Vec<(Vec<u8>, f64)>,
    /// The FMU's time as far as the master knows it.
    t: f64,
    trace: Vec<String>,
    /// (function, status) counts: fmi2OK doSteps and GetReals, discards, errors.
    stats: Stats,
    _f: std::marker::PhantomData<&'f ()>,
}

#[derive(Default, Debug, Clone, Copy)]
struct Stats {
    ok_steps: u64,
    ok_get_real: u64,
    discards: u64,
    errors: u64,
    recoveries: u64,
}

const KINDS: [c_int; 6] = [DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED, 4, -1];

impl<'f> Case<'f> {
    fn vr(&mut self) -> u32 {
        let n = self.fmu.n_vars();
        match self.rng.below(10) {
            0 => *self.rng.pick(&[n, 9999, u32::MAX, u32::MAX - 1, n + 1]),
            _ => self.rng.below(n as u64) as u32,
        }
    }

    fn vrs(&mut self) -> Vec<u32> {
        let k = self.rng.below(4) as usize;
        (0..k).map(|_| self.vr()).collect()
    }

    /// Mostly references of this type (settable ones when `set`), sometimes any.
    fn vrs_of(&mut self, ty: Ty, set: bool) -> Vec<u32> {
        let pool: Vec<u32> = self
            .fmu
            .vars
            .iter()
            .filter(|v| v.ty == ty && (!set || v.is("input") || v.is("parameter")))
            .map(|v| v.vr)
            .collect();
        if pool.is_empty() || self.rng.chance(25) {
            return self.vrs();
        }
        let k = 1 + self.rng.below(4) as usize;
        (0..k).map(|_| *self.rng.pick(&pool)).collect()
    }

    fn real_for(&mut self, vr: u32) -> f64 {
        let var = self.fmu.vars.get(vr as usize).cloned();
        match self.rng.below(14) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => *self.rng.pick(&[0.0, -0.0, 1e300, -1e300, 1e-300, f64::MAX, f64::MIN_POSITIVE]),
            4 => var.map_or(0.0, |v| v.min.next_down()),
            5 => var.map_or(0.0, |v| v.max.next_up()),
            6 => (self.rng.unit() - 0.5) * 10f64.powi(self.rng.below(12) as i32 - 3),
            _ => match var {
                Some(v) => {
                    let lo = if v.min.is_finite() { v.min } else { v.good_value() - 2.0 };
                    let hi = if v.max.is_finite() { v.max } else { v.good_value() + 2.0 };
                    lo + (hi - lo) * self.rng.unit()
                }
                None => self.rng.unit(),
            },
        }
    }

    fn step_size(&mut self) -> f64 {
        match self.rng.below(20) {
            0 => 0.0,
            1 => -1e-3,
            2 => f64::NAN,
            3 => f64::INFINITY,
            4 => 1e6,
            5 => 1e-300,
            6 => self.rng.unit() * 2.0,
            _ => *self.rng.pick(&[1e-3, 1e-3, 2e-3, 1e-2, 5e-4]),
        }
    }

    fn state_ptr(&mut self) -> FmuState {
        match self.rng.below(8) {
            0 => null_mut(),
            1 if self.use_stale && !self.stale.is_empty() => *self.rng.pick(&self.stale),
            2 if !self.foreign.is_empty() => *self.rng.pick(&self.foreign),
            3 => 0x1000 as FmuState,
            _ if !self.live.is_empty() => self.rng.pick(&self.live).0,
            _ => null_mut(),
        }
    }

    fn buffer(&mut self) -> Vec<u8> {
        let base = if self.buffers.is_empty() { Vec::new() } else { self.rng.pick(&self.buffers).0.clone() };
        match self.rng.below(6) {
            0 => (0..self.rng.below(200)).map(|_| self.rng.next() as u8).collect(),
            1 if !base.is_empty() => {
                let mut b = base;
                let i = self.rng.below(b.len() as u64) as usize;
                b[i] ^= 1 << self.rng.below(8);
                b
            }
            2 if !base.is_empty() => {
                let n = self.rng.below(base.len() as u64) as usize;
                base[..n].to_vec()
            }
            _ => base,
        }
    }

    /// A state pointer handed out: live (and no longer stale, if the address was reused).
    fn issued(&mut self, p: FmuState, t: f64) {
        self.stale.retain(|q| *q != p);
        self.live.push((p, t));
    }

    fn forget(&mut self, p: FmuState) {
        if let Some(k) = self.live.iter().position(|(q, _)| *q == p) {
            self.live.swap_remove(k);
            self.stale.push(p);
        }
    }

    /// One random call on `a`; returns (function name, status).
    fn call(&mut self) -> (&'static str, Status) {
        let c = self.a.c;
        let api = &self.fmu.api;
        let op = self.rng.below(32);
        match op {
            0 => {
                let cats: Vec<String> = (0..self.rng.below(3))
                    .map(|_| {
                        if self.rng.chance(15) {
                            "bogus".to_string()
                        } else {
                            self.rng.pick(&self.fmu.categories).clone()
                        }
                    })
                    .collect();
                let cats: Vec<&str> = cats.iter().map(|s| s.as_str()).collect();
                let on = self.rng.chance(70);
                ("fmi2SetDebugLogging", self.a.set_debug_logging(on, &cats))
            }
            1 => {
                let start = if self.rng.chance(80) { 0.0 } else { self.real_for(u32::MAX) };
                let (td, tol) = (self.rng.chance(30) as c_int, self.real_for(u32::MAX));
                let (sd, stop) = (self.rng.chance(30) as c_int, self.real_for(u32::MAX));
                let r = unsafe { (api.setup_experiment)(c, td, tol, start, sd, stop) };
                if r == OK {
                    self.t = start;
                }
                ("fmi2SetupExperiment", r)
            }
            2 => ("fmi2EnterInitializationMode", self.a.enter_init()),
            3 => ("fmi2ExitInitializationMode", self.a.exit_init()),
            4 => ("fmi2Terminate", self.a.terminate()),
            5 => {
                let r = self.a.reset();
                if r == OK {
                    self.t = 0.0;
                }
                ("fmi2Reset", r)
            }
            6..=8 => {
                let vrs = self.vrs_of(Ty::Real, false);
                let (r, v) = self.a.get_real(&vrs);
                if r == OK {
                    for (vr, x) in vrs.iter().zip(&v) {
                        assert!(
                            x.is_finite(),
                            "{}: fmi2GetReal returned fmi2OK with {} = {x}; last calls:\n  {}",
                            self.fmu.model,
                            self.fmu.vars[*vr as usize].name,
                            self.trace[self.trace.len().saturating_sub(40)..].join("\n  ")
                        );
                    }
                }
                ("fmi2GetReal", r)
            }
            9 => {
                let vrs = self.vrs_of(Ty::Integer, false);
                ("fmi2GetInteger", self.a.get_integer(&vrs).0)
            }
            10 => {
                let vrs = self.vrs();
                ("fmi2GetBoolean", self.a.get_boolean(&vrs).0)
            }
            11 => {
                let vrs = self.vrs();
                ("fmi2GetString", self.a.get_string(&vrs))
            }
            12..=14 => {
                let vrs = self.vrs_of(Ty::Real, true);
                let vals: Vec<f64> = vrs.iter().map(|&vr| self.real_for(vr)).collect();
                let r = self.a.set_real(&vrs, &vals);
                let named: Vec<String> = vrs
                    .iter()
                    .zip(&vals)
                    .map(|(vr, x)| format!("{}={x:e}", self.fmu.vars.get(*vr as usize).map_or("?", |v| v.name.as_str())))
                    .collect();
                self.trace.push(format!("  fmi2SetReal({})", named.join(", ")));
                ("fmi2SetReal", r)
            }
            15 => {
                let vrs = self.vrs_of(Ty::Integer, true);
                let vals: Vec<i32> = vrs.iter().map(|_| *self.rng.pick(&[0, 1, 2, -1, i32::MAX, i32::MIN])).collect();
                ("fmi2SetInteger", self.a.set_integer(&vrs, &vals))
            }
            16 => {
                let vrs = self.vrs();
                let vals = vec![1; vrs.len()];
                ("fmi2SetBoolean", self.a.set_boolean(&vrs, &vals))
            }
            17 => {
                let vrs = self.vrs();
                ("fmi2SetString", self.a.set_string(&vrs))
            }
            18 | 19 => {
                let mut slot = if self.rng.chance(75) { null_mut() } else { self.state_ptr() };
                let was = slot;
                let r = self.a.get_state(&mut slot);
                if r == OK && was.is_null() {
                    self.issued(slot, self.t);
                } else if r == OK {
                    if let Some(e) = self.live.iter_mut().find(|(q, _)| *q == slot) {
                        e.1 = self.t;
                    }
                }
                ("fmi2GetFMUstate", r)
            }
            20 | 21 => {
                let p = self.state_ptr();
                let r = self.a.set_state(p);
                if r == OK {
                    if let Some((_, t)) = self.live.iter().find(|(q, _)| *q == p) {
                        self.t = *t;
                    }
                }
                ("fmi2SetFMUstate", r)
            }
            22 => {
                let p = self.state_ptr();
                let mut slot = p;
                let r = self.a.free_state(&mut slot);
                if r == OK {
                    assert!(slot.is_null(), "fmi2FreeFMUstate left the pointer");
                    self.forget(p);
                }
                ("fmi2FreeFMUstate", r)
            }
            23 => {
                let p = self.state_ptr();
                ("fmi2SerializedFMUstateSize", self.a.state_size(p).0)
            }
            24 => {
                let p = self.state_ptr();
                let t = self.live.iter().find(|(q, _)| *q == p).map_or(f64::NAN, |e| e.1);
                let (s, n) = self.a.state_size(p);
                let n = if s == OK { n } else { 64 };
                let size = match self.rng.below(4) {
                    0 => self.rng.below(n as u64 + 1) as usize,
                    _ => n + self.rng.below(3) as usize,
                };
                let mut buf = vec![0u8; size];
                let r = self.a.serialize_into(p, &mut buf);
                if r == OK && s == OK && size >= n {
                    buf.truncate(n);
                    self.buffers.push((buf, t));
                }
                ("fmi2SerializeFMUstate", r)
            }
            25 => {
                let bytes = self.buffer();
                let mut slot = if self.rng.chance(80) { null_mut() } else { self.state_ptr() };
                let was = slot;
                let r = self.a.deserialize(&bytes, &mut slot);
                if r == OK && was.is_null() {
                    let t = self.buffers.iter().find(|(b, _)| *b == bytes).map_or(f64::NAN, |e| e.1);
                    self.issued(slot, t);
                }
                ("fmi2DeSerializeFMUstate", r)
            }
            26 => match self.rng.below(4) {
                0 => ("fmi2GetDirectionalDerivative", self.a.get_directional_derivative()),
                1 => ("fmi2SetRealInputDerivatives", self.a.set_real_input_derivatives()),
                2 => ("fmi2GetRealOutputDerivatives", self.a.get_real_output_derivatives()),
                _ => ("fmi2CancelStep", self.a.cancel_step()),
            },
            27..=29 => {
                let t = if self.rng.chance(85) { self.t } else { self.real_for(u32::MAX) };
                let h = self.step_size();
                let r = self.a.do_step(t, h);
                self.trace.push(format!("  fmi2DoStep(t = {t:e}, h = {h:e})"));
                if r == OK {
                    self.t = t + h;
                }
                ("fmi2DoStep", r)
            }
            30 => {
                let kind = *self.rng.pick(&KINDS);
                match self.rng.below(5) {
                    0 => ("fmi2GetStatus", self.a.get_status(kind).0),
                    1 => ("fmi2GetRealStatus", self.a.get_real_status(kind).0),
                    2 => ("fmi2GetIntegerStatus", self.a.get_integer_status(kind).0),
                    3 => ("fmi2GetBooleanStatus", self.a.get_boolean_status(kind).0),
                    _ => ("fmi2GetStringStatus", self.a.get_string_status(kind).0),
                }
            }
            _ => {
                // NULL arrays with a random count (n = 0 is a no-op, n > 0 refused).
                let n = self.rng.below(3) as usize;
                let dummy = [0.0f64; 4];
                match self.rng.below(4) {
                    0 => ("fmi2GetReal", unsafe { (api.get_real)(c, null(), n, null_mut()) }),
                    1 => ("fmi2SetReal", unsafe { (api.set_real)(c, null(), n, dummy.as_ptr()) }),
                    2 => ("fmi2SetInteger", unsafe { (api.set_integer)(c, [0u32; 4].as_ptr(), n, null()) }),
                    _ => ("fmi2SetDebugLogging", unsafe {
                        (api.set_debug_logging)(c, 1, n, null::<*const c_char>())
                    }),
                }
            }
        }
    }

    fn run(&mut self, calls: u64) {
        for _ in 0..calls {
            let n = self.a.log_len();
            let (func, r) = self.call();
            self.trace.push(format!("{func} -> {}", status_name(r)));
            let ctx = || self.trace[self.trace.len().saturating_sub(25)..].join("\n  ");
            assert!((0..=4).contains(&r), "{}: {func} returned {r}; last calls:\n  {}", self.fmu.model, ctx());
            assert_ne!(r, PENDING);
            // Stricter than the standard, as docs/guarantees.md promises: warnings are only
            // logged, fmi2Fatal is never needed.
            assert!(matches!(r, OK | DISCARD | ERROR), "{}: {func} returned {}; last calls:\n  {}", self.fmu.model, status_name(r), ctx());
            if r == ERROR || r == DISCARD {
                let since = self.a.sink.since(n);
                assert!(
                    since.iter().any(|e| e.status == r),
                    "{}: {func} returned {} without a log line of that status ({since:?}); last calls:\n  {}",
                    self.fmu.model,
                    status_name(r),
                    ctx()
                );
            }
            match (func, r) {
                ("fmi2DoStep", OK) => self.stats.ok_steps += 1,
                ("fmi2GetReal", OK) => self.stats.ok_get_real += 1,
                (_, DISCARD) => self.stats.discards += 1,
                (_, ERROR) => self.stats.errors += 1,
                _ => {}
            }
            // Most masters give up or reset after fmi2Error: recover often, so that the
            // sequence explores every state rather than staying in the error state.
            if r == ERROR && self.rng.chance(60) {
                self.stats.recoveries += 1;
                assert_eq!(self.a.reset(), OK, "{}: fmi2Reset after {func}:\n  {}", self.fmu.model, ctx());
                self.t = 0.0;
                self.trace.push("(recover: fmi2Reset)".into());
                if self.rng.chance(70) {
                    self.a.init();
                    self.trace.push("(recover: initialized)".into());
                }
            }
            if self.a.log_len() > 10_000 {
                self.a.clear_logs();
            }
        }
        // Whatever happened, fmi2Reset brings the instance back to a usable state.
        assert_eq!(self.a.reset(), OK, "{}: fmi2Reset after the sequence:\n  {}", self.fmu.model, self.trace.join("\n  "));
        self.a.init();
        assert_eq!(self.a.do_step(0.0, 1e-3), OK);
        assert!(self.a.reals(&self.fmu.real_outputs()).iter().all(|x| x.is_finite()));
        // Free what is left (the rest is freed with the instance).
        for (mut p, _) in std::mem::take(&mut self.live) {
            if self.rng.chance(50) {
                assert_eq!(self.a.free_state(&mut p), OK);
            }
        }
        for mut p in std::mem::take(&mut self.foreign) {
            assert_eq!(self.b.free_state(&mut p), OK);
        }
    }
}

#[test]
fn random_call_sequences_on_both_fmus() {
    let seed = env_u64("ABI_FUZZ_SEED", 0x5eed_2024);
    let cases = env_u64("ABI_FUZZ_CASES", 1500);
    let calls = env_u64("ABI_FUZZ_CALLS", 80);
    let started = std::time::Instant::now();
    let mut total = [0u64; 5];
    let mut stats = Stats::default();
    for (m, fmu) in both().into_iter().enumerate() {
        for k in 0..cases {
            let case_seed = seed ^ (k << 8) ^ m as u64;
            let mut rng = Rng::new(case_seed);
            let logging = rng.chance(70);
            let a = Instance::new(fmu, &format!("fuzz-{k}"), logging);
            let b = Instance::new(fmu, &format!("fuzz-{k}-other"), logging);
            // Start from a random point of the life cycle.
            match rng.below(4) {
                0 => {}
                1 => {
                    assert_eq!(a.setup(0.0), OK);
                    assert_eq!(a.enter_init(), OK);
                }
                _ => a.init(),
            }
            b.init();
            let foreign = vec![b.new_state()];
            let mut case = Case {
                fmu,
                rng,
                a,
                b,
                live: Vec::new(),
                stale: Vec::new(),
                foreign,
                use_stale: true,
                buffers: Vec::new(),
                t: 0.0,
                trace: vec![format!("case seed {case_seed:#x} ({})", fmu.model)],
                stats: Stats::default(),
                _f: std::marker::PhantomData,
            };
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| case.run(calls)));
            if let Err(e) = r {
                eprintln!("abi_fuzz: failing case: ABI_FUZZ_SEED={seed} case {k} of {} (case seed {case_seed:#x})", fmu.model);
                std::panic::resume_unwind(e);
            }
            stats.ok_steps += case.stats.ok_steps;
            stats.ok_get_real += case.stats.ok_get_real;
            stats.discards += case.stats.discards;
            stats.errors += case.stats.errors;
            stats.recoveries += case.stats.recoveries;
            for e in case.a.logs() {
                if (0..5).contains(&e.status) {
                    total[e.status as usize] += 1;
                }
            }
        }
    }
    eprintln!(
        "abi_fuzz: {} cases x {calls} calls on 2 FMUs in {:.2} s; logged OK {} Warning {} Discard {} Error {}",
        cases,
        started.elapsed().as_secs_f64(),
        total[0],
        total[1],
        total[2],
        total[3]
    );
    eprintln!("abi_fuzz: {stats:?}");
    // The generator reaches the interesting paths (a run that only hit refusals proves little).
    let scale = cases * calls / 18_000;
    assert!(stats.errors > 1000 * scale, "too few errors provoked: {stats:?}");
    assert!(stats.ok_steps > 1000 * scale, "too few accepted steps: {stats:?}");
    assert!(stats.ok_get_real > 1000 * scale, "too few accepted reads: {stats:?}");
    assert!(stats.discards > 10 * scale, "too few discarded steps: {stats:?}");
}

/// Deterministic: the same seed gives the same sequence of calls and statuses (with freed
/// pointers left out, see `use_stale`).
#[test]
fn fuzz_is_reproducible() {
    let run = || {
        let fmu = plant();
        let mut out = Vec::new();
        for k in 0..5u64 {
            let rng = Rng::new(77 + k);
            let a = Instance::new(fmu, "repro", true);
            let b = Instance::new(fmu, "repro-other", true);
            a.init();
            b.init();
            let mut case = Case {
                fmu,
                rng,
                a,
                b,
                live: Vec::new(),
                stale: Vec::new(),
                foreign: Vec::new(),
                use_stale: false,
                buffers: Vec::new(),
                t: 0.0,
                trace: Vec::new(),
                stats: Stats::default(),
                _f: std::marker::PhantomData,
            };
            case.run(80);
            out.extend(case.trace.clone());
        }
        out
    };
    assert_eq!(run(), run());
}
