//! The FMI 3.0 C functions, generic over the model. [`export_fmi3!`] instantiates them with
//! `#[no_mangle]` in a cdylib; their names differ from FMI 2.0's, so one library carries both
//! ABIs. Each one converts its C arguments and hands the call to the core (the same instance,
//! checks, state machine and FMU states as FMI 2.0); an FMI 2.0 instance pointer is refused (the
//! instance tag holds the version).
//!
//! Supported: Co-Simulation without event mode, and Model Exchange for models that have it;
//! Float64 and Int32 variables (FMI 2.0's Real and Integer, the same value references). The rest
//! (other types, clocks, configuration mode, directional derivatives, scheduled execution) is
//! refused with the reason.

use super::types::*;
use crate::fmi::core::ffi::{self, slice, slice_mut};
use crate::fmi::core::instance::Instance;
use crate::fmi::core::logger::{Logger, Sink};
use crate::fmi::core::me::MeHooks;
use crate::fmi::core::model::{CoSimulation, EventUpdate, Model};
use crate::fmi::core::state::{Interface, Op, Status, Version};
use std::panic::{catch_unwind, AssertUnwindSafe};

const V: Version = Version::Fmi3;

/// Runs `f` on the instance behind `c` (the core's guarded entry, FMI 3.0 tag).
///
/// # Safety
/// `c` must be NULL or a pointer returned by this library's fmi3Instantiate* and not yet freed.
pub unsafe fn guarded<M: Model>(c: fmi3Instance, func: &'static str, f: impl FnOnce(&mut Instance<M>) -> Status) -> fmi3Status {
    ffi::guarded(c, V, func, f).into()
}

pub fn get_version() -> fmi3String {
    FMI3_VERSION.as_ptr() as fmi3String
}

/// # Safety
/// Strings NULL or NUL-terminated; `log_message` the master's callback or NULL.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate<M: Model>(
    func: &'static str,
    name: fmi3String,
    token: fmi3String,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    interface: Interface,
    me: Option<MeHooks<M>>,
    refuse: Option<&str>,
) -> fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let sink = match log_message {
            Some(cb) => Sink::Fmi3(cb, env),
            None => Sink::None,
        };
        let log = Logger::new(sink, name, M::DESCRIPTION.log_categories, logging_on != 0);
        if let Some(why) = refuse {
            log.error(format_args!("{func}: {why}"));
            return std::ptr::null_mut();
        }
        ffi::instantiate::<M>(log, V, func, name, token, "instantiationToken", interface, me)
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// FMI 3.0 pointer rules.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate: *const fmi3ValueReference,
    _n_required_intermediate: usize,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
    me: Option<MeHooks<M>>,
) -> fmi3Instance {
    let refuse = (event_mode_used != 0).then_some("eventModeUsed: this FMU's Co-Simulation has no event mode (hasEventMode is false)");
    // `me` also serves Co-Simulation: the model's derivatives give the local derivative variables
    // when they are read.
    instantiate::<M>("fmi3InstantiateCoSimulation", name, token, logging_on, env, log_message, Interface::CoSimulation, me, refuse)
}

