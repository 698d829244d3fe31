//! (L20)-(L22) A causal identifier of the disturbances d1..d3 of eq. (31), for law 2's HOLD
//! (docs/law2.md, section 4, "Following the disturbance's swing").
//!
//! - (L20) Every [`Config::block`] seconds, the body accelerations the torques do not explain,
//!   Delta(p, q, r) / T - (k1 tau1, k2 tau2 cos alpha, k2 tau2 sin alpha) over the block (the
//!   controller's own k1, k2 and torques, eq. 28), are mapped back to (d1, d2, d3) by the inverse
//!   of eq. (31)'s map at the present attitude: one sample per block.
//! - (L20b) The relative errors e1, e2 of the controller's k1, k2 are estimated from the same
//!   blocks, by least squares over every block since the start whose torques explain at least
//!   [`Config::k_min`] on a channel: there the unexplained acceleration is e k tau (the
//!   approach's torques, up to 26 rad/s2) plus a disturbance an order of magnitude smaller. The
//!   samples are corrected by the estimate, and a block is a sample where what the estimate's
//!   remaining error can put into it is at most [`Config::max_model_error`]: at first the rule of
//!   (L20) (the torques explain at most 2 rad/s2, 10 % of which is 0.2), soon most of the approach.
//! - (L21) Every [`Config::refit`] seconds each channel's samples of the last [`Config::window`]
//!   seconds are fitted by least squares with d(t) = a sin(w t) + b cos(w t) + c, w searched on a
//!   grid of [`Config::n_freq`] frequencies; for each w the 3 x 3 normal equations are solved, and
//!   the w that leaves the least residual wins; (L21b) it is then refined between grid points, to the
//!   vertex of the parabola through its residual and its neighbours'.
//! - (L22) A fit is kept only if it leaves less than [`Config::max_unexplained`] of the channel's
//!   variance unexplained: a bias, a ramp or an error of k1, k2 is not mistaken for a swing.
//!
//! It knows nothing of the law's modes: it observes, and [`Identifier::prediction`] says what it has
//! found. Its whole memory is the struct (serde), so it is part of the FMU state.
//!
//! Written for a line-by-line mirror in tests/python/law2_reference.py (the same operations in the
//! same order, so that both pick the same frequency).

use crate::hsmc::{wrap_pi, Measurement};
use crate::plant::disturbance_from_rates;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::f64::consts::TAU;

/// The identifier's settings (s, Hz). Defaults: measured on the in-process loop, docs/law2.md.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Length of one sample's block [s] (a block is at least one communication step).
    pub block: f64,
    /// The fitted stretch of samples [s] ...
    pub window: f64,
    /// ... and the least of it before a first fit [s].
    pub min_window: f64,
    /// Time between fits [s].
    pub refit: f64,
    /// The frequency grid [Hz]: n_freq points from f_min to f_max (2 to [`MAX_FREQ`]).
    pub f_min: f64,
    pub f_max: f64,
    pub n_freq: usize,
    /// Largest share of a channel's variance a kept fit may leave unexplained.
    pub max_unexplained: f64,
    /// (L20) A block is a sample only if the error of the torque model can put at most this mean
    /// acceleration [rad/s2] into it: the relative error's bound (k_prior, then (L20b)'s
    /// uncertainty) times what the torques explain on each channel.
    pub max_model_error: f64,
    /// (L20b) The bound on the relative errors of k1, k2 before anything is learnt: 10 %
    /// (issue 5 (c)); the estimates are clipped to twice it.
    pub k_prior: f64,
    /// (L20b) A block informs a channel's k-error estimate only where the torques explain at
    /// least this mean acceleration [rad/s2] on it (the hold's small torques, which cancel the
    /// disturbance, would bias it).
    pub k_min: f64,
    /// (L20b) The disturbance's scale [rad/s2] in a block, against which the torques' part is
    /// estimated: the estimate's uncertainty is k_sigma / sqrt(sum of the squared explained
    /// accelerations of the informing blocks), at most k_prior.
    pub k_sigma: f64,
}

