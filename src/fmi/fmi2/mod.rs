//! The FMI 2.0 C ABI over the shared [`core`](super::core): its types and the functions
//! [`export_fmi2!`](crate::export_fmi2) exports from a cdylib.

pub mod abi;
pub mod types;