/// # Safety
/// FMI 3.0 pointer rules.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_model_exchange<M: Model>(
    name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    me: Option<MeHooks<M>>,
) -> fmi3Instance {
    instantiate::<M>("fmi3InstantiateModelExchange", name, token, logging_on, env, log_message, Interface::ModelExchange, me, None)
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn instantiate_scheduled_execution<M: Model>(name: fmi3String, logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback) -> fmi3Instance {
    let why = Some("scheduled execution is not supported (the XML declares no <ScheduledExecution>)");
    instantiate::<M>("fmi3InstantiateScheduledExecution", name, std::ptr::null(), logging_on, env, log_message, Interface::CoSimulation, None, why)
}

/// # Safety
/// `c` NULL or a live instance of this library.
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    ffi::free::<M>(c, V, "fmi3FreeInstance")
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_debug_logging<M: Model>(c: fmi3Instance, on: fmi3Boolean, n: usize, categories: *const fmi3String) -> fmi3Status {
    ffi::set_debug_logging::<M>(c, V, "fmi3SetDebugLogging", on != 0, n, categories).into()
}

/// fmi3EnterInitializationMode: FMI 2.0's fmi2SetupExperiment and fmi2EnterInitializationMode.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: f64,
    start: f64,
    stop_defined: fmi3Boolean,
    stop: f64,
) -> fmi3Status {
    guarded::<M>(c, "fmi3EnterInitializationMode", |inst| {
        if !inst.check(Op::EnterInitializationMode) {
            return Status::Error;
        }
        let s = inst.experiment("fmi3EnterInitializationMode", (tolerance_defined != 0).then_some(tolerance), start, (stop_defined != 0).then_some(stop));
        if s != Status::Ok {
            return s;
        }
        inst.enter_initialization_mode()
    })
}

macro_rules! simple {
    ($name:ident, $func:literal, $method:ident) => {
        /// # Safety
        /// FMI 3.0 pointer rules.
        pub unsafe fn $name<M: Model>(c: fmi3Instance) -> fmi3Status {
            guarded::<M>(c, $func, |i| i.$method())
        }
    };
}
simple!(exit_initialization_mode, "fmi3ExitInitializationMode", exit_initialization_mode);
simple!(terminate, "fmi3Terminate", terminate);
simple!(reset, "fmi3Reset", reset);
simple!(enter_event_mode, "fmi3EnterEventMode", enter_event_mode);
simple!(enter_continuous_time_mode, "fmi3EnterContinuousTimeMode", enter_continuous_time_mode);

/// The vr array and the value array, with FMI 3.0's nValues (scalars only here: nValues = nvr).
unsafe fn arrays<'a, M: Model, T>(inst: &mut Instance<M>, func: &str, vr: *const u32, nvr: usize, value: *mut T, n_values: usize) -> Result<(&'a [u32], &'a mut [T]), Status> {
    if n_values != nvr {
        return Err(inst.fail(format_args!("{func}: nValues {n_values} != nValueReferences {nvr} (this FMU has scalar variables only)")));
    }
    match (slice(vr, nvr), slice_mut(value, nvr)) {
        (Some(vr), Some(value)) => Ok((vr, value)),
        _ => Err(inst.fail(format_args!("{func}: NULL array with nValueReferences = {nvr}"))),
    }
}

/// # Safety
/// FMI 3.0 pointer rules: `vr` and `value` hold `nvr` and `n` elements.
pub unsafe fn get_float64<M: Model>(c: fmi3Instance, vr: *const u32, nvr: usize, value: *mut f64, n: usize) -> fmi3Status {
    guarded::<M>(c, "fmi3GetFloat64", |inst| match arrays(inst, "fmi3GetFloat64", vr, nvr, value, n) {
        Ok((vr, value)) => inst.get_real(vr, value),
        Err(s) => s,
    })
}
/// # Safety
/// As [`get_float64`].
pub unsafe fn get_int32<M: Model>(c: fmi3Instance, vr: *const u32, nvr: usize, value: *mut i32, n: usize) -> fmi3Status {
    guarded::<M>(c, "fmi3GetInt32", |inst| match arrays(inst, "fmi3GetInt32", vr, nvr, value, n) {
        Ok((vr, value)) => inst.get_integer(vr, value),
        Err(s) => s,
    })
}
/// # Safety
/// As [`get_float64`].
pub unsafe fn set_float64<M: Model>(c: fmi3Instance, vr: *const u32, nvr: usize, value: *const f64, n: usize) -> fmi3Status {
    guarded::<M>(c, "fmi3SetFloat64", |inst| match arrays(inst, "fmi3SetFloat64", vr, nvr, value as *mut f64, n) {
        Ok((vr, value)) => inst.set_real(vr, value),
        Err(s) => s,
    })
}
/// # Safety
/// As [`get_float64`].
pub unsafe fn set_int32<M: Model>(c: fmi3Instance, vr: *const u32, nvr: usize, value: *const i32, n: usize) -> fmi3Status {
    guarded::<M>(c, "fmi3SetInt32", |inst| match arrays(inst, "fmi3SetInt32", vr, nvr, value as *mut i32, n) {
        Ok((vr, value)) => inst.set_integer(vr, value),
        Err(s) => s,
    })
}
/// Types this FMU has no variables of (Float32, the other integer types, Boolean, String,
/// Binary): any value reference is unknown; none at all is fine.
///
/// # Safety
/// FMI 3.0 pointer rules: `vr` holds `nvr` elements.
pub unsafe fn no_variables<M: Model>(c: fmi3Instance, op: Op, ty: &'static str, vr: *const u32, nvr: usize) -> fmi3Status {
    let func = crate::fmi::core::state::rule(V, op).name;
    guarded::<M>(c, func, |inst| match slice(vr, nvr) {
        Some(vr) => inst.none_of_type(op, ty, vr),
        None => inst.fail(format_args!("{func}: NULL array with nValueReferences = {nvr}")),
    })
}

