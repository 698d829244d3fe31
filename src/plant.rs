//! The plant: attitude dynamics of the spherical underwater robot, eq. (28) of Liu (2020).
//!
//! State z = [phi, theta, psi, p, q, r, z7, alpha] (eqs. 1, 3, 7, 8). [`eq28`] is the equation as
//! printed, in Euler angles. The FMU integrates the same equations with the attitude held as a unit
//! quaternion ([`State`]), which has no singularity at theta = +-pi/2, and recovers continuous
//! (unwrapped) Euler angles from it; the two agree to integration accuracy (tests/plant.rs).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Which sleeve equation closes the model (findings.md, erratum 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SleeveModel {
    /// Eq. (28) as published: z7' = -2 k4 tau1, alpha' = z4 + z7.
    Published,
    /// Torque balance between shell and sleeve: alpha'' = -(k1 + k4) tau1, i.e. with
    /// alpha' = z4 + z7 (eq. 7) kept, z7' = -(2 k1 + k4) tau1.
    TorqueBalance,
}

/// The gains of eq. (26).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    pub k1: f64,
    /// k3 = k2 (eq. 26).
    pub k2: f64,
    pub k4: f64,
    pub sleeve: SleeveModel,
}

impl Gains {
    /// Eq. (26) from the inertias; I1z = I1y (eqs. 15, 20) and I2z = I2y (eq. 17).
    pub fn from_inertias(i1x: f64, i1y: f64, i2x: f64, i2y: f64, i3x: f64, sleeve: SleeveModel) -> Self {
        Gains {
            k1: 1.0 / i1x,         // eq. (26)
            k2: 1.0 / (i1y + i2y), // eq. (26), k3 = k2
            k4: 1.0 / (i2x + i3x), // eq. (26)
            sleeve,
        }
    }

    /// z7' for a long-axis torque tau1: eq. (28) line 7, or the torque-balance alternative.
    pub fn sleeve_accel(&self, tau1: f64) -> f64 {
        match self.sleeve {
            SleeveModel::Published => -2.0 * self.k4 * tau1, // eq. (28): z7' = -2 k4 tau1
            SleeveModel::TorqueBalance => -(2.0 * self.k1 + self.k4) * tau1,
        }
    }
}

/// The plant's inputs, held over a communication step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Inputs {
    pub tau1: f64,
    pub tau2: f64,
    /// Disturbance accelerations d1, d2, d3 of eq. (31), added to phi'', theta'', psi''.
    pub d: [f64; 3],
}

/// Eq. (5): Euler rates from body rates.
pub fn euler_rates(phi: f64, theta: f64, p: f64, q: f64, r: f64) -> [f64; 3] {
    let (st, ct) = theta.sin_cos();
    euler_rates_sc(phi.sin_cos(), st, ct, p, q, r)
}

/// Eq. (5) from (sin phi, cos phi), sin theta and cos theta (a caller may pass a regularized
/// cos theta).
pub fn euler_rates_sc((sf, cf): (f64, f64), st: f64, ct: f64, p: f64, q: f64, r: f64) -> [f64; 3] {
    let psi_dot = (q * sf + r * cf) * (1.0 / ct); // eq. (5)
    [
        p + psi_dot * st, // eq. (5): p + (q sin phi + r cos phi) tan theta
        q * cf - r * sf,  // eq. (5)
        psi_dot,
    ]
}

/// The body-rate derivative that adds `d` to (phi'', theta'', psi''): the inverse of eq. (5)
/// applied to d, w = [d1 - d3 sin(theta), d2 cos(phi) + d3 sin(phi) cos(theta),
/// -d2 sin(phi) + d3 cos(phi) cos(theta)]. (Eq. (5) differentiated with p, q, r held gives
/// eta'' = T(eta) w + ..., and T(eta)^-1 is this regular map.)
pub fn disturbance_rates(phi: f64, theta: f64, d: &[f64; 3]) -> [f64; 3] {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    [d[0] - d[2] * st, d[1] * cf + d[2] * sf * ct, -d[1] * sf + d[2] * cf * ct]
}

