//! Benchmarks of the built FMUs through their C ABI (issue 6), each against the plain arithmetic
//! it wraps, measured in the same run:
//!
//! - plant: fmi2SetReal(tau1, tau2) + fmi2DoStep + fmi2GetReal(11 outputs) per step, at h = 1 ms
//!   and 10 ms, replaying the torques of the paper's closed loop; floor: one classic RK4 step of
//!   eq. (28) in Euler form ([`spherical_hsmc::plant::eq28`]), and the FMU's own arithmetic
//!   (`State::substeps` + `State::advance`, no FMI layer) as a second reference.
//! - controller, per law of the XML's `law` min..max: fmi2SetReal(7 inputs) + fmi2GetReal(tau1,
//!   tau2) + fmi2DoStep; floor: one evaluation of eqs. (50)/(57) ([`spherical_hsmc::hsmc::law`]);
//!   law 2 is read beside one evaluation of its own law (`law2::step`, memory carried, and its
//!   disturbance identifier's observation, fits amortized).
//! - the closed loop of both FMUs, 10 s at 1 ms, instantiate to free.
//!
//! The libraries are target/x86_64-unknown-linux-gnu/release/lib{spherical_robot,hsmc_controller}.so
//! (target/release on other hosts), exactly what `cargo xtask dist` packs as binaries/linux64/<Model>.so (`cargo xtask bench` runs dist first);
//! `$FMU_LIB_DIR` overrides the directory. Under `cargo test --all-targets` (criterion's test
//! mode: each benchmark once) the debug libraries of the same build are used and the summary,
//! the accuracy check and the timing are skipped. `FMU_BENCH_PROFILE=<name>` runs only that
//! benchmark for 5 s and prints its ns per iteration (for `perf record`).

use criterion::Criterion;
use std::hint::black_box;
use libloading::Library;
use spherical_hsmc::fmi::Values;
use spherical_hsmc::hsmc::{law, Measurement, Params};
use spherical_hsmc::{identifier, law2};
use spherical_hsmc::models::{hsmc_controller, spherical_robot};
use spherical_hsmc::plant::{eq28, Gains, Inputs, SleeveModel, State};
use std::ffi::{c_char, c_int, c_void, CString};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

// ---- the C interface --------------------------------------------------------------------------

type Component = *mut c_void;
type Status = c_int;
const OK: Status = 0;

#[repr(C)]
struct Callbacks {
    logger: Option<unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, *const c_char)>,
    allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    env: *mut c_void,
}

unsafe extern "C" fn quiet_logger(_: *mut c_void, _: *const c_char, status: c_int, _: *const c_char, _: *const c_char, msg: *const c_char) {
    // Logging is off: only errors and discards arrive here, and the benchmark fails on those anyway.
    if status > 1 && !msg.is_null() {
        eprintln!("FMU: {}", std::ffi::CStr::from_ptr(msg).to_string_lossy());
    }
}
unsafe extern "C" fn calloc(n: usize, size: usize) -> *mut c_void {
    libc_calloc(n, size)
}
unsafe extern "C" fn free(p: *mut c_void) {
    libc_free(p)
}
extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

static CALLBACKS: Callbacks = Callbacks {
    logger: Some(quiet_logger),
    allocate: Some(calloc),
    free: Some(free),
    step_finished: None,
    env: std::ptr::null_mut(),
};
// SAFETY: read-only, and the environment pointer is NULL.
unsafe impl Sync for Callbacks {}

struct Api {
    _lib: Library,
    instantiate: unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Component,
    free_instance: unsafe extern "C" fn(Component),
    setup: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status,
    enter_init: unsafe extern "C" fn(Component) -> Status,
    exit_init: unsafe extern "C" fn(Component) -> Status,
    reset: unsafe extern "C" fn(Component) -> Status,
    set_real: unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status,
    get_real: unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status,
    set_integer: unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status,
    do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> Status,
    guid: CString,
}

