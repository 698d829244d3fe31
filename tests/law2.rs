//! Law 2's final hold (docs/law2.md (L16)-(L18)) on the plant of eq. (28): a tilt across u, which
//! no torque can push directly (F1), is brought back by the in-phase roll/tau2 dither alone,
//! without leaving HOLD for a touch-up roll; with the dither switched off it stays; and while the
//! sleeve drifts (u turning), the dither stays a smooth oscillation instead of switching at the
//! sample rate; and it holds a constant disturbance across u; and with its disturbance
//! identifier it lets a disturbance's forced swing happen instead of fighting it (L20)-(L23).

use spherical_hsmc::closed_loop::measure;
use spherical_hsmc::hsmc::{wrap_pi, Measurement};
use spherical_hsmc::law2::{self, Internal, Params, MODE_HOLD};
use spherical_hsmc::plant::{Gains, Inputs, SleeveModel, State};

fn gains() -> Gains {
    // The estimates of findings.md (not from the paper).
    Gains::from_inertias(0.27, 0.27, 0.03, 0.105, 0.17, SleeveModel::Published)
}

struct Run {
    /// Largest |phi|, |theta|, |psi| over the last second.
    final_error: f64,
    /// Largest |phi| (the roll the dither spends) over the run.
    max_roll: f64,
    /// Every step stayed in HOLD.
    held: bool,
    max_tau: (f64, f64),
    /// tau1 at every step.
    tau1: Vec<f64>,
}

/// Target: the origin. Start: rotated by `yaw` about the body z axis, at rest; the sleeve at
/// alpha = 0, so u = body y and the error lies across u; the sleeve turning at `z7` relative to
/// the shell (z7 + (2 k4 / k1) p is conserved, F4: u keeps turning at that rate while the roll is
/// held); `d` the disturbances d1..d3 of eq. (31), constant. The law starts in HOLD, as after a
/// roll.
fn run(pr: &Params, yaw: f64, z7: f64, d: [f64; 3], h: f64, t_end: f64) -> Run {
    let k = gains();
    let mut x = State::new([0.0, 0.0, yaw], [0.0; 3], z7, 0.0);
    let mut mem = Internal { mode: MODE_HOLD, fresh: 0, ..Internal::new(0.0) };
    let n = (t_end / h).round() as usize;
    let mut r = Run { final_error: 0.0, max_roll: 0.0, held: true, max_tau: (0.0, 0.0), tau1: Vec::with_capacity(n) };
    for i in 0..n {
        let m = measure(&x);
        let (out, next) = law2::step(pr, &mem, &m, &[0.0; 3], h, None);
        mem = next;
        r.held &= out.mode == MODE_HOLD;
        r.max_tau = (r.max_tau.0.max(out.tau1.abs()), r.max_tau.1.max(out.tau2.abs()));
        r.tau1.push(out.tau1);
        let u = Inputs { tau1: out.tau1, tau2: out.tau2, d };
        x = x.advance(&u, &k, h, x.substeps(&u, &k, h));
        r.max_roll = r.max_roll.max(x.euler[0].abs());
        if (i + 1) as f64 * h >= t_end - 1.0 {
            r.final_error = x.euler.iter().fold(r.final_error, |a, e| a.max(e.abs()));
        }
    }
    r
}

fn params() -> Params {
    let k = gains();
    Params { k1: k.k1, k2: k.k2, k4: k.k4, ..Params::default() }
}

#[test]
fn the_dither_brings_a_tilt_across_u_back_without_a_touch_up() {
    let pr = params();
    for h in [1e-3, 1e-2] {
        let r = run(&pr, 0.012, 0.0, [0.0; 3], h, 6.0);
        assert!(r.held, "h = {h}: left HOLD");
        assert!(r.final_error < 3e-3, "h = {h}: error {} over the last second", r.final_error);
        assert!(r.max_roll < 0.02, "h = {h}: the dither rolled {} rad", r.max_roll);
        assert!(r.max_tau.0 <= pr.tau1_max && r.max_tau.1 <= pr.tau2_max);
    }
}

