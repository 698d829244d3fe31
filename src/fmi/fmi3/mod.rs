//! The FMI 3.0 C ABI over the shared [`core`](super::core): its types and the functions
//! [`export_fmi3!`](crate::export_fmi3) exports. Everything but the C signatures and names is the
//! core's, as for FMI 2.0: the same model code, state machine, checks, FMU states and logging.

pub mod abi;
pub mod types;
