//! The hierarchical sliding-mode attitude law of Liu (2020): first-layer surfaces s1, s2, s3
//! (eqs. 35, 52), second-layer surface S (eq. 43), tau2 from eq. (50), tau1 from eq. (57).
//!
//! Law 0 is the law exactly as printed. Law 1 differs only in f2 (findings.md, erratum 1):
//! differentiating theta' = q cos(phi) - r sin(phi) along eq. (28) gives
//! theta'' = -phi' psi' cos(theta) + k2 cos(phi + alpha) tau2, where eq. (31) prints sin(theta).

use crate::plant::euler_rates_sc;

/// Which f2 the law uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum F2 {
    /// Eq. (31) as printed: f2 = -phi' psi' sin(theta).
    Printed,
    /// Corrected: f2 = -phi' psi' cos(theta).
    Corrected,
}

/// The law's parameters (paper Section 6 for the defaults, in the XML).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    pub big_c: f64,
    pub p1: f64,
    pub p2: f64,
    pub p1_prime: f64,
    pub p2_prime: f64,
    pub d2: f64,
    pub d3: f64,
    pub k1: f64,
    pub k2: f64,
    /// 0: sgn (eq. 39); > 0: sat(s / boundary_layer).
    pub boundary_layer: f64,
    pub tau1_max: f64,
    pub tau2_max: f64,
    pub f2: F2,
}

/// What the controller measures: attitude, body rates, sleeve angle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    pub phi: f64,
    pub theta: f64,
    pub psi: f64,
    pub p: f64,
    pub q: f64,
    pub r: f64,
    pub alpha: f64,
}

/// A measured angle's difference wrapped to [-pi, pi) (for the sleeve angle alpha, which laws and
/// observers compare across its wraps).
pub fn wrap_pi(x: f64) -> f64 {
    x - std::f64::consts::TAU * ((x + std::f64::consts::PI) / std::f64::consts::TAU).floor()
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Output {
    pub tau1: f64,
    pub tau2: f64,
    pub s1: f64,
    pub s2: f64,
    pub s3: f64,
    pub big_s: f64,
    /// The law was regularized: |C F2 + F3| or |cos(theta)| below [`SINGULAR_EPS`].
    pub singular: bool,
    /// A torque was clipped to its limit.
    pub saturated: bool,
}

/// Where a denominator of the law counts as zero. Below it the denominator keeps its sign and is
/// held at this magnitude, so the torque stays finite; it is then clipped to tau_max.
pub const SINGULAR_EPS: f64 = 1e-9;

/// Eq. (39), or its boundary-layer saturation.
pub fn switch(s: f64, boundary_layer: f64) -> f64 {
    if boundary_layer > 0.0 {
        (s / boundary_layer).clamp(-1.0, 1.0)
    } else if s > 0.0 {
        1.0 // eq. (39)
    } else if s < 0.0 {
        -1.0 // eq. (39)
    } else {
        0.0
    }
}

fn regularize(x: f64) -> (f64, bool) {
    if x.abs() < SINGULAR_EPS {
        (if x < 0.0 { -SINGULAR_EPS } else { SINGULAR_EPS }, true)
    } else {
        (x, false)
    }
}

/// The drift and input terms f1, f2, f3, F1, F2, F3 of eq. (31), with
/// eps11 = phi, eps12 = phi', eps21 = theta, eps22 = theta', eps32 = psi', eps41 = alpha.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terms {
    pub f1: f64,
    pub f2: f64,
    pub f3: f64,
    pub big_f1: f64,
    pub big_f2: f64,
    pub big_f3: f64,
}

/// Eq. (31)'s terms; `cos_theta` is passed regularized.
pub fn terms(phi: f64, theta: f64, cos_theta: f64, rates: &[f64; 3], alpha: f64, k2: f64, f2: F2) -> Terms {
    terms_sc(phi.sin_cos(), theta.sin(), cos_theta, rates, alpha.sin_cos(), k2, f2)
}

