//! Harness of the ABI test suite: drives the built FMUs as a master does, through the C functions
//! of the shared library packed in each .fmu, never through Rust internals.
//!
//! - [`plant`] / [`controller`] unpack target/fmu/<Model>.fmu (or `$FMU_DIR`) once per test
//!   binary, load binaries/linux64/<Model>.so with libloading and resolve all 34 FMI 2.0 CS
//!   functions as typed function pointers ([`Api`]); the variables come from the packed
//!   modelDescription.xml.
//! - [`Instance`] owns one component, its callback struct and its own [`LogSink`], which the
//!   logger callback reaches through componentEnvironment (no global log). Dropping it frees the
//!   component and checks the log invariants every message must meet (bounded, "%s" format,
//!   declared category, legal status, right instance name).
#![allow(dead_code)]

pub mod fmi3;

use libloading::Library;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::Read;
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

pub type Component = *mut c_void;
pub type FmuState = *mut c_void;
pub type Status = c_int;

pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
pub const PENDING: Status = 5;

pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;

pub const DO_STEP_STATUS: c_int = 0;
pub const PENDING_STATUS: c_int = 1;
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
pub const TERMINATED: c_int = 3;

/// Longest message the FMU promises to hand to the logger (bytes, without the NUL).
pub const MAX_MESSAGE: usize = 500;

pub fn status_name(s: Status) -> &'static str {
    match s {
        OK => "fmi2OK",
        WARNING => "fmi2Warning",
        DISCARD => "fmi2Discard",
        ERROR => "fmi2Error",
        FATAL => "fmi2Fatal",
        PENDING => "fmi2Pending",
        _ => "(not an fmi2Status)",
    }
}

// ---- the C interface ------------------------------------------------------------------------

/// The logger as this harness receives it. In C it is variadic; the FMU always passes the format
/// "%s" and exactly one `const char*`, which on x86_64 (System V) arrives in the sixth argument
/// register exactly as for this non-variadic signature.
pub type LoggerFn = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, *const c_char);

#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

type Vr = u32;

/// The 34 functions of FMI 2.0 Co-Simulation, typed as in fmi2FunctionTypes.h.
pub struct Api {
    pub get_types_platform: unsafe extern "C" fn() -> *const c_char,
    pub get_version: unsafe extern "C" fn() -> *const c_char,
    pub set_debug_logging: unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> Status,
    pub instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const CallbackFunctions,
        c_int,
        c_int,
    ) -> Component,
    pub free_instance: unsafe extern "C" fn(Component),
    pub setup_experiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status,
    pub enter_initialization_mode: unsafe extern "C" fn(Component) -> Status,
    pub exit_initialization_mode: unsafe extern "C" fn(Component) -> Status,
    pub terminate: unsafe extern "C" fn(Component) -> Status,
    pub reset: unsafe extern "C" fn(Component) -> Status,
    pub get_real: unsafe extern "C" fn(Component, *const Vr, usize, *mut f64) -> Status,
    pub get_integer: unsafe extern "C" fn(Component, *const Vr, usize, *mut c_int) -> Status,
    pub get_boolean: unsafe extern "C" fn(Component, *const Vr, usize, *mut c_int) -> Status,
    pub get_string: unsafe extern "C" fn(Component, *const Vr, usize, *mut *const c_char) -> Status,
    pub set_real: unsafe extern "C" fn(Component, *const Vr, usize, *const f64) -> Status,
    pub set_integer: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> Status,
    pub set_boolean: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> Status,
    pub set_string: unsafe extern "C" fn(Component, *const Vr, usize, *const *const c_char) -> Status,
    pub get_fmu_state: unsafe extern "C" fn(Component, *mut FmuState) -> Status,
    pub set_fmu_state: unsafe extern "C" fn(Component, FmuState) -> Status,
    pub free_fmu_state: unsafe extern "C" fn(Component, *mut FmuState) -> Status,
    pub serialized_fmu_state_size: unsafe extern "C" fn(Component, FmuState, *mut usize) -> Status,
    pub serialize_fmu_state: unsafe extern "C" fn(Component, FmuState, *mut c_char, usize) -> Status,
    pub deserialize_fmu_state: unsafe extern "C" fn(Component, *const c_char, usize, *mut FmuState) -> Status,
    pub get_directional_derivative:
        unsafe extern "C" fn(Component, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> Status,
    pub set_real_input_derivatives: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int, *const f64) -> Status,
    pub get_real_output_derivatives: unsafe extern "C" fn(Component, *const Vr, usize, *const c_int, *mut f64) -> Status,
    pub do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> Status,
    pub cancel_step: unsafe extern "C" fn(Component) -> Status,
    pub get_status: unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status,
    pub get_real_status: unsafe extern "C" fn(Component, c_int, *mut f64) -> Status,
    pub get_integer_status: unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status,
    pub get_boolean_status: unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status,
    pub get_string_status: unsafe extern "C" fn(Component, c_int, *mut *const c_char) -> Status,
}

/// fmi2EventInfo.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