#[test]
fn without_the_dither_the_tilt_across_u_stays() {
    let pr = Params { dither_acc: 0.0, ..params() };
    let r = run(&pr, 0.012, 0.0, [0.0; 3], 1e-3, 6.0);
    assert!(r.final_error > 0.011, "error {} although nothing pushes across u", r.final_error);
}

/// A constant psi'' disturbance (d3 of eq. (31); at this target it turns about the body z axis,
/// across u = body y) is held inside the 0.02 rad band by the dither alone (L18). The dither's
/// cap of 10 rad/s2 and roll of 8 mrad do it; the cap of 6 rad/s2 and roll of 6 mrad with the
/// sinusoidal push used before (until 2026-12-14 and issue 22's redesign) let the same disturbance
/// carry the tilt out of the band (83 mrad over the last second; out of HOLD with the touch-up
/// threshold of 70 mrad used until (L11b)).
#[test]
fn the_dither_holds_a_constant_disturbance_across_u() {
    let d = [0.0, 0.0, 0.024];
    for h in [1e-3, 1e-2] {
        let r = run(&params(), 0.0, 0.0, d, h, 8.0);
        assert!(r.held, "h = {h}: left HOLD");
        assert!(r.final_error < 0.01, "h = {h}: error {} over the last second", r.final_error);
        assert!(r.max_roll < 0.02, "h = {h}: the dither rolled {} rad", r.max_roll);
    }
    let weak = Params { dither_acc: 6.0, dither_roll: 0.006, dither_roll_share: 0.7, dither_push_h3: 0.0, ..params() };
    let r = run(&weak, 0.0, 0.0, d, 1e-3, 8.0);
    assert!(r.final_error > 0.02, "the old cap held it too: error {}", r.final_error);
}

/// Sign changes of the step-to-step change of `x` per second.
fn chattering(x: &[f64], h: f64) -> f64 {
    let d: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).filter(|d| d.abs() > 1e-9).collect();
    d.windows(2).filter(|w| w[0] * w[1] < 0.0).count() as f64 / (x.len() as f64 * h)
}

/// A slow roll disturbance leaves the sleeve turning (u at up to 1.5 rad/s in the Monte Carlo).
/// The across-u direction (L17) must follow u without lag: measured from a filtered u, it lagged
/// by a few tenths of a radian, the dither's own push along u then fed back into the across-u
/// demand within one step, and tau1, tau2 alternated from sample to sample (160 sign changes of
/// dtau/dt per second instead of the dither's 14).
#[test]
fn the_dither_stays_smooth_while_the_sleeve_turns_u() {
    let pr = params();
    let h = 1e-3;
    let skip = (0.3 / h) as usize; // past the dither's start
    // the 45 rad/s dither alone: 2 w / (2 pi) = 14.3 per second
    for z7 in [-1.5, 0.0, 0.5, 1.5] {
        let r = run(&pr, 0.012, z7, [0.0; 3], h, 1.5);
        let rate = chattering(&r.tau1[skip..], h);
        assert!(rate < 20.0, "z7 = {z7}: {rate} sign changes of dtau1/dt per second");
    }
}

/// The paper's scenario (start (pi/2, pi/4, pi/4) at rest, target (pi/6, pi/3, pi/2)) at a
/// communication step of `h`, with the torque limits `lim`: the largest angle error over the last
/// second and the sign changes of dtau1/dt per second.
fn paper_run(pr: &Params, h: f64, t_end: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    let k = gains();
    let target = [PI / 6.0, PI / 3.0, PI / 2.0];
    let mut x = State::new([PI / 2.0, PI / 4.0, PI / 4.0], [0.0; 3], 0.0, 0.0);
    let mut mem = Internal::new(0.0);
    let n = (t_end / h).round() as usize;
    let (mut err, mut tau1) = (0.0f64, Vec::with_capacity(n));
    for i in 0..n {
        let m = measure(&x);
        let (out, next) = law2::step(pr, &mem, &m, &target, h, None);
        mem = next;
        tau1.push(out.tau1);
        let u = Inputs { tau1: out.tau1, tau2: out.tau2, d: [0.0; 3] };
        x = x.advance(&u, &k, h, x.substeps(&u, &k, h));
        if (i + 1) as f64 * h >= t_end - 1.0 {
            err = (0..3).fold(err, |a, j| a.max((x.euler[j] - target[j]).abs()));
        }
    }
    (err, chattering(&tau1, h))
}

