//! The two models exported as FMUs: each a [`Model`](crate::fmi::Model) over its generated
//! variable table, with no C in it.

pub mod hsmc_controller;
pub mod spherical_robot;

pub use hsmc_controller::HsmcController;
pub use spherical_robot::SphericalRobot;
