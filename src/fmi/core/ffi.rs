//! The guarded entry of every C function, common to both ABIs: the instance behind a pointer
//! (checked by its tag), panics caught (none crosses the C ABI), C arrays as slices.

use super::instance::Instance;
use super::model::Model;
use super::state::{Status, Version};
use std::ffi::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The instance behind an instance pointer, if it is one of this model's made by `version`'s
/// instantiate.
///
/// # Safety
/// `c` must be NULL or a pointer returned by this library's instantiate and not yet freed.
pub unsafe fn instance<'a, M: Model>(c: *mut c_void, version: Version) -> Option<&'a mut Instance<M>> {
    if c.is_null() {
        return None;
    }
    let inst = &mut *(c as *mut Instance<M>);
    inst.magic_ok(version).then_some(inst)
}

/// Runs `f` on the instance behind `c`, logging the call (category logAll) and turning a panic
/// into an error. A NULL or foreign instance yields an error (no instance, so nothing to log to).
///
/// # Safety
/// As [`instance`].
pub unsafe fn guarded<M: Model>(
    c: *mut c_void,
    version: Version,
    func: &'static str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    let Some(inst) = instance::<M>(c, version) else {
        return Status::Error;
    };
    let ptr: *mut Instance<M> = inst;
    match catch_unwind(AssertUnwindSafe(|| {
        let inst = &mut *ptr;
        inst.log.trace(format_args!("{func}"));
        f(inst)
    })) {
        Ok(s) => s,
        Err(_) => {
            let inst = &mut *ptr;
            inst.fail(format_args!("{func}: internal error (a panic was caught); reset or free the instance"))
        }
    }
}

/// Frees the instance behind `c` (nothing for NULL or a foreign pointer).
///
/// # Safety
/// As [`instance`].
pub unsafe fn free<M: Model>(c: *mut c_void, version: Version, func: &'static str) {
    if let Some(inst) = instance::<M>(c, version) {
        inst.log.trace(format_args!("{func}"));
        let b = Box::from_raw(inst as *mut Instance<M>);
        // A panic in a model's Drop must not unwind into the master.
        let _ = catch_unwind(AssertUnwindSafe(move || drop(b)));
    }
}

/// A C array as a slice: empty for n = 0 (whatever the pointer), None for NULL with n > 0.
///
/// # Safety
/// A non-NULL `p` points to `n` valid elements.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

/// As [`slice`], writable.
///
/// # Safety
/// As [`slice`].
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

// ---- the parts of the C functions both ABIs share (pointer handling, then the core) ----------

use super::logger::Logger;
use super::me::MeHooks;
use super::snapshot::Snapshot;
use super::state::{Interface, Op};
use std::ffi::{c_char, CStr};

/// The common part of fmi2Instantiate and fmi3Instantiate*: the name and the GUID (FMI 3.0: the
/// instantiation token) checked, the instance made. NULL (with the reason logged) if refused.
///
/// # Safety
/// `name` and `token` NULL or NUL-terminated.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    log: Logger,
    version: Version,
    func: &str,
    name: *const c_char,
    token: *const c_char,
    token_name: &str,
    interface: Interface,
    me: Option<MeHooks<M>>,
) -> *mut c_void {
    if name.is_null() || *name == 0 {
        log.error(format_args!("{func}: instanceName must be a non-empty string"));
        return std::ptr::null_mut();
    }
    if token.is_null() {
        log.error(format_args!("{func}: {token_name} is NULL"));
        return std::ptr::null_mut();
    }
    let given = CStr::from_ptr(token).to_string_lossy();
    if given != M::DESCRIPTION.guid {
        log.error(format_args!("{func}: {token_name} {given} does not match {} of {}", M::DESCRIPTION.guid, M::DESCRIPTION.model_identifier));
        return std::ptr::null_mut();
    }
    // `me` is kept for Co-Simulation too: it computes the lazy variables when they are read.
    if interface == Interface::ModelExchange && me.is_none() {
        log.error(format_args!("{func}: {} is a Co-Simulation FMU only", M::DESCRIPTION.model_identifier));
        return std::ptr::null_mut();
    }
    log.trace(format_args!("{func}: {} instantiated for {interface:?}", M::DESCRIPTION.model_identifier));
    Box::into_raw(Box::new(Instance::<M>::new(log, version, interface, me))) as *mut c_void
}

/// fmi2SetDebugLogging / fmi3SetDebugLogging.
///
/// # Safety
/// As [`guarded`]; `categories` holds `n` NULL or NUL-terminated strings.
pub unsafe fn set_debug_logging<M: Model>(c: *mut c_void, version: Version, func: &'static str, on: bool, n: usize, categories: *const *const c_char) -> Status {
    guarded::<M>(c, version, func, |inst| {
        if !inst.check(Op::SetDebugLogging) {
            return Status::Error;
        }
        let Some(cats) = slice(categories, n) else {
            return inst.fail(format_args!("{func}: NULL categories with nCategories = {n}"));
        };
        if !on || cats.is_empty() {
            inst.log.set_all(on);
            return Status::Ok;
        }
        let mut mask = 0u64;
        for &cat in cats {
            if cat.is_null() {
                return inst.fail(format_args!("{func}: NULL category name"));
            }
            let name = CStr::from_ptr(cat).to_string_lossy();
            match M::DESCRIPTION.log_category(&name) {
                Some(i) if i < 64 => mask |= 1 << i,
                _ => {
                    return inst.fail(format_args!(
                        "{func}: unknown log category '{name}' (declared: {:?})",
                        M::DESCRIPTION.log_categories
                    ))
                }
            }
        }
        inst.log.set_only(mask);
        Status::Ok
    })
}