/// (L19) Above the 10 ms the gains are made for, the law stretches them in time (gain times step
/// stays as at 10 ms). At 20 ms without a torque limit it then still reaches the paper's target,
/// smoothly; with the 10 ms gains it switches at the sample rate and does not get there.
#[test]
fn above_ten_ms_the_stretched_gains_still_reach_the_target_smoothly() {
    let unlimited = Params { tau1_max: 1e9, tau2_max: 1e9, tau1_ramp: 0.0, ..params() };
    for h in [0.015, 0.02] {
        let (err, rate) = paper_run(&unlimited, h, 4.0);
        assert!(err < 0.01, "h = {h}: error {err} over the last second");
        assert!(rate < 5.0, "h = {h}: {rate} sign changes of dtau1/dt per second");
    }
    let (err, rate) = paper_run(&Params { h_design: f64::INFINITY, ..unlimited }, 0.02, 4.0);
    assert!(err > 0.1 && rate > 20.0, "the 10 ms gains at 20 ms: error {err}, {rate} sign changes per second");
    // At and below h_design nothing changes.
    assert_eq!(params().at_step(0.01), params());
    assert_eq!(params().at_step(0.01 + 1e-15), params()); // a master's rounding of h
    assert_eq!(params().at_step(1e-3), params());
}

/// A HOLD against d = (0, 0, D3 sin(w t)) that starts with the sleeve across the disturbance (u
/// along body y, d3 pushing mostly along body z at phi = theta = 0): the largest angle error over
/// the last 2 s of `t_end` (angles as attitudes, modulo 2 pi), with the identifier (L20)-(L23)
/// when `gate` > 0, and the number of steps out of HOLD.
fn swing_run(gate: f64, d3: f64, f: f64, h: f64, t_end: f64) -> (f64, usize) {
    swing_run_with(Params { swing_gate: gate, ..params() }, d3, f, h, t_end)
}

fn swing_run_with(pr: Params, d3: f64, f: f64, h: f64, t_end: f64) -> (f64, usize) {
    use spherical_hsmc::identifier::{Config, Identifier};
    let k = gains();
    let gate = pr.swing_gate;
    let cfg = Config::default();
    let mut id = Identifier::new(&cfg);
    let mut x = State::new([0.0; 3], [0.0; 3], 0.0, 0.0);
    let mut mem = Internal { mode: MODE_HOLD, fresh: 0, ..Internal::new(0.0) };
    let n = (t_end / h).round() as usize;
    let (mut err, mut left) = (0.0f64, 0);
    for i in 0..n {
        let t = i as f64 * h;
        let m = measure(&x);
        let seen = if gate > 0.0 { id.prediction(t) } else { None };
        let (out, next) = law2::step(&pr, &mem, &m, &[0.0; 3], h, seen.as_ref());
        mem = next;
        left += usize::from(out.mode != MODE_HOLD);
        if gate > 0.0 {
            id.observe(&cfg, [pr.k1, pr.k2], t, &m, [out.tau1, out.tau2]);
        }
        let u = Inputs { tau1: out.tau1, tau2: out.tau2, d: [0.0, 0.0, d3 * (std::f64::consts::TAU * f * t).sin()] };
        x = x.advance(&u, &k, h, x.substeps(&u, &k, h));
        if t >= t_end - 2.0 {
            err = x.euler.iter().fold(err, |a, e| a.max(wrap_pi(*e).abs()));
        }
    }
    (err, left)
}

