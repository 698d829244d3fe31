//! Random call sequences with random arguments (issue 37), coverage-guided: the input picks a
//! model, the FMI version (2.0 or 3.0) and the interface, then a sequence of calls, each with its
//! arguments drawn from the input (value references in and out of range, arrays of any length or
//! NULL, numbers from a table of hostile values or raw bits, FMU states of this instance, freed
//! or forged, serialized buffers cut short). Whatever the master does, the FMU must answer with a
//! status: a panic (the layer's catch logs "a panic was caught") aborts the run, and
//! AddressSanitizer reports any bad access or leak.
#![no_main]

use libfuzzer_sys::fuzz_target;
use spherical_hsmc::fmi::core::me::MeHooks;
use spherical_hsmc::fmi::fmi2::abi as f2;
use spherical_hsmc::fmi::fmi2::types::fmi2CallbackFunctions;
use spherical_hsmc::fmi::fmi3::abi as f3;
use spherical_hsmc::fmi::{CoSimulation, Model};
use spherical_hsmc::models::{ArcGuidance, HsmcController, PlanarMotion, SphericalRobot};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};

/// The layer's own message when its catch at the C ABI fired, matched from the start (other
/// messages may quote anything the input made).
fn is_caught_panic(message: &str) -> bool {
    let Some(rest) = message.strip_prefix("[fuzz] fmi").or_else(|| message.strip_prefix("fmi")) else { return false };
    let name_end = rest.find(|c: char| !c.is_ascii_alphanumeric()).unwrap_or(rest.len());
    rest[name_end..].starts_with(": internal error (a panic was caught)")
}

unsafe fn check(message: *const c_char) {
    if !message.is_null() {
        let text = CStr::from_ptr(message).to_string_lossy();
        if is_caught_panic(&text) {
            eprintln!("the FMU panicked: {text}");
            std::process::abort();
        }
    }
}

unsafe extern "C" fn log3(_env: *mut c_void, _status: c_int, _category: *const c_char, message: *const c_char) {
    check(message)
}

/// FMI 2.0's logger is variadic; the layer always passes the format "%s" and one string, which on
/// x86_64 arrives as this sixth argument (the ABI suites' harness reads it the same way).
unsafe extern "C" fn log2(_env: *mut c_void, _name: *const c_char, _status: c_int, _category: *const c_char, _format: *const c_char, message: *const c_char) {
    check(message)
}

const HOSTILE: [f64; 16] = [0.0, -0.0, 1e-3, 1.0, -1.0, 0.1, 10.0, 1e6, -1e6, 1e300, -1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE, 1.5707963267948966];

struct R<'a>(&'a [u8]);

impl R<'_> {
    fn u8(&mut self) -> u8 {
        let Some((&b, rest)) = self.0.split_first() else { return 0 };
        self.0 = rest;
        b
    }
    fn f64(&mut self) -> f64 {
        let b = self.u8();
        if b & 0x80 == 0 || self.0.len() < 8 {
            return HOSTILE[b as usize % HOSTILE.len()];
        }
        let (x, rest) = self.0.split_at(8);
        self.0 = rest;
        f64::from_le_bytes(x.try_into().unwrap())
    }
    /// A length: mostly small, sometimes the model's count, sometimes absurd.
    fn n(&mut self, model: usize) -> usize {
        match self.u8() {
            b @ 0..=199 => b as usize % 5,
            200..=239 => model,
            240..=254 => model + 1,
            255 => usize::MAX / 16,
        }
    }
    fn vrs(&mut self, n: usize, nvars: u32) -> Vec<u32> {
        (0..n.min(8)).map(|_| match self.u8() { 255 => u32::MAX, b => b as u32 % (nvars + 2) }).collect()
    }
    fn done(&self) -> bool {
        self.0.is_empty()
    }
}

/// A pointer to `v`'s data, or NULL when the input says so (with the claimed length kept).
fn ptr<T>(r: &mut R, v: &mut [T]) -> *mut T {
    if r.u8() % 8 == 0 {
        null_mut()
    } else {
        v.as_mut_ptr()
    }
}

