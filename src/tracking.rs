//! Law 3: law 2 following smooth, moving references. Derivation and measurements: docs/arc.md.
//!
//! Law 2 (src/law2.rs) regulates to a set point: its HOLD pushes the tilt error along u (the
//! direction tau2 pushes the body rates along) with the PD w_u' = k_p eps_u - k_hold w_u (L16),
//! which takes the reference's rate to be zero. When the reference turns at a (body-frame) rate
//! w_ref with acceleration a_ref, the error's rate is w_ref - w, and that PD lags the ramp by
//! k_hold w_ref / k_p. Law 3 adds the missing terms along u,
//!
//!   (T1)  delta_u = u . a_ref + k_hold u . w_ref ,
//!
//! so that HOLD becomes w_u' = a_ref,u + k_p eps_u + k_hold (w_ref,u - w_u): a PD on the error
//! with the reference's acceleration fed forward. Nothing else of law 2 changes: the modes, the
//! roll and across-u parts and the re-planning are law 2's; outside HOLD, and whenever the reference
//! rates are zero, law 3 is law 2 to the bit. Only the part of the reference's motion along u is fed
//! forward: a reference turning about a fixed axis is followed once u lies on that axis (law 2's
//! ORIENT puts it there when the error grows along it), any across-u part is left to law 2.
//!
//! (T2) The reference's angular velocity from the Euler angles' rates (ZYX, world frame):
//! w_world = psi' e_z + theta' Rz(psi) e_y + phi' Rz(psi) Ry(theta) e_x; its acceleration is taken
//! as the same map of the second derivatives, exact when one angle moves at a time (the arc: psi
//! only), and dropping the axes' own turning otherwise. Both are seen in the body frame, R^T.

use crate::hsmc::Measurement;
use crate::identifier::Prediction;
use crate::law2::{self, Internal, Output, Params, MODE_HOLD};

/// The references' first and second time derivatives, [phi, theta, psi] each.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rates {
    pub rate: [f64; 3],
    pub acc: [f64; 3],
}

/// (T2) The world-frame angular vector of Euler-angle derivatives `d` at the reference attitude.
fn world_vector(reference: &[f64; 3], d: &[f64; 3]) -> [f64; 3] {
    let (_, th, psi) = (reference[0], reference[1], reference[2]);
    let (st, ct) = th.sin_cos();
    let (sp, cp) = psi.sin_cos();
    // Rz(psi) e_y = (-sp, cp, 0); Rz(psi) Ry(theta) e_x = (cp ct, sp ct, -st)
    [-sp * d[1] + cp * ct * d[0], cp * d[1] + sp * ct * d[0], d[2] - st * d[0]]
}

/// A world vector in the body frame of the measured attitude, R^T v with R = Rz Ry Rx (L1).
fn to_body(x: &Measurement, v: &[f64; 3]) -> [f64; 3] {
    let (sf, cf) = x.phi.sin_cos();
    let (st, ct) = x.theta.sin_cos();
    let (sp, cp) = x.psi.sin_cos();
    // Rz^T: yaw back, then Ry^T, then Rx^T
    let (a0, a1, a2) = (cp * v[0] + sp * v[1], -sp * v[0] + cp * v[1], v[2]);
    let (b0, b1, b2) = (ct * a0 - st * a2, a1, st * a0 + ct * a2);
    [b0, cf * b1 + sf * b2, -sf * b1 + cf * b2]
}

/// One evaluation of law 3: law 2's [`law2::step`] and, in HOLD, (T1) added to tau2 before the
/// torque limit. Same arguments as law 2's, plus the reference's derivatives.
pub fn step(pr: &Params, st: &Internal, x: &Measurement, reference: &[f64; 3], rates: &Rates, h: f64, seen: Option<&Prediction>) -> (Output, Internal) {
    let (mut out, next) = law2::step(pr, st, x, reference, h, seen);
    if out.mode != MODE_HOLD || (rates.rate == [0.0; 3] && rates.acc == [0.0; 3]) {
        return (out, next);
    }
    let k_hold = if pr.stretches(h) { pr.at_step(h).k_hold } else { pr.k_hold };
    let w = to_body(x, &world_vector(reference, &rates.rate));
    let a = to_body(x, &world_vector(reference, &rates.acc));
    let (sa, ca) = x.alpha.sin_cos();
    // (T1) along u = (cos alpha, sin alpha) of the body (q, r) plane
    let delta = (a[1] * ca + a[2] * sa) + k_hold * (w[1] * ca + w[2] * sa);
    // law 2's tau2 is its demand / k2 clipped; a clipped one stays clipped the same way
    out.tau2 = crate::num::clip_sym(out.tau2 + delta / pr.k2, pr.tau2_max);
    (out, next)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (T2) at zero roll and pitch: a yaw rate is a world z rotation, the body z in the body.
    #[test]
    fn a_yaw_rate_is_the_body_z_rate_when_level() {
        let x = Measurement { phi: 0.0, theta: 0.0, psi: 0.7, p: 0.0, q: 0.0, r: 0.0, alpha: 0.0 };
        let w = to_body(&x, &world_vector(&[0.0, 0.0, 0.7], &[0.0, 0.0, 0.3]));
        assert!((w[0]).abs() < 1e-15 && w[1].abs() < 1e-15 && (w[2] - 0.3).abs() < 1e-15, "{w:?}");
    }

    /// (T2) against finite differences of the rotation: R(t)^T R(t + dt) ~ I + dt [w_body]x.
    #[test]
    fn the_euler_rate_map_matches_the_rotation() {
        let rot = |a: [f64; 3]| {
            let (sf, cf) = a[0].sin_cos();
            let (st, ct) = a[1].sin_cos();
            let (sp, cp) = a[2].sin_cos();
            [[cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf], [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf], [-st, ct * sf, ct * cf]]
        };
        let a0 = [0.3, -0.4, 1.1];
        let d = [0.2, -0.5, 0.7];
        let dt = 1e-7;
        let a1 = [a0[0] + dt * d[0], a0[1] + dt * d[1], a0[2] + dt * d[2]];
        let (r0, r1) = (rot(a0), rot(a1));
        // body-frame rate of the frame a: R0^T (R1 - R0) / dt
        let m = |i: usize, j: usize| (0..3).map(|k| r0[k][i] * (r1[k][j] - r0[k][j])).sum::<f64>() / dt;
        let fd = [m(2, 1), m(0, 2), m(1, 0)];
        let x = Measurement { phi: a0[0], theta: a0[1], psi: a0[2], p: 0.0, q: 0.0, r: 0.0, alpha: 0.0 };
        let w = to_body(&x, &world_vector(&a0, &d));
        for i in 0..3 {
            assert!((w[i] - fd[i]).abs() < 1e-6, "{w:?} vs {fd:?}");
        }
    }
}
