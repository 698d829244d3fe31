//! Law 2: a sequenced, smooth sliding-mode attitude law that brings all three angles to their
//! targets, where eqs. (50), (57) only drive S = C s2 + s3 to zero. Derivation, numbered
//! equations (L1)-(L19) and measured performance: docs/law2.md. Tags below name those equations.
//!
//! The error is split, in the body frame, into a tilt (rotation by gamma about an axis n in the
//! body y-z plane) followed by a roll chi about the body x axis: R_ref = R Rot(n, gamma) Rx(chi).
//! tau2 pushes (q, r) along u = (cos alpha, sin alpha) only; tau1 spins shell and sleeve, turning
//! both the body (roll) and alpha. Three modes:
//! - ORIENT: tau1 steers alpha onto the tilt axis (branch mod pi planned); tau2 only damps.
//! - MOVE:   tau2 removes the tilt as an eigen-axis rotation; tau1 holds alpha (small trim); a
//!   small tilt left across u goes to ROLL (L11c), a large one back to ORIENT.
//! - ROLL:   tau1 removes chi; tau2 damps, and past a few mrad of tilt also pushes it back along
//!   the sweeping u (L15b); back to ORIENT if the tilt drifts out all the same.
//! - HOLD:   the final hold against disturbances: tau2 holds the tilt along u, tau1 the roll, and
//!   an in-phase roll/tau2 dither pushes across u on demand; back to ORIENT only if the error
//!   leaves a band wider than the touch-up thresholds.
//!
//! A sampled-data law: [`step`] is evaluated once per communication point with the time since the
//! previous one; its whole memory is [`Internal`] (part of the FMU state).

use crate::num::clip_sym;
use crate::hsmc::{wrap_pi, Measurement};
use crate::identifier::Prediction;
use crate::plant::disturbance_rates;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

pub const MODE_ORIENT: i32 = 0;
pub const MODE_MOVE: i32 = 1;
pub const MODE_ROLL: i32 = 2;
pub const MODE_HOLD: i32 = 3;

/// The dither's angular frequency [rad/s] by default (L18); the identifier's blocks last one of its
/// periods (L20).
pub const DITHER_W: f64 = 45.0;