/// The inverse of [`disturbance_rates`]: the d of eq. (31) that a body-rate derivative `w` (the
/// part of (p, q, r)' the torques do not explain) stands for at (phi, theta):
/// d3 = (w2 sin(phi) + w3 cos(phi)) / cos(theta), d2 = w2 cos(phi) - w3 sin(phi),
/// d1 = w1 + d3 sin(theta). Undefined at cos(theta) = 0, as eq. (28) is.
pub fn disturbance_from_rates(phi: f64, theta: f64, w: &[f64; 3]) -> [f64; 3] {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let d3 = (w[1] * sf + w[2] * cf) / ct;
    [w[0] + d3 * st, w[1] * cf - w[2] * sf, d3]
}

/// [`disturbance_rates`] from the attitude quaternion (any norm) instead of the Euler angles: with
/// R = Rz(psi) Ry(theta) Rx(phi), R20 = -sin(theta), R21 = sin(phi) cos(theta) and
/// R22 = cos(phi) cos(theta), so no trigonometric call is needed (the cos(theta) that divides is
/// |(R21, R22)|; the map is undefined where it vanishes, as in Euler form).
pub fn disturbance_rates_quat(quat: &Quaternion<f64>, d: &[f64; 3]) -> [f64; 3] {
    let (w, x, y, z) = (quat.w, quat.i, quat.j, quat.k);
    let n = 1.0 / (w * w + x * x + y * y + z * z);
    let r20 = 2.0 * (x * z - w * y) * n;
    let r21 = 2.0 * (y * z + w * x) * n;
    let r22 = (w * w - x * x - y * y + z * z) * n;
    let ct = r21.hypot(r22);
    let (sf, cf) = if ct > 0.0 { (r21 / ct, r22 / ct) } else { (0.0, 1.0) };
    [d[0] + d[2] * r20, d[1] * cf + d[2] * r21, -d[1] * sf + d[2] * r22]
}

/// sin and cos of a + da from (s, c) = those of a. For |da| <= 0.05 (a substep turns the
/// sleeve by at most [`MAX_TURN_PER_SUBSTEP`]) the Taylor series of sin da and cos da to da^9
/// and da^8 (remainder below 1e-20) and the addition theorem replace two libm calls per RK4
/// stage; a larger da falls back to sin_cos.
#[inline]
fn sin_cos_shifted((s, c): (f64, f64), a: f64, da: f64) -> (f64, f64) {
    if da.abs() > 0.05 {
        return (a + da).sin_cos();
    }
    let d2 = da * da;
    let sd = da * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0) * (1.0 - d2 * (1.0 / 72.0)))));
    let cd = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))));
    (s * cd + c * sd, c * cd - s * sd)
}

/// Eq. (28) as printed (with the disturbances of eq. 31 mapped to the body rates): the
/// derivative of z = [phi, theta, psi, p, q, r, z7, alpha]. Singular at cos(theta) = 0.
pub fn eq28(z: &[f64; 8], u: &Inputs, k: &Gains) -> [f64; 8] {
    let [phi, theta, _psi, p, q, r, z7, alpha] = *z;
    let e = euler_rates(phi, theta, p, q, r);
    let w = disturbance_rates(phi, theta, &u.d);
    [
        e[0],                                    // eq. (28): z1' = z4 + z5 sin z1 tan z2 + z6 cos z1 tan z2
        e[1],                                    // eq. (28): z2' = z5 cos z1 - z6 sin z1
        e[2],                                    // eq. (28): z3' = z5 sin z1 / cos z2 + z6 cos z1 / cos z2
        k.k1 * u.tau1 + w[0],                    // eq. (28): z4' = k1 tau1
        k.k2 * u.tau2 * alpha.cos() + w[1],      // eq. (28): z5' = k2 tau2 cos z8
        k.k2 * u.tau2 * alpha.sin() + w[2],      // eq. (28): z6' = k3 tau2 sin z8, k3 = k2
        k.sleeve_accel(u.tau1),                  // eq. (28): z7' = -2 k4 tau1
        p + z7,                                  // eq. (28): z8' = z4 + z7
    ]
}

