//! The controller against the paper: eqs. (50) and (57) as printed, checked through identities
//! the paper derives them from (eqs. 37, 38, 42, 47, 48, 54, 56), at arbitrary inputs; and the
//! f2 erratum, checked against eq. (28) itself.

use spherical_hsmc::hsmc::{law, switch, terms, Measurement, Params, F2};
use spherical_hsmc::plant::{eq28, euler_rates, Gains, Inputs, SleeveModel};

fn paper_params(f2: F2) -> Params {
    Params {
        // Section 6 of the paper
        c1: 48.0, c2: 60.0, c3: 80.0, big_c: 96.0, p1: 8.0, p2: 9.0, p1_prime: 7.0, p2_prime: 12.0,
        d2: 0.1, d3: 0.3,
        k1: 1.0 / 0.27, k2: 1.0 / 0.375, // estimates (findings.md)
        boundary_layer: 0.0, tau1_max: 1e300, tau2_max: 1e300, f2,
    }
}

/// A small deterministic generator (xorshift), so failures are reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

fn random_case(rng: &mut Rng) -> (Measurement, [f64; 3]) {
    let m = Measurement {
        phi: rng.range(-4.0, 4.0),
        theta: rng.range(-1.3, 1.3),
        psi: rng.range(-4.0, 4.0),
        p: rng.range(-3.0, 3.0),
        q: rng.range(-3.0, 3.0),
        r: rng.range(-3.0, 3.0),
        alpha: rng.range(-4.0, 4.0),
    };
    let r = [rng.range(-2.0, 2.0), rng.range(-1.2, 1.2), rng.range(-2.0, 2.0)];
    (m, r)
}

fn close(a: f64, b: f64, scale: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * scale.max(1.0)
}

#[test]
fn eq50_is_tau21_plus_tau22_plus_tau2h_and_eq57_solves_eq56() {
    for f2 in [F2::Printed, F2::Corrected] {
        let k = paper_params(f2);
        let mut rng = Rng(0x9e3779b97f4a7c15);
        let mut checked = 0;
        for _ in 0..5000 {
            let (m, r) = random_case(&mut rng);
            let rates = euler_rates(m.phi, m.theta, m.p, m.q, m.r); // eq. (5)
            let t = terms(m.phi, m.theta, m.theta.cos(), &rates, m.alpha, k.k2, f2);
            if t.big_f2.abs() < 1e-2 || t.big_f3.abs() < 1e-2 || (k.big_c * t.big_f2 + t.big_f3).abs() < 1e-2 {
                continue; // eqs. (38), (48) divide by these; the composition loses digits near zero
            }
            let out = law(&m, &r, &k);
            let s2 = k.c2 * (m.theta - r[1]) + rates[1]; // eq. (35)
            let s3 = k.c3 * (m.psi - r[2]) + rates[2]; // eq. (35)
            let big_s = k.big_c * s2 + s3; // eq. (43)
            let s1 = k.c1 * (m.phi - r[0]) + rates[0]; // eq. (52)
            let sgn = |x: f64| switch(x, 0.0);
            let tau21 = (-k.c2 * rates[1] - t.f2 - k.d2 * sgn(s2)) / t.big_f2; // eq. (38)
            let tau22 = (-k.c3 * rates[2] - t.f3 - k.d3 * sgn(s3)) / t.big_f3; // eq. (38)
            let tau2h = -(k.big_c * t.big_f2 * tau22 + t.big_f3 * tau21 + k.p1 * sgn(big_s) + k.p2 * big_s)
                / (k.big_c * t.big_f2 + t.big_f3); // eq. (48)
            let tau2 = tau21 + tau22 + tau2h; // eq. (42)
            let scale = tau21.abs() + tau22.abs() + tau2h.abs();
            assert!(close(out.tau2, tau2, scale, 1e-9), "tau2 {} vs {} ({m:?})", out.tau2, tau2);
            // eq. (47): C s2' + s3' = -p1 sgn(S) - p2 S, with s' of eq. (37), d = 0 -- except that
            // eq. (46) drops the switching terms tau21 and tau22 bring in: with eq. (50) as printed,
            // S' = -p1 sgn(S) - p2 S - C D2 sgn(s2) - D3 sgn(s3) (a further erratum, measured here).
            let s2dot = k.c2 * rates[1] + t.f2 + t.big_f2 * out.tau2;
            let s3dot = k.c3 * rates[2] + t.f3 + t.big_f3 * out.tau2;
            let lhs = k.big_c * s2dot + s3dot;
            let rhs = -k.p1 * sgn(big_s) - k.p2 * big_s - k.big_c * k.d2 * sgn(s2) - k.d3 * sgn(s3);
            assert!(close(lhs, rhs, (k.big_c * t.big_f2 * out.tau2).abs() + big_s.abs(), 1e-9), "eq. 47: {lhs} vs {rhs}");
            // eq. (56): s1' = -p1' sgn(s1) - p2' s1, with s1' of eq. (54)
            let s1dot = k.c1 * rates[0] + t.f1 + t.big_f1 * out.tau2 + k.k1 * out.tau1;
            let rhs1 = -k.p1_prime * sgn(s1) - k.p2_prime * s1;
            assert!(close(s1dot, rhs1, (t.big_f1 * out.tau2).abs() + s1.abs(), 1e-9), "eq. 56: {s1dot} vs {rhs1}");
            assert_eq!((out.s1, out.s2, out.s3, out.big_s), (s1, s2, s3, big_s));
            checked += 1;
        }
        assert!(checked > 3000, "only {checked} cases checked");
    }
}

