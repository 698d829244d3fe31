//! What every interface of the layer shares, with no C ABI in it: the model traits, the variable
//! table and values, the state machine and its rules, the instance (lifecycle, get/set, argument
//! checks), FMU states, the logger's filter and the guarded entry of an FFI call.

pub mod description;
pub mod ffi;
pub mod instance;
pub mod logger;
pub mod me;
pub mod model;
pub mod snapshot;
pub mod tables;
pub mod state;