/// The plant state with the attitude as a unit quaternion (body to world, ZYX Euler convention:
/// q = qz(psi) qy(theta) qx(phi)), plus the continuous Euler angles last recovered from it.
/// Plain arrays, so the serialized FMU state does not depend on a library's representation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Quaternion [w, x, y, z].
    pub quat: [f64; 4],
    /// Body rates [p, q, r] (z4, z5, z6).
    pub omega: [f64; 3],
    pub z7: f64,
    pub alpha: f64,
    /// Continuous Euler angles [phi, theta, psi] (z1, z2, z3).
    pub euler: [f64; 3],
}

/// How finely one communication step is cut: no substep turns the body or the sleeve by more
/// than this many radians (the RK4 local error then stays far below 1e-9).
pub const MAX_TURN_PER_SUBSTEP: f64 = 0.01;
/// Substeps between recoveries of the Euler angles (at most 1 rad of turn between two).
pub const EULER_EVERY: u64 = 100;
/// A step needing more substeps than this is refused (fmi2Discard) rather than run for minutes.
pub const MAX_SUBSTEPS: u64 = 1_000_000;

#[derive(Clone, Copy)]
struct Deriv {
    quat: Quaternion<f64>,
    omega: Vector3<f64>,
    z7: f64,
    alpha: f64,
}

impl State {
    pub fn new(euler: [f64; 3], omega: [f64; 3], z7: f64, alpha: f64) -> Self {
        let q = UnitQuaternion::from_euler_angles(euler[0], euler[1], euler[2]);
        State { quat: [q.w, q.i, q.j, q.k], omega, z7, alpha, euler }
    }

    /// As eq. (28)'s z vector.
    pub fn z(&self) -> [f64; 8] {
        let [phi, theta, psi] = self.euler;
        let [p, q, r] = self.omega;
        [phi, theta, psi, p, q, r, self.z7, self.alpha]
    }

    pub fn is_finite(&self) -> bool {
        self.z().iter().chain(self.quat.iter()).all(|x| x.is_finite())
    }

    /// Substeps for a step of length h: enough that no substep turns more than
    /// [`MAX_TURN_PER_SUBSTEP`], bounding the rates over the step by their present value plus
    /// the held accelerations.
    pub fn substeps(&self, u: &Inputs, k: &Gains, h: f64) -> u64 {
        let accel = (k.k1 + k.k2 + k.sleeve_accel(1.0).abs()) * (u.tau1.abs() + u.tau2.abs())
            + u.d.iter().map(|d| d.abs()).sum::<f64>() * 2.0;
        let [p, q, r] = self.omega;
        let rate = (p * p + q * q + r * r).sqrt() + self.z7.abs() + p.abs() + accel * h;
        let n = (rate * h / MAX_TURN_PER_SUBSTEP).ceil();
        if n.is_nan() {
            u64::MAX
        } else {
            (n as u64).max(1)
        }
    }

    /// The derivative at one RK4 stage; `(sa, ca)` = (sin alpha, cos alpha).
    #[inline(always)]
    fn deriv(quat: &Quaternion<f64>, omega: &Vector3<f64>, z7: f64, (sa, ca): (f64, f64), u: &Inputs, k: &Gains) -> Deriv {
        // Kinematics: q' = q (x) (0, omega) / 2, the singularity-free form of eq. (5).
        let qdot = quat * Quaternion::new(0.0, omega.x, omega.y, omega.z) * 0.5;
        let w = if u.d == [0.0; 3] { [0.0; 3] } else { disturbance_rates_quat(quat, &u.d) };
        Deriv {
            quat: qdot,
            omega: Vector3::new(
                k.k1 * u.tau1 + w[0],      // eq. (28): z4' = k1 tau1
                k.k2 * u.tau2 * ca + w[1], // eq. (28): z5' = k2 tau2 cos z8
                k.k2 * u.tau2 * sa + w[2], // eq. (28): z6' = k3 tau2 sin z8
            ),
            z7: k.sleeve_accel(u.tau1),    // eq. (28): z7' = -2 k4 tau1
            alpha: omega.x + z7,           // eq. (28): z8' = z4 + z7
        }
    }