/// The law's parameters (rad, s, N.m). Defaults: docs/law2.md, section 5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// The controller's model of the plant: p' = k1 tau1, (q, r)' = k2 tau2 u, z7' = -2 k4 tau1 (eq. 28).
    pub k1: f64,
    pub k2: f64,
    pub k4: f64,
    /// Torque limits the law plans with (and clips to).
    pub tau1_max: f64,
    pub tau2_max: f64,
    /// Cap on the design accelerations [rad/s2] (binds when the torque limits are large).
    pub acc_cap: f64,
    /// Share of each acceleration budget built into the braking surfaces (L6); the rest reaches.
    pub rho: f64,
    /// Surface slopes near zero [1/s]: tilt, alpha orient, roll, alpha trim.
    pub c_t: f64,
    pub c_a: f64,
    pub c_r: f64,
    pub c_m: f64,
    /// Reaching rate inside the boundary layers [1/s].
    pub k_s: f64,
    /// Tilt-rate damping during ROLL [1/s].
    pub k_hold: f64,
    /// ROLL's tilt push (L15b): stiffness [1/s2], reached over roll_tilt_w [rad] of tilt above
    /// roll_tilt0 [rad]; below roll_tilt0 ROLL only damps.
    pub roll_kp: f64,
    pub roll_tilt0: f64,
    pub roll_tilt_w: f64,
    /// MOVE -> ROLL below the tilt eps_in [rad] and the tilt rate v_roll [rad/s]; ORIENT -> ROLL
    /// below the tilt eps_fine and the tilt rate v_fine [rad/s]; v_in [rad/s] bounds the roll rate
    /// at which the roll counts as done and the along-u rate at which MOVE re-plans.
    pub eps_in: f64,
    pub v_in: f64,
    pub v_roll: f64,
    pub v_fine: f64,
    /// ORIENT -> ROLL below the tilt eps_fine [rad]; ROLL -> ORIENT above eps_out [rad].
    pub eps_fine: f64,
    pub eps_out: f64,
    /// MOVE -> ORIENT when the tilt across u exceeds the tilt along u by this [rad].
    pub across_out: f64,
    /// (L11c) Where MOVE would re-orient, it hands a tilt below this [rad] to ROLL instead; 0: it
    /// always re-orients (the law until 2026-12-20).
    pub roll_handover: f64,
    /// Roll error regarded as done [rad].
    pub chi_done: f64,
    /// ORIENT -> MOVE below this alignment error [rad] and its rate [rad/s].
    pub al_in: f64,
    pub dal_in: f64,
    /// Below this demand [rad/s2] the alpha target is frozen.
    pub a_min: f64,
    /// Bandwidth of the filter on the alpha target's rate [rad/s].
    pub rate_w: f64,
    /// Bandwidth of the observer of alpha' = p + z7 [rad/s] (z7 is not measured).
    pub obs_w: f64,
    /// Largest trim of u away from the move axis [rad], and its regularization [rad/s2].
    pub trim_max: f64,
    pub a_floor: f64,
    /// Once the roll is done, ROLL -> HOLD below this tilt [rad], else ORIENT; HOLD -> ORIENT above hold_out
    /// [rad] or a roll error above hold_chi_out [rad].
    pub hold_in: f64,
    pub hold_out: f64,
    pub hold_chi_out: f64,
    /// HOLD's roll tracking gains [1/s2, 1/s] (L16).
    pub hold_kp_roll: f64,
    pub hold_kd_roll: f64,
    /// HOLD's across-u demand gains [1/s2, 1/s] (L17): slow against the dither.
    pub hold_kp_across: f64,
    pub hold_kd_across: f64,
    /// Dither (L18): roll amplitude [rad], angular frequency [rad/s], largest tau2 part [rad/s2],
    /// the share of that part over which the roll amplitude ramps up to full, and the across-u
    /// demands [rad/s2] above which the dither starts and below which it stops (hysteresis).
    pub dither_roll: f64,
    pub dither_w: f64,
    pub dither_acc: f64,
    pub dither_gate: f64,
    pub dither_on: f64,
    pub dither_off: f64,
    /// (L23) The largest forced swing [rad] across u of one identified disturbance component
    /// that HOLD follows instead of fighting; 0: none.
    pub swing_gate: f64,
    /// (L24) Share of the identified components HOLD fights (those above swing_gate) fed forward
    /// across u into the dither's demand: 1 = all, the default since (L20b) keeps the k1, k2
    /// errors out of the fits (before it, feeding them forward cost undisturbed runs, and the
    /// default was 0, feedback only; docs/law2.md, (L24)).
    pub hold_ff: f64,
    /// (L25) The dither's cap grows above dither_acc to what the fought components need,
    /// dither_need_gain times the A that would cancel their peak push across u, up to
    /// dither_acc_max [rad/s2] (0: the cap stays dither_acc).
    pub dither_acc_max: f64,
    pub dither_need_gain: f64,
    /// (L18) Share of the roll budget k1 tau1max the dither's roll acceleration b w^2 may take.
    pub dither_roll_share: f64,
    /// (L18b) Share of a third harmonic in the dither's push along u: the push is A (sin + h/9
    /// sin 3) / (1 - h/9), the same peak A, a fundamental (hence mean push across u) 1 / (1 - h/9)
    /// times the sinusoid's (9/8 at h = 1); 1 = flat top, 0 = the sinusoid of (L18).
    pub dither_push_h3: f64,
    /// (L18c) Share of a third harmonic in the dither's roll acceleration, as dither_push_h3 in
    /// the push: the same peak of tau1, a roll (hence mean push across u) up to 9/8 times the
    /// sinusoid's. It comes in as (L25)'s cap grows from dither_acc to tau2's limit k2 tau2max,
    /// and only where a step has 20 or more samples of the harmonic (10 or fewer: none).
    pub dither_roll_h3: f64,
    /// (L15c) ROLL fits its push along the sweeping u to a tilt demand weighed this much more
    /// across the hold's u (the one HOLD starts with) than along it; 1 = the projection of (L15b).
    pub roll_across_weight: f64,
    /// The longest communication step [s] the gains are made for (L19); above it they are
    /// stretched in time by h_design / h.
    pub h_design: f64,
    /// (L26) The shortest time [s] in which tau1 may cross the range of the roll budget (L8),
    /// -A_r / k1 to A_r / k1; 0 = no ramp. The dither's own rate stays below it (but for the
    /// steepest 7 % of (L18c)'s flat top at its full share), so only the steps of the approach (a
    /// switch of phase, a braking curve's turn) become ramps.
    pub tau1_ramp: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            k1: 1.0 / 0.27, // eq. (26) with the estimated inertias (findings.md)
            k2: 1.0 / 0.375,
            k4: 5.0,
            tau1_max: 5.0, // estimated motor limits (findings.md)
            tau2_max: 10.0,
            acc_cap: 600.0,
            rho: 0.26,
            c_t: 50.0,
            c_a: 40.0,
            c_r: 50.0,
            c_m: 8.5,
            k_s: 50.0,
            k_hold: 30.0,
            roll_kp: 25.0,
            roll_tilt0: 0.006,
            roll_tilt_w: 0.006,
            eps_in: 0.004,
            v_in: 0.008,
            v_roll: 0.012,
            v_fine: 0.1,
            eps_fine: 0.03,
            // (L11b) the touch-up thresholds, widened once the hold could bring a tilt back (R5): a
            // touch-up is a new roll of up to 2 rad, the hold's dither is cheaper
            eps_out: 0.08,
            across_out: 0.05,
            roll_handover: 0.08, // (L11c) eps_out, the tilt at which ROLL itself gives up
            chi_done: 0.003,
            al_in: 0.003,
            dal_in: 0.05,
            a_min: 0.3,
            rate_w: 100.0,
            obs_w: 60.0,
            trim_max: 0.1,
            a_floor: 2.0,
            hold_in: 0.07, // (L11b)
            hold_out: 0.15, // (L11b)
            hold_chi_out: 0.015,
            hold_kp_roll: 900.0,
            hold_kd_roll: 60.0,
            // (L17) in rad/s2 of real push across u: before issue 22 the dither was sized with
            // 1 + kappa = -0.70 instead of kappa = -1.70 (L18), so these gains and the dither's
            // thresholds were 0.70/1.70 of what they did; the factor keeps the thresholds as they
            // were. The gains were 4 x 17/7 = 9.71 until 2026-12-20; 7 asks the dither less for a
            // rate across u that the hold takes out anyway: 0.6-0.8 fewer sign changes of tau1 per
            // second at (A), (B), (C), the same share settled (law2-research.md, R5)
            hold_kp_across: 7.0,
            hold_kd_across: 7.0,
            // (L18) 9 mrad within 95 % of the roll budget (8 mrad within 90 % until 2026-12-20):
            // with (L26)'s ramps the larger roll's chattering stays below the filing-time medians
            // (law2-research.md, R7)
            dither_roll: 0.009,
            dither_w: DITHER_W,
            // the XML's start value of law2_dither_acc (12 since 2026-12-20, R7)
            dither_acc: 12.0,
            dither_gate: 0.3,
            dither_on: 0.012 * 17.0 / 7.0,
            dither_off: 0.002 * 17.0 / 7.0,
            swing_gate: 0.008,
            hold_ff: 1.0, // (L24), with (L20b) (2026-12-21, law2-research.md, R10)
            // above k2 tau2max (26.6 rad/s2 at the plant's k2): where the need asks for it, tau2's
            // clip makes the flat-top push a trapezoid, whose fundamental grows towards 4/pi of the
            // limit (25 until 2026-12-20; law2-research.md, R7)
            dither_acc_max: 35.0,
            dither_need_gain: 2.5,
            dither_roll_share: 0.95,
            dither_push_h3: 1.0,
            // (L18c) 2026-12-20 (law2-research.md, R8)
            dither_roll_h3: 1.0,
            roll_across_weight: 3.0,
            h_design: 0.01,
            // (L26) 1/30 s: 300 N.m/s at the limits of 5 N.m; the dither's largest rate, b w^2 / k1
            // times w, is 0.95 * 5 N.m * 45 rad/s = 214 N.m/s there (law2-research.md, R7), 1.5
            // times that with (L18c)'s flat top at its full share, whose steepest 7 % it trims
            tau1_ramp: 1.0 / 30.0,
        }
    }
}

