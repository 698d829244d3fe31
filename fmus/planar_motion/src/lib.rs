//! PlanarMotion.fmu: the FMI 2.0 CS C ABI for the PlanarMotion model.
spherical_hsmc::export_fmi2!(spherical_hsmc::models::PlanarMotion);