/// The 10 functions Model Exchange adds, typed as in fmi2FunctionTypes.h (an FMU whose XML
/// declares `<ModelExchange>` must export them).
pub struct MeApi {
    pub enter_event_mode: unsafe extern "C" fn(Component) -> Status,
    pub new_discrete_states: unsafe extern "C" fn(Component, *mut EventInfo) -> Status,
    pub enter_continuous_time_mode: unsafe extern "C" fn(Component) -> Status,
    pub completed_integrator_step: unsafe extern "C" fn(Component, c_int, *mut c_int, *mut c_int) -> Status,
    pub set_time: unsafe extern "C" fn(Component, f64) -> Status,
    pub set_continuous_states: unsafe extern "C" fn(Component, *const f64, usize) -> Status,
    pub get_derivatives: unsafe extern "C" fn(Component, *mut f64, usize) -> Status,
    pub get_event_indicators: unsafe extern "C" fn(Component, *mut f64, usize) -> Status,
    pub get_continuous_states: unsafe extern "C" fn(Component, *mut f64, usize) -> Status,
    pub get_nominals_of_continuous_states: unsafe extern "C" fn(Component, *mut f64, usize) -> Status,
}

// ---- the model description ------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Debug, Clone)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub ty: Ty,
    pub causality: String,
    pub variability: String,
    pub initial: String,
    pub start: Option<f64>,
    pub min: f64,
    pub max: f64,
}

impl Var {
    pub fn is(&self, causality: &str) -> bool {
        self.causality == causality
    }
    /// A value the FMU must accept for this variable (its start value, else inside min/max).
    pub fn good_value(&self) -> f64 {
        let inside = if self.min.is_finite() { self.min.max(0.0) } else { 0.0 };
        self.start.unwrap_or(inside.min(self.max))
    }
}

/// One loaded FMU: its library, functions and description.
pub struct Fmu {
    pub model: &'static str,
    pub guid: String,
    pub guid_c: CString,
    pub vars: Vec<Var>,
    pub categories: Vec<String>,
    pub api: Api,
    /// The Model Exchange functions, if the XML declares `<ModelExchange>`.
    pub me: Option<MeApi>,
    /// Value references of the continuous states and of their derivatives, in the order of
    /// ModelStructure/Derivatives (the x[] of Model Exchange), and numberOfEventIndicators.
    pub states: Vec<u32>,
    pub derivatives: Vec<u32>,
    pub n_event_indicators: usize,
    _lib: Library,
}

/// Where the suites find the library they load, as (archive folder under FMU_DIR, platform
/// folder, extension): win64 when they are cross-compiled for Windows and run under wine,
/// aarch64-linux when cross-compiled for aarch64 and run under qemu (xtask/src/emulated.rs),
/// linux64 otherwise. FMI 2.0 names no aarch64 Linux platform, so there the library comes from
/// the FMI 3.0 archive: it is the same library, exporting both versions' functions.
const BINARY: (&str, &str, &str) = if cfg!(windows) {
    ("", "win64", "dll")
} else if cfg!(target_arch = "aarch64") {
    ("fmi3", "aarch64-linux", "so")
} else {
    ("", "linux64", "so")
};

pub fn fmu_dir() -> PathBuf {
    std::env::var_os("FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target").join("fmu"))
}

/// The bytes of the entry `name` of the FMU archive `zip` read from `path` (for the messages).
pub fn archive_entry(zip: &mut zip::ZipArchive<std::fs::File>, path: &std::path::Path, name: &str) -> Vec<u8> {
    let mut bytes = Vec::new();
    zip.by_name(name)
        .unwrap_or_else(|e| panic!("{}: no {name}: {e}", path.display()))
        .read_to_end(&mut bytes)
        .unwrap();
    bytes
}