/// Second derivatives of (phi, theta, psi) along eq. (28) by central differences.
fn euler_accel(z: &[f64; 8], u: &Inputs, k: &Gains) -> [f64; 3] {
    let h = 1e-6;
    let dz = eq28(z, u, k);
    let at = |s: f64| {
        let zz: [f64; 8] = std::array::from_fn(|j| z[j] + s * dz[j]);
        euler_rates(zz[0], zz[1], zz[3], zz[4], zz[5])
    };
    let (a, b) = (at(h), at(-h));
    std::array::from_fn(|i| (a[i] - b[i]) / (2.0 * h))
}

#[test]
fn corrected_f2_matches_eq28_and_printed_f2_does_not() {
    let k = Gains::from_inertias(0.27, 0.27, 0.03, 0.105, 0.17, SleeveModel::Published);
    let mut rng = Rng(42);
    let mut printed_off = 0;
    for _ in 0..500 {
        let (m, _) = random_case(&mut rng);
        let z = [m.phi, m.theta, m.psi, m.p, m.q, m.r, rng.range(-1.0, 1.0), m.alpha];
        let u = Inputs { tau1: rng.range(-2.0, 2.0), tau2: rng.range(-2.0, 2.0), d: [0.0; 3] };
        let acc = euler_accel(&z, &u, &k);
        let rates = euler_rates(m.phi, m.theta, m.p, m.q, m.r);
        let good = terms(m.phi, m.theta, m.theta.cos(), &rates, m.alpha, k.k2, F2::Corrected);
        let scale = 1.0 + acc.iter().map(|a| a.abs()).sum::<f64>();
        // f1 + F1 tau2 + k1 tau1, f2 + F2 tau2, f3 + F3 tau2 (eq. 31)
        let phi_dd = good.f1 + good.big_f1 * u.tau2 + k.k1 * u.tau1;
        let theta_dd = good.f2 + good.big_f2 * u.tau2;
        let psi_dd = good.f3 + good.big_f3 * u.tau2;
        assert!((phi_dd - acc[0]).abs() < 1e-5 * scale, "phi'' {phi_dd} vs {}", acc[0]);
        assert!((theta_dd - acc[1]).abs() < 1e-5 * scale, "theta'' {theta_dd} vs {}", acc[1]);
        assert!((psi_dd - acc[2]).abs() < 1e-5 * scale, "psi'' {psi_dd} vs {}", acc[2]);
        let printed = terms(m.phi, m.theta, m.theta.cos(), &rates, m.alpha, k.k2, F2::Printed);
        if (printed.f2 + printed.big_f2 * u.tau2 - acc[1]).abs() > 1e-3 * scale {
            printed_off += 1;
        }
    }
    assert!(printed_off > 400, "the printed f2 should disagree with eq. (28): {printed_off}/500");
}

#[test]
fn singular_denominator_gives_finite_bounded_torques() {
    let mut k = paper_params(F2::Printed);
    k.tau1_max = 1e9;
    k.tau2_max = 1e9;
    // C F2 + F3 = k2 (C cos(beta) + sin(beta)/cos(theta)) = 0 at tan(beta) = -C cos(theta)
    let theta: f64 = 0.5;
    let beta = (-k.big_c * theta.cos()).atan();
    let m = Measurement { phi: beta, theta, psi: 0.0, p: 0.1, q: 0.2, r: 0.3, alpha: 0.0 };
    let out = law(&m, &[0.0, 1.0, 1.0], &k);
    assert!(out.tau1.is_finite() && out.tau2.is_finite());
    assert!(out.tau1.abs() <= 1e9 && out.tau2.abs() <= 1e9);
    // And at the Euler singularity.
    let m = Measurement { theta: std::f64::consts::FRAC_PI_2, ..m };
    let out = law(&m, &[0.0, 1.0, 1.0], &k);
    assert!(out.tau1.is_finite() && out.tau2.is_finite() && out.singular);
}

#[test]
fn saturation_and_boundary_layer() {
    let mut k = paper_params(F2::Corrected);
    k.tau1_max = 5.0;
    k.tau2_max = 10.0;
    let m = Measurement { phi: 1.5, theta: 0.7, psi: 0.7, p: 0.0, q: 0.0, r: 0.0, alpha: 0.0 };
    let out = law(&m, &[0.5, 1.0, 1.5], &k);
    assert!(out.tau1.abs() <= 5.0 && out.tau2.abs() <= 10.0 && out.saturated);
    assert_eq!(switch(0.025, 0.05), 0.5);
    assert_eq!(switch(-1.0, 0.05), -1.0);
    assert_eq!(switch(-1e-30, 0.0), -1.0); // eq. (39)
}
