//! The FMI 3.0 C functions of both FMUs (the same libraries as FMI 2.0's), through their C ABI:
//! what is particular to FMI 3.0 on top of the shared core the other suites test (pointers of
//! the other version refused, nValues, eventModeUsed, scheduled execution, types without
//! variables, the FMI 3.0 logger with the instance name and FMI 3.0 function names).

mod common;
use common::*;
use libloading::Library;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::Read;
use std::ptr::{null, null_mut};
use std::sync::Mutex;

type Inst = *mut c_void;
type LogFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

struct Fmi3 {
    token: CString,
    _lib: Library,
    inst_cs: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, u8, u8, u8, u8, *const u32, usize, *mut c_void, Option<LogFn>, *const c_void) -> Inst,
    inst_me: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, u8, u8, *mut c_void, Option<LogFn>) -> Inst,
    inst_se: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, u8, u8, *mut c_void, Option<LogFn>, *const c_void, *const c_void, *const c_void) -> Inst,
    free: unsafe extern "C" fn(Inst),
    enter_init: unsafe extern "C" fn(Inst, u8, f64, f64, u8, f64) -> c_int,
    exit_init: unsafe extern "C" fn(Inst) -> c_int,
    get_f64: unsafe extern "C" fn(Inst, *const u32, usize, *mut f64, usize) -> c_int,
    set_f64: unsafe extern "C" fn(Inst, *const u32, usize, *const f64, usize) -> c_int,
    get_f32: unsafe extern "C" fn(Inst, *const u32, usize, *mut f32, usize) -> c_int,
    do_step: unsafe extern "C" fn(Inst, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> c_int,
    reset: unsafe extern "C" fn(Inst) -> c_int,
    n_states: unsafe extern "C" fn(Inst, *mut usize) -> c_int,
}

fn load(model: &str) -> Fmi3 {
    let path = fmu_dir().join("fmi3").join(format!("{model}.fmu"));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml").unwrap().read_to_string(&mut xml).unwrap();
    let token = roxmltree::Document::parse(&xml).unwrap().root_element().attribute("instantiationToken").unwrap().to_string();
    let mut so = Vec::new();
    zip.by_name(&format!("binaries/x86_64-linux/{model}.so")).unwrap().read_to_end(&mut so).unwrap();
    let dir = tempfile::Builder::new().prefix(&format!("fmi3-{model}-")).tempdir().unwrap();
    let so_path = dir.path().join(format!("{model}.so"));
    std::fs::write(&so_path, &so).unwrap();
    // SAFETY: the FMU's library runs no initializers beyond Rust's own.
    let lib = unsafe { Library::new(&so_path) }.unwrap();
    macro_rules! sym {
        ($n:literal) => {
            // SAFETY: the type is fmi3FunctionTypes.h's for this name (fmi3Boolean as u8).
            *unsafe { lib.get($n) }.unwrap_or_else(|e| panic!("{model}: {}: {e}", $n))
        };
    }
    Fmi3 {
        token: CString::new(token).unwrap(),
        inst_cs: sym!("fmi3InstantiateCoSimulation"),
        inst_me: sym!("fmi3InstantiateModelExchange"),
        inst_se: sym!("fmi3InstantiateScheduledExecution"),
        free: sym!("fmi3FreeInstance"),
        enter_init: sym!("fmi3EnterInitializationMode"),
        exit_init: sym!("fmi3ExitInitializationMode"),
        get_f64: sym!("fmi3GetFloat64"),
        set_f64: sym!("fmi3SetFloat64"),
        get_f32: sym!("fmi3GetFloat32"),
        do_step: sym!("fmi3DoStep"),
        reset: sym!("fmi3Reset"),
        n_states: sym!("fmi3GetNumberOfContinuousStates"),
        _lib: lib,
    }
}

#[derive(Default)]
struct Log(Mutex<Vec<(c_int, String, String)>>);

impl Log {
    fn has(&self, status: c_int, needle: &str) -> bool {
        self.0.lock().unwrap().iter().any(|(s, _, m)| *s == status && m.contains(needle))
    }
    fn all(&self) -> Vec<(c_int, String, String)> {
        self.0.lock().unwrap().clone()
    }
}

unsafe extern "C" fn log(env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char) {
    let _ = std::panic::catch_unwind(|| {
        let log = &*(env as *const Log);
        let text = |p: *const c_char| if p.is_null() { String::new() } else { CStr::from_ptr(p).to_string_lossy().into_owned() };
        log.0.lock().unwrap().push((status, text(category), text(message)));
    });
}

fn cs(f: &Fmi3, name: &CStr, sink: &Log, event_mode: u8) -> Inst {
    let env = sink as *const Log as *mut c_void;
    unsafe { (f.inst_cs)(name.as_ptr(), f.token.as_ptr(), null(), 0, 1, event_mode, 0, null(), 0, env, Some(log), null()) }
}

