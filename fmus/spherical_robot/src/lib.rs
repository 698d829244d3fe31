//! SphericalRobot.fmu: the FMI 2.0 and FMI 3.0 C ABIs (Co-Simulation and Model Exchange) for the plant model.
spherical_hsmc::export_fmi2!(spherical_hsmc::models::SphericalRobot, me);
spherical_hsmc::export_fmi3!(spherical_hsmc::models::SphericalRobot, me);