impl Api {
    fn load(path: &Path, guid: &str) -> Api {
        // SAFETY: our own FMU libraries; the symbols have the FMI 2.0 signatures declared above.
        unsafe {
            let lib = Library::new(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            macro_rules! sym {
                ($name:literal) => {
                    *lib.get(concat!($name, "\0").as_bytes()).unwrap_or_else(|e| panic!("{}: {}: {e}", path.display(), $name))
                };
            }
            Api {
                instantiate: sym!("fmi2Instantiate"),
                free_instance: sym!("fmi2FreeInstance"),
                setup: sym!("fmi2SetupExperiment"),
                enter_init: sym!("fmi2EnterInitializationMode"),
                exit_init: sym!("fmi2ExitInitializationMode"),
                reset: sym!("fmi2Reset"),
                set_real: sym!("fmi2SetReal"),
                get_real: sym!("fmi2GetReal"),
                set_integer: sym!("fmi2SetInteger"),
                do_step: sym!("fmi2DoStep"),
                guid: CString::new(guid).unwrap(),
                _lib: lib,
            }
        }
    }
}

fn ok(s: Status, what: &str) {
    assert_eq!(s, OK, "{what} returned status {s}");
}

/// One instance, logging off.
struct Inst<'a> {
    api: &'a Api,
    c: Component,
    time: f64,
}