/// (L20)-(L23) A 1 Hz disturbance across u at the paper's bound D3 = 0.3 rad/s2 forces a swing of
/// about 8 mrad; fought by the dither alone it carries the hold to the edge of the 0.02 rad band.
/// With the identifier HOLD lets that swing happen and holds the rest: over the last 2 s of 8 s
/// the error stays within half the band (without: 13-14 mrad at 1 ms and 10 ms), and the run
/// never leaves HOLD.
#[test]
fn the_hold_follows_an_identified_swing_instead_of_fighting_it() {
    for h in [1e-3, 1e-2] {
        let (fought, _) = swing_run(0.0, 0.3, 1.0, h, 8.0);
        let (followed, left) = swing_run(0.015, 0.3, 1.0, h, 8.0);
        eprintln!("h = {h}: fought {fought:.4} rad, followed {followed:.4} rad");
        assert!(fought > 0.012, "h = {h}: without the identifier the error was only {fought}");
        assert!(followed < 0.01, "h = {h}: {followed} with the identifier, {fought} without");
        assert_eq!(left, 0, "h = {h}: left HOLD");
    }
}

/// law2_swing_gate = 0 is law 2 without the identifier, bit for bit: the FMU model in the project's
/// closed loop under a disturbance, against law2::step fed nothing.
#[test]
fn a_closed_gate_is_law_2_without_the_identifier() {
    use spherical_hsmc::closed_loop::Scenario;
    use spherical_hsmc::models::hsmc_controller::{law2_params, md::vr as cv};
    fn d(t: f64) -> [f64; 3] {
        [0.2 * (2.0 * t).sin(), 0.1 * (5.0 * t).cos(), 0.3 * (7.0 * t).sin()]
    }
    let mut sc = Scenario::paper(2, 1e-3, 8.0);
    sc.controller[cv::law2_swing_gate] = 0.0;
    (sc.controller[cv::tau1_max], sc.controller[cv::tau2_max]) = (5.0, 10.0);
    sc.disturbance = d;
    let got = sc.run().expect("closed loop");
    let pr = law2_params(&sc.controller);
    let target = [sc.controller[cv::phi_ref], sc.controller[cv::theta_ref], sc.controller[cv::psi_ref]];
    let mut x = sc.start;
    let mut mem = Internal::new(x.alpha);
    for (i, s) in got.iter().enumerate() {
        let m = measure(&x);
        let (out, next) = law2::step(&pr, &mem, &m, &target, 1e-3, None);
        mem = next;
        assert_eq!((out.tau1.to_bits(), out.tau2.to_bits()), (s.u.tau1.to_bits(), s.u.tau2.to_bits()), "step {i}");
        let u = Inputs { tau1: out.tau1, tau2: out.tau2, d: d(s.t) };
        x = x.advance(&u, &sc.plant, 1e-3, x.substeps(&u, &sc.plant, 1e-3));
    }
    assert!(got.len() > 3000);
    // and with the gate open the same loop differs once HOLD has a fit to follow
    sc.controller[cv::law2_swing_gate] = 0.015;
    let open = sc.run().expect("closed loop");
    assert!(open.iter().zip(&got).any(|(a, b)| a.u.tau2 != b.u.tau2));
}