fn load(model: &'static str) -> Fmu {
    let path = fmu_dir().join(format!("{model}.fmu"));
    if !path.is_file() {
        panic!("{} not found: run cargo xtask dist first (or set FMU_DIR)", path.display());
    }
    let file = std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut zip = zip::ZipArchive::new(file).unwrap_or_else(|e| panic!("{}: not a zip: {e}", path.display()));
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap_or_else(|e| panic!("{}: modelDescription.xml: {e}", path.display()))
        .read_to_string(&mut xml)
        .unwrap();
    let (folder, platform, ext) = BINARY;
    let lib_archive = fmu_dir().join(folder).join(format!("{model}.fmu"));
    let file = std::fs::File::open(&lib_archive).unwrap_or_else(|e| panic!("{}: {e}", lib_archive.display()));
    let mut lib_zip = zip::ZipArchive::new(file).unwrap_or_else(|e| panic!("{}: not a zip: {e}", lib_archive.display()));
    let so = archive_entry(&mut lib_zip, &lib_archive, &format!("binaries/{platform}/{model}.{ext}"));
    let dir = tempfile::Builder::new().prefix(&format!("abi-{model}-")).tempdir().expect("temp dir");
    let so_path = dir.path().join(format!("{model}.{ext}"));
    std::fs::write(&so_path, &so).expect("write .so");

    let (guid, vars, categories) = parse_description(&xml);
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    let svs: Vec<_> = root.descendants().filter(|n| n.has_tag_name("ScalarVariable")).collect();
    let vr_of = |n: roxmltree::Node| -> u32 { n.attribute("valueReference").unwrap().parse().unwrap() };
    let (mut states, mut derivatives) = (Vec::new(), Vec::new());
    for u in root.descendants().filter(|n| n.has_tag_name("Derivatives")).flat_map(|d| d.children().filter(|c| c.has_tag_name("Unknown"))) {
        let d = svs[u.attribute("index").unwrap().parse::<usize>().unwrap() - 1];
        let of: usize = d.children().find(|c| c.is_element()).unwrap().attribute("derivative").unwrap().parse().unwrap();
        derivatives.push(vr_of(d));
        states.push(vr_of(svs[of - 1]));
    }
    let n_event_indicators = root.attribute("numberOfEventIndicators").map_or(0, |s| s.parse().unwrap());
    let has_me = root.children().any(|n| n.has_tag_name("ModelExchange"));
    // SAFETY: loading the FMU's library runs no initializers beyond Rust's own.
    let lib = unsafe { Library::new(&so_path) }.unwrap_or_else(|e| panic!("dlopen {}: {e}", so_path.display()));
    // The mapping outlives the file: remove the copy now (the Fmu lives in a static that is
    // never dropped, so nothing else would).
    drop(dir);
    macro_rules! sym {
        ($name:literal) => {
            // SAFETY: the type is the one fmi2FunctionTypes.h declares for this name.
            *unsafe { lib.get($name) }.unwrap_or_else(|e| panic!("{model}: symbol {} missing: {e}", $name))
        };
    }
    let api = Api {
        get_types_platform: sym!("fmi2GetTypesPlatform"),
        get_version: sym!("fmi2GetVersion"),
        set_debug_logging: sym!("fmi2SetDebugLogging"),
        instantiate: sym!("fmi2Instantiate"),
        free_instance: sym!("fmi2FreeInstance"),
        setup_experiment: sym!("fmi2SetupExperiment"),
        enter_initialization_mode: sym!("fmi2EnterInitializationMode"),
        exit_initialization_mode: sym!("fmi2ExitInitializationMode"),
        terminate: sym!("fmi2Terminate"),
        reset: sym!("fmi2Reset"),
        get_real: sym!("fmi2GetReal"),
        get_integer: sym!("fmi2GetInteger"),
        get_boolean: sym!("fmi2GetBoolean"),
        get_string: sym!("fmi2GetString"),
        set_real: sym!("fmi2SetReal"),
        set_integer: sym!("fmi2SetInteger"),
        set_boolean: sym!("fmi2SetBoolean"),
        set_string: sym!("fmi2SetString"),
        get_fmu_state: sym!("fmi2GetFMUstate"),
        set_fmu_state: sym!("fmi2SetFMUstate"),
        free_fmu_state: sym!("fmi2FreeFMUstate"),
        serialized_fmu_state_size: sym!("fmi2SerializedFMUstateSize"),
        serialize_fmu_state: sym!("fmi2SerializeFMUstate"),
        deserialize_fmu_state: sym!("fmi2DeSerializeFMUstate"),
        get_directional_derivative: sym!("fmi2GetDirectionalDerivative"),
        set_real_input_derivatives: sym!("fmi2SetRealInputDerivatives"),
        get_real_output_derivatives: sym!("fmi2GetRealOutputDerivatives"),
        do_step: sym!("fmi2DoStep"),
        cancel_step: sym!("fmi2CancelStep"),
        get_status: sym!("fmi2GetStatus"),
        get_real_status: sym!("fmi2GetRealStatus"),
        get_integer_status: sym!("fmi2GetIntegerStatus"),
        get_boolean_status: sym!("fmi2GetBooleanStatus"),
        get_string_status: sym!("fmi2GetStringStatus"),
    };
    let me = has_me.then(|| MeApi {
        enter_event_mode: sym!("fmi2EnterEventMode"),
        new_discrete_states: sym!("fmi2NewDiscreteStates"),
        enter_continuous_time_mode: sym!("fmi2EnterContinuousTimeMode"),
        completed_integrator_step: sym!("fmi2CompletedIntegratorStep"),
        set_time: sym!("fmi2SetTime"),
        set_continuous_states: sym!("fmi2SetContinuousStates"),
        get_derivatives: sym!("fmi2GetDerivatives"),
        get_event_indicators: sym!("fmi2GetEventIndicators"),
        get_continuous_states: sym!("fmi2GetContinuousStates"),
        get_nominals_of_continuous_states: sym!("fmi2GetNominalsOfContinuousStates"),
    });
    Fmu {
        model,
        guid_c: CString::new(guid.clone()).unwrap(),
        guid,
        vars,
        categories,
        api,
        me,
        states,
        derivatives,
        n_event_indicators,
        _lib: lib,
    }
}

