//! Zero heap allocations on the hot path (issue 6): after initialization, fmi2SetReal,
//! fmi2GetReal and fmi2DoStep of both models allocate nothing, at h = 1 ms and 10 ms, logging off.
//!
//! The models are driven in-process through the generic FMI layer (spherical_hsmc::fmi::fmi2::abi,
//! the functions export_fmi2! wraps), under a counting global allocator. The counter is per
//! thread, so the test harness's other threads (other tests, output capture) cannot disturb it.

use spherical_hsmc::fmi::fmi2::abi;
use spherical_hsmc::fmi::fmi2::types::{fmi2CallbackFunctions, fmi2CallbackLogger, fmi2Component, fmi2Status};
use spherical_hsmc::fmi::Model;
use spherical_hsmc::models::{hsmc_controller, HsmcController, SphericalRobot};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{c_char, c_int, c_void, CString};

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn bump() {
    // try_with: the thread-local may be gone while a thread shuts down.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        bump();
        System.alloc(l)
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        bump();
        System.alloc_zeroed(l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        bump();
        System.realloc(p, l, n)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCS.with(|c| c.get())
}

// The master's callbacks: a logger that does not allocate (it only counts what reaches it).
thread_local! {
    static LOGGED: Cell<u64> = const { Cell::new(0) };
}
unsafe extern "C" fn logger(_: *mut c_void, _: *const c_char, _: c_int, _: *const c_char, _: *const c_char) {
    LOGGED.with(|c| c.set(c.get() + 1));
}
unsafe extern "C" fn calloc(n: usize, s: usize) -> *mut c_void {
    libc::calloc(n, s)
}
unsafe extern "C" fn free(p: *mut c_void) {
    libc::free(p)
}

fn callbacks() -> Box<fmi2CallbackFunctions> {
    // The layer's declared logger type is variadic; ours ignores the variadic part, which the
    // layer passes per the "%s" convention (a non-variadic callee reading fewer arguments is fine
    // on x86_64 System V).
    type Fixed = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);
    Box::new(fmi2CallbackFunctions {
        // SAFETY: see above; the callee never reads the variadic argument.
        logger: unsafe { std::mem::transmute::<Option<Fixed>, fmi2CallbackLogger>(Some(logger)) },
        allocateMemory: Some(calloc),
        freeMemory: Some(free),
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    })
}

fn instantiate<M: Model>(name: &str, cb: &fmi2CallbackFunctions) -> fmi2Component {
    let name = CString::new(name).unwrap();
    let guid = CString::new(M::DESCRIPTION.guid).unwrap();
    // SAFETY: valid, NUL-terminated strings and callbacks that outlive the instance.
    let c = unsafe { abi::instantiate::<M>(name.as_ptr(), 1, guid.as_ptr(), c"".as_ptr(), cb, 0, 0, None) };
    assert!(!c.is_null());
    unsafe {
        assert_eq!(abi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0), fmi2Status::fmi2OK);
    }
    c
}

fn init<M: Model>(c: fmi2Component) {
    unsafe {
        assert_eq!(abi::enter_initialization_mode::<M>(c), fmi2Status::fmi2OK);
        assert_eq!(abi::exit_initialization_mode::<M>(c), fmi2Status::fmi2OK);
    }
}

mod pv {
    pub use spherical_hsmc::models::spherical_robot::md::vr::*;
}
mod cv {
    pub use spherical_hsmc::models::hsmc_controller::md::vr::*;
}