/// The law's whole memory: 3 integers, 7 floats.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Internal {
    pub mode: i32,
    /// 1: the alpha target must be (re)planned.
    pub fresh: i32,
    /// Observer of the sleeve angle (unwrapped) and of alpha' = p + z7.
    pub alpha_hat: f64,
    pub dalpha_hat: f64,
    /// Unwrapped alpha target and the filtered non-roll rate nu of it.
    pub alpha_d: f64,
    pub dalpha_d: f64,
    /// tau1 applied over the last step.
    pub tau1_prev: f64,
    /// HOLD: the dither's phase [rad] (L18).
    pub phase: f64,
    /// HOLD: 1 while the dither works (L18).
    pub dither: i32,
    /// HOLD: the dither's amplitude envelope, 0..1 (L18); set to 0 as HOLD starts.
    pub envelope: f64,
}

impl Internal {
    pub fn new(alpha0: f64) -> Self {
        Internal { mode: MODE_ORIENT, fresh: 1, alpha_hat: alpha0, dalpha_hat: 0.0, alpha_d: alpha0, dalpha_d: 0.0, tau1_prev: 0.0, phase: 0.0, dither: 0, envelope: 0.0 }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Output {
    pub tau1: f64,
    pub tau2: f64,
    pub mode: i32,
    /// Tilt sliding vector (L9).
    pub sy: f64,
    pub sz: f64,
    /// The scalar surface of the active mode (ORIENT: alpha; MOVE: alpha trim; ROLL: chi), (L7).
    pub s1: f64,
    /// Tilt angle gamma (L2) and roll error chi (L4).
    pub gamma: f64,
    pub chi: f64,
}

/// x + k pi closest to `to`.
fn near_branch(x: f64, to: f64) -> f64 {
    let d = x - to;
    to + d - PI * (d / PI + 0.5).floor()
}

fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

/// (L6) sigma(e) = c e / sqrt(1 + c^2 |e| / (2a)) and d sigma/de: slope c near 0, the braking
/// curve sqrt(2 a |e|) sign(e) far out.
fn sqrt_surface(e: f64, c: f64, a: f64) -> (f64, f64) {
    let x = c * c * e.abs() / (2.0 * a);
    let g = c / (1.0 + x).sqrt();
    let dg = c * (1.0 + 0.5 * x) / ((1.0 + x) * (1.0 + x).sqrt());
    (g * e, dg)
}

/// (L7) Smooth sliding law for e'' = v: s = e' + sigma(e), v = -sigma'(e) e' - a_r sat(s k_s / a_r).
fn scalar_smc(e: f64, de: f64, c: f64, a_tot: f64, rho: f64, k_s: f64) -> (f64, f64) {
    let (sig, dsig) = sqrt_surface(e, c, rho * a_tot);
    let s = de + sig;
    let a_r = (1.0 - rho) * a_tot;
    (-dsig * de - a_r * sat(s * k_s / a_r), s)
}

/// (L17) (sin, cos) of alpha + (1 + kappa) chi (kap1 = 1 + kappa): the body-frame angle now of the
/// direction u will point in once the roll error chi is zero, which only the sleeve drift c turns
/// (F2). HOLD holds the tilt across it, and ROLL (L15c) weighs the tilt across it.
fn hold_axis(al: f64, kap1: f64, chi: f64) -> (f64, f64) {
    (al + kap1 * chi).sin_cos()
}

/// (L1) Body-to-world rotation R = Rz(psi) Ry(theta) Rx(phi), row-major.
fn rot_zyx(phi: f64, th: f64, psi: f64) -> [f64; 9] {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = th.sin_cos();
    let (sp, cp) = psi.sin_cos();
    [
        cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,
        sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,
        -st, ct * sf, ct * cf,
    ]
}

impl Params {
    /// Whether a step of `h` is longer than h_design (L19), beyond the rounding of a master that
    /// computes h as a difference of times.
    pub fn stretches(&self, h: f64) -> bool {
        h > self.h_design * (1.0 + 1e-9)
    }

    /// (L19) The parameters used for a step of `h`: themselves up to h_design; above it, every
    /// rate gain and bandwidth is scaled by f = h_design / h and every stiffness by f^2, so that
    /// gain times step stays what it is at h_design (a sampled-data loop with c h near 1 rings or
    /// switches at the sample rate). The dither keeps its samples per period and its along-u
    /// swing (w and dither_acc scale together). Budgets, thresholds and the slow across-u gains
    /// are physical or already slow and stay.
    pub fn at_step(&self, h: f64) -> Params {
        if !self.stretches(h) {
            return *self;
        }
        let f = self.h_design / h;
        Params {
            c_t: self.c_t * f,
            c_a: self.c_a * f,
            c_r: self.c_r * f,
            c_m: self.c_m * f,
            k_s: self.k_s * f,
            k_hold: self.k_hold * f,
            roll_kp: self.roll_kp * f * f,
            rate_w: self.rate_w * f,
            obs_w: self.obs_w * f,
            hold_kp_roll: self.hold_kp_roll * f * f,
            hold_kd_roll: self.hold_kd_roll * f,
            dither_w: self.dither_w * f,
            dither_acc: self.dither_acc * f * f,
            dither_acc_max: self.dither_acc_max * f * f,
            ..*self
        }
    }
}

/// One evaluation at a communication point, for the measurement `x` and the reference attitude
/// [phi_ref, theta_ref, psi_ref]; `h` is the time since the previous point and `seen` what the
/// disturbance identifier (src/identifier.rs) expects of d1..d3 now, if anything. Returns the
/// torques to hold until the next point and the law's new memory.
pub fn step(pr: &Params, st: &Internal, x: &Measurement, reference: &[f64; 3], h: f64, seen: Option<&Prediction>) -> (Output, Internal) {
    if pr.stretches(h) {
        evaluate(&pr.at_step(h), st, x, reference, h, seen)
    } else {
        evaluate(pr, st, x, reference, h, seen)
    }
}

/// (L23) The forced swing across the unit vector v = (-s0, c0) of the body y-z plane, and its
/// rate, of the identified components, as far as it can be followed: a component
/// d_i = a sin(w t) + b cos(w t) moves the body rates along m_i = eq. (31)'s map of e_i, so the tilt
/// across v swings by (v . m_i) d_i / w^2 with rate (v . m_i) d_i' / w^2 (up to the signs of the
/// tilt vector, eps' ~ -w_yz). A component whose swing S would exceed `gate` is followed by the
/// share gate / S only, a swing of `gate`, and the rest is fought: (L24) its acceleration across v
/// now, (1 - gate / S) (v . m_i) d_i, is the third result, and (L25) its peak, summed over the
/// fought components, the fourth: what the dither must push across u.
fn forced_swing(seen: Option<&Prediction>, x: &Measurement, (s0, c0): (f64, f64), gate: f64) -> (f64, f64, f64, f64) {
    let (mut xf, mut vf, mut ff, mut need) = (0.0, 0.0, 0.0, 0.0);
    let Some(pd) = seen else { return (xf, vf, ff, need) };
    for (i, d) in pd.d.iter().enumerate() {
        if d.omega.is_nan() || d.omega <= 0.0 {
            continue;
        }
        let mut e = [0.0; 3];
        e[i] = 1.0;
        let m = disturbance_rates(x.phi, x.theta, &e);
        let proj = -s0 * m[1] + c0 * m[2];
        let w2 = d.omega * d.omega;
        let (sn, cs) = (d.omega * pd.time).sin_cos();
        let push = (d.a * d.a + d.b * d.b).sqrt() * proj.abs(); // peak push across v
        let share = if push < gate * w2 { 1.0 } else { gate * w2 / push }; // followed share
        xf += share * proj * (d.a * sn + d.b * cs) / w2;
        vf += share * proj * (d.a * cs - d.b * sn) / d.omega;
        ff += (1.0 - share) * proj * (d.a * sn + d.b * cs);
        need += (1.0 - share) * push;
    }
    (xf, vf, ff, need)
}

/// [`step`] with the parameters for this h.
fn evaluate(pr: &Params, st: &Internal, x: &Measurement, reference: &[f64; 3], h: f64, seen: Option<&Prediction>) -> (Output, Internal) {
    let mut n = *st;
    let (p, q, r, al) = (x.p, x.q, x.r, x.alpha);

    // (L1)-(L2) attitude error in the body frame: E = R^T R_ref; b = E e1 the target x axis.
    let rm = rot_zyx(x.phi, x.theta, x.psi);
    let f = rot_zyx(reference[0], reference[1], reference[2]);
    let mut e = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            e[3 * i + j] = rm[i] * f[j] + rm[3 + i] * f[3 + j] + rm[6 + i] * f[6 + j];
        }
    }
    let (bx, by, bz) = (e[0], e[3], e[6]);
    let sgm = (by * by + bz * bz).sqrt();
    let gam = sgm.atan2(bx); // (L2) tilt angle in [0, pi]
    // (L3) tilt vector eps = gamma n, n = (0, -bz, by) / sgm
    let (ey, ez, ny, nz) = if sgm > 1e-9 { (-gam * bz / sgm, gam * by / sgm, -bz / sgm, by / sgm) } else { (0.0, 0.0, 1.0, 0.0) };
    let nx = 0.0;
    // (L4) roll of the remainder, Rot(n, gamma)^T E = Rx(chi), by Rodrigues on E's second column.
    let (cg, sg) = (bx, sgm);
    let (cy0, cy1, cy2) = (e[1], e[4], e[7]);
    let ndv = ny * cy1 + nz * cy2;
    let ncv1 = nz * cy0 - nx * cy2;
    let ncv2 = nx * cy1 - ny * cy0;
    let w1 = cy1 * cg - ncv1 * sg + ny * ndv * (1.0 - cg);
    let w2 = cy2 * cg - ncv2 * sg + nz * ndv * (1.0 - cg);
    let chi = w2.atan2(w1);

