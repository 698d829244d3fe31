//! The FMI 2.0 C functions, generic over the model. [`export_fmi2!`] instantiates them with
//! `#[no_mangle]` in a cdylib. Each one checks its pointers, catches any panic (none crosses the
//! C ABI) and hands a checked call to the core's [`Instance`].

use super::types::*;
use crate::fmi::core::ffi::{self, slice, slice_mut};
use crate::fmi::core::instance::Instance;
use crate::fmi::core::logger::{Logger, Sink};
use crate::fmi::core::me::MeHooks;
use crate::fmi::core::model::{CoSimulation, EventUpdate, Model};
use crate::fmi::core::state::{Interface, Op, Status, Version};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs `f` on the instance behind `c` (the core's guarded entry, FMI 2.0 tag).
///
/// # Safety
/// `c` must be NULL or a pointer returned by this library's fmi2Instantiate and not yet freed.
pub unsafe fn guarded<M: Model>(c: fmi2Component, func: &'static str, f: impl FnOnce(&mut Instance<M>) -> Status) -> fmi2Status {
    ffi::guarded(c, Version::Fmi2, func, f).into()
}

fn null_array<M: Model>(inst: &mut Instance<M>, func: &str, n: usize) -> Status {
    inst.fail(format_args!("{func}: NULL array with n = {n}"))
}

pub fn get_types_platform() -> fmi2String {
    FMI2_TYPES_PLATFORM.as_ptr() as fmi2String
}

pub fn get_version() -> fmi2String {
    FMI2_VERSION.as_ptr() as fmi2String
}

/// `me`: the model's Model Exchange functions if this library exports Model Exchange (then
/// fmuType may be either), None for Co-Simulation only.
///
/// # Safety
/// Pointers as the FMI 2.0 standard defines them (each may be NULL; strings NUL-terminated).
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
    me: Option<MeHooks<M>>,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let functions = functions.as_ref()?;
        let sink = match functions.logger {
            Some(cb) => Sink::Fmi2(cb, functions.componentEnvironment),
            None => Sink::None,
        };
        let log = Logger::new(sink, instance_name, M::DESCRIPTION.log_categories, logging_on != 0);
        const F: &str = "fmi2Instantiate";
        let interface = match fmu_type {
            t if t == fmi2CoSimulation => Interface::CoSimulation,
            t if t == fmi2ModelExchange && me.is_some() => Interface::ModelExchange,
            _ => {
                let supported = if me.is_some() { "Model Exchange (0) and Co-Simulation (1)" } else { "Co-Simulation (1) only" };
                log.error(format_args!("{F}: fmuType {fmu_type}: this FMU supports {supported}"));
                return None;
            }
        };
        let c = ffi::instantiate::<M>(log, Version::Fmi2, F, instance_name, guid, "fmuGUID", interface, me);
        (!c.is_null()).then_some(c)
    }));
    result.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` NULL or a live component of this library.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    ffi::free::<M>(c, Version::Fmi2, "fmi2FreeInstance")
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    ffi::set_debug_logging::<M>(c, Version::Fmi2, "fmi2SetDebugLogging", on != 0, n, categories).into()
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    guarded::<M>(c, "fmi2SetupExperiment", |inst| {
        inst.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start,
            (stop_defined != 0).then_some(stop),
        )
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, "fmi2EnterInitializationMode", |i| i.enter_initialization_mode())
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode())
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, "fmi2Terminate", |i| i.terminate())
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, "fmi2Reset", |i| i.reset())
}

macro_rules! getter {
    ($name:ident, $func:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// FMI 2.0 pointer rules: `vr` and `value` hold `nvr` elements.
        pub unsafe fn $name<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *mut $t) -> fmi2Status {
            guarded::<M>(c, $func, |inst| match (slice(vr, nvr), slice_mut(value, nvr)) {
                (Some(vr), Some(value)) => inst.$method(vr, value),
                _ => null_array(inst, $func, nvr),
            })
        }
    };
}
macro_rules! setter {
    ($name:ident, $func:literal, $t:ty, $method:ident) => {
        /// # Safety
        /// FMI 2.0 pointer rules: `vr` and `value` hold `nvr` elements.
        pub unsafe fn $name<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *const $t) -> fmi2Status {
            guarded::<M>(c, $func, |inst| match (slice(vr, nvr), slice(value, nvr)) {
                (Some(vr), Some(value)) => inst.$method(vr, value),
                _ => null_array(inst, $func, nvr),
            })
        }
    };
}
getter!(get_real, "fmi2GetReal", f64, get_real);
getter!(get_integer, "fmi2GetInteger", i32, get_integer);
getter!(get_boolean, "fmi2GetBoolean", i32, get_boolean);
setter!(set_real, "fmi2SetReal", f64, set_real);
setter!(set_integer, "fmi2SetInteger", i32, set_integer);
setter!(set_boolean, "fmi2SetBoolean", i32, set_boolean);

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_string<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *mut fmi2String) -> fmi2Status {
    guarded::<M>(c, "fmi2GetString", |inst| match (slice(vr, nvr), slice_mut(value, nvr)) {
        (Some(vr), Some(_)) => inst.none_of_type(Op::GetString, "String", vr),
        _ => null_array(inst, "fmi2GetString", nvr),
    })
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_string<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *const fmi2String) -> fmi2Status {
    guarded::<M>(c, "fmi2SetString", |inst| match (slice(vr, nvr), slice(value, nvr)) {
        (Some(vr), Some(_)) => inst.none_of_type(Op::SetString, "String", vr),
        _ => null_array(inst, "fmi2SetString", nvr),
    })
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    ffi::get_fmu_state::<M>(c, Version::Fmi2, "fmi2GetFMUstate", state).into()
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    ffi::set_fmu_state::<M>(c, Version::Fmi2, "fmi2SetFMUstate", state).into()
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    ffi::free_fmu_state::<M>(c, Version::Fmi2, "fmi2FreeFMUstate", state).into()
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn serialized_fmu_state_size<M: Model>(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    ffi::serialized_fmu_state_size::<M>(c, Version::Fmi2, "fmi2SerializedFMUstateSize", state, size).into()
}
/// # Safety
/// FMI 2.0 pointer rules: `buf` holds `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate, buf: *mut fmi2Byte, size: usize) -> fmi2Status {
    ffi::serialize_fmu_state::<M>(c, Version::Fmi2, "fmi2SerializeFMUstate", state, buf as *mut u8, size).into()
}
/// # Safety
/// FMI 2.0 pointer rules: `buf` holds `size` bytes.
pub unsafe fn deserialize_fmu_state<M: Model>(c: fmi2Component, buf: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status {
    ffi::deserialize_fmu_state::<M>(c, Version::Fmi2, "fmi2DeSerializeFMUstate", buf as *const u8, size, state).into()
}

/// Functions this FMU does not provide (the XML says so): Status::Error, with the reason.
///
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn unsupported<M: Model>(c: fmi2Component, op: Op, why: &'static str) -> fmi2Status {
    ffi::unsupported::<M>(c, Version::Fmi2, op, why).into()
}

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn do_step<M: CoSimulation>(c: fmi2Component, t: f64, h: f64, _no_prior: fmi2Boolean) -> fmi2Status {
    guarded::<M>(c, "fmi2DoStep", |inst| inst.do_step(t, h))
}

fn no_status<M: Model>(inst: &mut Instance<M>, func: &str, kind: fmi2StatusKind) -> Status {
    // FMI 2.0 section 4.2.3: a status the FMU does not provide yields Status::Discard.
    inst.log.discard(format_args!(
        "{func}: status kind {kind} is not available (doStep never returns fmi2Pending)"
    ));
    Status::Discard
}

macro_rules! status_getter {
    ($name:ident, $func:literal, $op:ident, $t:ty, |$inst:ident, $kind:ident| $body:expr) => {
        /// # Safety
        /// FMI 2.0 pointer rules.
        pub unsafe fn $name<M: Model>(c: fmi2Component, $kind: fmi2StatusKind, value: *mut $t) -> fmi2Status {
            guarded::<M>(c, $func, |$inst| {
                if !$inst.check(Op::$op) {
                    return Status::Error;
                }
                let Some(value) = value.as_mut() else {
                    return $inst.fail(format_args!("{}: value is NULL", $func));
                };
                match $body {
                    Some(v) => {
                        *value = v;
                        Status::Ok
                    }
                    None => no_status($inst, $func, $kind),
                }
            })
        }
    };
}
status_getter!(get_status, "fmi2GetStatus", GetStatus, fmi2Status, |inst, kind| { let _ = (&inst, kind); None::<fmi2Status> });
status_getter!(get_real_status, "fmi2GetRealStatus", GetRealStatus, f64, |inst, kind| (kind == fmi2LastSuccessfulTime).then(|| inst.time()));
status_getter!(get_integer_status, "fmi2GetIntegerStatus", GetIntegerStatus, i32, |inst, kind| { let _ = (&inst, kind); None::<i32> });
status_getter!(get_boolean_status, "fmi2GetBooleanStatus", GetBooleanStatus, i32, |inst, kind| (kind == fmi2Terminated).then_some(fmi2False));
status_getter!(get_string_status, "fmi2GetStringStatus", GetStringStatus, fmi2String, |inst, kind| { let _ = (&inst, kind); None::<fmi2String> });

// ---- Model Exchange ---------------------------------------------------------------------------

/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, "fmi2EnterEventMode", |i| i.enter_event_mode())
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn new_discrete_states<M: Model>(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
    guarded::<M>(c, "fmi2NewDiscreteStates", |inst| {
        let Some(info) = info.as_mut() else {
            return inst.fail(format_args!("fmi2NewDiscreteStates: fmi2EventInfo is NULL"));
        };
        let mut u = EventUpdate::default();
        let s = inst.new_discrete_states(&mut u);
        if s == Status::Ok {
            *info = fmi2EventInfo {
                newDiscreteStatesNeeded: fmi2False,
                terminateSimulation: u.terminate as fmi2Boolean,
                nominalsOfContinuousStatesChanged: fmi2False,
                valuesOfContinuousStatesChanged: fmi2False,
                nextEventTimeDefined: fmi2False,
                nextEventTime: 0.0,
            };
        }
        s
    })
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    guarded::<M>(c, "fmi2EnterContinuousTimeMode", |i| i.enter_continuous_time_mode())
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    ffi::completed_integrator_step::<M, _>(c, Version::Fmi2, "fmi2CompletedIntegratorStep", enter_event_mode, terminate).into()
}
/// # Safety
/// FMI 2.0 pointer rules.
pub unsafe fn set_time<M: Model>(c: fmi2Component, t: f64) -> fmi2Status {
    guarded::<M>(c, "fmi2SetTime", |i| i.set_time(t))
}
/// # Safety
/// FMI 2.0 pointer rules: `x` holds `nx` elements.
pub unsafe fn set_continuous_states<M: Model>(c: fmi2Component, x: *const f64, nx: usize) -> fmi2Status {
    ffi::with_array::<M, f64>(c, Version::Fmi2, "fmi2SetContinuousStates", x as *mut f64, nx, |inst, x| inst.set_continuous_states(x)).into()
}
macro_rules! me_getter {
    ($name:ident, $func:literal, $method:ident) => {
        /// # Safety
        /// FMI 2.0 pointer rules: the array holds `n` elements.
        pub unsafe fn $name<M: Model>(c: fmi2Component, out: *mut f64, n: usize) -> fmi2Status {
            ffi::with_array::<M, f64>(c, Version::Fmi2, $func, out, n, |inst, out| inst.$method(out)).into()
        }
    };
}
me_getter!(get_derivatives, "fmi2GetDerivatives", get_derivatives);
me_getter!(get_event_indicators, "fmi2GetEventIndicators", get_event_indicators);
me_getter!(get_continuous_states, "fmi2GetContinuousStates", get_continuous_states);
me_getter!(get_nominals_of_continuous_states, "fmi2GetNominalsOfContinuousStates", get_nominals);