    /// One classic RK4 step of eq. (28) in quaternion form, inputs held, Euler angles updated.
    pub fn rk4(&self, u: &Inputs, k: &Gains, h: f64) -> State {
        let mut s = self.rk4_attitude(self.alpha.sin_cos(), u, k, h);
        s.update_euler_from(&self.quat);
        s
    }

    /// [`State::update_euler`] unless the quaternion is still exactly `before` (the one the Euler
    /// angles were last recovered from, or set with): at rest the angles then stay exactly as they
    /// were, not moved by the 1-3 ulp of a quaternion round trip.
    fn update_euler_from(&mut self, before: &[f64; 4]) {
        if self.quat != *before {
            self.update_euler();
        }
    }

    /// Recovers the continuous Euler angles from the quaternion, nearest the last ones. Correct as
    /// long as the body turned by less than pi since they were last updated.
    pub fn update_euler(&mut self) {
        let [w, i, j, k] = self.quat;
        self.euler = continuous_euler(&Quaternion::new(w, i, j, k), &self.euler);
    }

    /// One RK4 step; `euler` is left as it was. `sc0` = (sin, cos) of `self.alpha`.
    fn rk4_attitude(&self, sc0: (f64, f64), u: &Inputs, k: &Gains, h: f64) -> State {
        let q0 = Quaternion::new(self.quat[0], self.quat[1], self.quat[2], self.quat[3]);
        let w0 = Vector3::from(self.omega);
        let (z0, a0) = (self.z7, self.alpha);
        let k1 = Self::deriv(&q0, &w0, z0, sc0, u, k);
        // A stage's alpha is a0 + da with |da| <= one substep's sleeve turn, so its sine and
        // cosine come from those of a0 (see `sin_cos_shifted`).
        let at = |d: &Deriv, s: f64| (q0 + d.quat * s, w0 + d.omega * s, z0 + d.z7 * s, sin_cos_shifted(sc0, a0, d.alpha * s));
        let (q, w, z, sc) = at(&k1, h / 2.0);
        let k2 = Self::deriv(&q, &w, z, sc, u, k);
        let (q, w, z, sc) = at(&k2, h / 2.0);
        let k3 = Self::deriv(&q, &w, z, sc, u, k);
        let (q, w, z, sc) = at(&k3, h);
        let k4 = Self::deriv(&q, &w, z, sc, u, k);
        let s = h / 6.0;
        let quat = q0 + (k1.quat + k2.quat * 2.0 + k3.quat * 2.0 + k4.quat) * s;
        // A body at rest (every stage's q' exactly zero) keeps its quaternion to the bit;
        // renormalizing it would move it by an ulp.
        let quat = if quat == q0 { q0 } else { quat.normalize() };
        let omega = w0 + (k1.omega + k2.omega * 2.0 + k3.omega * 2.0 + k4.omega) * s;
        State {
            quat: [quat.w, quat.i, quat.j, quat.k],
            omega: omega.into(),
            z7: z0 + (k1.z7 + 2.0 * k2.z7 + 2.0 * k3.z7 + k4.z7) * s,
            alpha: a0 + (k1.alpha + 2.0 * k2.alpha + 2.0 * k3.alpha + k4.alpha) * s,
            euler: self.euler,
        }
    }