/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    ffi::get_fmu_state::<M>(c, V, "fmi3GetFMUState", state).into()
}
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    ffi::set_fmu_state::<M>(c, V, "fmi3SetFMUState", state).into()
}
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    ffi::free_fmu_state::<M>(c, V, "fmi3FreeFMUState", state).into()
}
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn serialized_fmu_state_size<M: Model>(c: fmi3Instance, state: fmi3FMUState, size: *mut usize) -> fmi3Status {
    ffi::serialized_fmu_state_size::<M>(c, V, "fmi3SerializedFMUStateSize", state, size).into()
}
/// # Safety
/// FMI 3.0 pointer rules: `buf` holds `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState, buf: *mut fmi3Byte, size: usize) -> fmi3Status {
    ffi::serialize_fmu_state::<M>(c, V, "fmi3SerializeFMUState", state, buf, size).into()
}
/// # Safety
/// FMI 3.0 pointer rules: `buf` holds `size` bytes.
pub unsafe fn deserialize_fmu_state<M: Model>(c: fmi3Instance, buf: *const fmi3Byte, size: usize, state: *mut fmi3FMUState) -> fmi3Status {
    ffi::deserialize_fmu_state::<M>(c, V, "fmi3DeserializeFMUState", buf, size, state).into()
}

/// Functions this FMU does not provide: an error, with the reason.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn unsupported<M: Model>(c: fmi3Instance, op: Op, why: &'static str) -> fmi3Status {
    ffi::unsupported::<M>(c, V, op, why).into()
}

/// # Safety
/// FMI 3.0 pointer rules: the output pointers NULL or valid.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: CoSimulation>(
    c: fmi3Instance,
    t: f64,
    h: f64,
    _no_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut f64,
) -> fmi3Status {
    guarded::<M>(c, "fmi3DoStep", |inst| {
        let (Some(e), Some(ts), Some(er), Some(lt)) =
            (event_handling_needed.as_mut(), terminate_simulation.as_mut(), early_return.as_mut(), last_successful_time.as_mut())
        else {
            return inst.fail(format_args!("fmi3DoStep: an output pointer is NULL"));
        };
        let s = inst.do_step(t, h);
        if matches!(s, Status::Ok | Status::Discard) {
            (*e, *ts, *er, *lt) = (fmi3False, fmi3False, fmi3False, inst.time());
        }
        s
    })
}

// ---- Model Exchange ---------------------------------------------------------------------------