/// [`terms`] from the sines and cosines, each computed once by the caller.
fn terms_sc((sf, cf): (f64, f64), st: f64, cos_theta: f64, rates: &[f64; 3], (sa, ca): (f64, f64), k2: f64, f2: F2) -> Terms {
    let [e12, e22, e32] = *rates;
    let sec = 1.0 / cos_theta;
    let tt = st * sec;
    let (sfa, cfa) = (sf * ca + cf * sa, cf * ca - sf * sa);
    Terms {
        f1: e12 * e22 * tt + e22 * e32 * st * tt + e22 * e32 * cos_theta, // eq. (31)
        f2: match f2 {
            F2::Printed => -e12 * e32 * st,           // eq. (31) as printed
            F2::Corrected => -e12 * e32 * cos_theta, // erratum 1 (findings.md)
        },
        f3: e12 * e22 * sec + e22 * e32 * tt,       // eq. (31)
        big_f1: k2 * tt * sfa,                      // eq. (31): F1 = k2 tan(e21)(sin e11 cos e41 + cos e11 sin e41)
        big_f2: k2 * cfa,                           // eq. (31): F2 = k2 (cos e11 cos e41 - sin e11 sin e41)
        big_f3: k2 * sec * sfa,                     // eq. (31): F3 = k2 / cos(e21) (sin e11 cos e41 + cos e11 sin e41)
    }
}

/// Eqs. (35), (43), (50), (52), (57): the torques for measurement `m` and reference
/// `r` = [phi_d, theta_d, psi_d] (constant references: their derivatives are zero).
#[inline]
pub fn law(m: &Measurement, r: &[f64; 3], k: &Params) -> Output {
    // Taken first, off the dependency chain that ends in tau1 (a division there would wait).
    let inv_k1 = 1.0 / k.k1;
    let (st, ct) = m.theta.sin_cos();
    let (cos_theta, sing_cos) = regularize(ct);
    let sc_phi = m.phi.sin_cos();
    let rates = euler_rates_sc(sc_phi, st, cos_theta, m.p, m.q, m.r); // eq. (5)
    let t = terms_sc(sc_phi, st, cos_theta, &rates, m.alpha.sin_cos(), k.k2, k.f2);
    let [phi_dot, theta_dot, psi_dot] = rates;

    let s1 = k.c1 * (m.phi - r[0]) + phi_dot;   // eq. (52)
    let s2 = k.c2 * (m.theta - r[1]) + theta_dot; // eq. (35)
    let s3 = k.c3 * (m.psi - r[2]) + psi_dot;   // eq. (35)
    let big_s = k.big_c * s2 + s3;               // eq. (43)

    let sw = |s: f64| switch(s, k.boundary_layer);
    let (den, sing_den) = regularize(k.big_c * t.big_f2 + t.big_f3);
    // eq. (50)
    let tau2 = -(k.c3 * psi_dot + t.f3 + k.d3 * sw(s3)
        + k.big_c * k.c2 * theta_dot + k.big_c * t.f2 + k.big_c * k.d2 * sw(s2)
        + k.p1 * sw(big_s) + k.p2 * big_s)
        / den;
    let tau2_sat = crate::num::clip_sym(tau2, k.tau2_max);
    // eq. (57), with the tau2 actually applied
    let tau1 = -(k.p1_prime * sw(s1) + k.p2_prime * s1 + k.c1 * phi_dot + t.f1 + t.big_f1 * tau2_sat) * inv_k1;
    let tau1_sat = crate::num::clip_sym(tau1, k.tau1_max);
    Output {
        tau1: tau1_sat,
        tau2: tau2_sat,
        s1,
        s2,
        s3,
        big_s,
        singular: sing_cos || sing_den,
        saturated: tau1_sat != tau1 || tau2_sat != tau2,
    }
}