/// # Safety
/// As [`guarded`]; `state` NULL or a valid pointer to an FMU-state slot.
pub unsafe fn get_fmu_state<M: Model>(c: *mut c_void, version: Version, func: &'static str, state: *mut *mut c_void) -> Status {
    guarded::<M>(c, version, func, |inst| match (state as *mut *mut Snapshot<M>).as_mut() {
        Some(slot) => inst.get_fmu_state(slot),
        None => inst.fail(format_args!("{func}: FMUstate is NULL")),
    })
}
/// # Safety
/// As [`guarded`].
pub unsafe fn set_fmu_state<M: Model>(c: *mut c_void, version: Version, func: &'static str, state: *mut c_void) -> Status {
    guarded::<M>(c, version, func, |inst| inst.set_fmu_state(state as *mut Snapshot<M>))
}
/// # Safety
/// As [`get_fmu_state`].
pub unsafe fn free_fmu_state<M: Model>(c: *mut c_void, version: Version, func: &'static str, state: *mut *mut c_void) -> Status {
    guarded::<M>(c, version, func, |inst| match (state as *mut *mut Snapshot<M>).as_mut() {
        Some(slot) => inst.free_fmu_state(slot),
        None => inst.fail(format_args!("{func}: FMUstate is NULL")),
    })
}
/// # Safety
/// As [`guarded`]; `size` NULL or valid.
pub unsafe fn serialized_fmu_state_size<M: Model>(c: *mut c_void, version: Version, func: &'static str, state: *mut c_void, size: *mut usize) -> Status {
    guarded::<M>(c, version, func, |inst| match size.as_mut() {
        Some(size) => inst.serialized_size(state as *mut Snapshot<M>, size),
        None => inst.fail(format_args!("{func}: size is NULL")),
    })
}
/// # Safety
/// As [`guarded`]; `buf` holds `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(c: *mut c_void, version: Version, func: &'static str, state: *mut c_void, buf: *mut u8, size: usize) -> Status {
    guarded::<M>(c, version, func, |inst| match slice_mut(buf, size) {
        Some(out) if !buf.is_null() => inst.serialize(state as *mut Snapshot<M>, out),
        _ => inst.fail(format_args!("{func}: serializedState is NULL")),
    })
}
/// # Safety
/// As [`guarded`]; `buf` holds `size` bytes; `state` NULL or a valid slot.
pub unsafe fn deserialize_fmu_state<M: Model>(c: *mut c_void, version: Version, func: &'static str, buf: *const u8, size: usize, state: *mut *mut c_void) -> Status {
    guarded::<M>(c, version, func, |inst| match (slice(buf, size), (state as *mut *mut Snapshot<M>).as_mut()) {
        (Some(bytes), Some(slot)) if !buf.is_null() => inst.deserialize(bytes, slot),
        _ => inst.fail(format_args!("{func}: serializedState or FMUstate is NULL")),
    })
}

/// A function this FMU does not provide (the XML says so): an error, with the reason (where the
/// state table allows the call; elsewhere the illegal call sequence).
///
/// # Safety
/// As [`guarded`].
pub unsafe fn unsupported<M: Model>(c: *mut c_void, version: Version, op: Op, why: &'static str) -> Status {
    let func = super::state::rule(version, op).name;
    guarded::<M>(c, version, func, |inst| {
        if !inst.check(op) {
            return Status::Error;
        }
        inst.fail(format_args!("{func} is not supported: {why}"))
    })
}

/// A call that takes one C array of `n` elements: NULL with n > 0 is refused.
///
/// # Safety
/// As [`guarded`]; `p` NULL or holding `n` elements.
pub unsafe fn with_array<M: Model, T>(
    c: *mut c_void,
    version: Version,
    func: &'static str,
    p: *mut T,
    n: usize,
    f: impl FnOnce(&mut Instance<M>, &mut [T]) -> Status,
) -> Status {
    guarded::<M>(c, version, func, |inst| match slice_mut(p, n) {
        Some(a) => f(inst, a),
        None => inst.fail(format_args!("{func}: NULL array with n = {n}")),
    })
}

/// fmi2/fmi3CompletedIntegratorStep: both flags false (this layer never asks for event mode or
/// termination here; the event indicators do). `B` is the version's boolean (int or bool).
///
/// # Safety
/// As [`guarded`]; the flag pointers NULL or valid.
pub unsafe fn completed_integrator_step<M: Model, B: From<bool>>(c: *mut c_void, version: Version, func: &'static str, enter_event_mode: *mut B, terminate: *mut B) -> Status {
    guarded::<M>(c, version, func, |inst| match (enter_event_mode.as_mut(), terminate.as_mut()) {
        (Some(e), Some(t)) => {
            let s = inst.completed_integrator_step();
            if s == Status::Ok {
                (*e, *t) = (B::from(false), B::from(false));
            }
            s
        }
        _ => inst.fail(format_args!("{func}: enterEventMode or terminateSimulation is NULL")),
    })
}