    // (L5) observer of alpha' = p + z7: alpha'' = (k1 - 2 k4) tau1, corrected by the wrapped innovation.
    let kab = pr.k1 - 2.0 * pr.k4;
    let mut ah = n.alpha_hat + h * n.dalpha_hat + 0.5 * h * h * kab * n.tau1_prev;
    let mut dah = n.dalpha_hat + h * kab * n.tau1_prev;
    let rp = (-pr.obs_w * h).exp();
    let inn = wrap_pi(al - ah);
    ah += (1.0 - rp * rp) * inn;
    dah += (1.0 - rp) * (1.0 - rp) / h * inn;
    n.alpha_hat = ah;
    n.dalpha_hat = dah;

    // (L8) acceleration budgets from the torque limits
    let a_t = (pr.k2 * pr.tau2_max).min(pr.acc_cap);
    let a_a = ((2.0 * pr.k1 - 2.0 * pr.k4).abs() * pr.tau1_max).min(pr.acc_cap);
    let a_rl = (pr.k1 * pr.tau1_max).min(pr.acc_cap);
    let a_al = ((pr.k1 - 2.0 * pr.k4).abs() * pr.tau1_max).min(pr.acc_cap);
    // (F2) d(alpha - alpha_n)/d(roll) = 1 + kappa, kappa = 1 - 2 k4 / k1: how far u turns per roll
    let kap1 = 2.0 - 2.0 * pr.k4 / pr.k1;

