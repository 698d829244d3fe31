//! A generic FMI 2.0 Co-Simulation export layer. It knows nothing of robots: a model implements
//! [`Model`] over the variable table build.rs generates from its XML, and a cdylib exports it with
//! [`export_fmi2!`](crate::export_fmi2).

pub mod abi;
pub mod description;
pub mod instance;
pub mod logger;
pub mod model;
pub mod snapshot;
pub mod types;

pub use description::{BooleanVr, IntegerVr, ModelDescription, RealVr, Values};
pub use logger::Logger;
pub use model::{Failure, Model, ModelResult, Phase};