fn parse_description(xml: &str) -> (String, Vec<Var>, Vec<String>) {
    let doc = roxmltree::Document::parse(xml).expect("modelDescription.xml parses");
    let root = doc.root_element();
    let guid = root.attribute("guid").expect("guid").to_string();
    let categories = root
        .descendants()
        .filter(|n| n.has_tag_name("Category"))
        .map(|n| n.attribute("name").unwrap().to_string())
        .collect();
    let num = |n: roxmltree::Node, a: &str| n.attribute(a).map(|s| s.parse::<f64>().unwrap());
    let mut vars: Vec<Var> = root
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .map(|sv| {
            let t = sv.children().find(|c| c.is_element()).expect("type element");
            let ty = match t.tag_name().name() {
                "Real" => Ty::Real,
                "Integer" => Ty::Integer,
                "Boolean" => Ty::Boolean,
                "String" => Ty::String,
                other => panic!("type {other}"),
            };
            Var {
                name: sv.attribute("name").unwrap().to_string(),
                vr: sv.attribute("valueReference").unwrap().parse().unwrap(),
                ty,
                causality: sv.attribute("causality").unwrap_or("local").to_string(),
                variability: sv.attribute("variability").unwrap_or("continuous").to_string(),
                initial: sv.attribute("initial").unwrap_or("").to_string(),
                start: num(t, "start"),
                min: num(t, "min").unwrap_or(f64::NEG_INFINITY),
                max: num(t, "max").unwrap_or(f64::INFINITY),
            }
        })
        .collect();
    vars.sort_by_key(|v| v.vr);
    for (i, v) in vars.iter().enumerate() {
        assert_eq!(v.vr as usize, i, "value references are dense 0..N-1");
    }
    (guid, vars, categories)
}

static PLANT: OnceLock<Fmu> = OnceLock::new();
static CONTROLLER: OnceLock<Fmu> = OnceLock::new();

/// SphericalRobot.fmu, loaded once per test binary.
pub fn plant() -> &'static Fmu {
    PLANT.get_or_init(|| load("SphericalRobot"))
}
/// HsmcController.fmu, loaded once per test binary.
pub fn controller() -> &'static Fmu {
    CONTROLLER.get_or_init(|| load("HsmcController"))
}
pub fn both() -> [&'static Fmu; 2] {
    [plant(), controller()]
}
static MOTION: OnceLock<Fmu> = OnceLock::new();
static GUIDANCE: OnceLock<Fmu> = OnceLock::new();
/// Every FMU `cargo xtask dist` packs: the two above and the arc experiment's PlanarMotion and
/// ArcGuidance (docs/arc.md), for the model-independent checks of the layer.
pub fn every_model() -> [&'static Fmu; 4] {
    [plant(), controller(), MOTION.get_or_init(|| load("PlanarMotion")), GUIDANCE.get_or_init(|| load("ArcGuidance"))]
}

impl Fmu {
    pub fn var(&self, name: &str) -> &Var {
        self.vars.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{}: no variable {name}", self.model))
    }
    pub fn vr(&self, name: &str) -> u32 {
        self.var(name).vr
    }
    pub fn vars_where(&self, f: impl Fn(&Var) -> bool) -> Vec<&Var> {
        self.vars.iter().filter(|v| f(v)).collect()
    }
    pub fn real_outputs(&self) -> Vec<u32> {
        self.vars_where(|v| v.ty == Ty::Real && v.is("output")).iter().map(|v| v.vr).collect()
    }
    pub fn first_input(&self) -> &Var {
        self.vars.iter().find(|v| v.ty == Ty::Real && v.is("input")).expect("an input")
    }
    pub fn first_output(&self) -> &Var {
        self.vars.iter().find(|v| v.ty == Ty::Real && v.is("output")).expect("an output")
    }
    /// The Integer parameter of each model (sleeve_model / law): fixed.
    pub fn integer_parameter(&self) -> &Var {
        self.vars.iter().find(|v| v.ty == Ty::Integer && v.is("parameter")).expect("an Integer parameter")
    }
    pub fn n_vars(&self) -> u32 {
        self.vars.len() as u32
    }
    pub fn is_plant(&self) -> bool {
        self.model == "SphericalRobot"
    }

    pub fn instance(&'static self, name: &str) -> Instance {
        Instance::new(self, name, true)
    }

    /// A Model Exchange instance (the FMU must declare `<ModelExchange>`).
    pub fn me_instance(&'static self, name: &str) -> Instance {
        let cname = CString::new(name).unwrap();
        match self.instantiate_raw(Some(&cname), MODEL_EXCHANGE, Some(&self.guid_c), true, true, true) {
            Ok(i) => i,
            Err(sink) => panic!("{}: fmi2Instantiate({name}, ModelExchange) returned NULL: {:?}", self.model, sink.all()),
        }
    }

    /// fmi2Instantiate with the given arguments: the instance, or (NULL returned) the log of the
    /// refused call.
    pub fn instantiate_raw(
        &'static self,
        name: Option<&CStr>,
        fmu_type: c_int,
        guid: Option<&CStr>,
        with_functions: bool,
        with_logger: bool,
        logging_on: bool,
    ) -> Result<Instance, Box<LogSink>> {
        let sink = Box::new(LogSink::default());
        let callbacks = Box::new(CallbackFunctions {
            logger: if with_logger { Some(record_log) } else { None },
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*sink as *const LogSink as *mut c_void,
        });
        let res = c"file:///nonexistent/resources";
        // SAFETY: every pointer is NULL or valid for the call; the callbacks outlive the component.
        let c = unsafe {
            (self.api.instantiate)(
                name.map_or(std::ptr::null(), |n| n.as_ptr()),
                fmu_type,
                guid.map_or(std::ptr::null(), |g| g.as_ptr()),
                res.as_ptr(),
                if with_functions { &*callbacks } else { std::ptr::null() },
                0,
                logging_on as c_int,
            )
        };
        if c.is_null() {
            return Err(sink);
        }
        Ok(Instance {
            fmu: self,
            c,
            name: name.map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
            sink,
            _callbacks: callbacks,
        })
    }
}

