//! SphericalRobot.fmu: the FMI 2.0 C ABI (Co-Simulation and Model Exchange) for the plant model.
spherical_hsmc::export_fmi2!(spherical_hsmc::models::SphericalRobot, me);
