"""law2: sequenced (hybrid) smooth sliding-mode attitude law for the spherical
underwater robot of the paper (plant eq. 28, published sleeve equation).

    step(P, st, inp, h) -> (tau1, tau2, new_st, diag)

Written for a line-by-line port to Rust: plain float arithmetic (sqrt, sin, cos,
atan2, floor, exp), no numpy/scipy, fixed internal state (class Internal).
Tags (L1)..(L23) refer to the numbered equations in docs/law2.md.

Idea. The error is split, in the body frame, into a TILT (rotation about an axis
n lying in the body y-z plane, angle gamma) followed by a ROLL (rotation about the
body x axis, angle chi):  R_ref = R * Rot(n, gamma) * Rx(chi).
  * tau2 accelerates (q, r) along u = (cos alpha, sin alpha): it can perform the
    tilt as a straight eigen-axis rotation once u is parallel to n.
  * tau1 spins the shell (p) and the sleeve; alpha' = p + z7. Steering alpha onto
    n costs a roll of the shell, fixed afterwards.
  * with q = r = 0 and tau2 = 0, tau1 rolls the body about x: only the roll part
    of the error changes.
Modes (Internal.mode):
  MODE_ORIENT = 0 : (phase A) tau1 steers alpha onto the tilt direction (mod pi, branch
                    planned); tau2 only damps (q, r) along u.
  MODE_MOVE   = 1 : (phase B) tau2 = projection of the tilt sliding demand on u; tau1
                    keeps alpha at the move axis plus a bounded trim (across-u demand);
                    a small tilt left across u goes to ROLL (L11c), a large one to ORIENT.
  MODE_ROLL   = 2 : (phase C) tau1 removes the roll error chi; tau2 damps (q, r) along
                    the sweeping u and, past a few mrad of tilt, pushes the tilt back
                    along it (L15b). Touch-up (back to ORIENT) on tilt > eps_out,
                    or when the roll is done and the tilt is still above hold_in.
"""
import math

MODE_ORIENT = 0
MODE_MOVE = 1
MODE_ROLL = 2
MODE_HOLD = 3
PI = math.pi
TWO_PI = 2.0 * math.pi