impl<'a> Inst<'a> {
    fn new(api: &'a Api, name: &str, integers: &[(u32, c_int)]) -> Self {
        let name = CString::new(name).unwrap();
        // SAFETY: FMI 2.0 calls with valid arguments.
        let c = unsafe { (api.instantiate)(name.as_ptr(), 1, api.guid.as_ptr(), c"".as_ptr(), &CALLBACKS, 0, 0) };
        assert!(!c.is_null(), "fmi2Instantiate failed");
        let mut i = Inst { api, c, time: 0.0 };
        i.init(integers);
        i
    }
    fn init(&mut self, integers: &[(u32, c_int)]) {
        // SAFETY: as above.
        unsafe {
            ok((self.api.setup)(self.c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
            for &(vr, x) in integers {
                ok((self.api.set_integer)(self.c, &vr, 1, &x), "fmi2SetInteger");
            }
            ok((self.api.enter_init)(self.c), "fmi2EnterInitializationMode");
            ok((self.api.exit_init)(self.c), "fmi2ExitInitializationMode");
        }
        self.time = 0.0;
    }
    fn restart(&mut self, integers: &[(u32, c_int)]) {
        // SAFETY: as above.
        unsafe { ok((self.api.reset)(self.c), "fmi2Reset") };
        self.init(integers);
    }
    #[inline(always)]
    fn set(&self, vr: &[u32], x: &[f64]) -> Status {
        // SAFETY: vr and x hold vr.len() elements.
        unsafe { (self.api.set_real)(self.c, vr.as_ptr(), vr.len(), x.as_ptr()) }
    }
    #[inline(always)]
    fn get(&self, vr: &[u32], x: &mut [f64]) -> Status {
        debug_assert_eq!(vr.len(), x.len());
        // SAFETY: as above.
        unsafe { (self.api.get_real)(self.c, vr.as_ptr(), vr.len(), x.as_mut_ptr()) }
    }
    #[inline(always)]
    fn step(&mut self, h: f64) -> Status {
        // SAFETY: a live component.
        let s = unsafe { (self.api.do_step)(self.c, self.time, h, 1) };
        self.time += h;
        s
    }
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        // SAFETY: a live component, freed once.
        unsafe { (self.api.free_instance)(self.c) }
    }
}

// ---- the variables (value references from the generated tables) --------------------------------

mod pv {
    pub use spherical_hsmc::models::spherical_robot::md::vr::*;
}
mod cv {
    pub use spherical_hsmc::models::hsmc_controller::md::vr::*;
}
const P_IN: [u32; 2] = [pv::tau1.0, pv::tau2.0];
/// The plant's 11 outputs.
const P_OUT: [u32; 11] = [
    pv::phi.0, pv::theta.0, pv::psi.0, pv::p.0, pv::q.0, pv::r.0, pv::omega_sleeve.0, pv::alpha.0,
    pv::phi_dot.0, pv::theta_dot.0, pv::psi_dot.0,
];
/// Plant outputs wired to the controller (the first 7 of P_OUT except omega_sleeve: see WIRE).
const P_WIRED: [u32; 7] = [pv::phi.0, pv::theta.0, pv::psi.0, pv::p.0, pv::q.0, pv::r.0, pv::alpha.0];
const C_IN: [u32; 7] = [cv::phi.0, cv::theta.0, cv::psi.0, cv::p.0, cv::q.0, cv::r.0, cv::alpha.0];
const C_OUT: [u32; 2] = [cv::tau1.0, cv::tau2.0];

/// The `law` range of modelDescription/HsmcController.xml (min..=max).
fn laws() -> std::ops::RangeInclusive<c_int> {
    let xml = hsmc_controller::md::XML;
    let at = xml.find("name=\"law\"").expect("law in the XML");
    let rest = &xml[at..];
    let attr = |a: &str| -> c_int {
        let i = rest.find(&format!("{a}=\"")).expect("law min/max") + a.len() + 2;
        rest[i..rest[i..].find('"').unwrap() + i].parse().unwrap()
    };
    attr("min")..=attr("max")
}

// ---- the scenario -------------------------------------------------------------------------------

const T_END: f64 = 10.0;

/// The paper's closed loop through the FMUs (law 0, h = 1 ms, 10 s): the torques and the
/// controller inputs at every communication point, replayed by the single-FMU benchmarks.
struct Record {
    tau: Vec<[f64; 2]>,
    meas: Vec<[f64; 7]>,
}

/// One closed-loop run (Gauss-Seidel as python/cosim.py): instantiate, initialize, 10 s, free.
fn closed_loop(plant: &Api, ctrl: &Api, h: f64, mut rec: Option<&mut Record>) -> Status {
    let mut p = Inst::new(plant, "plant", &[]);
    let mut c = Inst::new(ctrl, "controller", &[]);
    let n = (T_END / h).round() as usize;
    let (mut y, mut u) = ([0.0; 7], [0.0; 2]);
    for _ in 0..n {
        let mut s = p.get(&P_WIRED, &mut y);
        s |= c.set(&C_IN, &y);
        s |= c.get(&C_OUT, &mut u);
        s |= p.set(&P_IN, &u);
        if let Some(r) = rec.as_deref_mut() {
            r.tau.push(u);
            r.meas.push(y);
        }
        s |= p.step(h);
        s |= c.step(h);
        if s != OK {
            return s;
        }
    }
    black_box((y, u));
    OK
}

/// A benchmark as criterion's `iter_custom` takes it: run `iters` iterations, return their time.
type Routine<'a> = Box<dyn FnMut(u64) -> Duration + 'a>;

/// fmi2SetReal(tau) + fmi2DoStep(h) + fmi2GetReal(11 outputs), replaying `tau`; the instance is
/// reset (untimed) when the replay ends.
fn plant_routine<'a>(api: &'a Api, tau: &'a [[f64; 2]], h: f64) -> Routine<'a> {
    let mut inst = Inst::new(api, "plant", &[]);
    let mut idx = 0;
    let mut out = [0.0; 11];
    Box::new(move |iters| {
        let mut total = Duration::ZERO;
        let mut left = iters;
        while left > 0 {
            let k = left.min((tau.len() - idx) as u64) as usize;
            let t0 = Instant::now();
            for u in &tau[idx..idx + k] {
                let s = inst.set(&P_IN, u) | inst.step(h) | inst.get(&P_OUT, &mut out);
                debug_assert_eq!(s, OK);
                if s != OK {
                    panic!("plant step at t = {} failed ({s})", inst.time);
                }
                black_box(&out);
            }
            total += t0.elapsed();
            left -= k as u64;
            idx += k;
            if idx == tau.len() {
                inst.restart(&[]);
                idx = 0;
            }
        }
        total
    })
}

/// fmi2SetReal(7 inputs) + fmi2GetReal(tau1, tau2) + fmi2DoStep, replaying the measurements.
fn controller_routine<'a>(api: &'a Api, meas: &'a [[f64; 7]], law: c_int) -> Routine<'a> {
    let mut inst = Inst::new(api, "controller", &[(cv::law.0, law)]);
    let mut i = 0;
    let mut out = [0.0; 2];
    Box::new(move |iters| {
        let t0 = Instant::now();
        for _ in 0..iters {
            let s = inst.set(&C_IN, &meas[i]) | inst.get(&C_OUT, &mut out) | inst.step(1e-3);
            if s != OK {
                panic!("controller step failed ({s})");
            }
            black_box(&out);
            i = if i + 1 == meas.len() { 0 } else { i + 1 };
        }
        t0.elapsed()
    })
}

// ---- the floors: the same arithmetic written plainly ---------------------------------------------

/// One classic RK4 step of eq. (28) in Euler form, inputs held.
#[inline(never)]
fn rk4_eq28(z: &[f64; 8], u: &Inputs, k: &Gains, h: f64) -> [f64; 8] {
    let add = |a: &[f64; 8], d: &[f64; 8], s: f64| std::array::from_fn::<f64, 8, _>(|i| a[i] + d[i] * s);
    let k1 = eq28(z, u, k);
    let k2 = eq28(&add(z, &k1, h / 2.0), u, k);
    let k3 = eq28(&add(z, &k2, h / 2.0), u, k);
    let k4 = eq28(&add(z, &k3, h), u, k);
    std::array::from_fn(|i| z[i] + (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) * h / 6.0)
}

fn plant_model() -> (Gains, State) {
    let v = Values::from_start(&spherical_robot::md::DESCRIPTION);
    let sleeve = if v[pv::sleeve_model] == 1 { SleeveModel::TorqueBalance } else { SleeveModel::Published };
    let g = Gains::from_inertias(v[pv::I1x], v[pv::I1y], v[pv::I2x], v[pv::I2y], v[pv::I3x], sleeve);
    let s = State::new([v[pv::phi0], v[pv::theta0], v[pv::psi0]], [v[pv::p0], v[pv::q0], v[pv::r0]], v[pv::omega_sleeve0], v[pv::alpha0]);
    (g, s)
}

fn law_params(l: c_int) -> Params {
    let mut v = Values::from_start(&hsmc_controller::md::DESCRIPTION);
    v[cv::law] = l;
    hsmc_controller::params(&v)
}

fn reference() -> [f64; 3] {
    let v = Values::from_start(&hsmc_controller::md::DESCRIPTION);
    [v[cv::phi_ref], v[cv::theta_ref], v[cv::psi_ref]]
}

fn inputs(u: &[f64; 2]) -> Inputs {
    Inputs { tau1: u[0], tau2: u[1], d: [0.0; 3] }
}

/// The FMU's own arithmetic without the FMI layer: State::substeps + State::advance, replayed.
fn advance_routine<'a>(tau: &'a [[f64; 2]], h: f64) -> Routine<'a> {
    let (g, s0) = plant_model();
    let mut s = s0;
    let mut i = 0;
    Box::new(move |iters| {
        let t0 = Instant::now();
        for _ in 0..iters {
            let u = inputs(&tau[i]);
            let n = s.substeps(&u, &g, h);
            s = s.advance(&u, &g, h, n);
            black_box(&s);
            i += 1;
            if i == tau.len() {
                (s, i) = (s0, 0);
            }
        }
        t0.elapsed()
    })
}