    // (L9) tilt sliding vector S = w_yz - sigma(eps), sigma(eps) = g(gamma) eps
    let a_s = pr.rho * a_t;
    let a_r = (1.0 - pr.rho) * a_t;
    let xg = pr.c_t * pr.c_t * gam / (2.0 * a_s);
    let g = pr.c_t / (1.0 + xg).sqrt();
    let dg = -0.25 * pr.c_t.powi(3) / a_s / ((1.0 + xg) * (1.0 + xg).sqrt());
    let (sy, sz) = (q - g * ey, r - g * ez);
    let sn = (sy * sy + sz * sz).sqrt();
    // eps' ~ -w_yz - p J eps
    let (dey, dez) = (-q + p * ez, -r - p * ey);
    let dgam = if gam > 1e-9 { (ey * dey + ez * dez) / gam } else { 0.0 };
    let ks = a_r / sn.max(a_r / pr.k_s); // vector boundary layer
    // (L10) demanded (q', r'): S' = -kS S
    let ay = -ks * sy + g * dey + dg * dgam * ey;
    let az = -ks * sz + g * dez + dg * dgam * ez;
    // the same without the roll-induced rotation of eps, to point alpha
    let (dy, dz) = (ay - g * p * ez, az + g * p * ey);
    let dn = (dy * dy + dz * dz).sqrt();
    let wn = (q * q + r * r).sqrt();