/// The closed loop of both models (law `law`), `steps` steps of `h`, counting the allocations of
/// every successful step after initialization. Returns (allocations, messages logged, steps done).
fn run_loop(law: i32, h: f64, steps: usize) -> (u64, u64, usize) {
    let cb = callbacks();
    let p = instantiate::<SphericalRobot>("plant", &cb);
    let c = instantiate::<HsmcController>("controller", &cb);
    let p_out = [pv::phi.0, pv::theta.0, pv::psi.0, pv::p.0, pv::q.0, pv::r.0, pv::omega_sleeve.0, pv::alpha.0,
        pv::phi_dot.0, pv::theta_dot.0, pv::psi_dot.0];
    let p_wired = [pv::phi.0, pv::theta.0, pv::psi.0, pv::p.0, pv::q.0, pv::r.0, pv::alpha.0];
    let c_in = [cv::phi.0, cv::theta.0, cv::psi.0, cv::p.0, cv::q.0, cv::r.0, cv::alpha.0];
    let c_out = [cv::tau1.0, cv::tau2.0, cv::s1.0, cv::s2.0, cv::s3.0, cv::S.0];
    let p_in = [pv::tau1.0, pv::tau2.0];
    let ok = fmi2Status::fmi2OK;
    unsafe {
        assert_eq!(abi::set_integer::<HsmcController>(c, &cv::law.0, 1, &law), ok);
        init::<SphericalRobot>(p);
        init::<HsmcController>(c);
    }
    let (mut y, mut u, mut all) = ([0.0; 7], [0.0; 6], [0.0; 11]);
    let logged0 = LOGGED.with(|l| l.get());
    let mut n = 0;
    let mut done = 0;
    let mut t = 0.0;
    for _ in 0..steps {
        let before = allocations();
        // SAFETY: live components, arrays of the given lengths.
        let s = unsafe {
            [
                abi::get_real::<SphericalRobot>(p, p_wired.as_ptr(), 7, y.as_mut_ptr()),
                abi::set_real::<HsmcController>(c, c_in.as_ptr(), 7, y.as_ptr()),
                abi::get_real::<HsmcController>(c, c_out.as_ptr(), 6, u.as_mut_ptr()),
                abi::set_real::<SphericalRobot>(p, p_in.as_ptr(), 2, u.as_ptr()),
                abi::do_step::<SphericalRobot>(p, t, h, 0),
                abi::do_step::<HsmcController>(c, t, h, 0),
                abi::get_real::<SphericalRobot>(p, p_out.as_ptr(), 11, all.as_mut_ptr()),
            ]
        };
        if s.iter().any(|&s| s != ok) {
            // The law diverged and the plant refused the step (fmi2Discard): the failure path
            // formats its message into a String (Failure::Discard), which is not the hot path.
            // Only the steps that succeeded are counted.
            break;
        }
        n += allocations() - before;
        t += h;
        done += 1;
    }
    let logged = LOGGED.with(|l| l.get()) - logged0;
    unsafe {
        abi::free_instance::<SphericalRobot>(p);
        abi::free_instance::<HsmcController>(c);
    }
    (n, logged, done)
}

#[test]
fn the_counter_counts() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 16]);
    drop(v);
    assert_eq!(allocations() - before, 1);
}

#[test]
fn closed_loop_allocates_nothing_after_initialization() {
    let (lo, hi) = (hsmc_controller::md::DESCRIPTION.variable(cv::law.0).unwrap().min, hsmc_controller::md::DESCRIPTION
        .variable(cv::law.0)
        .unwrap()
        .max);
    for law in lo as i32..=hi as i32 {
        // Laws 0 and 1 diverge at 10 ms sampling (the plant discards a step after about 10), and the
        // steps before that take up to ~1e6 substeps: 8 steps keep the debug test fast. Law 2 runs
        // 3 s at 1 ms, past its identifier's first fits (L21), and 3 s at 10 ms.
        let (n1, n10) = if law == 2 { (3000, 300) } else { (1000, 8) };
        for (h, steps) in [(1e-3, n1), (1e-2, n10)] {
            let (n, logged, done) = run_loop(law, h, steps);
            eprintln!("law {law}, h = {h}: {done} steps, {n} allocations, {logged} messages");
            assert_eq!(done, steps, "law {law}, h = {h}: only {done} steps");
            assert_eq!(n, 0, "law {law}, h = {h}: {n} heap allocations in {done} steps after initialization");
        }
    }
}

/// The plant alone at a steady torque: no substep count, no step size makes it allocate.
#[test]
fn plant_steps_allocate_nothing() {
    let cb = callbacks();
    for h in [1e-3, 1e-2] {
        let p = instantiate::<SphericalRobot>("plant", &cb);
        init::<SphericalRobot>(p);
        let mut out = [0.0; 16];
        let vrs: Vec<u32> = (pv::phi.0..=pv::psi_dot.0).collect();
        let before_loop = allocations();
        let mut t = 0.0;
        for i in 0..2000 {
            let u = [0.2 * (i as f64 * 0.01).cos(), 0.1];
            unsafe {
                assert_eq!(abi::set_real::<SphericalRobot>(p, [pv::tau1.0, pv::tau2.0].as_ptr(), 2, u.as_ptr()), fmi2Status::fmi2OK);
                assert_eq!(abi::do_step::<SphericalRobot>(p, t, h, 0), fmi2Status::fmi2OK);
                assert_eq!(abi::get_real::<SphericalRobot>(p, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()), fmi2Status::fmi2OK);
            }
            t += h;
        }
        assert_eq!(allocations() - before_loop, 0, "h = {h}");
        unsafe { abi::free_instance::<SphericalRobot>(p) };
    }
}