/// (L23)-(L25) A slow disturbance across u whose swing is too large to follow whole: HOLD follows
/// the share of it that fits in the swing gate (8 mrad) and fights the rest with a dither sized
/// from the identified push, the fought part fed forward (L24). d3 = 0.05 rad/s2 at 0.25 Hz (a
/// 20 mrad swing): over the last 2 s of 10 s the error stays in the 0.02 rad band at 1 ms and
/// 10 ms. d3 = 0.15 rad/s2 at 0.3 Hz (42 mrad) at 1 ms: held at 10.1 mrad; with the dither's cap
/// held at dither_acc (dither_acc_max = 0) the error over the last 2 s is 36.4 mrad, out of the
/// band. And the cap may ask for more than tau2 can give (dither_acc_max 35 rad/s2 against k2
/// tau2max = 26.6): d3 = 0.31 rad/s2 at 0.45 Hz (39 mrad) at 1 ms is held at 16.7 mrad, and with
/// the cap at 25 rad/s2, a push that never reaches tau2's limit, the hold leaves the band (25.2
/// mrad); both with the sinusoidal roll, so that the cap alone decides. (L18c) Where the push is
/// at tau2's limit, the roll's flat top gives the rest: d3 = 0.38 rad/s2 at 0.55 Hz is held at
/// 16.5 mrad, and leaves the band with the sinusoidal roll (20.8 mrad). None of these runs leaves
/// HOLD. (The figures since (L20b), with the fought part fed forward; before it the cases were
/// 0.12 rad/s2 at 0.3 Hz, 0.25 and 0.29 rad/s2 at 0.45 Hz, which the hold now keeps in the band
/// without the feature each case is for.)
#[test]
fn the_hold_follows_what_fits_and_fights_the_rest_with_a_sized_dither() {
    for h in [1e-3, 1e-2] {
        let (err, left) = swing_run_with(params(), 0.05, 0.25, h, 10.0);
        eprintln!("h = {h}: {err:.4} rad");
        assert_eq!(left, 0, "h = {h}: left HOLD");
        assert!(err < 0.02, "h = {h}: {err} rad, out of the band");
    }
    let (sized, left) = swing_run_with(params(), 0.15, 0.3, 1e-3, 10.0);
    let (capped, _) = swing_run_with(Params { dither_acc_max: 0.0, ..params() }, 0.15, 0.3, 1e-3, 10.0);
    eprintln!("0.15 rad/s2 at 0.3 Hz: sized {sized:.4} rad, cap at dither_acc {capped:.4} rad");
    assert!(sized < 0.02 && left == 0, "{sized} rad with the sized dither (left HOLD {left} steps)");
    assert!(capped > 0.02, "the cap at dither_acc held it too ({capped} rad): the test shows nothing");
    let sine_roll = Params { dither_roll_h3: 0.0, ..params() };
    let (clipped, left) = swing_run_with(sine_roll, 0.31, 0.45, 1e-3, 10.0);
    let (within, _) = swing_run_with(Params { dither_acc_max: 25.0, ..sine_roll }, 0.31, 0.45, 1e-3, 10.0);
    eprintln!("0.31 rad/s2 at 0.45 Hz: cap 35 {clipped:.4} rad, cap 25 {within:.4} rad");
    assert!(clipped < 0.02 && left == 0, "{clipped} rad with the cap of 35 rad/s2 (left HOLD {left} steps)");
    assert!(within > 0.02, "the cap of 25 rad/s2 held it too ({within} rad): the test shows nothing");
    let (flat, left) = swing_run_with(params(), 0.38, 0.55, 1e-3, 10.0);
    let (sine, _) = swing_run_with(sine_roll, 0.38, 0.55, 1e-3, 10.0);
    eprintln!("0.38 rad/s2 at 0.55 Hz: flat-top roll {flat:.4} rad, sinusoidal roll {sine:.4} rad");
    assert!(flat < 0.02 && left == 0, "{flat} rad with the roll's flat top (left HOLD {left} steps)");
    assert!(sine > 0.02, "the sinusoidal roll held it too ({sine} rad): the test shows nothing");
}

/// (L18b) The flat-top push along u, (sin + sin 3 / 9) / (8 / 9), has the sinusoid's peak and a
/// fundamental 9/8 of it: at the same cap on tau2's dither part, 12 % more mean push across u.
/// A constant psi'' disturbance across u (as above) of 0.065 rad/s2 at 1 ms and 0.085 rad/s2 at
/// 10 ms is held within 15 mrad by the flat top (measured 12.3 mrad at both over the last second,
/// the dither's 9 mrad of roll included) and carries the sinusoid's hold out of the band (50 and
/// 41 mrad). (With the dither's 8 mrad of roll before (L26), the same at 0.05 and 0.07 rad/s2.)
#[test]
fn the_flat_top_push_holds_more_across_u_than_the_sinusoid() {
    let sine = Params { dither_push_h3: 0.0, ..params() };
    for (d3, h) in [(0.065, 1e-3), (0.085, 1e-2)] {
        let flat = run(&params(), 0.0, 0.0, [0.0, 0.0, d3], h, 8.0);
        let sin = run(&sine, 0.0, 0.0, [0.0, 0.0, d3], h, 8.0);
        eprintln!("d3 = {d3} at h = {h}: flat top {:.4} rad, sinusoid {:.4} rad", flat.final_error, sin.final_error);
        assert!(flat.held && flat.final_error < 0.015, "h = {h}: the flat top left {} rad", flat.final_error);
        assert!(flat.max_tau.0 <= params().tau1_max && flat.max_tau.1 <= params().tau2_max);
        assert!(sin.final_error > 0.02, "h = {h}: the sinusoid held it too ({} rad): the test shows nothing", sin.final_error);
    }
}

