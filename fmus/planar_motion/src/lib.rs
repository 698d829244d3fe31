//! PlanarMotion.fmu: the FMI 2.0 and FMI 3.0 Co-Simulation C ABIs for the PlanarMotion model.
spherical_hsmc::export_fmi2!(spherical_hsmc::models::PlanarMotion);
spherical_hsmc::export_fmi3!(spherical_hsmc::models::PlanarMotion);
