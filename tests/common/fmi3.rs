//! The FMI 3.0 archives (target/fmu/fmi3/<Model>.fmu) through their C ABI, for the suites that
//! call every function: the library of the platform the suite runs on (x86_64-windows under
//! wine, x86_64-linux otherwise), every exported symbol by name, and an instance with its own log.
//! The variables are those of the FMI 2.0 description: the FMI 3.0 XML is generated from it with
//! the same value references (xtask/src/fmi3.rs).
#![allow(dead_code)]

use super::{fmu_dir, Fmu};
use libloading::Library;
use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::{Mutex, OnceLock};

pub type Inst = *mut c_void;
const BINARY: (&str, &str) = if cfg!(windows) {
    ("x86_64-windows", "dll")
} else if cfg!(target_arch = "aarch64") {
    ("aarch64-linux", "so")
} else {
    ("x86_64-linux", "so")
};

/// Every fmi3 function the standard's headers declare (the library must export them all).
pub const FUNCTIONS: &[&str] = &[
    "fmi3GetVersion", "fmi3SetDebugLogging", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution", "fmi3FreeInstance", "fmi3EnterInitializationMode", "fmi3ExitInitializationMode",
    "fmi3EnterEventMode", "fmi3Terminate", "fmi3Reset", "fmi3GetFloat32", "fmi3GetFloat64", "fmi3GetInt8", "fmi3GetUInt8",
    "fmi3GetInt16", "fmi3GetUInt16", "fmi3GetInt32", "fmi3GetUInt32", "fmi3GetInt64", "fmi3GetUInt64", "fmi3GetBoolean",
    "fmi3GetString", "fmi3GetBinary", "fmi3GetClock", "fmi3SetFloat32", "fmi3SetFloat64", "fmi3SetInt8", "fmi3SetUInt8",
    "fmi3SetInt16", "fmi3SetUInt16", "fmi3SetInt32", "fmi3SetUInt32", "fmi3SetInt64", "fmi3SetUInt64", "fmi3SetBoolean",
    "fmi3SetString", "fmi3SetBinary", "fmi3SetClock", "fmi3GetNumberOfVariableDependencies", "fmi3GetVariableDependencies",
    "fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState", "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative", "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode", "fmi3GetIntervalDecimal", "fmi3GetIntervalFraction", "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction", "fmi3SetIntervalDecimal", "fmi3SetIntervalFraction", "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction", "fmi3EvaluateDiscreteStates", "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep", "fmi3SetTime", "fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators", "fmi3GetContinuousStates", "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates", "fmi3EnterStepMode", "fmi3GetOutputDerivatives",
    "fmi3DoStep", "fmi3ActivateModelPartition",
];

pub struct Fmu3 {
    /// The FMI 2.0 archive of the same model: its variables, states and categories.
    pub base: &'static Fmu,
    pub token: CString,
    pub has_me: bool,
    syms: HashMap<&'static str, usize>,
    _lib: Library,
}

fn load(base: &'static Fmu) -> Fmu3 {
    let model = base.model;
    let path = fmu_dir().join("fmi3").join(format!("{model}.fmu"));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap();
    let xml = String::from_utf8(super::archive_entry(&mut zip, &path, "modelDescription.xml")).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let token = doc.root_element().attribute("instantiationToken").unwrap().to_string();
    let has_me = doc.root_element().children().any(|n| n.has_tag_name("ModelExchange"));
    let (platform, ext) = BINARY;
    let so = super::archive_entry(&mut zip, &path, &format!("binaries/{platform}/{model}.{ext}"));
    let dir = tempfile::Builder::new().prefix(&format!("fmi3-{model}-")).tempdir().unwrap();
    let so_path = dir.path().join(format!("{model}.{ext}"));
    std::fs::write(&so_path, &so).unwrap();
    // SAFETY: the FMU's library runs no initializers beyond Rust's own.
    let lib = unsafe { Library::new(&so_path) }.unwrap_or_else(|e| panic!("{}: {e}", so_path.display()));
    drop(dir);
    let mut syms = HashMap::new();
    for &f in FUNCTIONS {
        // SAFETY: only the address is taken; it is called through the type its header gives.
        let p: libloading::Symbol<*const c_void> = unsafe { lib.get(f.as_bytes()) }.unwrap_or_else(|e| panic!("{model}: {f}: {e}"));
        syms.insert(f, *p as usize);
    }
    Fmu3 { base, token: CString::new(token).unwrap(), has_me, syms, _lib: lib }
}

