//! Law 3 (src/tracking.rs) on a yaw ramp through the plant of eq. (28), in process: the tracking
//! error it leaves, against law 2's lag on the same ramp. docs/arc.md, section 3.

use spherical_hsmc::closed_loop::{Sample, Scenario};
use spherical_hsmc::models::hsmc_controller::md::vr as cv;
use std::f64::consts::FRAC_PI_2;

/// The ramp: psi_ref = w (t - t0) after t0, the arc's heading rate (0.1 m/s on 0.5 m).
const W: f64 = 0.2;
const T0: f64 = 0.5;

fn ramp(t: f64) -> [[f64; 3]; 3] {
    let on = t > T0;
    [[0.0, 0.0, if on { W * (t - T0) } else { 0.0 }], [0.0, 0.0, if on { W } else { 0.0 }], [0.0; 3]]
}

fn run(law: i32, disturbance: fn(f64) -> [f64; 3]) -> Vec<Sample> {
    let mut s = Scenario::paper(law, 1e-3, 6.0);
    s.start = spherical_hsmc::plant::State::new([0.0; 3], [0.0; 3], 0.0, FRAC_PI_2);
    s.controller[cv::phi_ref] = 0.0;
    s.controller[cv::theta_ref] = 0.0;
    s.controller[cv::psi_ref] = 0.0;
    // the estimated motor limits (findings.md): the XML's defaults are unlimited
    s.controller[cv::tau1_max] = 5.0;
    s.controller[cv::tau2_max] = 10.0;
    s.reference = Some(ramp);
    s.disturbance = disturbance;
    let out = s.run().expect("runs");
    assert!(out.iter().all(|x| x.u.tau1.abs() <= 5.0 && x.u.tau2.abs() <= 10.0));
    out
}

/// Largest |psi - psi_ref| after the ramp's start transient (1 s) and largest |phi|, |theta|.
fn errors(out: &[Sample]) -> (f64, f64) {
    let mut e_psi: f64 = 0.0;
    let mut e_other: f64 = 0.0;
    for s in out.iter().filter(|s| s.t > T0 + 1.0) {
        e_psi = e_psi.max((s.x.psi - ramp(s.t)[0][2]).abs());
        e_other = e_other.max(s.x.phi.abs()).max(s.x.theta.abs());
    }
    (e_psi, e_other)
}

fn none(_: f64) -> [f64; 3] {
    [0.0; 3]
}

/// The paper's current as a torque about the heading axis (docs/arc.md): d3 = k2 tau_w.
fn current(t: f64) -> [f64; 3] {
    [0.0, 0.0, (1.0 / 0.375) * (0.6 + 0.8 * (0.8 * t + std::f64::consts::FRAC_PI_4).sin())]
}

/// Law 2's HOLD lags a 0.2 rad/s ramp by k_hold w / k_p = 4 w / k_hold = 27 mrad (L16); law 3
/// feeds the rate forward, which cancels that lag: measured 7e-8 rad (the sampled-data and
/// nonlinear remainder); the bound 1e-5 rad is 2700x below law 2's lag.
#[test]
fn law3_tracks_a_yaw_ramp_that_law2_lags() {
    let (e2, _) = errors(&run(2, none));
    let (e3, other) = errors(&run(3, none));
    eprintln!("yaw ramp 0.2 rad/s: law 2 max error {e2:.3e} rad, law 3 {e3:.3e} rad, roll/pitch {other:.3e} rad");
    assert!(e2 > 0.02, "law 2 lags the ramp: {e2}");
    assert!(e3 < 1e-5, "law 3 follows the ramp: {e3}");
    assert!(other < 0.01, "roll and pitch stay put: {other}");
}

/// Under the paper's current as a yaw torque, d3 = k2 tau_w = 1.60 + 2.13 sin(0.8 t + pi/4)
/// rad/s2, HOLD's PD (k_p = 225 /s2, k_hold = 30 /s) leaves at most 1.60 / 225 + 2.13 /
/// |225 - 0.64 + 24 j| = 16.6 mrad (measured 16.1 mrad); the bound is that plus 20 %.
#[test]
fn law3_tracks_a_yaw_ramp_under_the_current() {
    let (e3, other) = errors(&run(3, current));
    eprintln!("yaw ramp under the current: law 3 max error {e3:.3e} rad, roll/pitch {other:.3e} rad");
    assert!(e3 < 0.02, "{e3}");
    assert!(other < 0.02, "{other}");
}

/// With zero reference rates (the paper's set-point scenario) law 3 is law 2 to the bit.
#[test]
fn law3_without_reference_rates_is_law2() {
    let a = Scenario::paper(2, 1e-3, 3.0).run().expect("runs");
    let b = Scenario::paper(3, 1e-3, 3.0).run().expect("runs");
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.row().map(f64::to_bits), y.row().map(f64::to_bits), "t = {}", x.t);
    }
}