// ---- logging --------------------------------------------------------------------------------

#[derive(Debug, Clone)]
pub struct LogEntry {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub format: String,
    pub message: String,
    /// Raw byte length of the message (before lossy UTF-8 conversion).
    pub len: usize,
}

#[derive(Default)]
pub struct LogSink {
    pub entries: Mutex<Vec<LogEntry>>,
}

impl LogSink {
    pub fn all(&self) -> Vec<LogEntry> {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
    pub fn len(&self) -> usize {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).len()
    }
    pub fn take(&self) -> Vec<LogEntry> {
        std::mem::take(&mut *self.entries.lock().unwrap_or_else(|e| e.into_inner()))
    }
    pub fn since(&self, n: usize) -> Vec<LogEntry> {
        self.entries.lock().unwrap_or_else(|e| e.into_inner())[n..].to_vec()
    }
}

unsafe fn text(p: *const c_char) -> (String, usize) {
    if p.is_null() {
        ("<NULL>".into(), 0)
    } else {
        let c = CStr::from_ptr(p);
        (c.to_string_lossy().into_owned(), c.to_bytes().len())
    }
}

/// The logger callback: records into the [`LogSink`] behind componentEnvironment. Never panics
/// (a panic here would abort the process).
pub unsafe extern "C" fn record_log(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    format: *const c_char,
    arg: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        let sink = &*(env as *const LogSink);
        let (format, _) = text(format);
        // Only read the variadic argument when the format says there is exactly one string.
        let (message, len) = if format == "%s" { text(arg) } else { (format.clone(), format.len()) };
        let entry = LogEntry { instance: text(instance).0, status, category: text(category).0, format, message, len };
        sink.entries.lock().unwrap_or_else(|e| e.into_inner()).push(entry);
    });
}

// ---- an instance ----------------------------------------------------------------------------

/// One component of an FMU with its own log. Freed on drop.
pub struct Instance {
    pub fmu: &'static Fmu,
    pub c: Component,
    pub name: String,
    pub sink: Box<LogSink>,
    _callbacks: Box<CallbackFunctions>,
}

// SAFETY: an FMU component may be used from any one thread at a time (FMI 2.0 section 2.1.5);
// Instance is moved, never shared.
unsafe impl Send for Instance {}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: a live component of this library.
            unsafe { (self.fmu.api.free_instance)(self.c) };
            self.c = std::ptr::null_mut();
        }
        if !std::thread::panicking() {
            check_log_invariants(self.fmu, &self.name, &self.sink.all());
        }
    }
}

/// What every message must satisfy, checked when an instance is dropped.
pub fn check_log_invariants(fmu: &Fmu, name: &str, entries: &[LogEntry]) {
    for e in entries {
        assert!(e.len <= MAX_MESSAGE, "{}: message of {} bytes > {MAX_MESSAGE}: {:?}", fmu.model, e.len, e.message);
        assert_eq!(e.format, "%s", "{}: logger format must be \"%s\": {e:?}", fmu.model);
        assert!((0..=4).contains(&e.status), "{}: logged status {}: {e:?}", fmu.model, e.status);
        assert!(fmu.categories.contains(&e.category), "{}: undeclared category {:?}", fmu.model, e.category);
        // The FMU may cut a very long instance name, but never a short one.
        let cut = e.instance.len() >= 100 && name.len() > e.instance.len() && name.starts_with(&e.instance);
        assert!(e.instance == name || cut, "{}: message logged under another instance name: {e:?}", fmu.model);
        let expected_cat = match e.status {
            ERROR => Some("logStatusError"),
            DISCARD => Some("logStatusDiscard"),
            WARNING => Some("logStatusWarning"),
            _ => None,
        };
        if let Some(cat) = expected_cat {
            assert_eq!(e.category, cat, "{}: {e:?}", fmu.model);
        }
    }
}

impl Instance {
    pub fn new(fmu: &'static Fmu, name: &str, logging_on: bool) -> Instance {
        let cname = CString::new(name).unwrap();
        match fmu.instantiate_raw(Some(&cname), CO_SIMULATION, Some(&fmu.guid_c), true, true, logging_on) {
            Ok(i) => i,
            Err(sink) => panic!("{}: fmi2Instantiate({name}) returned NULL: {:?}", fmu.model, sink.all()),
        }
    }

    pub fn api(&self) -> &Api {
        &self.fmu.api
    }
    pub fn logs(&self) -> Vec<LogEntry> {
        self.sink.all()
    }
    pub fn clear_logs(&self) {
        self.sink.take();
    }
    pub fn log_len(&self) -> usize {
        self.sink.len()
    }