static FMUS: OnceLock<Vec<Fmu3>> = OnceLock::new();

/// The four FMI 3.0 archives, loaded once per test binary.
pub fn every_model() -> &'static [Fmu3] {
    FMUS.get_or_init(|| super::every_model().into_iter().map(load).collect())
}

impl Fmu3 {
    /// The function `name` as the C type `T` (a function pointer type of fmi3FunctionTypes.h).
    ///
    /// # Safety
    /// `T` must be the function's C signature (pointer arguments may be typed `*mut c_void`).
    pub unsafe fn f<T: Copy>(&self, name: &str) -> T {
        let p = self.syms[name];
        assert_eq!(std::mem::size_of::<T>(), std::mem::size_of::<usize>());
        std::mem::transmute_copy(&p)
    }

    pub fn instantiate(&'static self, name: &str, me: bool) -> Inst3 {
        self.instantiate_with(name, me, true)
    }

    /// fmi3InstantiateModelExchange or fmi3InstantiateCoSimulation (no event mode, no early
    /// return, no intermediate update) with loggingOn as given; must succeed.
    pub fn instantiate_with(&'static self, name: &str, me: bool, logging: bool) -> Inst3 {
        let logging = logging as u8;
        let sink = Box::new(Log3::default());
        let cname = CString::new(name).unwrap();
        let env = &*sink as *const Log3 as *mut c_void;
        type Cs = unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, u8, u8, u8, u8, *const u32, usize, *mut c_void, Option<LogFn>, *const c_void) -> Inst;
        type Me = unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, u8, u8, *mut c_void, Option<LogFn>) -> Inst;
        // SAFETY: the signatures of fmi3FunctionTypes.h; the sink outlives the instance.
        let c = unsafe {
            if me {
                self.f::<Me>("fmi3InstantiateModelExchange")(cname.as_ptr(), self.token.as_ptr(), null(), 0, logging, env, Some(record))
            } else {
                self.f::<Cs>("fmi3InstantiateCoSimulation")(cname.as_ptr(), self.token.as_ptr(), null(), 0, logging, 0, 0, null(), 0, env, Some(record), null())
            }
        };
        assert!(!c.is_null(), "{}: fmi3Instantiate returned NULL: {:?}", self.base.model, sink.all());
        Inst3 { fmu: self, c, name: name.to_string(), me, sink }
    }
}

pub type LogFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

#[derive(Default)]
pub struct Log3(Mutex<Vec<(c_int, String, String)>>);

impl Log3 {
    pub fn all(&self) -> Vec<(c_int, String, String)> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
    pub fn len(&self) -> usize {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).len()
    }
    pub fn since(&self, n: usize) -> Vec<(c_int, String, String)> {
        self.0.lock().unwrap_or_else(|e| e.into_inner())[n..].to_vec()
    }
}

unsafe extern "C" fn record(env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        let log = &*(env as *const Log3);
        let text = |p: *const c_char| if p.is_null() { String::new() } else { CStr::from_ptr(p).to_string_lossy().into_owned() };
        log.0.lock().unwrap_or_else(|e| e.into_inner()).push((status, text(category), text(message)));
    });
}

/// One FMI 3.0 instance with its log; freed on drop.
pub struct Inst3 {
    pub fmu: &'static Fmu3,
    pub c: Inst,
    pub name: String,
    pub me: bool,
    pub sink: Box<Log3>,
}