    // (L11) modes, with hysteresis
    let e_a_prev = ah - n.alpha_d;
    match n.mode {
        MODE_ORIENT => {
            if gam < pr.eps_fine && wn < pr.v_fine {
                n.mode = MODE_ROLL;
            } else if n.fresh == 0 && e_a_prev.abs() < pr.al_in && (dah + p - n.dalpha_d).abs() < pr.dal_in {
                n.mode = MODE_MOVE;
            }
        }
        MODE_MOVE => {
            let (sa0, ca0) = al.sin_cos();
            let e_par = ey * ca0 + ez * sa0;
            let e_perp = -ey * sa0 + ez * ca0;
            let w_par = q * ca0 + r * sa0;
            if gam < pr.eps_in && wn < pr.v_roll {
                n.mode = MODE_ROLL;
            } else if (e_par.abs() < pr.eps_in && w_par.abs() < pr.v_in) || e_perp.abs() > e_par.abs() + pr.across_out {
                // residual tilt is across u, or a disturbance drives it there
                if gam < pr.roll_handover {
                    // (L11c) small: ROLL's push along the sweeping u takes it out (L15b, L15c). A
                    // re-plan would roll up to 2 rad to turn u onto it, and ROLL roll it back,
                    // leaving u where it was (alpha + kappa chi turns only with c, F2)
                    n.mode = MODE_ROLL;
                } else {
                    n.mode = MODE_ORIENT; // re-orient
                    n.fresh = 1;
                }
            }
        }
        MODE_ROLL => {
            let rolled = chi.abs() < pr.chi_done && p.abs() < pr.v_in;
            if rolled && gam < pr.hold_in {
                n.mode = MODE_HOLD;
                n.phase = 0.0;
                n.dither = 0;
                n.envelope = 0.0; // the dither starts from zero
            } else if gam > pr.eps_out || rolled {
                // the tilt left the band during the roll, or is still above hold_in after it: touch up
                n.mode = MODE_ORIENT;
                n.fresh = 1;
            }
        }
        _ => {
            if gam > pr.hold_out || chi.abs() > pr.hold_chi_out {
                n.mode = MODE_ORIENT;
                n.fresh = 1;
            }
        }
    }

    // (L12) alpha target: the direction of D (mod pi), branch planned on entering ORIENT
    let ad_prev = n.alpha_d;
    let ad_fresh = n.fresh;
    if n.mode == MODE_ORIENT {
        if dn > pr.a_min || n.fresh == 1 {
            let raw = if dn > 1e-12 { dz.atan2(dy) } else { ah };
            if n.fresh == 1 {
                let b0 = near_branch(raw, ah);
                n.alpha_d = b0;
                let mut best = f64::INFINITY;
                for kk in -2..=2 {
                    let bk = b0 + kk as f64 * PI;
                    let ea = ah - bk;
                    let chi_c = wrap_pi(chi + ea / kap1); // roll left for ROLL
                    let cost = 2.0 * (ea.abs() / (pr.rho * a_a)).sqrt() + 2.0 * (chi_c.abs() / (pr.rho * a_rl)).sqrt();
                    if cost < best {
                        best = cost;
                        n.alpha_d = bk;
                    }
                }
                n.fresh = 0;
            } else {
                n.alpha_d = near_branch(raw, n.alpha_d);
            }
        }
        // nu: rotation of the target not caused by the roll (zero at rest)
        if ad_fresh == 1 {
            n.dalpha_d = 0.0;
        } else {
            let rr = (-pr.rate_w * h).exp();
            n.dalpha_d = rr * n.dalpha_d + (1.0 - rr) * ((n.alpha_d - ad_prev) / h + p);
        }
    }

    let (sa, ca) = al.sin_cos();
    let mut au = ay * ca + az * sa; // demand along u
    let ap = -ay * sa + az * ca; // demand across u