class Params:
    """All tunables, with defaults. Units: rad, s, N.m."""

    def __init__(self, **kw):
        # controller's model of the plant
        self.k1 = 3.70            # p' = k1 tau1
        self.k2 = 2.67            # (q', r') = k2 tau2 (cos alpha, sin alpha)
        self.k4 = 5.0             # z7' = -2 k4 tau1  (observer and alpha'' = (2k1-2k4) tau1 + ...)
        # actuator limits known to the controller (math.inf = unlimited)
        self.tau1_max = 5.0
        self.tau2_max = 10.0
        self.acc_cap = 600.0      # rad/s^2: cap on design accelerations (binding when limits = inf)
        self.rho = 0.26           # share of each acceleration budget built into the sqrt surfaces
        self.c_t = 50.0           # 1/s: slope of the tilt surface near 0
        self.c_a = 40.0           # 1/s: slope of the alpha-steering surface near 0
        self.c_r = 50.0           # 1/s: slope of the roll surface near 0
        self.k_s = 50.0           # 1/s: reaching rate inside the boundary layers
        self.k_hold = 30.0        # 1/s: tilt-hold reaching rate during ROLL
        self.roll_kp = 25.0       # 1/s^2: ROLL's tilt push along u (L15b) ...
        self.roll_tilt0 = 0.006   # rad: ... above this tilt ...
        self.roll_tilt_w = 0.006  # rad: ... reached over this much more
        self.eps_in = 0.004       # rad: tilt error below which ROLL may start
        self.eps_fine = 0.03      # rad: ORIENT -> ROLL below this tilt
        self.v_in = 0.008         # rad/s: roll rate below which the roll counts as done
        self.v_roll = 0.012       # rad/s: tilt rate below which ROLL may start (from MOVE)
        self.v_fine = 0.1         # rad/s: ... from ORIENT, with the tilt below eps_fine
        self.across_out = 0.05    # rad: MOVE -> ORIENT when the tilt across u exceeds that along u by this
        self.roll_handover = 0.08  # (L11c) rad: ... or -> ROLL instead when the tilt is below this
        self.eps_out = 0.08       # rad: tilt error above which ROLL falls back to ORIENT
        self.chi_done = 0.003     # rad: roll error regarded as done (with |p| < v_in)
        self.al_in = 0.003        # rad: alpha alignment error to leave ORIENT for MOVE
        self.dal_in = 0.05        # rad/s: alignment-error rate to leave ORIENT
        self.a_min = 0.3          # rad/s^2: below |A| the alpha target is frozen
        self.rate_w = 100.0       # rad/s: filter on the finite-difference rate of alpha_d
        self.obs_w = 60.0         # rad/s: bandwidth of the alpha/alpha' observer
        self.c_m = 8.5            # 1/s: slope of the alpha-trim surface in MOVE
        self.trim_max = 0.1       # rad: largest trim of u away from the move axis
        self.a_floor = 2.0        # rad/s^2: regularizes the trim when the along-u demand is small
        self.plan = 1             # 1: choose alpha branch (mod pi) minimizing A+C time
        # final hold (HOLD), docs/law2.md (L16)-(L18)
        self.hold_in = 0.07       # rad: ROLL -> HOLD below this tilt once the roll is done (else ORIENT)
        self.hold_out = 0.15      # rad: HOLD -> ORIENT above this tilt
        self.hold_chi_out = 0.015  # rad: ... or this roll error
        self.hold_kp_roll = 900.0  # 1/s^2: roll tracking
        self.hold_kd_roll = 60.0   # 1/s
        # (L17) across-u demand in rad/s2 of real push, slow against the dither (4 x 17/7 = 9.71,
        # the gains of before issue 22 rescaled from 1 + kappa to kappa, until 2026-12-20)
        self.hold_kp_across = 7.0         # 1/s^2
        self.hold_kd_across = 7.0         # 1/s
        self.dither_roll = 0.009   # rad: dither roll amplitude
        self.dither_roll_share = 0.95  # share of the roll budget k1 tau1max the dither's roll may take
        self.dither_push_h3 = 1.0     # (L18b) third harmonic in the dither's push: 1 = flat top
        self.dither_roll_h3 = 1.0     # (L18c) third harmonic in the dither's roll acceleration, as the cap nears tau2's limit
        self.roll_across_weight = 3.0  # (L15c) ROLL's weight on the tilt across the hold's u
        self.dither_w = 45.0       # rad/s: dither angular frequency
        self.dither_acc = 12.0     # rad/s^2: largest dither part of k2 tau2
        self.dither_gate = 0.3     # share of dither_acc above which the roll amplitude is full
        self.dither_on = 0.012 * 17.0 / 7.0   # rad/s^2: the dither starts above this across-u demand
        self.dither_off = 0.002 * 17.0 / 7.0  # rad/s^2: ... and stops below this one
        self.swing_gate = 0.008    # rad: (L23) largest identified forced swing HOLD follows; 0 = none
        self.hold_ff = 1.0         # (L24) share of the fought components fed forward across u (with (L20b))
        self.dither_acc_max = 35.0  # rad/s^2: (L25) the largest cap the fought components' need may ask for
        self.dither_need_gain = 2.5  # (L25) the cap: this times the A that cancels their peak push
        self.h_design = 0.01       # s: longest step the gains are made for (L19)
        self.tau1_ramp = 1.0 / 30.0  # s: (L26) shortest time for tau1 to cross -A_r/k1..A_r/k1; 0 = none
        for k, v in kw.items():
            if not hasattr(self, k):
                raise KeyError(k)
            setattr(self, k, v)

    def at_step(self, h):
        """(L19) Above h_design, rate gains and bandwidths scale by f = h_design / h, stiffnesses
        by f^2 (the dither's w and dither_acc with them); budgets and thresholds stay."""
        if not h > self.h_design * (1.0 + 1e-9):   # beyond a master's rounding of h
            return self
        f = self.h_design / h
        q = Params(**vars(self))
        for k in ("c_t", "c_a", "c_r", "c_m", "k_s", "k_hold", "rate_w", "obs_w", "hold_kd_roll", "dither_w"):
            setattr(q, k, getattr(self, k) * f)
        for k in ("roll_kp", "hold_kp_roll", "dither_acc", "dither_acc_max"):
            setattr(q, k, getattr(self, k) * f * f)
        return q


class Internal:
    """Fixed internal state: 7 floats, 3 ints."""

    def __init__(self, alpha0=0.0):
        self.mode = MODE_ORIENT    # int
        self.fresh = 1             # int: 1 -> alpha target must be (re)planned
        self.alpha_hat = alpha0    # float: observer, sleeve angle (unwrapped)
        self.dalpha_hat = 0.0      # float: observer, alpha' = p + z7
        self.alpha_d = alpha0      # float: unwrapped alpha target (branch kept continuous)
        self.dalpha_d = 0.0        # float: filtered non-roll rate nu of alpha_d
        self.tau1_prev = 0.0       # float: tau1 applied over the last step
        self.phase = 0.0           # float: HOLD's dither phase
        self.dither = 0            # int: HOLD, 1 while the dither works
        self.envelope = 0.0        # float: HOLD, the dither's amplitude envelope 0..1; 0 as HOLD starts

    def copy(self):
        n = Internal()
        n.mode = self.mode; n.fresh = self.fresh
        n.alpha_hat = self.alpha_hat; n.dalpha_hat = self.dalpha_hat
        n.alpha_d = self.alpha_d; n.dalpha_d = self.dalpha_d; n.tau1_prev = self.tau1_prev
        n.phase = self.phase; n.dither = self.dither; n.envelope = self.envelope
        return n


def wrap_pi(x):
    """wrap to [-pi, pi)."""
    return x - TWO_PI * math.floor((x + PI) / TWO_PI)


def near_branch(x, ref):
    """x + k pi closest to ref."""
    d = x - ref
    return ref + d - PI * math.floor(d / PI + 0.5)