/// Exports the whole FMI 2.0 Co-Simulation function set of a [`CoSimulation`](crate::fmi::CoSimulation) model
/// from a cdylib: `spherical_hsmc::export_fmi2!(MyModel);`. With `, me` the model is also a
/// [`ModelExchange`](crate::fmi::ModelExchange) one and the Model Exchange functions are exported
/// as well (one library, both interfaces, as the XML's `<ModelExchange>` and `<CoSimulation>`
/// share the modelIdentifier): `spherical_hsmc::export_fmi2!(MyModel, me);`
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        $crate::export_fmi2!(@cs $model, None);
    };
    ($model:ty, me) => {
        $crate::export_fmi2!(@cs $model, Some($crate::fmi::core::me::MeHooks::<$model>::of()));
        const _: () = {
            use $crate::fmi::fmi2::abi as a;
            use $crate::fmi::fmi2::types::*;
            type M = $model;
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status { a::enter_event_mode::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status { a::new_discrete_states::<M>(c, info) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status { a::enter_continuous_time_mode::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(c: fmi2Component, no_prior: fmi2Boolean, enter: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean) -> fmi2Status { a::completed_integrator_step::<M>(c, no_prior, enter, terminate) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status { a::set_time::<M>(c, t) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status { a::set_continuous_states::<M>(c, x, nx) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status { a::get_derivatives::<M>(c, dx, nx) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(c: fmi2Component, z: *mut fmi2Real, nz: usize) -> fmi2Status { a::get_event_indicators::<M>(c, z, nz) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status { a::get_continuous_states::<M>(c, x, nx) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
                a::get_nominals_of_continuous_states::<M>(c, x, nx)
            }
        };
    };
    (@cs $model:ty, $me:expr) => {
        const _: () = {
            use $crate::fmi::fmi2::abi as a;
            use $crate::fmi::core::state::Op;
            use $crate::fmi::fmi2::types::*;
            type M = $model;
            const NO_DIRECTIONAL: &str = "providesDirectionalDerivative is false";
            const NO_DERIVATIVES: &str = "canInterpolateInputs is false and maxOutputDerivativeOrder is 0";

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String { a::get_types_platform() }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> fmi2String { a::get_version() }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(c: fmi2Component, on: fmi2Boolean, n: usize, cats: *const fmi2String) -> fmi2Status {
                a::set_debug_logging::<M>(c, on, n, cats)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(name: fmi2String, ty: fmi2Type, guid: fmi2String, res: fmi2String,
                f: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging: fmi2Boolean) -> fmi2Component {
                a::instantiate::<M>(name, ty, guid, res, f, visible, logging, $me)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) { a::free_instance::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(c: fmi2Component, tol_defined: fmi2Boolean, tol: fmi2Real,
                start: fmi2Real, stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status {
                a::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status { a::enter_initialization_mode::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status { a::exit_initialization_mode::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status { a::terminate::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status { a::reset::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Real) -> fmi2Status { a::get_real::<M>(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status { a::get_integer::<M>(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status { a::get_boolean::<M>(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status { a::get_string::<M>(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Real) -> fmi2Status { a::set_real::<M>(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status { a::set_integer::<M>(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status { a::set_boolean::<M>(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status { a::set_string::<M>(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status { a::get_fmu_state::<M>(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status { a::set_fmu_state::<M>(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status { a::free_fmu_state::<M>(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status { a::serialized_fmu_state_size::<M>(c, s, size) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(c: fmi2Component, s: fmi2FMUstate, b: *mut fmi2Byte, size: usize) -> fmi2Status { a::serialize_fmu_state::<M>(c, s, b, size) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: fmi2Component, b: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status { a::deserialize_fmu_state::<M>(c, b, size, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(c: fmi2Component, _u: *const fmi2ValueReference, _nu: usize,
                _k: *const fmi2ValueReference, _nk: usize, _dk: *const fmi2Real, _du: *mut fmi2Real) -> fmi2Status {
                a::unsupported::<M>(c, Op::GetDirectionalDerivative, NO_DIRECTIONAL)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize,
                _o: *const fmi2Integer, _v: *const fmi2Real) -> fmi2Status {
                a::unsupported::<M>(c, Op::SetRealInputDerivatives, NO_DERIVATIVES)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize,
                _o: *const fmi2Integer, _v: *mut fmi2Real) -> fmi2Status {
                a::unsupported::<M>(c, Op::GetRealOutputDerivatives, NO_DERIVATIVES)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean) -> fmi2Status { a::do_step::<M>(c, t, h, no_prior) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                a::unsupported::<M>(c, Op::CancelStep, "doStep is synchronous and never returns fmi2Pending")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status { a::get_status::<M>(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status { a::get_real_status::<M>(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Integer) -> fmi2Status { a::get_integer_status::<M>(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status { a::get_boolean_status::<M>(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2String) -> fmi2Status { a::get_string_status::<M>(c, k, v) }
        };
    };
}