    // (L13) tau2: the demand projected on u = (cos alpha, sin alpha)
    if n.mode == MODE_ORIENT {
        au = -pr.k_s * (q * ca + r * sa); // no tilt push while orienting: damp only
    } else if n.mode == MODE_ROLL {
        // (L15b) damping along u; past roll_tilt0 of tilt, blended over roll_tilt_w into a PD on
        // the tilt along the sweeping u with the tilt's rate in the rolling body, eps' = -w - p J eps
        // as a demand vector on (q', r'): -k_hold w + blend (roll_kp eps + k_hold (eps' + w)).
        let blend = if pr.roll_tilt_w > 0.0 { ((gam - pr.roll_tilt0) / pr.roll_tilt_w).clamp(0.0, 1.0) } else { 0.0 };
        let vy = -pr.k_hold * q + blend * (pr.roll_kp * ey + pr.k_hold * (dey + q));
        let vz = -pr.k_hold * r + blend * (pr.roll_kp * ez + pr.k_hold * (dez + r));
        // (L15c) tau2 pushes along the sweeping u only. In the hold's frame, u_h = (c0, s0) (its
        // aim al + kap1 chi, as in (L17)) and v = (-s0, c0), the demand is (a_par, a_v); the push
        // au along u gives (uu au, uv au). au is the weighted least-squares fit, the error across
        // u_h weighed roll_across_weight times: what is left across u_h when the roll ends is what
        // HOLD can only fight with the dither, so ROLL takes it out while it still can.
        let (s0, c0) = hold_axis(al, kap1, chi);
        let (uu, uv) = (ca * c0 + sa * s0, -ca * s0 + sa * c0);
        let (a_par, a_v) = (vy * c0 + vz * s0, -vy * s0 + vz * c0);
        let wr = pr.roll_across_weight;
        au = (wr * uv * a_v + uu * a_par) / (wr * uv * uv + uu * uu);
    } else if n.mode == MODE_HOLD {
        // (L16) along u: w' = k_p eps - k_hold w, critically damped (k_p = k_hold^2 / 4)
        au = 0.25 * pr.k_hold * pr.k_hold * (ey * ca + ez * sa) - pr.k_hold * (q * ca + r * sa);
    }