/// Law 2 in closed loop on eq. (28) at 1 ms, from the Euler angles `euler` at rest (sleeve at
/// alpha = 0), under a constant psi'' disturbance `d3`, to the target at the origin, for at most
/// 8 s. `visit` sees each step: its index, the law's memory before and after it, its output, the
/// measurement and the state; the first Some it returns ends the run with that value.
fn from_rest<T>(pr: &Params, euler: [f64; 3], d3: f64, mut visit: impl FnMut(usize, &Internal, &Internal, &law2::Output, &Measurement, &State) -> Option<T>) -> Option<T> {
    let (k, h) = (gains(), 1e-3);
    let mut x = State::new(euler, [0.0; 3], 0.0, 0.0);
    let mut mem = Internal::new(0.0);
    for i in 0..8000 {
        let m = measure(&x);
        let (out, next) = law2::step(pr, &mem, &m, &[0.0; 3], h, None);
        if let Some(v) = visit(i, &mem, &next, &out, &m, &x) {
            return Some(v);
        }
        mem = next;
        let u = Inputs { tau1: out.tau1, tau2: out.tau2, d: [0.0, 0.0, d3] };
        x = x.advance(&u, &k, h, x.substeps(&u, &k, h));
    }
    None
}

/// The rate across the hold's u (L17) when HOLD starts, from a closed loop started with a roll
/// error `phi0` and a small tilt, under a constant psi'' disturbance `d3`; NaN if HOLD never starts.
fn rate_across_at_hold(pr: &Params, phi0: f64, d3: f64) -> f64 {
    let kap1 = 2.0 - 2.0 * pr.k4 / pr.k1;
    from_rest(pr, [phi0, 0.05, -0.03], d3, |_, before, after, out, m, x| {
        (after.mode == MODE_HOLD && before.mode != MODE_HOLD).then(|| {
            let (s0, c0) = (m.alpha + kap1 * out.chi).sin_cos();
            -x.omega[1] * s0 + x.omega[2] * c0
        })
    })
    .unwrap_or(f64::NAN)
}

/// (L15c) ROLL fits its push along the sweeping u to the tilt demand with the part across the
/// hold's u weighed 3 times: the rate across u that HOLD inherits (and can only fight with the
/// dither) is smaller. Over four roll errors, undisturbed and under 0.05 rad/s2 across u: never
/// larger than with the plain projection (weight 1), and in sum about 0.6 of it (measured
/// 0.0047 -> 0.0028 rad/s undisturbed, 0.133 -> 0.079 rad/s disturbed).
#[test]
fn roll_leaves_less_rate_across_the_holds_u() {
    let plain = Params { roll_across_weight: 1.0, ..params() };
    for d3 in [0.0, 0.05] {
        let (mut sum_w, mut sum_p) = (0.0, 0.0);
        for phi0 in [0.4, 0.8, 1.2, -0.6] {
            let (w, p) = (rate_across_at_hold(&params(), phi0, d3).abs(), rate_across_at_hold(&plain, phi0, d3).abs());
            eprintln!("d3 = {d3}, phi0 = {phi0}: across-u rate at HOLD {w:.4} rad/s (weight 1: {p:.4})");
            assert!(w <= p + 1e-4, "d3 = {d3}, phi0 = {phi0}: {w} rad/s, more than the projection's {p}");
            sum_w += w;
            sum_p += p;
        }
        assert!(sum_w < 0.7 * sum_p, "d3 = {d3}: {sum_w} rad/s in sum against the projection's {sum_p}");
    }
}