fn rk4_routine<'a>(tau: &'a [[f64; 2]], h: f64) -> Routine<'a> {
    let (g, s0) = plant_model();
    let z = s0.z();
    let mut i = 0;
    Box::new(move |iters| {
        let t0 = Instant::now();
        for _ in 0..iters {
            black_box(rk4_eq28(black_box(&z), &inputs(&tau[i]), &g, h));
            i = if i + 1 == tau.len() { 0 } else { i + 1 };
        }
        t0.elapsed()
    })
}

/// A recorded row (phi, theta, psi, p, q, r, alpha) as the laws' input.
fn measurement(row: &[f64; 7]) -> Measurement {
    let [phi, theta, psi, p, q, r, alpha] = *row;
    Measurement { phi, theta, psi, p, q, r, alpha }
}

fn law_routine<'a>(meas: &'a [[f64; 7]], l: c_int) -> Routine<'a> {
    let (k, r) = (law_params(l), reference());
    let mut i = 0;
    Box::new(move |iters| {
        let t0 = Instant::now();
        for _ in 0..iters {
            black_box(law(black_box(&measurement(&meas[i])), &r, &k));
            i = if i + 1 == meas.len() { 0 } else { i + 1 };
        }
        t0.elapsed()
    })
}

/// One evaluation of law 2 (`law2::step`, src/law2.rs) with its memory carried from sample to
/// sample, and its disturbance identifier shown the sample (src/identifier.rs, a fit every 0.2 s
/// amortized), as the FMU does: law 2's own arithmetic, beside which its FMU figure is read.
fn law2_routine<'a>(meas: &'a [[f64; 7]]) -> Routine<'a> {
    let k = hsmc_controller::law2_params(&Values::from_start(&hsmc_controller::md::DESCRIPTION));
    let r = reference();
    let cfg = identifier::Config::default();
    let mut memory = law2::Internal::new(meas[0][6]);
    let mut id = identifier::Identifier::new(&cfg);
    let (mut i, mut t) = (0, 0.0);
    Box::new(move |iters| {
        let t0 = Instant::now();
        for _ in 0..iters {
            let m = measurement(&meas[i]);
            let seen = id.prediction(t);
            let (out, next) = law2::step(&k, &memory, black_box(&m), &r, 1e-3, seen.as_ref());
            black_box(out);
            memory = next;
            id.observe(&cfg, [k.k1, k.k2], t, &m, [out.tau1, out.tau2]);
            i = if i + 1 == meas.len() { 0 } else { i + 1 };
            t += 1e-3;
        }
        t0.elapsed()
    })
}