impl Drop for Inst3 {
    fn drop(&mut self) {
        type Free = unsafe extern "C" fn(Inst);
        // SAFETY: a live instance of this library.
        unsafe { self.fmu.f::<Free>("fmi3FreeInstance")(self.c) };
    }
}

type Simple = unsafe extern "C" fn(Inst) -> c_int;
type Values = unsafe extern "C" fn(Inst, *const u32, usize, *mut c_void, usize) -> c_int;

impl Inst3 {
    /// Calls a function that takes only the instance.
    pub fn simple(&self, name: &str) -> c_int {
        unsafe { self.fmu.f::<Simple>(name)(self.c) }
    }
    pub fn enter_init(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> c_int {
        type F = unsafe extern "C" fn(Inst, u8, f64, f64, u8, f64) -> c_int;
        unsafe {
            self.fmu.f::<F>("fmi3EnterInitializationMode")(self.c, tolerance.is_some() as u8, tolerance.unwrap_or(0.0), start, stop.is_some() as u8, stop.unwrap_or(0.0))
        }
    }
    /// Enter and exit initialization from 0 with no stop time; both OK.
    pub fn init(&self) {
        assert_eq!(self.enter_init(None, 0.0, None), 0, "{:?}", self.sink.all());
        assert_eq!(self.simple("fmi3ExitInitializationMode"), 0, "{:?}", self.sink.all());
    }
    /// fmi3Get/Set of any type: `n` values at `buf` (nValues = nvr).
    pub fn values(&self, name: &str, vrs: &[u32], buf: *mut c_void) -> c_int {
        unsafe { self.fmu.f::<Values>(name)(self.c, vrs.as_ptr(), vrs.len(), buf, vrs.len()) }
    }
    pub fn get_real(&self, vrs: &[u32]) -> (c_int, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = self.values("fmi3GetFloat64", vrs, out.as_mut_ptr() as *mut c_void);
        (s, out)
    }
    pub fn set_real(&self, vrs: &[u32], vals: &[f64]) -> c_int {
        self.values("fmi3SetFloat64", vrs, vals.as_ptr() as *mut c_void)
    }
    pub fn get_integer(&self, vrs: &[u32]) -> (c_int, Vec<i32>) {
        let mut out = vec![0; vrs.len()];
        let s = self.values("fmi3GetInt32", vrs, out.as_mut_ptr() as *mut c_void);
        (s, out)
    }
    pub fn set_integer(&self, vrs: &[u32], vals: &[i32]) -> c_int {
        self.values("fmi3SetInt32", vrs, vals.as_ptr() as *mut c_void)
    }
    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        self.do_step_with(t, h, false)
    }
    pub fn do_step_with(&self, t: f64, h: f64, no_prior: bool) -> c_int {
        type F = unsafe extern "C" fn(Inst, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> c_int;
        let (mut e, mut ts, mut er, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        unsafe { self.fmu.f::<F>("fmi3DoStep")(self.c, t, h, no_prior as u8, &mut e, &mut ts, &mut er, &mut last) }
    }
    pub fn set_time(&self, t: f64) -> c_int {
        type F = unsafe extern "C" fn(Inst, f64) -> c_int;
        unsafe { self.fmu.f::<F>("fmi3SetTime")(self.c, t) }
    }
    pub fn completed_integrator_step(&self, no_prior: bool) -> c_int {
        type F = unsafe extern "C" fn(Inst, u8, *mut u8, *mut u8) -> c_int;
        let (mut e, mut t) = (7u8, 7u8);
        unsafe { self.fmu.f::<F>("fmi3CompletedIntegratorStep")(self.c, no_prior as u8, &mut e, &mut t) }
    }
    pub fn update_discrete_states(&self) -> c_int {
        type F = unsafe extern "C" fn(Inst, *mut u8, *mut u8, *mut u8, *mut u8, *mut u8, *mut f64) -> c_int;
        let (mut a, mut b, mut c, mut d, mut e, mut t) = (7u8, 7u8, 7u8, 7u8, 7u8, f64::NAN);
        unsafe { self.fmu.f::<F>("fmi3UpdateDiscreteStates")(self.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut t) }
    }
    /// One of the functions over an array of states or event indicators, `n` elements.
    pub fn array(&self, name: &str, n: usize) -> (c_int, Vec<f64>) {
        type F = unsafe extern "C" fn(Inst, *mut f64, usize) -> c_int;
        let mut out = vec![0.0; n];
        let s = unsafe { self.fmu.f::<F>(name)(self.c, out.as_mut_ptr(), n) };
        (s, out)
    }
    pub fn set_states(&self, x: &[f64]) -> c_int {
        type F = unsafe extern "C" fn(Inst, *const f64, usize) -> c_int;
        unsafe { self.fmu.f::<F>("fmi3SetContinuousStates")(self.c, x.as_ptr(), x.len()) }
    }
    pub fn number(&self, name: &str) -> (c_int, usize) {
        type F = unsafe extern "C" fn(Inst, *mut usize) -> c_int;
        let mut n = usize::MAX;
        let s = unsafe { self.fmu.f::<F>(name)(self.c, &mut n) };
        (s, n)
    }
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> c_int {
        type F = unsafe extern "C" fn(Inst, u8, usize, *const *const c_char) -> c_int;
        let c: Vec<CString> = categories.iter().map(|s| CString::new(*s).unwrap()).collect();
        let p: Vec<*const c_char> = c.iter().map(|s| s.as_ptr()).collect();
        unsafe { self.fmu.f::<F>("fmi3SetDebugLogging")(self.c, on as u8, p.len(), if p.is_empty() { null() } else { p.as_ptr() }) }
    }
    pub fn get_state(&self, slot: &mut *mut c_void) -> c_int {
        type F = unsafe extern "C" fn(Inst, *mut *mut c_void) -> c_int;
        unsafe { self.fmu.f::<F>("fmi3GetFMUState")(self.c, slot) }
    }
    pub fn set_state(&self, s: *mut c_void) -> c_int {
        type F = unsafe extern "C" fn(Inst, *mut c_void) -> c_int;
        unsafe { self.fmu.f::<F>("fmi3SetFMUState")(self.c, s) }
    }
    pub fn free_state(&self, slot: &mut *mut c_void) -> c_int {
        type F = unsafe extern "C" fn(Inst, *mut *mut c_void) -> c_int;
        unsafe { self.fmu.f::<F>("fmi3FreeFMUState")(self.c, slot) }
    }
    pub fn state_size(&self, s: *mut c_void) -> (c_int, usize) {
        type F = unsafe extern "C" fn(Inst, *mut c_void, *mut usize) -> c_int;
        let mut n = 0;
        let r = unsafe { self.fmu.f::<F>("fmi3SerializedFMUStateSize")(self.c, s, &mut n) };
        (r, n)
    }
    pub fn serialize(&self, s: *mut c_void, buf: &mut [u8]) -> c_int {
        type F = unsafe extern "C" fn(Inst, *mut c_void, *mut u8, usize) -> c_int;
        unsafe { self.fmu.f::<F>("fmi3SerializeFMUState")(self.c, s, buf.as_mut_ptr(), buf.len()) }
    }
    pub fn deserialize(&self, buf: &[u8], slot: &mut *mut c_void) -> c_int {
        type F = unsafe extern "C" fn(Inst, *const u8, usize, *mut *mut c_void) -> c_int;
        unsafe { self.fmu.f::<F>("fmi3DeserializeFMUState")(self.c, buf.as_ptr(), buf.len(), slot) }
    }
    /// A new FMU state of the instance as it is now (must succeed).
    pub fn new_state(&self) -> *mut c_void {
        let mut s = null_mut();
        assert_eq!(self.get_state(&mut s), 0, "{:?}", self.sink.all());
        s
    }
}