    /// Asserts that a message with this status, naming `func` and logged under this instance's
    /// name, was logged since log index `from`.
    pub fn assert_logged_since(&self, from: usize, status: Status, func: &str) {
        let since = self.sink.since(from);
        assert!(
            since.iter().any(|e| e.status == status && e.message.contains(func) && e.instance == self.name),
            "{}: expected a {} message naming {func} under instance {:?}; got {since:#?}",
            self.fmu.model,
            status_name(status),
            self.name
        );
    }

    pub fn setup(&self, start: f64) -> Status {
        unsafe { (self.api().setup_experiment)(self.c, 0, 0.0, start, 0, 0.0) }
    }
    pub fn enter_init(&self) -> Status {
        unsafe { (self.api().enter_initialization_mode)(self.c) }
    }
    pub fn exit_init(&self) -> Status {
        unsafe { (self.api().exit_initialization_mode)(self.c) }
    }
    /// setup(0), enter, exit; all must be fmi2OK.
    pub fn init(&self) {
        assert_eq!(self.setup(0.0), OK, "{}: setup {:?}", self.fmu.model, self.logs());
        assert_eq!(self.enter_init(), OK, "{}: enter {:?}", self.fmu.model, self.logs());
        assert_eq!(self.exit_init(), OK, "{}: exit {:?}", self.fmu.model, self.logs());
    }
    pub fn terminate(&self) -> Status {
        unsafe { (self.api().terminate)(self.c) }
    }
    pub fn reset(&self) -> Status {
        unsafe { (self.api().reset)(self.c) }
    }
    pub fn do_step(&self, t: f64, h: f64) -> Status {
        unsafe { (self.api().do_step)(self.c, t, h, 1) }
    }
    pub fn get_real(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut out = vec![f64::from_bits(0x7ff8_dead_beef_0001); vrs.len()];
        let s = unsafe { (self.api().get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    /// GetReal that must succeed.
    pub fn reals(&self, vrs: &[u32]) -> Vec<f64> {
        let (s, v) = self.get_real(vrs);
        assert_eq!(s, OK, "{}: fmi2GetReal({vrs:?}): {:?}", self.fmu.model, self.logs());
        v
    }
    pub fn real(&self, vr: u32) -> f64 {
        self.reals(&[vr])[0]
    }
    pub fn set_real(&self, vrs: &[u32], vals: &[f64]) -> Status {
        assert_eq!(vrs.len(), vals.len());
        unsafe { (self.api().set_real)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_integer(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut out = vec![i32::MIN; vrs.len()];
        let s = unsafe { (self.api().get_integer)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn set_integer(&self, vrs: &[u32], vals: &[i32]) -> Status {
        assert_eq!(vrs.len(), vals.len());
        unsafe { (self.api().set_integer)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_boolean(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut out = vec![-7; vrs.len()];
        let s = unsafe { (self.api().get_boolean)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn set_boolean(&self, vrs: &[u32], vals: &[i32]) -> Status {
        unsafe { (self.api().set_boolean)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_string(&self, vrs: &[u32]) -> Status {
        let mut out = vec![std::ptr::null(); vrs.len()];
        unsafe { (self.api().get_string)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }
    pub fn set_string(&self, vrs: &[u32]) -> Status {
        let vals = vec![c"x".as_ptr(); vrs.len()];
        unsafe { (self.api().set_string)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Status {
        let owned: Vec<CString> = categories.iter().map(|c| CString::new(*c).unwrap()).collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        let p = if ptrs.is_empty() { std::ptr::null() } else { ptrs.as_ptr() };
        unsafe { (self.api().set_debug_logging)(self.c, on as c_int, ptrs.len(), p) }
    }

    pub fn get_state(&self, slot: &mut FmuState) -> Status {
        unsafe { (self.api().get_fmu_state)(self.c, slot) }
    }
    /// A new FMU state (fmi2GetFMUstate into a NULL slot); must succeed.
    pub fn new_state(&self) -> FmuState {
        let mut s: FmuState = std::ptr::null_mut();
        assert_eq!(self.get_state(&mut s), OK, "{}: fmi2GetFMUstate: {:?}", self.fmu.model, self.logs());
        assert!(!s.is_null());
        s
    }
    pub fn set_state(&self, s: FmuState) -> Status {
        unsafe { (self.api().set_fmu_state)(self.c, s) }
    }
    pub fn free_state(&self, slot: &mut FmuState) -> Status {
        unsafe { (self.api().free_fmu_state)(self.c, slot) }
    }
    pub fn state_size(&self, s: FmuState) -> (Status, usize) {
        let mut n = usize::MAX;
        let st = unsafe { (self.api().serialized_fmu_state_size)(self.c, s, &mut n) };
        (st, n)
    }
    pub fn serialize_into(&self, s: FmuState, buf: &mut [u8]) -> Status {
        unsafe { (self.api().serialize_fmu_state)(self.c, s, buf.as_mut_ptr() as *mut c_char, buf.len()) }
    }
    /// Size + serialize; must succeed.
    pub fn serialize(&self, s: FmuState) -> Vec<u8> {
        let (st, n) = self.state_size(s);
        assert_eq!(st, OK, "{}: fmi2SerializedFMUstateSize: {:?}", self.fmu.model, self.logs());
        let mut buf = vec![0u8; n];
        assert_eq!(self.serialize_into(s, &mut buf), OK, "{}: fmi2SerializeFMUstate: {:?}", self.fmu.model, self.logs());
        buf
    }
    pub fn deserialize(&self, bytes: &[u8], slot: &mut FmuState) -> Status {
        unsafe { (self.api().deserialize_fmu_state)(self.c, bytes.as_ptr() as *const c_char, bytes.len(), slot) }
    }

    pub fn get_status(&self, kind: c_int) -> (Status, c_int) {
        let mut v = -1;
        (unsafe { (self.api().get_status)(self.c, kind, &mut v) }, v)
    }
    pub fn get_real_status(&self, kind: c_int) -> (Status, f64) {
        let mut v = f64::NAN;
        (unsafe { (self.api().get_real_status)(self.c, kind, &mut v) }, v)
    }
    pub fn get_integer_status(&self, kind: c_int) -> (Status, c_int) {
        let mut v = -1;
        (unsafe { (self.api().get_integer_status)(self.c, kind, &mut v) }, v)
    }
    pub fn get_boolean_status(&self, kind: c_int) -> (Status, c_int) {
        let mut v = -1;
        (unsafe { (self.api().get_boolean_status)(self.c, kind, &mut v) }, v)
    }
    pub fn get_string_status(&self, kind: c_int) -> (Status, *const c_char) {
        let mut v = std::ptr::null();
        (unsafe { (self.api().get_string_status)(self.c, kind, &mut v) }, v)
    }
    pub fn get_directional_derivative(&self) -> Status {
        let unknown = [self.fmu.first_output().vr];
        let known = [self.fmu.first_input().vr];
        let dk = [1.0];
        let mut du = [0.0];
        unsafe { (self.api().get_directional_derivative)(self.c, unknown.as_ptr(), 1, known.as_ptr(), 1, dk.as_ptr(), du.as_mut_ptr()) }
    }
    pub fn set_real_input_derivatives(&self) -> Status {
        let vr = [self.fmu.first_input().vr];
        let order = [1];
        let v = [0.0];
        unsafe { (self.api().set_real_input_derivatives)(self.c, vr.as_ptr(), 1, order.as_ptr(), v.as_ptr()) }
    }
    pub fn get_real_output_derivatives(&self) -> Status {
        let vr = [self.fmu.first_output().vr];
        let order = [1];
        let mut v = [0.0];
        unsafe { (self.api().get_real_output_derivatives)(self.c, vr.as_ptr(), 1, order.as_ptr(), v.as_mut_ptr()) }
    }
    pub fn cancel_step(&self) -> Status {
        unsafe { (self.api().cancel_step)(self.c) }
    }

    // ---- Model Exchange ---------------------------------------------------------------------

    pub fn me_api(&self) -> &MeApi {
        self.fmu.me.as_ref().expect("an FMU with Model Exchange")
    }
    pub fn enter_event_mode(&self) -> Status {
        unsafe { (self.me_api().enter_event_mode)(self.c) }
    }
    pub fn new_discrete_states(&self) -> (Status, EventInfo) {
        let mut info = EventInfo { terminate_simulation: 7, ..Default::default() };
        let s = unsafe { (self.me_api().new_discrete_states)(self.c, &mut info) };
        (s, info)
    }
    pub fn enter_continuous_time_mode(&self) -> Status {
        unsafe { (self.me_api().enter_continuous_time_mode)(self.c) }
    }
    pub fn completed_integrator_step(&self) -> (Status, c_int, c_int) {
        let (mut e, mut t) = (7, 7);
        let s = unsafe { (self.me_api().completed_integrator_step)(self.c, 1, &mut e, &mut t) };
        (s, e, t)
    }
    pub fn set_time(&self, t: f64) -> Status {
        unsafe { (self.me_api().set_time)(self.c, t) }
    }
    pub fn set_states(&self, x: &[f64]) -> Status {
        unsafe { (self.me_api().set_continuous_states)(self.c, x.as_ptr(), x.len()) }
    }
    fn me_get(&self, f: unsafe extern "C" fn(Component, *mut f64, usize) -> Status, n: usize) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; n];
        let s = unsafe { f(self.c, out.as_mut_ptr(), n) };
        (s, out)
    }
    pub fn get_derivatives(&self) -> (Status, Vec<f64>) {
        self.me_get(self.me_api().get_derivatives, self.fmu.states.len())
    }
    pub fn get_event_indicators(&self) -> (Status, Vec<f64>) {
        self.me_get(self.me_api().get_event_indicators, self.fmu.n_event_indicators)
    }
    pub fn get_states(&self) -> (Status, Vec<f64>) {
        self.me_get(self.me_api().get_continuous_states, self.fmu.states.len())
    }
    pub fn get_nominals(&self) -> (Status, Vec<f64>) {
        self.me_get(self.me_api().get_nominals_of_continuous_states, self.fmu.states.len())
    }
    /// Model Exchange: setup(0), enter, exit (now in event mode), fmi2NewDiscreteStates, enter
    /// continuous-time mode; all must be fmi2OK.
    pub fn me_init(&self) {
        self.init();
        let (s, info) = self.new_discrete_states();
        assert_eq!((s, info.terminate_simulation), (OK, 0), "{}: {:?}", self.fmu.model, self.logs());
        assert_eq!(self.enter_continuous_time_mode(), OK, "{}: {:?}", self.fmu.model, self.logs());
    }
}

// ---- a closed loop through the C ABI --------------------------------------------------------

/// Plant outputs fed to the controller inputs of the same name.
pub const FEEDBACK: [&str; 7] = ["phi", "theta", "psi", "p", "q", "r", "alpha"];
pub const TORQUES: [&str; 2] = ["tau1", "tau2"];

/// The plant and the controller coupled at communication points, as a master does it.
pub struct Loop {
    pub plant: Instance,
    pub ctrl: Instance,
    pub t: f64,
    fb_out: Vec<u32>,
    fb_in: Vec<u32>,
    tau_out: Vec<u32>,
    tau_in: Vec<u32>,
    rec_plant: Vec<u32>,
    rec_ctrl: Vec<u32>,
}

impl Loop {
    /// Two initialized instances (names `<tag>-plant`, `<tag>-ctrl`); `setup` may set parameters
    /// or references before initialization.
    pub fn new(tag: &str) -> Loop {
        Loop::with(tag, |_, _| {})
    }

    /// As [`Loop::new`], with `setup(plant, controller)` called before initialization.
    pub fn with(tag: &str, setup: impl FnOnce(&Instance, &Instance)) -> Loop {
        let (p, c) = (plant(), controller());
        let l = Loop {
            plant: p.instance(&format!("{tag}-plant")),
            ctrl: c.instance(&format!("{tag}-ctrl")),
            t: 0.0,
            fb_out: FEEDBACK.iter().map(|n| p.vr(n)).collect(),
            fb_in: FEEDBACK.iter().map(|n| c.vr(n)).collect(),
            tau_out: TORQUES.iter().map(|n| c.vr(n)).collect(),
            tau_in: TORQUES.iter().map(|n| p.vr(n)).collect(),
            rec_plant: p.real_outputs(),
            rec_ctrl: c.real_outputs(),
        };
        setup(&l.plant, &l.ctrl);
        l.init();
        l
    }

    pub fn init(&self) {
        self.plant.init();
        self.ctrl.init();
    }

    /// Both back to instantiated (fmi2Reset) and initialized again.
    pub fn reset(&mut self) {
        assert_eq!(self.plant.reset(), OK);
        assert_eq!(self.ctrl.reset(), OK);
        self.t = 0.0;
        self.init();
    }

    /// One communication step of h; returns the bits of all Real outputs of both FMUs at the new
    /// communication point.
    pub fn step(&mut self, h: f64) -> Vec<u64> {
        let y = self.plant.reals(&self.fb_out);
        assert_eq!(self.ctrl.set_real(&self.fb_in, &y), OK, "controller inputs {y:?}: {:?}", self.ctrl.logs());
        let u = self.ctrl.reals(&self.tau_out);
        assert_eq!(self.plant.set_real(&self.tau_in, &u), OK, "plant torques {u:?}: {:?}", self.plant.logs());
        assert_eq!(self.plant.do_step(self.t, h), OK, "plant doStep at {}: {:?}", self.t, self.plant.logs());
        assert_eq!(self.ctrl.do_step(self.t, h), OK, "controller doStep at {}: {:?}", self.t, self.ctrl.logs());
        // The next time as the FMU computes it (t + h), so that currentCommunicationPoint matches.
        self.t += h;
        self.outputs()
    }

    pub fn outputs(&self) -> Vec<u64> {
        let mut bits: Vec<u64> = self.plant.reals(&self.rec_plant).iter().map(|x| x.to_bits()).collect();
        bits.extend(self.ctrl.reals(&self.rec_ctrl).iter().map(|x| x.to_bits()));
        for b in &bits {
            assert!(f64::from_bits(*b).is_finite(), "non-finite output at t = {}", self.t);
        }
        bits
    }

    /// `n` steps of h; the output bits after each.
    pub fn run(&mut self, n: usize, h: f64) -> Vec<Vec<u64>> {
        (0..n).map(|_| self.step(h)).collect()
    }

    /// Restores serialized states of both instances (fmi2DeSerializeFMUstate + fmi2SetFMUstate)
    /// taken at time `t`; returns the two states, for the caller to free.
    pub fn restore(&mut self, plant: &[u8], ctrl: &[u8], t: f64) -> (FmuState, FmuState) {
        let (mut sp, mut sc) = (std::ptr::null_mut(), std::ptr::null_mut());
        assert_eq!(self.plant.deserialize(plant, &mut sp), OK, "{:?}", self.plant.logs());
        assert_eq!(self.ctrl.deserialize(ctrl, &mut sc), OK, "{:?}", self.ctrl.logs());
        assert_eq!(self.plant.set_state(sp), OK);
        assert_eq!(self.ctrl.set_state(sc), OK);
        self.t = t;
        (sp, sc)
    }
}

/// Reads VmRSS (resident set size) of this process in KiB.
pub fn rss_kib() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    s.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS")
}

/// A small deterministic generator (xorshift64*), so runs are reproducible from a seed.
pub struct Rng(pub u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    pub fn chance(&mut self, percent: u64) -> bool {
        self.below(100) < percent
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len() as u64) as usize]
    }
}