    // (L14), (L14b), (L15) tau1
    let (tau1, s1) = match n.mode {
        MODE_ORIENT => {
            // e_a = alpha - alpha_d, alpha_d' = -p + nu: e_a'' = (2 k1 - 2 k4) tau1
            let e_a = ah - n.alpha_d;
            let de_a = dah + p - n.dalpha_d;
            let (u, s) = scalar_smc(e_a, de_a, pr.c_a, a_a, pr.rho, pr.k_s);
            (u / (2.0 * pr.k1 - 2.0 * pr.k4), s)
        }
        MODE_MOVE => {
            // eigen-axis move; u held near alpha_d with a bounded trim delta toward the across-u demand
            let dlt = clip_sym(au * ap / (au * au + pr.a_floor * pr.a_floor), pr.trim_max);
            let e_a = ah - (n.alpha_d + dlt);
            let (u, s) = scalar_smc(e_a, dah, pr.c_m, a_al, pr.rho, pr.k_s);
            (u / (pr.k1 - 2.0 * pr.k4), s) // alpha'' = (k1 - 2 k4) tau1
        }
        MODE_ROLL => {
            // chi' = -p, chi'' = -k1 tau1
            let (u, s) = scalar_smc(chi, -p, pr.c_r, a_rl, pr.rho, pr.k_s);
            (-u / pr.k1, s)
        }
        _ => {
            // (L17) across u: u's direction in the target frame is alpha - chi, which turns at
            // (1 + kappa) p + c (F2); alpha - chi + (1 + kappa) chi turns only with the sleeve drift c:
            // where u points at zero roll error, free of the dither's swing and without lag when c
            // turns u. v is across it; in the body, at the angle alpha + (1 + kappa) chi + pi/2.
            // The demand across v is slow against the dither. (L23) It holds the tilt across v on
            // the identified disturbance's forced swing, not on zero: one push fewer.
            let (s0, c0) = hold_axis(al, kap1, chi);
            let (xf, vf, ff, need) = forced_swing(seen, x, (s0, c0), pr.swing_gate);
            let (p_perp, d_perp) = (pr.hold_kp_across * (-ey * s0 + ez * c0 - xf), pr.hold_kd_across * (-q * s0 + r * c0 + vf));
            // (L24) the fought components' push across v is cancelled, not left to the PD: eps_v''
            // = -(push across v) - (v . w), so the push asked for is the PD minus ff
            let a_perp = p_perp - d_perp - pr.hold_ff * ff;
            // (L18) in-phase dither: the roll follows chi_d = b sin(phase); tau2 adds A sin(phase)
            // along u. The roll turns u by (1 + kappa) chi_d (F2), and the roll acceleration about
            // the axis the along-u swing has tilted pushes across u too: the mean push across u is
            // kappa <chi_d A sin> = |kappa| A b / 2 = 1.70 A b / 2 (docs/law2.md, (F5); checked
            // against eq. (28) in tests/python/test_hold_bound.py). A = 2 a_perp / (|kappa| b_max), capped at dither_acc; the
            // dither starts when |a_perp| exceeds dither_on and stops when both its terms, the tilt
            // across u and its rate, are below dither_off (so a small residual is left alone and a
            // started correction is finished, not stopped where the two cancel on the way); b ramps
            // up with |A| to b_max: dither_roll, or less where dither_roll_share (95 %) of the roll budget (L8) cannot swing it.
            let b_max = pr.dither_roll.min(pr.dither_roll_share * a_rl / (pr.dither_w * pr.dither_w));
            // (L18b) the push's waveform (sin + h/9 sin 3) / (1 - h/9) has the peak 1 and the
            // fundamental 1 / (1 - h/9): the mean push across u is that times |kappa| A b / 2
            let u_peak = 1.0 - pr.dither_push_h3 / 9.0;
            let turn0 = (kap1 - 1.0).abs() * b_max / u_peak; // |kappa| b_max times the fundamental
            // (L25) the cap: dither_acc, or what the fought components need (dither_need_gain times
            // the A that cancels their peak push), up to dither_acc_max; dither_acc = 0: no dither
            let cap = if turn0 > 0.0 && pr.dither_acc > 0.0 { pr.dither_acc.max(pr.dither_acc_max.min(2.0 * pr.dither_need_gain * need / turn0)) } else { pr.dither_acc };
            // (L18c) the roll's third harmonic: in as the cap nears tau2's limit (where the push
            // alone runs out), out where a step has too few samples of it (10 ms: 4.7)
            let in_need = if a_t > pr.dither_acc { ((cap - pr.dither_acc) / (a_t - pr.dither_acc)).clamp(0.0, 1.0) } else { 1.0 };
            let in_samples = ((TAU / (3.0 * pr.dither_w * h) - 10.0) / 10.0).clamp(0.0, 1.0);
            let g = pr.dither_roll_h3 * in_need * in_samples;
            let r_peak = 1.0 - g / 9.0;
            let turn = turn0 / r_peak;
            let ramp = pr.dither_gate * cap;
            if a_perp.abs() > pr.dither_on {
                n.dither = 1;
            } else if p_perp.abs().max(d_perp.abs()) < pr.dither_off {
                n.dither = 0;
            }
            let (a_dith, share) = if n.dither == 1 && turn > 0.0 && ramp > 0.0 {
                let a = clip_sym(2.0 * a_perp / turn, cap);
                (a, ((a.abs() - 2.0 * pr.dither_off / turn) / ramp).clamp(0.0, 1.0))
            } else {
                (0.0, 0.0) // off, or no roll budget: nothing to push with
            };
            // the amplitude follows that share by at most its full value per dither period, so
            // the dither starts and stops smoothly, not with a step of chi_d and of the push
            let slew = pr.dither_w * h / TAU;
            let share = n.envelope + clip_sym(share - n.envelope, slew);
            n.envelope = share;
            let b = b_max * share;
            n.phase = (n.phase + pr.dither_w * h) % TAU;
            let (sp, cp) = n.phase.sin_cos();
            let (s3, c3) = (3.0 * n.phase).sin_cos();
            au += a_dith * share * (sp + pr.dither_push_h3 / 9.0 * s3) / u_peak;
            // (L16) roll tracks chi_d: chi'' = -k1 tau1; (L18c) chi_d = b (sin + g/81 sin 3) / r_peak,
            // whose acceleration -b w^2 (sin + g/9 sin 3) / r_peak has the peak b w^2
            let w = pr.dither_w;
            let e_chi = chi - b * (sp + g / 81.0 * s3) / r_peak;
            let acc = -b * w * w * (sp + g / 9.0 * s3) / r_peak - pr.hold_kp_roll * e_chi - pr.hold_kd_roll * (-p - b * w * (cp + g / 27.0 * c3) / r_peak);
            (-acc / pr.k1, e_chi)
        }
    };
    let tau2 = clip_sym(au / pr.k2, pr.tau2_max);
    let mut tau1 = clip_sym(tau1, pr.tau1_max); // no integrator anywhere: no wind-up
    // (L26) tau1 ramps: at most 2 A_r / k1 per tau1_ramp; the observer (L5) is fed what is applied
    let d = 2.0 * a_rl / (pr.k1.abs() * pr.tau1_ramp) * h;
    if d > 0.0 && d.is_finite() {
        tau1 = n.tau1_prev + clip_sym(tau1 - n.tau1_prev, d);
    }
    n.tau1_prev = tau1;
    (Output { tau1, tau2, mode: n.mode, sy, sz, s1, gamma: gam, chi }, n)
}
