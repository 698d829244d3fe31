//! A generic FMI export layer. It knows nothing of robots: a model implements [`Model`] (and
//! [`CoSimulation`]) over the variable table build.rs generates from its XML, and a cdylib exports
//! it with [`export_fmi2!`](crate::export_fmi2) and [`export_fmi3!`](crate::export_fmi3).
//!
//! - [`core`]: everything that is not the C ABI (state machine, checks, FMU states, logging).
//! - [`fmi2`]: the FMI 2.0 C functions over the core; [`fmi3`]: the FMI 3.0 ones. Their names
//!   differ, so one cdylib exports both (`export_fmi2!` and `export_fmi3!`): one binary per
//!   platform serves the FMI 2.0 and the FMI 3.0 archive.
//!
//! What a master passes never reaches a panic here (issue 37): the layer has no unwrap, expect,
//! panic or unreachable, and no indexing that clippy cannot see is in bounds, unless allowed where
//! it stands with the invariant that keeps it in bounds as the reason. `cargo xtask test` runs
//! clippy with these lints denied; the catch at the ABI stays as the last line.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::unreachable, clippy::indexing_slicing))]

pub mod core;
pub mod fmi2;
pub mod fmi3;

pub use self::core::description::{BooleanVr, IntegerVr, ModelDescription, RealVr, Values};
pub use self::core::logger::Logger;
pub use self::core::model::{CoSimulation, EventUpdate, Failure, Model, ModelExchange, ModelResult, Phase};
pub use self::core::state::Status;