// ---- the report ----------------------------------------------------------------------------------

/// ns per iteration: the median of 9 batches of about 0.1 s each.
fn ns_per_iter(f: &mut Routine) -> f64 {
    let mut n = 1u64;
    while f(n) < Duration::from_millis(20) {
        n *= 2;
    }
    let n = n * 5;
    let mut v: Vec<f64> = (0..9).map(|_| f(n).as_nanos() as f64 / n as f64).collect();
    v.sort_by(f64::total_cmp);
    v[4]
}

/// Substeps per doStep along the replay (the rule State::substeps that the FMU applies) and the
/// largest deviation of the FMU's outputs from a tight solution (64 x the substeps) of the same
/// held torques; last, the same deviation of one RK4 step per doStep (no substeps).
fn substeps_and_accuracy(api: &Api, tau: &[[f64; 2]], h: f64) -> (f64, u64, f64, f64) {
    let (g, mut tight) = plant_model();
    let mut single = tight;
    let mut err1 = 0.0f64;
    let mut fmu = Inst::new(api, "plant", &[]);
    let mut out = [0.0; 11];
    let (mut total, mut max, mut err) = (0u64, 0u64, 0.0f64);
    for u in tau {
        let ui = inputs(u);
        let n = tight.substeps(&ui, &g, h);
        total += n;
        max = max.max(n);
        tight = tight.advance(&ui, &g, h, 64 * n);
        // For comparison: one RK4 step per doStep whatever the rates (no substeps).
        single = single.advance(&ui, &g, h, 1);
        let (a, b) = (single.z(), tight.z());
        err1 = (0..8).fold(err1, |e, j| e.max((a[j] - b[j]).abs()));
        ok(fmu.set(&P_IN, u) | fmu.step(h) | fmu.get(&P_OUT, &mut out), "plant step");
        let z = tight.z();
        for j in 0..8 {
            err = err.max((out[j] - z[j]).abs());
        }
    }
    (total as f64 / tau.len() as f64, max, err, err1)
}

