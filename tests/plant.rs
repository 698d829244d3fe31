//! The plant against eq. (28): the quaternion integration the FMU uses must reproduce the Euler-
//! angle equations as printed, to 1e-7 with smooth inputs held per 1 ms step for 3 s.

use spherical_hsmc::plant::{eq28, euler_rates, Gains, Inputs, SleeveModel, State};
use std::f64::consts::PI;

fn gains(sleeve: SleeveModel) -> Gains {
    // The estimates of findings.md (not from the paper).
    Gains::from_inertias(0.27, 0.27, 0.03, 0.105, 0.17, sleeve)
}

/// A tight reference: eq. (28) in Euler form, classic RK4 with 200 substeps per 1 ms step.
fn reference(z0: [f64; 8], u: impl Fn(f64) -> Inputs, k: &Gains, h: f64, steps: usize) -> Vec<[f64; 8]> {
    let sub = 200;
    let hs = h / sub as f64;
    let mut z = z0;
    let mut out = vec![z];
    for i in 0..steps {
        let ui = u(i as f64 * h);
        for _ in 0..sub {
            let add = |a: &[f64; 8], b: &[f64; 8], s: f64| std::array::from_fn::<f64, 8, _>(|j| a[j] + s * b[j]);
            let k1 = eq28(&z, &ui, k);
            let k2 = eq28(&add(&z, &k1, hs / 2.0), &ui, k);
            let k3 = eq28(&add(&z, &k2, hs / 2.0), &ui, k);
            let k4 = eq28(&add(&z, &k3, hs), &ui, k);
            z = std::array::from_fn(|j| z[j] + hs / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
        }
        out.push(z);
    }
    out
}

fn smooth(t: f64) -> Inputs {
    Inputs { tau1: 0.4 * (2.0 * t).sin(), tau2: 0.6 * (3.0 * t).cos() + 0.2, d: [0.05 * t.sin(), -0.03, 0.04 * (5.0 * t).cos()] }
}

fn max_error(sleeve: SleeveModel) -> f64 {
    let k = gains(sleeve);
    let (h, steps) = (1e-3, 3000);
    let start = State::new([PI / 2.0, PI / 4.0, PI / 4.0], [0.1, -0.2, 0.3], 0.5, 0.2);
    let refz = reference(start.z(), smooth, &k, h, steps);
    let mut x = start;
    let mut worst: f64 = 0.0;
    for (i, zr) in refz.iter().enumerate().skip(1) {
        let u = smooth((i - 1) as f64 * h);
        x = x.advance(&u, &k, h, x.substeps(&u, &k, h));
        let z = x.z();
        for j in 0..8 {
            worst = worst.max((z[j] - zr[j]).abs());
        }
    }
    // The run must be a real test: the attitude moved by more than a radian.
    let moved = (x.z()[2] - start.z()[2]).abs() + (x.z()[0] - start.z()[0]).abs();
    assert!(moved > 1.0, "inputs too weak to test anything (moved {moved})");
    worst
}

#[test]
fn quaternion_plant_matches_eq28_to_1e7_published_sleeve() {
    let e = max_error(SleeveModel::Published);
    assert!(e < 1e-7, "max state error {e:e}");
}

#[test]
fn quaternion_plant_matches_eq28_to_1e7_torque_balance_sleeve() {
    let e = max_error(SleeveModel::TorqueBalance);
    assert!(e < 1e-7, "max state error {e:e}");
}

#[test]
fn torque_balance_sleeve_gives_alpha_ddot_minus_k1_plus_k4_tau1() {
    let k = gains(SleeveModel::TorqueBalance);
    let z = [0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0];
    let u = Inputs { tau1: 1.5, ..Default::default() };
    let d = eq28(&z, &u, &k);
    // alpha'' = p' + z7' (eq. 28: alpha' = z4 + z7)
    assert!((d[3] + d[6] - (-(k.k1 + k.k4) * 1.5)).abs() < 1e-12);
    let published = eq28(&z, &u, &gains(SleeveModel::Published));
    assert!((published[3] + published[6] - (k.k1 - 2.0 * k.k4) * 1.5).abs() < 1e-12); // eq. (29)
}

#[test]
fn gains_follow_eq26() {
    let k = gains(SleeveModel::Published);
    assert!((k.k1 - 1.0 / 0.27).abs() < 1e-12);
    assert!((k.k2 - 1.0 / 0.375).abs() < 1e-12);
    assert!((k.k4 - 5.0).abs() < 1e-12);
}

#[test]
fn disturbances_add_exactly_to_the_euler_accelerations() {
    // With tau = 0 and zero rates, eta'' = T(eta) omega' must equal d (eq. 31).
    let k = gains(SleeveModel::Published);
    let z = [0.7, -0.4, 1.1, 0.0, 0.0, 0.0, 0.0, 0.3];
    let u = Inputs { tau1: 0.0, tau2: 0.0, d: [0.2, -0.1, 0.3] };
    let dz = eq28(&z, &u, &k);
    let eta_ddot = euler_rates(z[0], z[1], dz[3], dz[4], dz[5]);
    for i in 0..3 {
        assert!((eta_ddot[i] - u.d[i]).abs() < 1e-12, "{i}: {eta_ddot:?}");
    }
}

#[test]
fn passes_through_the_euler_singularity_without_nan() {
    // Pitch straight up through theta = pi/2 and beyond: eq. (28) in Euler form is singular there,
    // the quaternion state is not; angles stay finite and continuous.
    let k = gains(SleeveModel::Published);
    let mut x = State::new([0.0, 1.4, 0.0], [0.0, 2.0, 0.0], 0.0, 0.0);
    let u = Inputs::default();
    let mut prev = x.euler;
    for _ in 0..200 {
        x = x.advance(&u, &k, 1e-3, x.substeps(&u, &k, 1e-3));
        assert!(x.is_finite());
        for i in 0..3 {
            assert!((x.euler[i] - prev[i]).abs() < 0.1, "jump in angle {i}: {prev:?} -> {:?}", x.euler);
        }
        prev = x.euler;
    }
    assert!(x.euler[1] > PI / 2.0 + 0.1, "theta should continue past pi/2: {:?}", x.euler);
}

#[test]
fn angles_are_continuous_not_wrapped() {
    let k = gains(SleeveModel::Published);
    let mut x = State::new([0.0, 0.3, 0.0], [10.0, 0.0, 0.0], 0.0, 0.0);
    let u = Inputs::default();
    for _ in 0..1000 {
        x = x.advance(&u, &k, 1e-3, x.substeps(&u, &k, 1e-3));
    }
    // 10 rad/s about the long axis for 1 s: phi winds to about 10 rad, not wrapped to (-pi, pi].
    assert!((x.euler[0] - 10.0).abs() < 1e-6, "{:?}", x.euler);
}

#[test]
fn quaternion_disturbance_map_equals_the_euler_one_at_any_norm() {
    use nalgebra::{Quaternion, UnitQuaternion};
    use spherical_hsmc::plant::{disturbance_rates, disturbance_rates_quat};
    let d = [0.2, -0.1, 0.3];
    for i in 0..200 {
        let t = i as f64;
        let (phi, theta, psi) = (3.0 * (0.37 * t).sin(), 1.5 * (0.53 * t).cos(), 3.0 * (0.71 * t).sin());
        let q = UnitQuaternion::from_euler_angles(phi, theta, psi);
        // RK4 stage quaternions are not of unit norm: the map must not depend on it.
        let scale = 1.0 + 0.01 * (t * 0.9).sin();
        let w = disturbance_rates_quat(&(Quaternion::new(q.w, q.i, q.j, q.k) * scale), &d);
        let e = disturbance_rates(phi, theta, &d);
        for j in 0..3 {
            assert!((w[j] - e[j]).abs() < 1e-13, "{i}/{j}: {w:?} vs {e:?}");
        }
    }
}

#[test]
fn the_disturbance_map_inverts() {
    use spherical_hsmc::plant::{disturbance_from_rates, disturbance_rates};
    for i in 0..200 {
        let t = i as f64;
        let (phi, theta) = (3.0 * (0.37 * t).sin(), 1.4 * (0.53 * t).cos());
        let d = [0.2 * (0.3 * t).cos(), -0.1 * (0.9 * t).sin(), 0.3 * (1.3 * t).cos()];
        let back = disturbance_from_rates(phi, theta, &disturbance_rates(phi, theta, &d));
        for j in 0..3 {
            assert!((back[j] - d[j]).abs() < 1e-12 * (1.0 + 1.0 / theta.cos().abs()), "{i}/{j}: {back:?} vs {d:?}");
        }
    }
}

#[test]
fn a_body_at_rest_stays_exactly_where_it_is() {
    // Zero inputs and zero rates are an exact equilibrium of eq. (28): the angles must not move by
    // even an ulp (the quaternion round trip used to shift theta and psi by 1-3 ulp).
    let k = gains(SleeveModel::Published);
    for euler in [[PI / 2.0, PI / 4.0, PI / 4.0], [0.3, -1.2, 7.0], [-2.0, 0.1, -0.4]] {
        let start = State::new(euler, [0.0; 3], 0.0, 0.25);
        let mut s = start;
        for n in [1, 3, 250] {
            s = s.advance(&Inputs::default(), &k, 1e-3, n);
            assert_eq!(s.euler, euler, "after a step of {n} substeps");
            assert_eq!(s.rk4(&Inputs::default(), &k, 1e-3).euler, euler);
        }
        assert_eq!(s, start);
    }
}
