//! FMI 2.0 Co-Simulation FMUs of the spherical underwater exploring robot of Liu (2020) and of its
//! hierarchical sliding-mode attitude controller.
//!
//! - [`fmi`]: the generic FMI export layer (state machine, checks, logging, FMU states) and its
//!   FMI 2.0 C ABI.
//! - [`plant`]: eq. (28). [`hsmc`]: eqs. (31), (35), (43), (50), (52), (57).
//! - [`law2`]: law 2, the sequenced sliding-mode law; [`identifier`]: the disturbance identifier its
//!   hold uses; [`tracking`]: law 3, law 2 following moving references.
//! - [`models`]: the two FMU models, over the variable tables generated from `modelDescription/`.
//! - [`closed_loop`]: the plant and the controller wired in Rust, as the reference for tests.
//! - [`num`]: limits of values that come from outside, which never panic.

pub mod closed_loop;
pub mod fmi;
pub mod hsmc;
pub mod identifier;
pub mod law2;
pub mod models;
pub mod num;
pub mod plant;
pub mod tracking;