/// (L11b) HOLD keeps a tilt across u of up to hold_out = 0.15 rad and brings it back with the
/// dither instead of a touch-up roll: 0.12 rad across u, at rest, ends within 1.3 mrad by 8 s at
/// 1 ms and 10 ms without leaving HOLD, rolling at most 10 mrad. With the old hold_out of 0.07 rad
/// the same start leaves HOLD for a touch-up.
#[test]
fn the_hold_brings_back_a_large_tilt_across_u_without_a_touch_up() {
    for h in [1e-3, 1e-2] {
        let r = run(&params(), 0.12, 0.0, [0.0; 3], h, 8.0);
        assert!(r.held, "h = {h}: left HOLD");
        assert!(r.final_error < 3e-3, "h = {h}: error {} over the last second", r.final_error);
        assert!(r.max_roll < 0.02, "h = {h}: the dither rolled {} rad", r.max_roll);
        assert!(r.max_tau.0 <= params().tau1_max && r.max_tau.1 <= params().tau2_max);
    }
    let old = run(&Params { hold_out: 0.07, ..params() }, 0.12, 0.0, [0.0; 3], 1e-3, 8.0);
    assert!(!old.held, "hold_out = 0.07 kept the hold too: the test shows nothing");
}

/// [`from_rest`] from the roll error `phi0` and a tilt of (theta, psi) = `tilt`, for 8 s: how many
/// times the law enters ORIENT after its start, and when its last HOLD began (NaN if it is not in
/// HOLD at 8 s).
fn approach(pr: &Params, phi0: f64, tilt: (f64, f64), d3: f64) -> (usize, f64) {
    let (mut orients, mut held_from) = (0, f64::NAN);
    from_rest::<()>(pr, [phi0, tilt.0, tilt.1], d3, |i, before, after, _, _, _| {
        if after.mode == law2::MODE_ORIENT && before.mode != law2::MODE_ORIENT {
            orients += 1;
        }
        if after.mode != MODE_HOLD {
            held_from = f64::NAN;
        } else if before.mode != MODE_HOLD {
            held_from = i as f64 * 1e-3;
        }
        None
    });
    (orients, held_from)
}

/// (L11c) Where MOVE leaves a small tilt across u, ROLL takes it instead of a re-plan (whose roll
/// of up to 2 rad ROLL would undo, leaving u where it was). Over 15 starts under 0.1 rad/s2 across
/// the target's y-z plane: never more re-plans than without the handover, and in sum less than half
/// (measured 6 against 23; 8 against 25 before (L26)'s ramps); undisturbed, where MOVE leaves
/// nothing across u, the same runs.
#[test]
fn move_hands_a_small_tilt_across_u_to_roll() {
    let old = Params { roll_handover: 0.0, ..params() };
    let (mut sum_new, mut sum_old) = (0, 0);
    for phi0 in [0.4, 0.8, 1.2, -0.6, 2.5] {
        for tilt in [(0.05, -0.03), (0.3, 0.2), (-0.6, 0.4)] {
            let (a, b) = (approach(&params(), phi0, tilt, 0.0), approach(&old, phi0, tilt, 0.0));
            assert!(a.0 == b.0 && (a.1 - b.1).abs() < 1e-9, "phi0 = {phi0}, tilt {tilt:?}, undisturbed: {a:?} against {b:?}");
            let (a, b) = (approach(&params(), phi0, tilt, 0.1), approach(&old, phi0, tilt, 0.1));
            eprintln!("phi0 = {phi0}, tilt {tilt:?}, d3 = 0.1: re-plans {} (without the handover {}), HOLD from {:.2} s ({:.2} s)", a.0, b.0, a.1, b.1);
            assert!(a.0 <= b.0, "phi0 = {phi0}, tilt {tilt:?}: {} re-plans against {}", a.0, b.0);
            sum_new += a.0;
            sum_old += b.0;
        }
    }
    assert!(2 * sum_new < sum_old, "{sum_new} re-plans in sum against {sum_old} without the handover");
}

