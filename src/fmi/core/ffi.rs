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