/// # Safety
/// FMI 3.0 pointer rules: the output pointers NULL or valid.
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: Model>(
    c: fmi3Instance,
    need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut f64,
) -> fmi3Status {
    guarded::<M>(c, "fmi3UpdateDiscreteStates", |inst| {
        let (Some(a), Some(b), Some(n), Some(v), Some(d), Some(t)) = (
            need_update.as_mut(),
            terminate_simulation.as_mut(),
            nominals_changed.as_mut(),
            values_changed.as_mut(),
            next_event_time_defined.as_mut(),
            next_event_time.as_mut(),
        ) else {
            return inst.fail(format_args!("fmi3UpdateDiscreteStates: an output pointer is NULL"));
        };
        let mut u = EventUpdate::default();
        let s = inst.new_discrete_states(&mut u);
        if s == Status::Ok {
            (*a, *b, *n, *v, *d, *t) = (fmi3False, u.terminate as fmi3Boolean, fmi3False, fmi3False, fmi3False, 0.0);
        }
        s
    })
}
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn completed_integrator_step<M: Model>(c: fmi3Instance, _no_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean, terminate: *mut fmi3Boolean) -> fmi3Status {
    ffi::completed_integrator_step::<M, _>(c, V, "fmi3CompletedIntegratorStep", enter_event_mode, terminate).into()
}
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn set_time<M: Model>(c: fmi3Instance, t: f64) -> fmi3Status {
    guarded::<M>(c, "fmi3SetTime", |i| i.set_time(t))
}
/// # Safety
/// FMI 3.0 pointer rules: `x` holds `nx` elements.
pub unsafe fn set_continuous_states<M: Model>(c: fmi3Instance, x: *const f64, nx: usize) -> fmi3Status {
    ffi::with_array::<M, f64>(c, V, "fmi3SetContinuousStates", x as *mut f64, nx, |inst, x| inst.set_continuous_states(x)).into()
}
macro_rules! me_getter {
    ($name:ident, $func:literal, $method:ident) => {
        /// # Safety
        /// FMI 3.0 pointer rules: the array holds `n` elements.
        pub unsafe fn $name<M: Model>(c: fmi3Instance, out: *mut f64, n: usize) -> fmi3Status {
            ffi::with_array::<M, f64>(c, V, $func, out, n, |inst, out| inst.$method(out)).into()
        }
    };
}
me_getter!(get_continuous_state_derivatives, "fmi3GetContinuousStateDerivatives", get_derivatives);
me_getter!(get_event_indicators, "fmi3GetEventIndicators", get_event_indicators);
me_getter!(get_continuous_states, "fmi3GetContinuousStates", get_continuous_states);
me_getter!(get_nominals_of_continuous_states, "fmi3GetNominalsOfContinuousStates", get_nominals);

/// fmi3GetNumberOfContinuousStates / fmi3GetNumberOfEventIndicators.
///
/// # Safety
/// FMI 3.0 pointer rules.
pub unsafe fn get_number<M: Model>(c: fmi3Instance, op: Op, n: usize, out: *mut usize) -> fmi3Status {
    let func = crate::fmi::core::state::rule(V, op).name;
    guarded::<M>(c, func, |inst| {
        if !inst.check(op) {
            return Status::Error;
        }
        match out.as_mut() {
            Some(o) => {
                *o = n;
                Status::Ok
            }
            None => inst.fail(format_args!("{func}: the output pointer is NULL")),
        }
    })
}