#[test]
fn fmi3_co_simulation_runs_and_checks_like_fmi2() {
    for model in ["SphericalRobot", "HsmcController"] {
        let f = load(model);
        let sink = Log::default();
        let i = cs(&f, c"fmi3-cs", &sink, 0);
        assert!(!i.is_null(), "{model}: {:?}", sink.all());
        unsafe {
            assert_eq!((f.enter_init)(i, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((f.exit_init)(i), OK);
            let (mut e, mut t, mut r, mut last) = (7u8, 7u8, 7u8, -1.0);
            assert_eq!((f.do_step)(i, 0.0, 1e-3, 1, &mut e, &mut t, &mut r, &mut last), OK, "{:?}", sink.all());
            assert_eq!((e, t, r, last), (0, 0, 0, 1e-3));
            // the independent variable `time` follows the instance
            let time_vr = if model == "SphericalRobot" { 39 } else { 46 };
            let mut x = [0.0];
            assert_eq!((f.get_f64)(i, [time_vr].as_ptr(), 1, x.as_mut_ptr(), 1), OK);
            assert_eq!(x[0], 1e-3);
            // nValues must equal the number of value references (scalars only)
            assert_eq!((f.get_f64)(i, [0u32].as_ptr(), 1, x.as_mut_ptr(), 2), ERROR);
            assert!(sink.has(ERROR, "fmi3GetFloat64: nValues 2"), "{:?}", sink.all());
            assert_eq!((f.reset)(i), OK);
            assert_eq!((f.enter_init)(i, 0, 0.0, 0.0, 0, 0.0), OK);
            // no Float32 variables: none asked is fine, any value reference is unknown
            assert_eq!((f.get_f32)(i, null(), 0, null_mut(), 0), OK, "{:?}", sink.all());
            assert_eq!((f.get_f32)(i, [0u32].as_ptr(), 1, [0f32].as_mut_ptr(), 1), ERROR);
            assert!(sink.has(ERROR, "no Float32 variables"));
            // a step out of order is refused under the FMI 3.0 name, with the instance name
            assert_eq!((f.reset)(i), OK);
            assert_eq!((f.do_step)(i, 0.0, 1e-3, 1, &mut e, &mut t, &mut r, &mut last), ERROR);
            assert!(sink.has(ERROR, "[fmi3-cs] fmi3DoStep: Illegal call sequence"), "{:?}", sink.all());
            // NULL outputs of fmi3DoStep refused, not written
            assert_eq!((f.reset)(i), OK);
            assert_eq!((f.enter_init)(i, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((f.exit_init)(i), OK);
            assert_eq!((f.do_step)(i, 0.0, 1e-3, 1, null_mut(), &mut t, &mut r, &mut last), ERROR);
            // bad values refused as in FMI 2.0
            assert_eq!((f.reset)(i), OK);
            assert_eq!((f.set_f64)(i, [0u32].as_ptr(), 1, [f64::NAN].as_ptr(), 1), ERROR);
            // fmi3GetNumberOfContinuousStates "can only be called in Model Exchange" (FMI 3.0.2
            // section 2.3.2): refused on a Co-Simulation instance, untouched output.
            assert_eq!((f.reset)(i), OK);
            let mut n = 99;
            assert_eq!((f.n_states)(i, &mut n), ERROR);
            assert_eq!(n, 99);
            assert!(sink.has(ERROR, "a ModelExchange function, and this is a CoSimulation instance"), "{:?}", sink.all());
            (f.free)(i);
        }
        for (status, category, _) in sink.all() {
            assert!((0..=4).contains(&status));
            assert!(["logEvents", "logStatusWarning", "logStatusDiscard", "logStatusError", "logAll"].contains(&category.as_str()), "{category}");
        }
    }
}

#[test]
fn fmi3_refuses_what_it_does_not_provide() {
    for model in ["SphericalRobot", "HsmcController"] {
        let f = load(model);
        let sink = Log::default();
        let env = &sink as *const Log as *mut c_void;
        // event mode in Co-Simulation, scheduled execution, a wrong token
        assert!(cs(&f, c"fmi3-ev", &sink, 1).is_null());
        assert!(sink.has(ERROR, "eventModeUsed"));
        let se = unsafe { (f.inst_se)(c"fmi3-se".as_ptr(), f.token.as_ptr(), null(), 0, 1, env, Some(log), null(), null(), null()) };
        assert!(se.is_null() && sink.has(ERROR, "scheduled execution"));
        let bad = unsafe { (f.inst_cs)(c"fmi3-tok".as_ptr(), c"{0}".as_ptr(), null(), 0, 1, 0, 0, null(), 0, env, Some(log), null()) };
        assert!(bad.is_null() && sink.has(ERROR, "instantiationToken {0} does not match"));
        // Model Exchange: the plant only
        let me = unsafe { (f.inst_me)(c"fmi3-me".as_ptr(), f.token.as_ptr(), null(), 0, 1, env, Some(log)) };
        assert_eq!(me.is_null(), model == "HsmcController", "{model}: {:?}", sink.all());
        if !me.is_null() {
            unsafe { (f.free)(me) };
        }
    }
}

/// FMI 2.0 and 3.0 share one library: an instance of one version is refused by the other's
/// functions (the tag holds the version), with no crash and nothing touched.
#[test]
fn instances_of_one_version_are_refused_by_the_other() {
    let f = load("SphericalRobot");
    let fmu2 = plant();
    let i2 = fmu2.instance("fmi2-inst");
    i2.init();
    let sink = Log::default();
    let i3 = cs(&f, c"fmi3-inst", &sink, 0);
    assert!(!i3.is_null());
    unsafe {
        assert_eq!((f.enter_init)(i3, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((f.exit_init)(i3), OK);
        let (mut e, mut t, mut r, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!((f.do_step)(i2.c, 0.0, 1e-3, 1, &mut e, &mut t, &mut r, &mut last), ERROR);
        assert_eq!((fmu2.api.do_step)(i3, 0.0, 1e-3, 1), ERROR);
        // both still work
        assert_eq!((f.do_step)(i3, 0.0, 1e-3, 1, &mut e, &mut t, &mut r, &mut last), OK);
        assert_eq!(i2.do_step(0.0, 1e-3), OK);
        (f.free)(i3);
    }
}