impl Default for Config {
    fn default() -> Self {
        // block: one period of law 2's dither ((L18), 45 rad/s), so that the dither's torques,
        // whatever k1, k2's errors make of them, average out of every sample
        Config {
            block: TAU / crate::law2::DITHER_W,
            window: 4.0,
            min_window: 2.0,
            refit: 0.2,
            f_min: 0.05,
            f_max: 2.2,
            n_freq: 80,
            max_unexplained: 0.7,
            // 10 % of (L20)'s 2 rad/s2 before (L20b) has learnt anything
            max_model_error: 0.2,
            k_prior: 0.1,
            k_min: 1.0,
            // measured (docs/law2-research.md, R10): 0.25 and 0.5 the same, 1.0 a point less
            k_sigma: 0.5,
        }
    }
}

/// The most grid frequencies a fit searches (its sums are on the stack: no allocation).
pub const MAX_FREQ: usize = 128;

/// One channel's fitted sinusoid, d(t) = a sin(omega t) + b cos(omega t) (the fit's constant is
/// left out: a bias has no swing to follow). omega = 0: no fit kept.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Sinusoid {
    pub a: f64,
    pub b: f64,
    pub omega: f64,
}

/// What the identifier expects of d1..d3 at `time` (the master's clock).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Prediction {
    pub time: f64,
    pub d: [Sinusoid; 3],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identifier {
    /// Whether anything has been observed yet, and the time of the last observation.
    started: bool,
    time: f64,
    /// The open block: its start, the body rates then, and what the torques explain of their
    /// change since (the sum of k tau dt).
    block_start: f64,
    block_rates: [f64; 3],
    explained: [f64; 3],
    /// The torques applied since the last observation and the sleeve angle then.
    tau1: f64,
    tau2: f64,
    alpha: f64,
    /// (L20) samples: (mid-time of the block, d1, d2, d3), oldest first, at most `window` old.
    samples: VecDeque<[f64; 4]>,
    /// Time of the last fit, and its result ((L22): omega = 0 where no fit was kept).
    fitted: bool,
    fit_time: f64,
    fit: [Sinusoid; 3],
    /// (L20b) The k-error fit's sums over the informing blocks: (sum e1^2, sum e1 w1) for k1 on p'
    /// and (sum |e|^2, sum e . w) for k2 on (q', r'), e what the torques explain, w what they do not.
    torque_fit: [f64; 4],
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Cramer's rule (3 x 3 normal equations); None when they are singular.
fn solve3(m: &[[f64; 3]; 3], y: &[f64; 3]) -> Option<[f64; 3]> {
    let d = det3(m);
    if d.abs() < 1e-12 {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut mk = *m;
        for r in 0..3 {
            mk[r][k] = y[r];
        }
        *xk = det3(&mk) / d;
    }
    Some(x)
}

/// (L20b) The least-squares relative error sum(e w) / sum(e^2), clipped to twice k_prior, and its
/// uncertainty k_sigma / sqrt(sum(e^2)), at most k_prior; (0, k_prior) before any informing block.
fn relative_error(cfg: &Config, ee: f64, ew: f64) -> (f64, f64) {
    if ee > 0.0 {
        (crate::num::clip_sym(ew / ee, 2.0 * cfg.k_prior), (cfg.k_sigma / ee.sqrt()).min(cfg.k_prior))
    } else {
        (0.0, cfg.k_prior)
    }
}

impl Identifier {
    /// An identifier that has seen nothing; its window is allocated here, once, for `cfg`.
    pub fn new(cfg: &Config) -> Self {
        Self::empty(VecDeque::with_capacity(Self::capacity(cfg)))
    }

    fn empty(samples: VecDeque<[f64; 4]>) -> Self {
        Identifier {
            started: false,
            time: 0.0,
            block_start: 0.0,
            block_rates: [0.0; 3],
            explained: [0.0; 3],
            tau1: 0.0,
            tau2: 0.0,
            alpha: 0.0,
            samples,
            fitted: false,
            fit_time: 0.0,
            fit: [Sinusoid::default(); 3],
            torque_fit: [0.0; 4],
        }
    }

    /// Forgets everything seen (keeps the window's allocation): for a pause in the observations,
    /// after which the open block and the window would mix two stretches of time.
    pub fn reset(&mut self) {
        let mut samples = std::mem::take(&mut self.samples);
        samples.clear();
        *self = Self::empty(samples);
    }

    /// Whether it has observed anything since it was made or reset.
    pub fn has_started(&self) -> bool {
        self.started
    }

    /// Number of samples held (at most `window / block + 1` between observations).
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The most samples the window can hold (one more is pushed before the oldest is dropped).
    fn capacity(cfg: &Config) -> usize {
        (cfg.window / cfg.block).ceil() as usize + 2
    }

    /// Whether this could be an identifier's memory under `cfg` (for a state read back from a
    /// buffer): a window no longer than it can be, finite times and finite sums of (L20b)'s fit.
    pub fn is_plausible(&self, cfg: &Config) -> bool {
        self.samples.len() <= Self::capacity(cfg)
            && self.time.is_finite()
            && self.fit_time.is_finite()
            && self.block_start.is_finite()
            && self.torque_fit.iter().all(|v| v.is_finite())
    }

    /// Observes the measurement `m` at `time`, with [tau1, tau2] the torques applied from now
    /// to the next observation and [k1, k2] the controller's model of eq. (28). A time that does
    /// not advance is ignored.
    pub fn observe(&mut self, cfg: &Config, [k1, k2]: [f64; 2], time: f64, m: &Measurement, [tau1, tau2]: [f64; 2]) {
        let rates = [m.p, m.q, m.r];
        if !self.started {
            self.started = true;
            self.open_block(time, rates);
        } else {
            let h = time - self.time;
            if h.is_nan() || h <= 0.0 {
                return;
            }
            // (L20) what the held torques explain over the step, u at the step's mean sleeve angle
            let am = self.alpha + 0.5 * wrap_pi(m.alpha - self.alpha);
            self.explained[0] += k1 * self.tau1 * h;
            self.explained[1] += k2 * self.tau2 * am.cos() * h;
            self.explained[2] += k2 * self.tau2 * am.sin() * h;
            let tt = time - self.block_start;
            if tt >= cfg.block - 1e-9 {
                let mut w = [0.0; 3];
                let mut e = [0.0; 3];
                for j in 0..3 {
                    w[j] = (rates[j] - self.block_rates[j] - self.explained[j]) / tt;
                    e[j] = self.explained[j] / tt;
                }
                let err = self.torque_correction(cfg, &e, &mut w);
                let d = disturbance_from_rates(m.phi, m.theta, &w);
                if err <= cfg.max_model_error {
                    self.samples.push_back([self.block_start + 0.5 * tt, d[0], d[1], d[2]]);
                }
                while self.samples.front().is_some_and(|s| s[0] < time - cfg.window) {
                    self.samples.pop_front();
                }
                self.open_block(time, rates);
            }
        }
        self.time = time;
        self.tau1 = tau1;
        self.tau2 = tau2;
        self.alpha = m.alpha;
        let due = !self.fitted || time - self.fit_time >= cfg.refit - 1e-9;
        if due && self.samples.front().is_some_and(|s| time - s[0] >= cfg.min_window) {
            self.fit = self.fit_all(cfg);
            self.fitted = true;
            self.fit_time = time;
        }
    }

    /// (L20b) Adds the block's explained accelerations `e` and unexplained `w` to the k-error fit
    /// where they inform it, corrects `w` by the estimate, and returns the mean acceleration [rad/s2]
    /// the estimate's remaining error may still put into `w`.
    fn torque_correction(&mut self, cfg: &Config, e: &[f64; 3], w: &mut [f64; 3]) -> f64 {
        let e2 = e[1] * e[1] + e[2] * e[2];
        let tf = &mut self.torque_fit;
        if e[0].abs() >= cfg.k_min {
            tf[0] += e[0] * e[0];
            tf[1] += e[0] * w[0];
        }
        if e2 >= cfg.k_min * cfg.k_min {
            tf[2] += e2;
            tf[3] += e[1] * w[1] + e[2] * w[2];
        }
        let (eps1, u1) = relative_error(cfg, tf[0], tf[1]);
        let (eps2, u2) = relative_error(cfg, tf[2], tf[3]);
        w[0] -= eps1 * e[0];
        w[1] -= eps2 * e[1];
        w[2] -= eps2 * e[2];
        (u1 * u1 * e[0] * e[0] + u2 * u2 * e2).sqrt()
    }

    /// (L20b) The estimated relative errors of the controller's k1, k2: the plant's are (1 + e) k.
    pub fn torque_errors(&self, cfg: &Config) -> [f64; 2] {
        let tf = &self.torque_fit;
        [relative_error(cfg, tf[0], tf[1]).0, relative_error(cfg, tf[2], tf[3]).0]
    }

    fn open_block(&mut self, time: f64, rates: [f64; 3]) {
        self.block_start = time;
        self.block_rates = rates;
        self.explained = [0.0; 3];
    }

    /// What has been identified, to be evaluated at `time`; None before the first fit.
    pub fn prediction(&self, time: f64) -> Option<Prediction> {
        self.fitted.then_some(Prediction { time, d: self.fit })
    }

    /// (L21), (L22) the least-squares fit of every channel.
    fn fit_all(&self, cfg: &Config) -> [Sinusoid; 3] {
        let nf = cfg.n_freq.clamp(2, MAX_FREQ);
        let w0 = TAU * cfg.f_min;
        let dw = TAU * (cfg.f_max - cfg.f_min) / (nf - 1) as f64;
        // Normal equations for (a, b, c) at each frequency: the regressor (sin, cos, 1) is the
        // same for all channels, only the right-hand sides differ.
        let mut ss = [0.0; MAX_FREQ];
        let mut sc = [0.0; MAX_FREQ];
        let mut s1 = [0.0; MAX_FREQ];
        let mut cc = [0.0; MAX_FREQ];
        let mut c1 = [0.0; MAX_FREQ];
        let mut sd = [[0.0; 3]; MAX_FREQ];
        let mut cd = [[0.0; 3]; MAX_FREQ];
        let mut sum = [0.0; 3];
        let mut sum2 = [0.0; 3];
        for smp in &self.samples {
            let t = smp[0];
            // sin, cos of w t along the grid by rotation: (w0 + k dw) t
            let (mut s, mut c) = ((w0 * t).sin(), (w0 * t).cos());
            let (sr, cr) = ((dw * t).sin(), (dw * t).cos());
            for k in 0..nf {
                ss[k] += s * s;
                sc[k] += s * c;
                s1[k] += s;
                cc[k] += c * c;
                c1[k] += c;
                for j in 0..3 {
                    sd[k][j] += s * smp[1 + j];
                    cd[k][j] += c * smp[1 + j];
                }
                let s_next = s * cr + c * sr;
                c = c * cr - s * sr;
                s = s_next;
            }
            for j in 0..3 {
                sum[j] += smp[1 + j];
                sum2[j] += smp[1 + j] * smp[1 + j];
            }
        }
        let n = self.samples.len() as f64;
        let mut out = [Sinusoid::default(); 3];
        for j in 0..3 {
            let mut best = (f64::INFINITY, Sinusoid::default());
            let mut residuals = [f64::INFINITY; MAX_FREQ];
            let mut k_best = None;
            for k in 0..nf {
                let m = [[ss[k], sc[k], s1[k]], [sc[k], cc[k], c1[k]], [s1[k], c1[k], n]];
                let y = [sd[k][j], cd[k][j], sum[j]];
                if let Some(x) = solve3(&m, &y) {
                    let sse = sum2[j] - (x[0] * y[0] + x[1] * y[1] + x[2] * y[2]);
                    residuals[k] = sse;
                    if sse < best.0 {
                        best = (sse, Sinusoid { a: x[0], b: x[1], omega: w0 + k as f64 * dw });
                        k_best = Some(k);
                    }
                }
            }
            // (L21b) between grid points: the vertex of the parabola through the best point's
            // residual and its neighbours', fitted again there and kept if it leaves less
            if let Some(k) = k_best.filter(|&k| k > 0 && k + 1 < nf) {
                if let Some(fit) = self.fit_between(j, w0 + k as f64 * dw, dw, [residuals[k - 1], residuals[k], residuals[k + 1]], sum2[j]) {
                    if fit.0 < best.0 {
                        best = fit;
                    }
                }
            }
            // (L22) the channel's variance about its mean, in a second pass
            let mean = sum[j] / n;
            let mut var = 0.0;
            for smp in &self.samples {
                var += (smp[1 + j] - mean) * (smp[1 + j] - mean);
            }
            if var > 0.0 && best.0 / var < cfg.max_unexplained {
                out[j] = best.1;
            }
        }
        out
    }

    /// (L21b) The fit of channel j at the vertex of the parabola through the residuals [r-, r0, r+]
    /// at w_k - dw, w_k, w_k + dw (at most half a grid step from w_k), and the residual it leaves;
    /// None where the three do not bend upwards or the normal equations are singular.
    fn fit_between(&self, j: usize, w_k: f64, dw: f64, [rm, r0, rp]: [f64; 3], sum2: f64) -> Option<(f64, Sinusoid)> {
        let bend = rm - 2.0 * r0 + rp;
        if !(bend > 0.0 && bend.is_finite()) {
            return None;
        }
        let w = w_k + (0.5 * (rm - rp) / bend).clamp(-0.5, 0.5) * dw;
        let mut m = [[0.0; 3]; 3];
        let mut y = [0.0; 3];
        for smp in &self.samples {
            let (s, c) = (w * smp[0]).sin_cos();
            let row = [s, c, 1.0];
            for u in 0..3 {
                for v in 0..3 {
                    m[u][v] += row[u] * row[v];
                }
                y[u] += row[u] * smp[1 + j];
            }
        }
        let x = solve3(&m, &y)?;
        Some((sum2 - (x[0] * y[0] + x[1] * y[1] + x[2] * y[2]), Sinusoid { a: x[0], b: x[1], omega: w }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_rest(phi: f64, theta: f64, rates: [f64; 3], alpha: f64) -> Measurement {
        Measurement { phi, theta, psi: 0.0, p: rates[0], q: rates[1], r: rates[2], alpha }
    }

    /// Feeds the body rates of d = `d(t)` acting alone (torques zero) at a fixed attitude.
    fn run(d: impl Fn(f64) -> [f64; 3], h: f64, t_end: f64) -> Identifier {
        let cfg = Config::default();
        let (phi, theta) = (0.4, -0.3);
        let mut id = Identifier::new(&cfg);
        let mut w = [0.0; 3];
        let n = (t_end / h).round() as usize;
        for i in 0..=n {
            let t = i as f64 * h;
            id.observe(&cfg, [3.7, 2.67], t, &at_rest(phi, theta, w, 0.0), [0.0, 0.0]);
            // exact integral of the rates' derivative over the step, by the midpoint
            let acc = crate::plant::disturbance_rates(phi, theta, &d(t + 0.5 * h));
            for j in 0..3 {
                w[j] += acc[j] * h;
            }
        }
        id
    }

    #[test]
    fn it_finds_a_sinusoid_on_each_channel() {
        let truth = [(0.2, 0.8, 0.3), (0.1, 1.3, 2.0), (0.3, 0.5, -1.0)];
        let id = run(|t| std::array::from_fn(|j| truth[j].0 * (TAU * truth[j].1 * t + truth[j].2).sin() + 0.01), 1e-3, 6.0);
        let p = id.prediction(6.0).expect("a fit after 6 s");
        for (j, &s) in p.d.iter().enumerate() {
            let (amp, f) = (s.a.hypot(s.b), s.omega / TAU);
            // within half the grid's step (2.15 / 79 = 0.027 Hz); (L21b) does better, below
            assert!((f - truth[j].1).abs() < 0.014, "channel {j}: {f} Hz");
            assert!((amp - truth[j].0).abs() < 0.1 * truth[j].0, "channel {j}: amplitude {amp}");
            // the phase of the last sample agrees
            let t = 5.99;
            let got = s.a * (s.omega * t).sin() + s.b * (s.omega * t).cos();
            let want = truth[j].0 * (TAU * truth[j].1 * t + truth[j].2).sin();
            assert!((got - want).abs() < 0.15 * truth[j].0, "channel {j}: {got} vs {want}");
        }
    }

    #[test]
    fn between_grid_points_the_frequency_is_refined() {
        // (L21b) each truth halfway between two grid points (0.05 + (k + 1/2) 2.15 / 79 Hz), where
        // the grid alone is 0.0136 Hz off, which over the 2 s from the window's middle to its end
        // turns the phase by 0.17 rad (the amplitude is the block average's, a few % less)
        let df = 2.15 / 79.0;
        let truth: [(f64, f64, f64); 3] = std::array::from_fn(|j| (0.2, 0.05 + (10.5 + 20.0 * j as f64) * df, 0.7 * j as f64));
        let id = run(|t| std::array::from_fn(|j| truth[j].0 * (TAU * truth[j].1 * t + truth[j].2).sin()), 1e-3, 6.0);
        let p = id.prediction(6.0).expect("a fit after 6 s");
        for (j, &s) in p.d.iter().enumerate() {
            let f = s.omega / TAU;
            assert!((f - truth[j].1).abs() < 0.002, "channel {j}: {f} Hz against {} Hz", truth[j].1);
            // a sin + b cos = A sin(w t + atan2(b, a)): the phase at the last sample
            let t = 5.99;
            let slip = wrap_pi(s.omega * t + s.b.atan2(s.a) - (TAU * truth[j].1 * t + truth[j].2));
            assert!(slip.abs() < 0.04, "channel {j}: phase {slip} rad off");
        }
    }

    #[test]
    fn a_bias_or_a_ramp_is_not_a_swing() {
        // biases with a little fast noise, beyond the grid (an exact constant leaves only
        // rounding, which a sinusoid may fit, with an amplitude of 1e-14)
        let id = run(|t| [0.2 + 0.01 * (37.0 * t).sin(), 0.05 * t, -0.3 + 0.01 * (53.0 * t).sin()], 1e-3, 6.0);
        let p = id.prediction(6.0).expect("a fit after 6 s");
        // a block lasts one dither period (0.14 s), so the fast noise is sampled at 7.2 Hz and
        // aliases, attenuated by the block's average, into the band: a fit may be made of it,
        // never of the bias (0.2 and -0.3 against the noise's 0.01)
        for j in [0, 2] {
            assert!(p.d[j].omega == 0.0 || p.d[j].a.hypot(p.d[j].b) < 0.01, "{:?}", p.d[j]);
        }
        // a ramp over 4 s is well fitted by the slowest sinusoids; it must at least stay slow
        assert!(p.d[1].omega < TAU * 0.2, "{:?}", p.d[1]);
    }

    #[test]
    fn nothing_before_min_window_and_the_window_is_bounded() {
        let cfg = Config::default();
        let id = run(|t| [0.0, 0.1 * (3.0 * t).sin(), 0.0], 1e-3, 1.9);
        assert!(id.prediction(1.9).is_none());
        let id = run(|t| [0.0, 0.1 * (3.0 * t).sin(), 0.0], 1e-3, 20.0);
        assert!(id.len() as f64 <= cfg.window / cfg.block + 1.0, "{}", id.len());
        // a block is a whole number of steps: at 50 ms, 3 steps (0.15 s, the first multiple of
        // the step at least one dither period long)
        let id = run(|t| [0.0, 0.1 * (3.0 * t).sin(), 0.0], 0.05, 20.0);
        assert!(id.len() as f64 <= cfg.window / 0.15 + 1.0 && id.len() >= 26, "{}", id.len());
        assert!((id.prediction(20.0).unwrap().d[1].omega - 3.0).abs() < 0.1);
    }

    #[test]
    fn the_torques_it_is_told_of_are_not_disturbances() {
        // tau1, tau2 act alone, as the controller's model says: nothing is left to identify
        let cfg = Config::default();
        let (k1, k2) = (3.7, 2.67);
        let mut id = Identifier::new(&cfg);
        let (mut w, mut alpha) = ([0.0; 3], 0.0f64);
        let h = 1e-3;
        for i in 0..6000 {
            let t = i as f64 * h;
            let (tau1, tau2) = (0.5 * (2.0 * t).sin(), (1.1 * t).cos());
            id.observe(&cfg, [k1, k2], t, &at_rest(0.1, 0.2, w, alpha), [tau1, tau2]);
            let dalpha = 0.3 * h; // the sleeve turns; u is taken at the step's mean angle
            let am = alpha + 0.5 * dalpha;
            w[0] += k1 * tau1 * h;
            w[1] += k2 * tau2 * am.cos() * h;
            w[2] += k2 * tau2 * am.sin() * h;
            alpha = wrap_pi(alpha + dalpha);
        }
        for s in id.samples.iter() {
            assert!(s[1..].iter().all(|d| d.abs() < 1e-9), "{s:?}");
        }
    }

    #[test]
    fn the_torque_models_errors_are_learnt_and_kept_out_of_the_samples() {
        // (L20b) the plant's k1, k2 are 10 % above and 8 % below the controller's; 3 s of large
        // torques (up to 16 and 22 rad/s2 of the controller's model, an approach's) under a small
        // disturbance, at a fixed attitude, the sleeve turning
        let (k1, k2) = (3.7, 2.67);
        let (k1p, k2p) = (1.1 * k1, 0.92 * k2);
        let (phi, theta) = (0.1, 0.2);
        let d = |t: f64| [0.05 * (1.3 * t).sin(), 0.08 * (0.9 * t).cos(), 0.1 * (0.7 * t + 0.5).sin()];
        let run = |cfg: &Config| {
            let mut id = Identifier::new(cfg);
            let (mut w, mut alpha) = ([0.0; 3], 0.0f64);
            let h = 1e-3;
            for i in 0..3000 {
                let t = i as f64 * h;
                let (tau1, tau2) = (4.3 * (5.0 * t).sin(), 8.2 * (3.1 * t).cos());
                id.observe(cfg, [k1, k2], t, &at_rest(phi, theta, w, alpha), [tau1, tau2]);
                let dalpha = 2.0 * h;
                let am = alpha + 0.5 * dalpha;
                let acc = crate::plant::disturbance_rates(phi, theta, &d(t + 0.5 * h));
                w[0] += (k1p * tau1 + acc[0]) * h;
                w[1] += (k2p * tau2 * am.cos() + acc[1]) * h;
                w[2] += (k2p * tau2 * am.sin() + acc[2]) * h;
                alpha = wrap_pi(alpha + dalpha);
            }
            id
        };
        let cfg = Config::default();
        let id = run(&cfg);
        let e = id.torque_errors(&cfg);
        assert!((e[0] - 0.1).abs() < 0.005 && (e[1] + 0.08).abs() < 0.005, "{e:?}");
        // (L20)'s rule alone, nothing learnt (no block informs the estimate): a block is a sample
        // only where the torques explain at most 2 rad/s2, and then carries up to 0.2 of their error
        let blind = run(&Config { k_min: f64::INFINITY, ..cfg });
        assert_eq!(blind.torque_errors(&cfg), [0.0, 0.0]);
        let late = |id: &Identifier| id.samples.iter().filter(|s| s[0] > 1.0).copied().collect::<Vec<_>>();
        let worst = |v: &[[f64; 4]]| v.iter().map(|s| (1..4).map(|j| (s[j] - d(s[0])[j - 1]).abs()).fold(0.0, f64::max)).fold(0.0, f64::max);
        // over the last 2 s (14 blocks) the rule alone takes almost none; with (L20b) half or more,
        // within 0.05 rad/s2 of the truth, where the model's 10 % would put 1.6-1.8 into a block
        let (seen, blind) = (late(&id), late(&blind));
        assert!(seen.len() >= 7 && blind.len() < 3, "{} against {} samples", seen.len(), blind.len());
        assert!(worst(&seen) < 0.05, "{} rad/s2 off", worst(&seen));
    }

    #[test]
    fn reset_forgets_and_keeps_the_allocation() {
        let mut id = run(|t| [0.0, 0.1 * (3.0 * t).sin(), 0.0], 1e-3, 5.0);
        let cap = id.samples.capacity();
        assert!(id.prediction(5.0).is_some());
        id.reset();
        assert!(id.is_empty() && id.prediction(5.0).is_none() && !id.has_started());
        assert_eq!(id.samples.capacity(), cap);
        let mut fresh = Identifier::new(&Config::default());
        fresh.samples = id.samples.clone();
        assert_eq!(id, fresh, "reset is new, but for the allocation");
    }

    #[test]
    fn an_overlong_window_is_implausible() {
        let cfg = Config::default();
        let mut id = run(|t| [0.0, 0.1 * (3.0 * t).sin(), 0.0], 1e-3, 10.0);
        assert!(id.is_plausible(&cfg));
        assert!(id.samples.len() < Identifier::capacity(&cfg), "it never fills its capacity");
        while id.samples.len() <= Identifier::capacity(&cfg) {
            id.samples.push_back([0.0; 4]);
        }
        assert!(!id.is_plausible(&cfg));
        let mut id = Identifier::new(&cfg);
        id.time = f64::INFINITY;
        assert!(!id.is_plausible(&cfg));
    }

    #[test]
    fn a_time_that_does_not_advance_is_ignored() {
        let cfg = Config::default();
        let mut id = Identifier::new(&cfg);
        let m = at_rest(0.0, 0.0, [0.0; 3], 0.0);
        id.observe(&cfg, [3.7, 2.67], 1.0, &m, [1.0, 1.0]);
        let before = id.clone();
        id.observe(&cfg, [3.7, 2.67], 1.0, &m, [2.0, 2.0]);
        id.observe(&cfg, [3.7, 2.67], f64::NAN, &m, [2.0, 2.0]);
        assert_eq!(id, before);
    }
}