/// RMS of `x` minus its centred 25 ms moving average, from 1 s on (the Monte Carlo's chattering
/// amplitude, study/metrics.py).
fn high_frequency_rms(x: &[f64], h: f64) -> f64 {
    let n = ((0.025 / h).round() as usize | 1).max(3);
    let half = n / 2;
    let from = ((1.0 / h).round() as usize).max(half);
    let r: Vec<f64> = (from..x.len() - half).map(|i| x[i] - x[i - half..=i + half].iter().sum::<f64>() / n as f64).collect();
    (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt()
}

/// (L26) tau1 crosses the roll budget's range in tau1_ramp at the fastest (300 N.m/s), so the
/// approach's steps (a switch of phase, a braking curve's turn: up to 4.8 N.m in one 1 ms step
/// without the ramp) become ramps, with the same outcome; the dither's own rate is below it (but
/// for the steepest 7 % of (L18c)'s flat top at its full share). Over 8 starts, undisturbed and
/// under a constant 0.1 rad/s2 across the target's y-z plane: the rate holds everywhere, every run
/// is in HOLD at 8 s with its final error within 5 mrad of the run without the ramp, and the
/// chattering amplitude is lower in sum.
#[test]
fn tau1_ramps_instead_of_stepping() {
    let pr = params();
    let old = Params { tau1_ramp: 0.0, ..pr };
    let h = 1e-3;
    let rate = 2.0 * (pr.k1 * pr.tau1_max).min(pr.acc_cap) / pr.k1 / pr.tau1_ramp; // 300 N.m/s
    let record = |pr: &Params, euler: [f64; 3], d3: f64| {
        let mut tau1 = Vec::with_capacity(8000);
        let mut end = (0, 0.0f64);
        from_rest::<()>(pr, euler, d3, |i, _, after, out, _, x| {
            tau1.push(out.tau1);
            if i == 7999 {
                // the attitude's error: angles modulo 2 pi
                end = (after.mode, x.euler.iter().fold(0.0f64, |a, e| a.max(wrap_pi(*e).abs())));
            }
            None
        });
        (tau1, end)
    };
    let fastest = |t: &[f64]| t.windows(2).fold(0.0f64, |a, w| a.max((w[1] - w[0]).abs() / h));
    let (mut hf_new, mut hf_old, mut step_old) = (0.0, 0.0, 0.0f64);
    for euler in [[1.0, 0.4, -0.8], [-2.5, 0.2, 0.6], [0.3, -0.7, 2.0], [2.8, 0.6, -2.4]] {
        for d3 in [0.0, 0.1] {
            let ((a, end_a), (b, end_b)) = (record(&pr, euler, d3), record(&old, euler, d3));
            let (ra, rb) = (fastest(&a), fastest(&b));
            eprintln!("{euler:?}, d3 = {d3}: fastest tau1 {ra:.0} N.m/s ({rb:.0} without the ramp); HF RMS {:.3} ({:.3}) N.m; at 8 s mode {} error {:.4} ({} {:.4})", high_frequency_rms(&a, h), high_frequency_rms(&b, h), end_a.0, end_a.1, end_b.0, end_b.1);
            assert!(ra <= rate * (1.0 + 1e-9), "{euler:?}, d3 = {d3}: tau1 changed at {ra} N.m/s");
            assert!(end_a.0 == MODE_HOLD && end_b.0 == MODE_HOLD, "{euler:?}, d3 = {d3}: modes {} and {} at 8 s", end_a.0, end_b.0);
            assert!((end_a.1 - end_b.1).abs() < 5e-3, "{euler:?}, d3 = {d3}: final error {} against {}", end_a.1, end_b.1);
            hf_new += high_frequency_rms(&a, h);
            hf_old += high_frequency_rms(&b, h);
            step_old = step_old.max(rb);
        }
    }
    assert!(step_old > 3.0 * rate, "without the ramp tau1 changed at {step_old} N.m/s at most: nothing to ramp");
    assert!(hf_new < hf_old, "chattering amplitude {hf_new} with the ramp against {hf_old} without");
}