    /// Advances by h in `n` equal RK4 substeps. Each substep turns the body by at most
    /// [`MAX_TURN_PER_SUBSTEP`] (see [`State::substeps`]), so up to [`EULER_EVERY`] substeps
    /// turn it by less than 1 rad and the Euler angles need recovering only at the end.
    pub fn advance(&self, u: &Inputs, k: &Gains, h: f64, n: u64) -> State {
        let hs = h / n as f64;
        let mut s = *self;
        let mut recovered_at = self.quat;
        for i in 1..=n {
            s = s.rk4_attitude(s.alpha.sin_cos(), u, k, hs);
            if i % EULER_EVERY == 0 || i == n {
                s.update_euler_from(&recovered_at);
                recovered_at = s.quat;
            }
        }
        s
    }
}

/// The ZYX Euler angles (phi, theta, psi) of a unit quaternion, theta in [-pi/2, pi/2], from the
/// entries of R = Rz(psi) Ry(theta) Rx(phi): R20 = -sin(theta), (R21, R22) = cos(theta) (sin phi,
/// cos phi), (R10, R00) = cos(theta) (sin psi, cos psi). Three atan2, no division (nalgebra's
/// `euler_angles` also takes cos(theta) and divides by it); undefined where cos(theta) = 0,
/// which the plant refuses to reach.
fn euler_zyx(q: &Quaternion<f64>) -> (f64, f64, f64) {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let r20 = 2.0 * (x * z - w * y);
    let r21 = 2.0 * (y * z + w * x);
    let r22 = 1.0 - 2.0 * (x * x + y * y);
    let r10 = 2.0 * (x * y + w * z);
    let r00 = 1.0 - 2.0 * (y * y + z * z);
    (r21.atan2(r22), (-r20).atan2((r21 * r21 + r22 * r22).sqrt()), r10.atan2(r00))
}

/// `y` rounded to the nearest integer (halves away from zero), for |y| < 2^52: the integer
/// conversion stays in registers where `f64::round` is a libm call on baseline x86-64. NaN
/// gives 0 (the caller's state check catches a NaN state).
#[inline]
fn whole_turns(y: f64) -> f64 {
    if y >= 0.0 {
        (y + 0.5) as i64 as f64
    } else {
        -((0.5 - y) as i64 as f64)
    }
}

/// The Euler angles of `quat` nearest to `prev` among the equivalent triples
/// (phi, theta, psi) and (phi + pi, pi - theta, psi + pi), each shifted by whole turns: the
/// continuous angles eq. (28) integrates.
pub fn continuous_euler(quat: &Quaternion<f64>, prev: &[f64; 3]) -> [f64; 3] {
    let (phi, theta, psi) = euler_zyx(quat);
    let near = |x: f64, to: f64| x + TAU * whole_turns((to - x) * (1.0 / TAU));
    let a = [near(phi, prev[0]), near(theta, prev[1]), near(psi, prev[2])];
    let b = [near(phi + PI, prev[0]), near(PI - theta, prev[1]), near(psi + PI, prev[2])];
    let dist = |c: &[f64; 3]| (0..3).map(|i| (c[i] - prev[i]).abs()).sum::<f64>();
    if dist(&b) < dist(&a) {
        b
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::sin_cos_shifted;

    #[test]
    fn shifted_sine_and_cosine_match_libm_on_both_branches() {
        for i in 0..2001 {
            let a = -7.0 + 0.007 * i as f64;
            // |da| up to 0.2: the series below 0.05, the fallback above.
            let da = 0.2 * ((i as f64) * 0.61).sin();
            let (s, c) = sin_cos_shifted(a.sin_cos(), a, da);
            let (se, ce) = (a + da).sin_cos();
            // The addition theorem rounds two products and a sum: a few ulps of 1, far below the
            // RK4 truncation error it feeds.
            assert!((s - se).abs() < 1e-15 && (c - ce).abs() < 1e-15, "a {a} da {da}: {s} {c} vs {se} {ce}");
        }
    }
}