def clamp(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


def sat(x):
    return clamp(x, -1.0, 1.0)


def sqrt_surface(e, c, a):
    """(L6) sigma(e) = c e / sqrt(1 + c^2 |e| / (2a)) and d sigma / de.
    slope c near 0, sqrt(2 a |e|) sign(e) far away (braking curve with deceleration a)."""
    x = c * c * abs(e) / (2.0 * a)
    g = c / math.sqrt(1.0 + x)
    dg = c * (1.0 + 0.5 * x) / ((1.0 + x) * math.sqrt(1.0 + x))
    return g * e, dg


def scalar_smc(e, de, c, a_tot, rho, k_s):
    """(L7) smooth sliding law for e'' = u:  s = e' + sigma(e),
    u = -sigma'(e) e' - a_r sat(s / Phi), a_r = (1-rho) a_tot, Phi = a_r / k_s."""
    sig, dsig = sqrt_surface(e, c, rho * a_tot)
    s = de + sig
    a_r = (1.0 - rho) * a_tot
    u = -dsig * de - a_r * sat(s * k_s / a_r)
    return u, s


def hold_axis(al, kap1, chi):
    """(L17) sin and cos of alpha + (1 + kappa) chi, where u points once chi is zero."""
    a = al + kap1 * chi
    return math.sin(a), math.cos(a)


def rot_zyx(phi, th, psi):
    """(L1) body->world rotation R = Rz(psi) Ry(th) Rx(phi), row-major 9 floats."""
    sf = math.sin(phi); cf = math.cos(phi)
    st = math.sin(th); ct = math.cos(th)
    sp = math.sin(psi); cp = math.cos(psi)
    return (cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,
            sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,
            -st, ct * sf, ct * cf)


def disturbance_rates(phi, th, d):
    """Eq. (31)'s d1..d3 as body-rate derivatives (src/plant.rs)."""
    sf = math.sin(phi); cf = math.cos(phi)
    st = math.sin(th); ct = math.cos(th)
    return (d[0] - d[2] * st, d[1] * cf + d[2] * sf * ct, -d[1] * sf + d[2] * cf * ct)


def disturbance_from_rates(phi, th, w):
    """The inverse of disturbance_rates."""
    sf = math.sin(phi); cf = math.cos(phi)
    st = math.sin(th); ct = math.cos(th)
    d3 = (w[1] * sf + w[2] * cf) / ct
    return (w[0] + d3 * st, w[1] * cf - w[2] * sf, d3)


class IdConfig:
    """(L20)-(L22) the identifier's settings (s, Hz)."""
    block = TWO_PI / 45.0  # one period of the dither (L18): its torques average out of a sample
    window = 4.0
    min_window = 2.0
    refit = 0.2
    f_min = 0.05
    f_max = 2.2
    n_freq = 80
    max_unexplained = 0.7
    max_model_error = 0.2  # rad/s2: (L20) what the torque model's error may put into a sample
    k_prior = 0.1  # (L20b) bound on k1's, k2's relative errors before anything is learnt
    k_min = 1.0    # rad/s2: (L20b) a block informs a channel's k-error fit from this on
    k_sigma = 0.5  # rad/s2: (L20b) the disturbance's scale in a block


def det3(m):
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def solve3(m, y):
    """Cramer's rule; None when singular."""
    d = det3(m)
    if abs(d) < 1e-12:
        return None
    x = []
    for k in range(3):
        mk = [list(row) for row in m]
        for r in range(3):
            mk[r][k] = y[r]
        x.append(det3(mk) / d)
    return x


def relative_error(cfg, ee, ew):
    """(L20b) the least-squares relative error, clipped to 2 k_prior, and its uncertainty."""
    if ee > 0.0:
        return min(max(ew / ee, -2.0 * cfg.k_prior), 2.0 * cfg.k_prior), min(cfg.k_sigma / math.sqrt(ee), cfg.k_prior)
    return 0.0, cfg.k_prior


class Identifier:
    """(L20)-(L22) causal identifier of d1..d3 (src/identifier.rs, same operations in the same
    order): per block, the body accelerations the torques do not explain, mapped back by eq. (31);
    every refit, a least-squares sinusoid + constant per channel over the window, frequency on a
    grid refined between its points (L21b), kept if it leaves less than max_unexplained of the
    variance."""

    def __init__(self):
        self.started = False
        self.time = 0.0
        self.block_start = 0.0
        self.block_rates = [0.0, 0.0, 0.0]
        self.explained = [0.0, 0.0, 0.0]
        self.tau1 = 0.0; self.tau2 = 0.0; self.alpha = 0.0
        self.samples = []               # (mid-time, d1, d2, d3), oldest first
        self.fitted = False
        self.fit_time = 0.0
        self.fit = [(0.0, 0.0, 0.0)] * 3  # (a, b, omega): a sin(omega t) + b cos(omega t); omega 0 = none
        self.torque_fit = [0.0, 0.0, 0.0, 0.0]  # (L20b) sums of the k-error fit

    def observe(self, cfg, k1, k2, time, inp, tau1, tau2):
        rates = [inp["p"], inp["q"], inp["r"]]
        if not self.started:
            self.started = True
            self._open(time, rates)
        else:
            h = time - self.time
            if not h > 0.0:
                return
            am = self.alpha + 0.5 * wrap_pi(inp["alpha"] - self.alpha)
            self.explained[0] += k1 * self.tau1 * h
            self.explained[1] += k2 * self.tau2 * math.cos(am) * h
            self.explained[2] += k2 * self.tau2 * math.sin(am) * h
            tt = time - self.block_start
            if tt >= cfg.block - 1e-9:
                w = [(rates[j] - self.block_rates[j] - self.explained[j]) / tt for j in range(3)]
                e = [self.explained[j] / tt for j in range(3)]
                err = self._torque_correction(cfg, e, w)
                d = disturbance_from_rates(inp["phi"], inp["theta"], w)
                if err <= cfg.max_model_error:
                    self.samples.append((self.block_start + 0.5 * tt, d[0], d[1], d[2]))
                while self.samples and self.samples[0][0] < time - cfg.window:
                    self.samples.pop(0)
                self._open(time, rates)
        self.time = time
        self.tau1 = tau1; self.tau2 = tau2; self.alpha = inp["alpha"]
        due = (not self.fitted) or time - self.fit_time >= cfg.refit - 1e-9
        if due and self.samples and time - self.samples[0][0] >= cfg.min_window:
            self.fit = self._fit_all(cfg)
            self.fitted = True
            self.fit_time = time

    def _torque_correction(self, cfg, e, w):
        """(L20b) adds the block to the k-error fit where it informs it, corrects w in place,
        returns what the estimate's remaining error may still put into w."""
        e2 = e[1] * e[1] + e[2] * e[2]
        tf = self.torque_fit
        if abs(e[0]) >= cfg.k_min:
            tf[0] += e[0] * e[0]
            tf[1] += e[0] * w[0]
        if e2 >= cfg.k_min * cfg.k_min:
            tf[2] += e2
            tf[3] += e[1] * w[1] + e[2] * w[2]
        eps1, u1 = relative_error(cfg, tf[0], tf[1])
        eps2, u2 = relative_error(cfg, tf[2], tf[3])
        w[0] -= eps1 * e[0]
        w[1] -= eps2 * e[1]
        w[2] -= eps2 * e[2]
        return math.sqrt(u1 * u1 * e[0] * e[0] + u2 * u2 * e2)

    def _open(self, time, rates):
        self.block_start = time
        self.block_rates = list(rates)
        self.explained = [0.0, 0.0, 0.0]

    def prediction(self, time):
        """(time, [(a, b, omega)] * 3), or None before the first fit."""
        return (time, list(self.fit)) if self.fitted else None

    def _fit_all(self, cfg):
        nf = max(cfg.n_freq, 2)
        w0 = TWO_PI * cfg.f_min
        dw = TWO_PI * (cfg.f_max - cfg.f_min) / (nf - 1)
        ss = [0.0] * nf; sc = [0.0] * nf; s1 = [0.0] * nf; cc = [0.0] * nf; c1 = [0.0] * nf
        sd = [[0.0, 0.0, 0.0] for _ in range(nf)]; cd = [[0.0, 0.0, 0.0] for _ in range(nf)]
        tot = [0.0, 0.0, 0.0]; tot2 = [0.0, 0.0, 0.0]
        for smp in self.samples:
            t = smp[0]
            s = math.sin(w0 * t); c = math.cos(w0 * t)
            sr = math.sin(dw * t); cr = math.cos(dw * t)
            for k in range(nf):
                ss[k] += s * s; sc[k] += s * c; s1[k] += s; cc[k] += c * c; c1[k] += c
                sdk = sd[k]; cdk = cd[k]
                for j in range(3):
                    sdk[j] += s * smp[1 + j]
                    cdk[j] += c * smp[1 + j]
                s_next = s * cr + c * sr
                c = c * cr - s * sr
                s = s_next
            for j in range(3):
                tot[j] += smp[1 + j]
                tot2[j] += smp[1 + j] * smp[1 + j]
        n = float(len(self.samples))
        out = []
        for j in range(3):
            best_sse, best = math.inf, (0.0, 0.0, 0.0)
            residuals = [math.inf] * nf
            k_best = None
            for k in range(nf):
                m = ((ss[k], sc[k], s1[k]), (sc[k], cc[k], c1[k]), (s1[k], c1[k], n))
                y = (sd[k][j], cd[k][j], tot[j])
                x = solve3(m, y)
                if x is not None:
                    sse = tot2[j] - (x[0] * y[0] + x[1] * y[1] + x[2] * y[2])
                    residuals[k] = sse
                    if sse < best_sse:
                        best_sse, best = sse, (x[0], x[1], w0 + k * dw)
                        k_best = k
            # (L21b) between grid points: the parabola's vertex, fitted again, kept if it leaves less
            if k_best is not None and 0 < k_best < nf - 1:
                fit = self._fit_between(j, w0 + k_best * dw, dw, residuals[k_best - 1:k_best + 2], tot2[j])
                if fit is not None and fit[0] < best_sse:
                    best_sse, best = fit
            mean = tot[j] / n
            var = 0.0
            for smp in self.samples:
                var += (smp[1 + j] - mean) * (smp[1 + j] - mean)
            out.append(best if var > 0.0 and best_sse / var < cfg.max_unexplained else (0.0, 0.0, 0.0))
        return out

    def _fit_between(self, j, w_k, dw, r, sum2):
        """(L21b) channel j's fit at the vertex of the parabola through the residuals r at w_k - dw,
        w_k, w_k + dw (at most half a step from w_k): (residual, (a, b, omega)), or None."""
        rm, r0, rp = r
        bend = rm - 2.0 * r0 + rp
        if not (bend > 0.0 and math.isfinite(bend)):
            return None
        w = w_k + min(max(0.5 * (rm - rp) / bend, -0.5), 0.5) * dw
        m = [[0.0] * 3 for _ in range(3)]
        y = [0.0] * 3
        for smp in self.samples:
            row = (math.sin(w * smp[0]), math.cos(w * smp[0]), 1.0)
            for u in range(3):
                for v in range(3):
                    m[u][v] += row[u] * row[v]
                y[u] += row[u] * smp[1 + j]
        x = solve3(m, y)
        if x is None:
            return None
        return sum2 - (x[0] * y[0] + x[1] * y[1] + x[2] * y[2]), (x[0], x[1], w)


def forced_swing(seen, inp, s0, c0, gate):
    """(L23) the identified forced swing across v = (-s0, c0) and its rate, each component
    followed by the share whose swing fits in `gate`; (L24) the rest's acceleration across v now,
    the third result; (L25) the rest's peak push across v, summed, the fourth."""
    xf = 0.0; vf = 0.0; ff = 0.0; need = 0.0
    if seen is None:
        return xf, vf, ff, need
    time, comps = seen
    for i, (a, b, om) in enumerate(comps):
        if not om > 0.0:
            continue
        e = [0.0, 0.0, 0.0]; e[i] = 1.0
        m = disturbance_rates(inp["phi"], inp["theta"], e)
        proj = -s0 * m[1] + c0 * m[2]
        w2 = om * om
        sn = math.sin(om * time); cs = math.cos(om * time)
        push = math.sqrt(a * a + b * b) * abs(proj)
        share = 1.0 if push < gate * w2 else gate * w2 / push
        xf += share * proj * (a * sn + b * cs) / w2
        vf += share * proj * (a * cs - b * sn) / om
        ff += (1.0 - share) * proj * (a * sn + b * cs)
        need += (1.0 - share) * push
    return xf, vf, ff, need


def step(P, st, inp, h, seen=None):
    """One communication step. inp: dict phi, theta, psi, p, q, r, alpha,
    phi_ref, theta_ref, psi_ref; seen: Identifier.prediction(now) or None. Returns tau1, tau2
    (held over [t, t+h)), the new internal state and diagnostics."""
    P = P.at_step(h)
    n = st.copy()
    p = inp["p"]; q = inp["q"]; r = inp["r"]; al = inp["alpha"]

    # ---- (L1)-(L2) attitude error in the body frame: E = R^T R_ref -----------
    R = rot_zyx(inp["phi"], inp["theta"], inp["psi"])
    F = rot_zyx(inp["phi_ref"], inp["theta_ref"], inp["psi_ref"])
    E = [0.0] * 9
    for i in range(3):
        for j in range(3):
            E[3 * i + j] = R[i] * F[j] + R[3 + i] * F[3 + j] + R[6 + i] * F[6 + j]
    # target x axis in body coordinates = first column of E
    bx = E[0]; by = E[3]; bz = E[6]
    sgm = math.sqrt(by * by + bz * bz)
    gam = math.atan2(sgm, bx)                      # tilt angle gamma in [0, pi]
    # (L3) tilt vector eps = gamma * n, n = e1 x b / |e1 x b| = (0, -bz, by)/sgm
    if sgm > 1e-9:
        ey = -gam * bz / sgm
        ez = gam * by / sgm
    else:
        ey = 0.0; ez = 0.0
    # (L4) roll angle chi of the remainder: Rot(n,gamma)^T E ~ Rx(chi).
    # The tilt maps e1 to b; remove it analytically via the y,z columns.
    # Rotation taking e1 to b about n (Rodrigues), applied transposed to E's
    # second column gives (0, cos chi, sin chi).
    if sgm > 1e-9:
        nx = 0.0; ny = -bz / sgm; nz = by / sgm
    else:
        nx = 0.0; ny = 1.0; nz = 0.0
    cg = bx; sg = sgm
    # second column of E
    cy0 = E[1]; cy1 = E[4]; cy2 = E[7]
    # Rot(n,gamma)^T v = v cg - (n x v) sg + n (n.v)(1 - cg)
    ndv = ny * cy1 + nz * cy2
    ncv0 = ny * cy2 - nz * cy1
    ncv1 = nz * cy0 - nx * cy2
    ncv2 = nx * cy1 - ny * cy0
    w1 = cy1 * cg - ncv1 * sg + ny * ndv * (1.0 - cg)
    w2 = cy2 * cg - ncv2 * sg + nz * ndv * (1.0 - cg)
    chi = math.atan2(w2, w1)                       # roll still to do (about body x)

    # ---- (L5) observer for alpha' = p + z7 (z7 not measured) ---------------
    kab = P.k1 - 2.0 * P.k4                         # alpha'' = (k1 - 2 k4) tau1 + w1
    ah = n.alpha_hat + h * n.dalpha_hat + 0.5 * h * h * kab * n.tau1_prev
    dah = n.dalpha_hat + h * kab * n.tau1_prev
    rp = math.exp(-P.obs_w * h)
    inn = wrap_pi(al - ah)
    ah = ah + (1.0 - rp * rp) * inn
    dah = dah + (1.0 - rp) * (1.0 - rp) / h * inn
    n.alpha_hat = ah; n.dalpha_hat = dah

    # ---- acceleration budgets (L8) --------------------------------------------
    A_t = min(P.k2 * P.tau2_max, P.acc_cap)                   # tilt
    A_a = min(abs(2.0 * P.k1 - 2.0 * P.k4) * P.tau1_max, P.acc_cap)  # alpha steering
    A_r = min(P.k1 * P.tau1_max, P.acc_cap)                   # roll
    A_al = min(abs(P.k1 - 2.0 * P.k4) * P.tau1_max, P.acc_cap)  # alpha alone (p free)
    kap1 = 2.0 - 2.0 * P.k4 / P.k1      # (F2) d(alpha - alpha_n)/d(roll) = 1 + kappa

    # ---- (L9) tilt sliding vector S = w_yz - sigma(eps) ---------------------------
    a_s = P.rho * A_t
    a_r = (1.0 - P.rho) * A_t
    x = P.c_t * P.c_t * gam / (2.0 * a_s)
    g = P.c_t / math.sqrt(1.0 + x)                  # sigma(eps) = g(gamma) eps
    dg = -0.25 * P.c_t ** 3 / a_s / ((1.0 + x) * math.sqrt(1.0 + x))   # dg/dgamma
    Sy = q - g * ey
    Sz = r - g * ez
    Sn = math.sqrt(Sy * Sy + Sz * Sz)
    # eps' ~ -w_yz - p J eps  (J: +90 deg in the y-z plane)
    dey = -q + p * ez
    dez = -r - p * ey
    if gam > 1e-9:
        dgam = (ey * dey + ez * dez) / gam
    else:
        dgam = 0.0
    kS = a_r / max(Sn, a_r / P.k_s)                 # vector boundary layer
    # (L10) demanded (q', r'):  S' = k2 tau2 u + w - d/dt sigma(eps) = -kS S
    Ay = -kS * Sy + g * dey + dg * dgam * ey
    Az = -kS * Sz + g * dez + dg * dgam * ez
    An = math.sqrt(Ay * Ay + Az * Az)
    # direction used for alpha: same demand without the roll-induced rotation
    # of eps (-p J eps), which alpha_d' = -p already accounts for
    Dy = Ay - g * p * ez
    Dz = Az + g * p * ey
    Dn = math.sqrt(Dy * Dy + Dz * Dz)
    wn = math.sqrt(q * q + r * r)

    # ---- (L11) mode logic with hysteresis ----------------------------------
    e_a_prev = ah - n.alpha_d
    if n.mode == MODE_ORIENT:
        if gam < P.eps_fine and wn < P.v_fine:
            n.mode = MODE_ROLL
        elif n.fresh == 0 and abs(e_a_prev) < P.al_in and abs(dah + p - n.dalpha_d) < P.dal_in:
            n.mode = MODE_MOVE
    elif n.mode == MODE_MOVE:
        # along-u part of the tilt error and of the tilt rate
        ca0 = math.cos(al); sa0 = math.sin(al)
        e_par = ey * ca0 + ez * sa0
        e_perp = -ey * sa0 + ez * ca0
        w_par = q * ca0 + r * sa0
        if gam < P.eps_in and wn < P.v_roll:
            n.mode = MODE_ROLL
        elif (abs(e_par) < P.eps_in and abs(w_par) < P.v_in) or abs(e_perp) > abs(e_par) + P.across_out:
            if gam < P.roll_handover:     # (L11c) a small tilt is ROLL's (its push along the sweeping u)
                n.mode = MODE_ROLL
            else:
                n.mode = MODE_ORIENT      # residual tilt is across u (or driven there): re-orient
                n.fresh = 1
    elif n.mode == MODE_ROLL:
        rolled = abs(chi) < P.chi_done and abs(p) < P.v_in
        if rolled and gam < P.hold_in:
            n.mode = MODE_HOLD
            n.phase = 0.0
            n.dither = 0
            n.envelope = 0.0              # the dither starts from zero
        elif gam > P.eps_out or rolled:   # left the band, or still above hold_in after the roll
            n.mode = MODE_ORIENT
            n.fresh = 1
    else:
        if gam > P.hold_out or abs(chi) > P.hold_chi_out:
            n.mode = MODE_ORIENT
            n.fresh = 1

    # ---- (L12) alpha target: direction of D (mod pi), branch planned (ORIENT) ----
    ad_prev = n.alpha_d
    ad_fresh = n.fresh
    if n.mode == MODE_ORIENT:
        if Dn > P.a_min or n.fresh == 1:
            raw = math.atan2(Dz, Dy) if Dn > 1e-12 else ah
            if n.fresh == 1:
                b0 = near_branch(raw, ah)
                n.alpha_d = b0
                if P.plan == 1:
                    best = 1e30
                    for kk in (-2, -1, 0, 1, 2):
                        bk = b0 + kk * PI
                        ea = ah - bk
                        chi_c = wrap_pi(chi + ea / kap1)  # roll left for phase C
                        cost = 2.0 * math.sqrt(abs(ea) / (P.rho * A_a)) + \
                            2.0 * math.sqrt(abs(chi_c) / (P.rho * A_r))
                        if cost < best:
                            best = cost; n.alpha_d = bk
                n.fresh = 0
            else:
                n.alpha_d = near_branch(raw, n.alpha_d)
        # nu: rotation of the target not caused by the roll (zero at rest)
        if ad_fresh == 1:
            n.dalpha_d = 0.0
        else:
            rr = math.exp(-P.rate_w * h)
            n.dalpha_d = rr * n.dalpha_d + (1.0 - rr) * ((n.alpha_d - ad_prev) / h + p)

    ca = math.cos(al); sa = math.sin(al)
    Au = Ay * ca + Az * sa                          # demand along u
    Ap = -Ay * sa + Az * ca                         # demand across u

    # ---- (L13) tau2: projection of the demand on u = (cos alpha, sin alpha) -------
    if n.mode == MODE_ORIENT:
        Au = -P.k_s * (q * ca + r * sa)             # no tilt push while orienting: damp only
    elif n.mode == MODE_ROLL:
        # (L15b) damping only for a small tilt (a stiff hold through the sweeping u leaves
        # a rate across u behind); past roll_tilt0, blended over roll_tilt_w into a PD on the
        # tilt along u with its rate in the rolling body, eps' = -w - p J eps, as a demand on (q', r')
        blend = min(max((gam - P.roll_tilt0) / P.roll_tilt_w, 0.0), 1.0) if P.roll_tilt_w > 0.0 else 0.0
        vy = -P.k_hold * q + blend * (P.roll_kp * ey + P.k_hold * (dey + q))
        vz = -P.k_hold * r + blend * (P.roll_kp * ez + P.k_hold * (dez + r))
        # (L15c) the push along the sweeping u is the least-squares fit of that demand, weighed
        # roll_across_weight times across the hold's u_h = (c0, s0), angle al + kap1 chi (L17)
        s0, c0 = hold_axis(al, kap1, chi)
        uu = ca * c0 + sa * s0; uv = -ca * s0 + sa * c0
        a_par = vy * c0 + vz * s0; a_v = -vy * s0 + vz * c0
        wr = P.roll_across_weight
        Au = (wr * uv * a_v + uu * a_par) / (wr * uv * uv + uu * uu)
    elif n.mode == MODE_HOLD:
        # (L16) along u: w' = k_p eps - k_hold w, critically damped (k_p = k_hold^2 / 4)
        Au = 0.25 * P.k_hold * P.k_hold * (ey * ca + ez * sa) - P.k_hold * (q * ca + r * sa)

    # ---- (L14)/(L15) tau1 --------------------------------------------------------
    xf = 0.0                                        # (L23) HOLD's forced swing across v
    if n.mode == MODE_ORIENT:
        # e_a = alpha - alpha_d,  alpha_d' = -p + nu:  e_a'' = (2 k1 - 2 k4) tau1 (+ 2 w1)
        e_a = ah - n.alpha_d
        de_a = dah + p - n.dalpha_d
        u, s1 = scalar_smc(e_a, de_a, P.c_a, A_a, P.rho, P.k_s)
        tau1 = u / (2.0 * P.k1 - 2.0 * P.k4)
    elif n.mode == MODE_MOVE:
        # (L14b) eigen-axis move, u kept near alpha_d (fixed in the body) with a bounded
        # trim delta that tilts tau2 to produce the across-u demand Ap:
        #   k2 tau2 sin(delta) ~ Ap  ->  delta = Au Ap / (Au^2 + a_fl^2)
        dlt = clamp(Au * Ap / (Au * Au + P.a_floor * P.a_floor), -P.trim_max, P.trim_max)
        e_a = ah - (n.alpha_d + dlt)
        de_a = dah                                   # alpha_d fixed in the body frame
        u, s1 = scalar_smc(e_a, de_a, P.c_m, A_al, P.rho, P.k_s)
        tau1 = u / (P.k1 - 2.0 * P.k4)               # alpha'' = (k1 - 2 k4) tau1 (+ w1)
    elif n.mode == MODE_ROLL:
        # chi' = -p, chi'' = -k1 tau1 (- w1)
        e_a = ah - n.alpha_d
        u, s1 = scalar_smc(chi, -p, P.c_r, A_r, P.rho, P.k_s)
        tau1 = -u / P.k1
    else:
        # (L17) u's direction in the target frame is alpha - chi, turning at (1 + kappa) p + c;
        # alpha - chi + (1 + kappa) chi turns only with the sleeve drift c: u at zero roll error,
        # free of the dither's swing and without lag. v across it: body angle alpha + kap1 chi + pi/2
        e_a = ah - n.alpha_d
        s0, c0 = hold_axis(al, kap1, chi)
        # (L23) the tilt across v is held on the identified disturbance's forced swing
        xf, vf, ff, need = forced_swing(seen, inp, s0, c0, P.swing_gate)
        p_perp = P.hold_kp_across * (-ey * s0 + ez * c0 - xf)
        d_perp = P.hold_kd_across * (-q * s0 + r * c0 + vf)
        a_perp = p_perp - d_perp - P.hold_ff * ff  # (L24) the fought components cancelled

        # (L18) in-phase dither: roll chi_d = b sin(phase), tau2 adds A sin(phase) along u: mean
        # push across u |kappa| A b / 2 (u turned by (1 + kappa) chi_d, and the roll about the axis
        # the along-u swing tilted)
        b_max = min(P.dither_roll, P.dither_roll_share * A_r / (P.dither_w * P.dither_w))  # within the roll budget
        # (L18b) push waveform (sin + h/9 sin 3) / (1 - h/9): peak 1, fundamental 1 / (1 - h/9)
        u_peak = 1.0 - P.dither_push_h3 / 9.0
        turn0 = abs(kap1 - 1.0) * b_max / u_peak  # |kappa| b_max times the fundamental
        # (L25) the cap: dither_acc, or what the fought components need, up to dither_acc_max
        cap = max(P.dither_acc, min(P.dither_acc_max, 2.0 * P.dither_need_gain * need / turn0)) if turn0 > 0.0 and P.dither_acc > 0.0 else P.dither_acc
        # (L18c) the roll's third harmonic: in as the cap nears tau2's limit, out below 20 samples of it
        in_need = clamp((cap - P.dither_acc) / (A_t - P.dither_acc), 0.0, 1.0) if A_t > P.dither_acc else 1.0
        in_samples = clamp((TWO_PI / (3.0 * P.dither_w * h) - 10.0) / 10.0, 0.0, 1.0)
        g = P.dither_roll_h3 * in_need * in_samples
        r_peak = 1.0 - g / 9.0
        turn = turn0 / r_peak
        ramp = P.dither_gate * cap
        if abs(a_perp) > P.dither_on:       # hysteresis: start above dither_on, stop when the tilt
            n.dither = 1                    # across u and its rate are both below dither_off
        elif max(abs(p_perp), abs(d_perp)) < P.dither_off:
            n.dither = 0
        if n.dither == 1 and turn > 0.0 and ramp > 0.0:
            a_dith = clamp(2.0 * a_perp / turn, -cap, cap)
            share = clamp((abs(a_dith) - 2.0 * P.dither_off / turn) / ramp, 0.0, 1.0)
        else:
            a_dith, share = 0.0, 0.0       # off, or no roll budget: nothing to push with
        # the amplitude follows that share by at most its full value per dither period
        slew = P.dither_w * h / TWO_PI
        share = n.envelope + clamp(share - n.envelope, -slew, slew)
        n.envelope = share
        b = b_max * share
        n.phase = math.fmod(n.phase + P.dither_w * h, TWO_PI)
        sp = math.sin(n.phase); cp = math.cos(n.phase)
        s3 = math.sin(3.0 * n.phase); c3 = math.cos(3.0 * n.phase)
        Au += a_dith * share * (sp + P.dither_push_h3 / 9.0 * s3) / u_peak
        # (L16) roll tracks chi_d: chi'' = -k1 tau1; (L18c) chi_d = b (sin + g/81 sin 3) / r_peak
        w = P.dither_w
        s1 = chi - b * (sp + g / 81.0 * s3) / r_peak
        acc = -b * w * w * (sp + g / 9.0 * s3) / r_peak - P.hold_kp_roll * s1 - P.hold_kd_roll * (-p - b * w * (cp + g / 27.0 * c3) / r_peak)
        tau1 = -acc / P.k1
    tau2 = clamp(Au / P.k2, -P.tau2_max, P.tau2_max)
    tau1 = clamp(tau1, -P.tau1_max, P.tau1_max)     # no integrator anywhere -> no wind-up
    # (L26) tau1 ramps: at most 2 A_r / k1 per tau1_ramp; the observer (L5) is fed what is applied
    d = 2.0 * A_r / (abs(P.k1) * P.tau1_ramp) * h if P.tau1_ramp > 0.0 and P.k1 != 0.0 else math.inf
    if 0.0 < d < math.inf:
        tau1 = n.tau1_prev + clamp(tau1 - n.tau1_prev, -d, d)
    n.tau1_prev = tau1
    gate = 1.0

    diag = {"mode": n.mode, "swing": xf, "Sy": Sy, "Sz": Sz, "s1": s1, "gamma": gam, "chi": chi,
            "e_a": e_a, "alpha_d": n.alpha_d, "Ay": Ay, "Az": Az, "gate": gate,
            "dalpha_hat": dah}
    return tau1, tau2, n, diag
