//! A generic FMI export layer. It knows nothing of robots: a model implements [`Model`] (and
//! [`CoSimulation`]) over the variable table build.rs generates from its XML, and a cdylib exports
//! it with [`export_fmi2!`](crate::export_fmi2).
//!
//! - [`core`]: everything that is not the C ABI (state machine, checks, FMU states, logging).
//! - [`fmi2`]: the FMI 2.0 C functions over the core.

pub mod core;
pub mod fmi2;

pub use self::core::description::{BooleanVr, IntegerVr, ModelDescription, RealVr, Values};
pub use self::core::logger::Logger;
pub use self::core::model::{CoSimulation, EventUpdate, Failure, Model, ModelExchange, ModelResult, Phase};
pub use self::core::state::Status;