unsafe fn run2<M: Model + CoSimulation>(r: &mut R, hooks: Option<MeHooks<M>>, me: bool) {
    let name = CString::new("fuzz").unwrap();
    let guid = CString::new(M::DESCRIPTION.guid).unwrap();
    let cb = fmi2CallbackFunctions {
        logger: Some(std::mem::transmute::<*const (), spherical_hsmc::fmi::core::logger::Fmi2LogFn>(log2 as *const ())),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    let c = f2::instantiate::<M>(name.as_ptr(), if me { 0 } else { 1 }, guid.as_ptr(), null(), &cb, 0, (r.u8() & 1) as i32, hooks);
    if c.is_null() {
        return;
    }
    let nv = M::DESCRIPTION.variables.len() as u32;
    let nx = M::DESCRIPTION.states.len();
    let mut states: Vec<*mut c_void> = Vec::new();
    let mut buf: Vec<u8> = Vec::new();
    let cats = [c"logAll".as_ptr(), c"logStatusError".as_ptr(), c"logEvents".as_ptr(), c"nonsense".as_ptr(), null()];
    while !r.done() {
        let op = r.u8() % 30;
        let n = r.n(nx);
        let mut vals: Vec<f64> = (0..n.min(8)).map(|_| r.f64()).collect();
        let mut ints: Vec<i32> = vals.iter().map(|x| *x as i32).collect();
        let vrs = r.vrs(n, nv);
        let (pv, pi) = (ptr(r, &mut vals), ptr(r, &mut ints));
        let pvr = if r.u8() % 8 == 0 { null() } else { vrs.as_ptr() };
        let k = n.min(vrs.len()).min(vals.len());
        match op {
            0 => drop(f2::setup_experiment::<M>(c, r.u8() as i32 & 1, r.f64(), r.f64(), r.u8() as i32 & 1, r.f64())),
            1 => drop(f2::enter_initialization_mode::<M>(c)),
            2 => drop(f2::exit_initialization_mode::<M>(c)),
            3 => drop(f2::do_step::<M>(c, r.f64(), r.f64(), 1)),
            4 => drop(f2::get_real::<M>(c, pvr, k, pv)),
            5 => drop(f2::set_real::<M>(c, pvr, k, pv)),
            6 => drop(f2::get_integer::<M>(c, pvr, k, pi)),
            7 => drop(f2::set_integer::<M>(c, pvr, k, pi)),
            8 => drop(f2::get_boolean::<M>(c, pvr, k, pi)),
            9 => drop(f2::set_boolean::<M>(c, pvr, k, pi)),
            10 => drop(f2::terminate::<M>(c)),
            11 => drop(f2::reset::<M>(c)),
            12 => {
                let mut s = if r.u8() & 1 == 0 { null_mut() } else { states.last().copied().unwrap_or(null_mut()) };
                if f2::get_fmu_state::<M>(c, &mut s) as i32 == 0 && !states.contains(&s) {
                    states.push(s);
                }
            }
            13 => drop(f2::set_fmu_state::<M>(c, states.get(r.u8() as usize % (states.len() + 1)).copied().unwrap_or(8 as *mut c_void))),
            14 => {
                let i = r.u8() as usize % (states.len() + 1);
                let mut s = states.get(i).copied().unwrap_or(null_mut());
                if f2::free_fmu_state::<M>(c, &mut s) as i32 == 0 && i < states.len() {
                    states.remove(i);
                }
            }
            15 => {
                let s = states.last().copied().unwrap_or(null_mut());
                let mut size = 0usize;
                if f2::serialized_fmu_state_size::<M>(c, s, &mut size) as i32 == 0 {
                    buf = vec![0u8; size];
                    f2::serialize_fmu_state::<M>(c, s, buf.as_mut_ptr() as *mut _, size);
                }
            }
            16 => {
                let cut = buf.len().saturating_sub(r.u8() as usize % 3);
                if let Some(b) = buf.get_mut(r.u8() as usize) {
                    *b ^= r.u8();
                }
                let mut s = null_mut();
                if f2::deserialize_fmu_state::<M>(c, buf.as_ptr() as *const _, cut, &mut s) as i32 == 0 {
                    states.push(s);
                }
            }
            17 => {
                let rest = &cats[r.u8() as usize % cats.len()..];
                let on = r.u8() as i32 & 1;
                drop(f2::set_debug_logging::<M>(c, on, (r.u8() as usize % 3).min(rest.len()), rest.as_ptr()));
            }
            18 => drop(f2::set_time::<M>(c, r.f64())),
            19 => drop(f2::set_continuous_states::<M>(c, pv, n.min(vals.len()))),
            20 => drop(f2::get_derivatives::<M>(c, pv, n.min(vals.len()))),
            21 => drop(f2::get_event_indicators::<M>(c, pv, n.min(vals.len()))),
            22 => drop(f2::get_continuous_states::<M>(c, pv, n.min(vals.len()))),
            23 => drop(f2::get_nominals_of_continuous_states::<M>(c, pv, n.min(vals.len()))),
            24 => drop(f2::enter_event_mode::<M>(c)),
            25 => {
                let mut info: spherical_hsmc::fmi::fmi2::types::fmi2EventInfo = std::mem::zeroed();
                drop(f2::new_discrete_states::<M>(c, if r.u8() & 7 == 0 { null_mut() } else { &mut info }));
            }
            26 => drop(f2::enter_continuous_time_mode::<M>(c)),
            27 => {
                let (mut e, mut t) = (0, 0);
                drop(f2::completed_integrator_step::<M>(c, 1, &mut e, &mut t));
            }
            28 => {
                let mut x = 0.0;
                drop(f2::get_real_status::<M>(c, r.u8() as i32 % 5, if r.u8() & 7 == 0 { null_mut() } else { &mut x }));
            }
            _ => drop(f2::do_step::<M>(null_mut(), 0.0, 1e-3, 1)),
        }
    }
    f2::free_instance::<M>(c);
}

unsafe fn run3<M: Model + CoSimulation>(r: &mut R, hooks: Option<MeHooks<M>>, me: bool) {
    let name = CString::new("fuzz").unwrap();
    let token = CString::new(M::DESCRIPTION.guid).unwrap();
    let logging = r.u8() & 1;
    let c = if me {
        f3::instantiate_model_exchange::<M>(name.as_ptr(), token.as_ptr(), null(), 0, logging, null_mut(), Some(log3), hooks)
    } else {
        f3::instantiate_co_simulation::<M>(name.as_ptr(), token.as_ptr(), null(), 0, logging, r.u8() & 1, 0, null(), 0, null_mut(), Some(log3), None, hooks)
    };
    if c.is_null() {
        return;
    }
    let nv = M::DESCRIPTION.variables.len() as u32;
    let nx = M::DESCRIPTION.states.len();
    let mut states: Vec<*mut c_void> = Vec::new();
    while !r.done() {
        let op = r.u8() % 18;
        let n = r.n(nx);
        let mut vals: Vec<f64> = (0..n.min(8)).map(|_| r.f64()).collect();
        let mut ints: Vec<i32> = vals.iter().map(|x| *x as i32).collect();
        let vrs = r.vrs(n, nv);
        let (pv, pi) = (ptr(r, &mut vals), ptr(r, &mut ints));
        let k = n.min(vrs.len()).min(vals.len());
        let nvalues = if r.u8() % 8 == 0 { k + 1 } else { k };
        let (mut b1, mut b2, mut b3, mut t) = (0u8, 0u8, 0u8, 0.0);
        match op {
            0 => drop(f3::enter_initialization_mode::<M>(c, r.u8() & 1, r.f64(), r.f64(), r.u8() & 1, r.f64())),
            1 => drop(f3::exit_initialization_mode::<M>(c)),
            2 => drop(f3::do_step::<M>(c, r.f64(), r.f64(), 1, &mut b1, &mut b2, &mut b3, &mut t)),
            3 => drop(f3::get_float64::<M>(c, vrs.as_ptr(), k, pv, nvalues)),
            4 => drop(f3::set_float64::<M>(c, vrs.as_ptr(), k, pv, nvalues)),
            5 => drop(f3::get_int32::<M>(c, vrs.as_ptr(), k, pi, nvalues)),
            6 => drop(f3::set_int32::<M>(c, vrs.as_ptr(), k, pi, nvalues)),
            7 => drop(f3::terminate::<M>(c)),
            8 => drop(f3::reset::<M>(c)),
            9 => {
                let mut s = null_mut();
                if f3::get_fmu_state::<M>(c, &mut s) as i32 == 0 {
                    states.push(s);
                }
            }
            10 => drop(f3::set_fmu_state::<M>(c, states.last().copied().unwrap_or(null_mut()))),
            11 => {
                if let Some(mut s) = states.pop() {
                    f3::free_fmu_state::<M>(c, &mut s);
                }
            }
            12 => drop(f3::set_time::<M>(c, r.f64())),
            13 => drop(f3::set_continuous_states::<M>(c, pv, n.min(vals.len()))),
            14 => drop(f3::get_continuous_state_derivatives::<M>(c, pv, n.min(vals.len()))),
            15 => drop(f3::enter_event_mode::<M>(c)),
            16 => drop(f3::update_discrete_states::<M>(c, &mut b1, &mut b2, &mut b3, &mut 0u8, &mut 0u8, &mut t)),
            _ => drop(f3::enter_continuous_time_mode::<M>(c)),
        }
    }
    f3::free_instance::<M>(c);
}

fuzz_target!(|data: &[u8]| {
    let mut r = R(data);
    let sel = r.u8();
    let v3 = sel & 0x10 != 0;
    // SAFETY: every pointer handed to the FMU is NULL, a forged FMU state (which the layer must
    // refuse without reading it), or valid for the length claimed with it: the layer cannot know
    // the length of a C array, so claiming more than was allocated is no misuse it could refuse.
    unsafe {
        macro_rules! go {
            ($m:ty, $hooks:expr, $me:expr) => {
                if v3 { run3::<$m>(&mut r, $hooks, $me) } else { run2::<$m>(&mut r, $hooks, $me) }
            };
        }
        match sel % 5 {
            0 => go!(SphericalRobot, Some(MeHooks::of()), false),
            1 => go!(SphericalRobot, Some(MeHooks::of()), true),
            2 => go!(HsmcController, None, false),
            3 => go!(PlanarMotion, None, false),
            _ => go!(ArcGuidance, None, false),
        }
    }
});
