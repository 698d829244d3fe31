//! The packed FMUs through an independent Rust master, rust-fmi's importer (`fmi` crate): it
//! unzips the .fmu, loads the binary and calls the C ABI. The two-FMU loop must reproduce the
//! project's own Rust closed loop bit for bit, and FMU states must rewind it bit for bit.
//! Needs the FMUs: `cargo xtask test` builds them first (or run `cargo xtask dist`).

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::FmiStatus;
use spherical_hsmc::closed_loop::{Sample, Scenario};
use spherical_hsmc::hsmc::{Measurement, Output};
use spherical_hsmc::models::{hsmc_controller, spherical_robot};
use std::path::PathBuf;

use hsmc_controller::md::vr as cv;
use spherical_robot::md::vr as pv;

fn fmu(model: &str) -> PathBuf {
    let dir = std::env::var_os("FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fmu"));
    let path = dir.join(format!("{model}.fmu"));
    assert!(path.exists(), "{} missing: run `cargo xtask dist` (cargo xtask test does)", path.display());
    path
}

struct Loop {
    _imports: (Fmi2Import, Fmi2Import),
    plant: InstanceCS,
    ctrl: InstanceCS,
}

const SENSED_P: [u32; 7] = [pv::phi.0, pv::theta.0, pv::psi.0, pv::p.0, pv::q.0, pv::r.0, pv::alpha.0];
const SENSED_C: [u32; 7] = [cv::phi.0, cv::theta.0, cv::psi.0, cv::p.0, cv::q.0, cv::r.0, cv::alpha.0];
const TORQUE_C: [u32; 6] = [cv::tau1.0, cv::tau2.0, cv::s1.0, cv::s2.0, cv::s3.0, cv::S.0];
const TORQUE_P: [u32; 2] = [pv::tau1.0, pv::tau2.0];

impl Loop {
    fn new(law: i32) -> Self {
        let pi: Fmi2Import = fmi::import::from_path(fmu("SphericalRobot")).expect("import plant");
        let ci: Fmi2Import = fmi::import::from_path(fmu("HsmcController")).expect("import controller");
        let mut plant = pi.instantiate_cs("plant", false, false).expect("instantiate plant");
        let mut ctrl = ci.instantiate_cs("controller", false, false).expect("instantiate controller");
        for i in [&mut plant, &mut ctrl] {
            i.setup_experiment(None, 0.0, None).unwrap();
            i.enter_initialization_mode().unwrap();
        }
        ctrl.set_integer(&[cv::law.0], &[law]).unwrap();
        for i in [&mut plant, &mut ctrl] {
            i.exit_initialization_mode().unwrap();
        }
        Loop { _imports: (pi, ci), plant, ctrl }
    }

    /// One Gauss-Seidel exchange and step from t; returns the sample at t.
    fn step(&mut self, t: f64, h: f64) -> Sample {
        let mut x = [0.0; 7];
        self.plant.get_real(&SENSED_P, &mut x).unwrap();
        self.ctrl.set_real(&SENSED_C, &x).unwrap();
        let mut u = [0.0; 6];
        self.ctrl.get_real(&TORQUE_C, &mut u).unwrap();
        self.plant.set_real(&TORQUE_P, &u[..2]).unwrap();
        self.plant.do_step(t, h, true).unwrap();
        self.ctrl.do_step(t, h, true).unwrap();
        let x = Measurement { phi: x[0], theta: x[1], psi: x[2], p: x[3], q: x[4], r: x[5], alpha: x[6] };
        Sample { t, x, u: Output { tau1: u[0], tau2: u[1], s1: u[2], s2: u[3], s3: u[4], big_s: u[5], ..Default::default() } }
    }
}

fn rust_loop(law: i32, t_end: f64) -> Vec<Sample> {
    Scenario::paper(law, 1e-3, t_end).run().expect("rust loop")
}

fn bits(s: &Sample) -> Vec<u64> {
    s.row().iter().map(|x| x.to_bits()).collect()
}

#[test]
fn importer_loop_is_bit_identical_to_the_rust_loop() {
    for law in [0, 1, 2] {
        let reference = rust_loop(law, 0.5);
        let mut lp = Loop::new(law);
        for (i, want) in reference.iter().enumerate().take(500) {
            let got = lp.step(i as f64 * 1e-3, 1e-3);
            assert_eq!(bits(&got), bits(want), "law {law}, step {i}");
        }
    }
}

#[test]
fn fmu_state_and_serialization_rewind_bit_for_bit() {
    let mut lp = Loop::new(1);
    for i in 0..100 {
        lp.step(i as f64 * 1e-3, 1e-3);
    }
    let ps = lp.plant.get_fmu_state().unwrap();
    let cs = lp.ctrl.get_fmu_state().unwrap();
    let bytes = lp.plant.serialize_fmu_state(&ps).unwrap();
    let first: Vec<_> = (100..200).map(|i| bits(&lp.step(i as f64 * 1e-3, 1e-3))).collect();

    assert!(lp.plant.set_fmu_state(&ps).ok().is_ok());
    assert!(lp.ctrl.set_fmu_state(&cs).ok().is_ok());
    let again: Vec<_> = (100..200).map(|i| bits(&lp.step(i as f64 * 1e-3, 1e-3))).collect();
    assert_eq!(first, again);

    let restored = lp.plant.deserialize_fmu_state(&bytes).unwrap();
    assert!(lp.plant.set_fmu_state(&restored).ok().is_ok());
    assert!(lp.ctrl.set_fmu_state(&cs).ok().is_ok());
    let third: Vec<_> = (100..200).map(|i| bits(&lp.step(i as f64 * 1e-3, 1e-3))).collect();
    assert_eq!(first, third);
}
