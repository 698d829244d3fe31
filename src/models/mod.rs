//! The models exported as FMUs: each a [`Model`](crate::fmi::Model) over its generated
//! variable table, with no C in it.

pub mod arc_guidance;
pub mod hsmc_controller;
pub mod planar_motion;
pub mod spherical_robot;

pub use arc_guidance::ArcGuidance;
pub use hsmc_controller::HsmcController;
pub use planar_motion::PlanarMotion;
pub use spherical_robot::SphericalRobot;