fn lib_dir(bench_mode: bool) -> PathBuf {
    if let Some(d) = std::env::var_os("FMU_LIB_DIR") {
        return PathBuf::from(d);
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target"));
    // On x86_64 Linux `cargo xtask dist` links the release libraries with zig, for glibc 2.17,
    // under target/x86_64-unknown-linux-gnu/release; elsewhere it builds target/release.
    let order: &[&str] = if bench_mode { &["release", "x86_64-unknown-linux-gnu/release"] } else { &["debug", "release", "x86_64-unknown-linux-gnu/release"] };
    // Of the profiles that have both libraries, the most recently built pair: a debug build left
    // from before a change must not shadow the release build `cargo xtask dist` just made.
    let built = |p: &str| {
        let stamp = |lib: &str| std::fs::metadata(target.join(p).join(lib)).and_then(|m| m.modified()).ok();
        Some(stamp("libspherical_robot.so")?.min(stamp("libhsmc_controller.so")?))
    };
    if let Some(p) = order.iter().filter_map(|p| built(p).map(|t| (t, p))).max().map(|(_, p)| p) {
        return target.join(p);
    }
    panic!("no built FMU libraries under {} ({order:?}): run `cargo xtask dist` first", target.display());
}

fn main() {
    let bench_mode = std::env::args().any(|a| a == "--bench") && !std::env::args().any(|a| a == "--test");
    let dir = lib_dir(bench_mode);
    eprintln!("fmu bench: libraries from {}", dir.display());
    let plant = Api::load(&dir.join("libspherical_robot.so"), spherical_robot::md::DESCRIPTION.guid);
    let ctrl = Api::load(&dir.join("libhsmc_controller.so"), hsmc_controller::md::DESCRIPTION.guid);

    let mut rec = Record { tau: Vec::new(), meas: Vec::new() };
    ok(closed_loop(&plant, &ctrl, 1e-3, Some(&mut rec)), "the recorded closed loop (law 0, 1 ms)");
    // At 10 ms the plant replays the same torques averaged over each 10 ms (the sliding-mode
    // torques chatter from step to step; their mean over a window drives the plant along nearly
    // the same trajectory). The closed loop itself does not complete 10 s at 10 ms: eq. (50) as
    // printed diverges at that sampling, and holding single 1 ms samples for 10 ms spins the
    // plant up to thousands of substeps per step.
    let tau10: Vec<[f64; 2]> = rec
        .tau
        .chunks(10)
        .map(|w| [w.iter().map(|u| u[0]).sum::<f64>() / w.len() as f64, w.iter().map(|u| u[1]).sum::<f64>() / w.len() as f64])
        .collect();

    let secs = |s: f64| Duration::from_secs_f64(s);
    let mut c = Criterion::default()
        .warm_up_time(secs(0.3))
        .measurement_time(secs(1.2))
        .sample_size(20)
        .without_plots()
        .configure_from_args();

    // name, routine, floor name
    let mut rows: Vec<(String, Routine, &str)> = vec![
        ("plant_doStep_1ms".into(), plant_routine(&plant, &rec.tau, 1e-3), "rk4_eq28_1ms"),
        ("plant_doStep_10ms".into(), plant_routine(&plant, &tau10, 1e-2), "rk4_eq28_10ms"),
        ("floor/rk4_eq28_1ms".into(), rk4_routine(&rec.tau, 1e-3), ""),
        ("floor/rk4_eq28_10ms".into(), rk4_routine(&tau10, 1e-2), ""),
        ("ref/state_advance_1ms".into(), advance_routine(&rec.tau, 1e-3), "rk4_eq28_1ms"),
        ("ref/state_advance_10ms".into(), advance_routine(&tau10, 1e-2), "rk4_eq28_10ms"),
    ];
    for l in laws() {
        // Law 2 (issue 5) is not eqs. (50)/(57): its figure is read beside its own arithmetic.
        let floor = if l == 2 { "law2_step" } else { "law_eq50_57" };
        rows.push((format!("controller_law{l}"), controller_routine(&ctrl, &rec.meas, l), floor));
    }
    rows.push(("floor/law_eq50_57".into(), law_routine(&rec.meas, 0), ""));
    rows.push(("ref/law2_step".into(), law2_routine(&rec.meas), ""));
    let mut loop_routine: Routine = Box::new(|iters| {
        let t0 = Instant::now();
        for _ in 0..iters {
            ok(closed_loop(&plant, &ctrl, 1e-3, None), "closed loop");
        }
        t0.elapsed()
    });

    // FMU_BENCH_PROFILE=<name>: run only that routine for a few seconds (for `perf record`).
    if let Ok(only) = std::env::var("FMU_BENCH_PROFILE") {
        let (_, f, _) = rows.iter_mut().find(|r| r.0 == only).unwrap_or_else(|| panic!("no benchmark named {only}"));
        let t0 = Instant::now();
        let mut iters = 0u64;
        while t0.elapsed() < Duration::from_secs(5) {
            f(100_000);
            iters += 100_000;
        }
        println!("{only}: {:.1} ns per iteration ({iters} iterations)", t0.elapsed().as_nanos() as f64 / iters as f64);
        return;
    }
    for (name, f, _) in rows.iter_mut() {
        c.bench_function(name, |b| b.iter_custom(&mut *f));
    }
    c.bench_function("closed_loop_10s_1ms", |b| b.iter_custom(&mut loop_routine));
    c.final_summary();
    if !bench_mode {
        return;
    }

    // Our own summary: medians of short batches, re-measured here so the ratios come from one run.
    let mut ns: Vec<(String, f64, &str)> = Vec::new();
    for (name, f, floor) in rows.iter_mut() {
        ns.push((name.clone(), ns_per_iter(f), floor));
    }
    let find = |n: &str| ns.iter().find(|r| r.0.ends_with(n)).map(|r| r.1).unwrap();
    let (s1, s1max, e1, e1single) = substeps_and_accuracy(&plant, &rec.tau, 1e-3);
    let (s10, s10max, e10, e10single) = substeps_and_accuracy(&plant, &tau10, 1e-2);
    let mut lp = Vec::new();
    for _ in 0..5 {
        lp.push(loop_routine(1).as_secs_f64() * 1e3);
    }
    lp.sort_by(f64::total_cmp);

    println!("\n==== summary (median ns per call; ratio = / floor) ====");
    for (name, v, floor) in &ns {
        if floor.is_empty() {
            println!("{name:<28} {v:>10.1} ns");
        } else {
            println!("{name:<28} {v:>10.1} ns   x{:.2} of {floor}", v / find(floor));
        }
    }
    println!(
        "substeps per doStep: 1 ms mean {s1:.2} (max {s1max}); 10 ms mean {s10:.2} (max {s10max})"
    );
    println!(
        "plant_doStep per substep:    1 ms {:.1} ns (x{:.2} of rk4_eq28_1ms); 10 ms {:.1} ns (x{:.2} of rk4_eq28_10ms)",
        find("plant_doStep_1ms") / s1,
        find("plant_doStep_1ms") / s1 / find("rk4_eq28_1ms"),
        find("plant_doStep_10ms") / s10,
        find("plant_doStep_10ms") / s10 / find("rk4_eq28_10ms")
    );
    println!("accuracy vs 64x substeps:    1 ms max |dz| {e1:.2e}; 10 ms max |dz| {e10:.2e}");
    println!("  (one RK4 step per doStep:  1 ms max |dz| {e1single:.2e}; 10 ms max |dz| {e10single:.2e})");
    println!("closed_loop_10s_1ms          {:.2} ms (median of 5; min {:.2} ms)", lp[2], lp[0]);
}
