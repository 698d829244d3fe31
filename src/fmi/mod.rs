//! A generic FMI export layer. It knows nothing of robots: a model implements [`Model`] (and
//! [`CoSimulation`]) over the variable table build.rs generates from its XML, and a cdylib exports
//! it with [`export_fmi2!`](crate::export_fmi2) and [`export_fmi3!`](crate::export_fmi3).
//!
//! - [`core`]: everything that is not the C ABI (state machine, checks, FMU states, logging).
//! - [`fmi2`]: the FMI 2.0 C functions over the core; [`fmi3`]: the FMI 3.0 ones. Their names
//!   differ, so one cdylib exports both (`export_fmi2!` and `export_fmi3!`): one binary per
//!   platform serves the FMI 2.0 and the FMI 3.0 archive.

pub mod core;
pub mod fmi2;
pub mod fmi3;

pub use self::core::description::{BooleanVr, IntegerVr, ModelDescription, RealVr, Values};
pub use self::core::logger::Logger;
pub use self::core::model::{CoSimulation, EventUpdate, Failure, Model, ModelExchange, ModelResult, Phase};
pub use self::core::state::Status;