/// Exports the FMI 3.0 function set of a [`CoSimulation`](crate::fmi::CoSimulation) model from a
/// cdylib: `spherical_hsmc::export_fmi3!(MyModel);`, with `, me` also Model Exchange
/// (`spherical_hsmc::export_fmi3!(MyModel, me);`). FMI 3.0 masters load every function, so the
/// Model Exchange ones are exported either way; without `me`, fmi3InstantiateModelExchange
/// refuses and so there is no instance they could act on. The same library may export FMI 2.0
/// too ([`export_fmi2!`](crate::export_fmi2)): the names differ.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::export_fmi3!(@common $model, None);
        $crate::export_fmi3!(@me $model);
    };
    ($model:ty, me) => {
        $crate::export_fmi3!(@common $model, Some($crate::fmi::core::me::MeHooks::<$model>::of()));
        $crate::export_fmi3!(@me $model);
    };
    (@me $model:ty) => {
        const _: () = {
            use $crate::fmi::fmi3::abi as a;
            use $crate::fmi::core::state::Op;
            use $crate::fmi::fmi3::types::*;
            type M = $model;
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status { a::enter_continuous_time_mode::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: fmi3Instance, no_prior: fmi3Boolean, enter: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean) -> fmi3Status { a::completed_integrator_step::<M>(c, no_prior, enter, terminate) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, t: fmi3Float64) -> fmi3Status { a::set_time::<M>(c, t) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status { a::set_continuous_states::<M>(c, x, nx) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, dx: *mut fmi3Float64, nx: usize) -> fmi3Status {
                a::get_continuous_state_derivatives::<M>(c, dx, nx)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, z: *mut fmi3Float64, nz: usize) -> fmi3Status { a::get_event_indicators::<M>(c, z, nz) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status { a::get_continuous_states::<M>(c, x, nx) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status {
                a::get_nominals_of_continuous_states::<M>(c, x, nx)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                a::get_number::<M>(c, Op::GetNumberOfEventIndicators, <M as $crate::fmi::Model>::DESCRIPTION.event_indicators.len(), n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                a::get_number::<M>(c, Op::GetNumberOfContinuousStates, <M as $crate::fmi::Model>::DESCRIPTION.states.len(), n)
            }
        };
    };
    (@common $model:ty, $me:expr) => {
        const _: () = {
            use $crate::fmi::fmi3::abi as a;
            use $crate::fmi::core::state::Op;
            use $crate::fmi::fmi3::types::*;
            type M = $model;
            const NO_DIRECTIONAL: &str = "providesDirectionalDerivatives and providesAdjointDerivatives are false";
            const NO_CLOCKS: &str = "this FMU has no clocks";
            const NO_CONFIGURATION: &str = "this FMU has no structural parameters";
            const NO_EVENT_MODE_CS: &str = "Co-Simulation without event mode (hasEventMode is false)";

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> fmi3String { a::get_version() }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(c: fmi3Instance, on: fmi3Boolean, n: usize, cats: *const fmi3String) -> fmi3Status {
                a::set_debug_logging::<M>(c, on, n, cats)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(name: fmi3String, token: fmi3String, res: fmi3String, visible: fmi3Boolean,
                logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback) -> fmi3Instance {
                a::instantiate_model_exchange::<M>(name, token, res, visible, logging, env, log, $me)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(name: fmi3String, token: fmi3String, res: fmi3String, visible: fmi3Boolean,
                logging: fmi3Boolean, event_mode_used: fmi3Boolean, early_return: fmi3Boolean, required: *const fmi3ValueReference,
                n_required: usize, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback,
                update: fmi3IntermediateUpdateCallback) -> fmi3Instance {
                a::instantiate_co_simulation::<M>(name, token, res, visible, logging, event_mode_used, early_return, required, n_required, env, log, update, $me)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(name: fmi3String, _token: fmi3String, _res: fmi3String, _visible: fmi3Boolean,
                logging: fmi3Boolean, env: fmi3InstanceEnvironment, log: fmi3LogMessageCallback, _clock: fmi3ClockUpdateCallback,
                _lock: fmi3LockPreemptionCallback, _unlock: fmi3UnlockPreemptionCallback) -> fmi3Instance {
                a::instantiate_scheduled_execution::<M>(name, logging, env, log)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) { a::free_instance::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(c: fmi3Instance, tol_defined: fmi3Boolean, tol: fmi3Float64,
                start: fmi3Float64, stop_defined: fmi3Boolean, stop: fmi3Float64) -> fmi3Status {
                a::enter_initialization_mode::<M>(c, tol_defined, tol, start, stop_defined, stop)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status { a::exit_initialization_mode::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status { a::enter_event_mode::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status { a::terminate::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status { a::reset::<M>(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Float64, n: usize) -> fmi3Status {
                a::get_float64::<M>(c, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Float64, n: usize) -> fmi3Status {
                a::set_float64::<M>(c, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int32, n: usize) -> fmi3Status {
                a::get_int32::<M>(c, vr, nvr, v, n)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int32, n: usize) -> fmi3Status {
                a::set_int32::<M>(c, vr, nvr, v, n)
            }
            $crate::export_fmi3!(@none fmi3GetFloat32, GetFloat32, fmi3SetFloat32, SetFloat32, "Float32", f32);
            $crate::export_fmi3!(@none fmi3GetInt8, GetInt8, fmi3SetInt8, SetInt8, "Int8", i8);
            $crate::export_fmi3!(@none fmi3GetUInt8, GetUInt8, fmi3SetUInt8, SetUInt8, "UInt8", u8);
            $crate::export_fmi3!(@none fmi3GetInt16, GetInt16, fmi3SetInt16, SetInt16, "Int16", i16);
            $crate::export_fmi3!(@none fmi3GetUInt16, GetUInt16, fmi3SetUInt16, SetUInt16, "UInt16", u16);
            $crate::export_fmi3!(@none fmi3GetUInt32, GetUInt32, fmi3SetUInt32, SetUInt32, "UInt32", u32);
            $crate::export_fmi3!(@none fmi3GetInt64, GetInt64, fmi3SetInt64, SetInt64, "Int64", i64);
            $crate::export_fmi3!(@none fmi3GetUInt64, GetUInt64, fmi3SetUInt64, SetUInt64, "UInt64", u64);
            $crate::export_fmi3!(@none fmi3GetBoolean, GetBoolean, fmi3SetBoolean, SetBoolean, "Boolean", fmi3Boolean);
            $crate::export_fmi3!(@none fmi3GetString, GetString, fmi3SetString, SetString, "String", fmi3String);
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _sizes: *mut usize,
                _v: *mut fmi3Binary, _n: usize) -> fmi3Status {
                a::no_variables::<M>(c, Op::GetBinary, "Binary", vr, nvr)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _sizes: *const usize,
                _v: *const fmi3Binary, _n: usize) -> fmi3Status {
                a::no_variables::<M>(c, Op::SetBinary, "Binary", vr, nvr)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Clock) -> fmi3Status {
                a::no_variables::<M>(c, Op::GetClock, "Clock", vr, nvr)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Clock) -> fmi3Status {
                a::no_variables::<M>(c, Op::SetClock, "Clock", vr, nvr)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: fmi3Instance, _vr: fmi3ValueReference, _n: *mut usize) -> fmi3Status {
                a::unsupported::<M>(c, Op::GetNumberOfVariableDependencies, "the dependencies are in the modelDescription's ModelStructure")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(c: fmi3Instance, _dep: fmi3ValueReference, _ei: *mut usize,
                _ind: *mut fmi3ValueReference, _eii: *mut usize, _kinds: *mut fmi3DependencyKind, _n: usize) -> fmi3Status {
                a::unsupported::<M>(c, Op::GetVariableDependencies, "the dependencies are in the modelDescription's ModelStructure")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status { a::get_fmu_state::<M>(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status { a::set_fmu_state::<M>(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status { a::free_fmu_state::<M>(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: fmi3Instance, s: fmi3FMUState, size: *mut usize) -> fmi3Status {
                a::serialized_fmu_state_size::<M>(c, s, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(c: fmi3Instance, s: fmi3FMUState, b: *mut fmi3Byte, size: usize) -> fmi3Status {
                a::serialize_fmu_state::<M>(c, s, b, size)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(c: fmi3Instance, b: *const fmi3Byte, size: usize, s: *mut fmi3FMUState) -> fmi3Status {
                a::deserialize_fmu_state::<M>(c, b, size, s)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(c: fmi3Instance, _u: *const fmi3ValueReference, _nu: usize,
                _k: *const fmi3ValueReference, _nk: usize, _seed: *const fmi3Float64, _ns: usize, _sens: *mut fmi3Float64, _nsens: usize) -> fmi3Status {
                a::unsupported::<M>(c, Op::GetDirectionalDerivative, NO_DIRECTIONAL)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(c: fmi3Instance, _u: *const fmi3ValueReference, _nu: usize,
                _k: *const fmi3ValueReference, _nk: usize, _seed: *const fmi3Float64, _ns: usize, _sens: *mut fmi3Float64, _nsens: usize) -> fmi3Status {
                a::unsupported::<M>(c, Op::GetAdjointDerivative, NO_DIRECTIONAL)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                a::unsupported::<M>(c, Op::EnterConfigurationMode, NO_CONFIGURATION)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                a::unsupported::<M>(c, Op::ExitConfigurationMode, NO_CONFIGURATION)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _i: *mut fmi3Float64,
                _q: *mut fmi3IntervalQualifier) -> fmi3Status { a::unsupported::<M>(c, Op::GetIntervalDecimal, NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _i: *mut u64,
                _r: *mut u64, _q: *mut fmi3IntervalQualifier) -> fmi3Status { a::unsupported::<M>(c, Op::GetIntervalFraction, NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _s: *mut fmi3Float64) -> fmi3Status {
                a::unsupported::<M>(c, Op::GetShiftDecimal, NO_CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _s: *mut u64, _r: *mut u64) -> fmi3Status {
                a::unsupported::<M>(c, Op::GetShiftFraction, NO_CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _i: *const fmi3Float64) -> fmi3Status {
                a::unsupported::<M>(c, Op::SetIntervalDecimal, NO_CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _i: *const u64,
                _r: *const u64) -> fmi3Status { a::unsupported::<M>(c, Op::SetIntervalFraction, NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _s: *const fmi3Float64) -> fmi3Status {
                a::unsupported::<M>(c, Op::SetShiftDecimal, NO_CLOCKS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _s: *const u64,
                _r: *const u64) -> fmi3Status { a::unsupported::<M>(c, Op::SetShiftFraction, NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                a::unsupported::<M>(c, Op::EvaluateDiscreteStates, "providesEvaluateDiscreteStates is false")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(c: fmi3Instance, need: *mut fmi3Boolean, terminate: *mut fmi3Boolean,
                nominals: *mut fmi3Boolean, values: *mut fmi3Boolean, next_defined: *mut fmi3Boolean, next: *mut fmi3Float64) -> fmi3Status {
                a::update_discrete_states::<M>(c, need, terminate, nominals, values, next_defined, next)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                a::unsupported::<M>(c, Op::EnterStepMode, NO_EVENT_MODE_CS)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize,
                _o: *const fmi3Int32, _v: *mut fmi3Float64, _nv: usize) -> fmi3Status {
                a::unsupported::<M>(c, Op::GetOutputDerivatives, "maxOutputDerivativeOrder is 0")
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(c: fmi3Instance, t: fmi3Float64, h: fmi3Float64, no_prior: fmi3Boolean,
                event: *mut fmi3Boolean, terminate: *mut fmi3Boolean, early: *mut fmi3Boolean, last: *mut fmi3Float64) -> fmi3Status {
                a::do_step::<M>(c, t, h, no_prior, event, terminate, early, last)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(c: fmi3Instance, _clock: fmi3ValueReference, _t: fmi3Float64) -> fmi3Status {
                a::unsupported::<M>(c, Op::ActivateModelPartition, "scheduled execution is not supported")
            }
        };
    };
    (@none $get:ident, $getop:ident, $set:ident, $setop:ident, $ty:literal, $t:ty) => {
        #[no_mangle]
        pub unsafe extern "C" fn $get(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut $t, _n: usize) -> fmi3Status {
            a::no_variables::<M>(c, Op::$getop, $ty, vr, nvr)
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const $t, _n: usize) -> fmi3Status {
            a::no_variables::<M>(c, Op::$setop, $ty, vr, nvr)
        }
    };
}
