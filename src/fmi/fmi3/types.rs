//! The C types of the FMI 3.0 interface (fmi3PlatformTypes.h, fmi3FunctionTypes.h), declared by
//! hand so that the FMUs build without bindgen or libclang.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use crate::fmi::core::logger::Fmi3LogFn;
use crate::fmi::core::state::Status;
use std::ffi::{c_char, c_int, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float64 = f64;
pub type fmi3Float32 = f32;
pub type fmi3Int32 = i32;
/// fmi3Boolean is C's `bool`; taken as a byte (any nonzero is true) so that no value a master
/// passes is undefined behaviour in Rust.
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
pub type fmi3Clock = u8;
/// fmi3IntervalQualifier and fmi3DependencyKind, C enums.
pub type fmi3IntervalQualifier = c_int;
pub type fmi3DependencyKind = c_int;

pub const fmi3True: fmi3Boolean = 1;
pub const fmi3False: fmi3Boolean = 0;

/// fmi3Status, as a C enum.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum fmi3Status {
    fmi3OK = 0,
    fmi3Warning = 1,
    fmi3Discard = 2,
    fmi3Error = 3,
    fmi3Fatal = 4,
}

impl From<Status> for fmi3Status {
    fn from(s: Status) -> Self {
        match s {
            Status::Ok => fmi3Status::fmi3OK,
            Status::Warning => fmi3Status::fmi3Warning,
            Status::Discard => fmi3Status::fmi3Discard,
            Status::Error => fmi3Status::fmi3Error,
        }
    }
}

pub type fmi3LogMessageCallback = Option<Fmi3LogFn>;
pub type fmi3IntermediateUpdateCallback = Option<unsafe extern "C" fn()>;
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

pub const FMI3_VERSION: &[u8] = b"3.0\0";
