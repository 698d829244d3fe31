"""An independent implementation, in numpy/scipy, of the paper's plant (eq. 28, Euler form) and law
(eqs. 5, 31, 35, 43, 50, 52, 57), written from the paper and not from the Rust code, for the fmpy
round trips to be checked against."""
import math

import numpy as np
from scipy.integrate import solve_ivp

# Estimates of findings.md (not from the paper): I1x = I1y = 0.27, I2x = 0.03, I2y = 0.105, I3x = 0.17
K1, K2, K4 = 1 / 0.27, 1 / (0.27 + 0.105), 1 / (0.03 + 0.17)  # eq. (26)
# Section 6 of the paper
GAINS = dict(c1=48.0, c2=60.0, c3=80.0, C=96.0, p1=8.0, p2=9.0, p1_prime=7.0, p2_prime=12.0, D2=0.1, D3=0.3)
START = (math.pi / 2, math.pi / 4, math.pi / 4)  # Section 6
TARGET = (math.pi / 6, math.pi / 3, math.pi / 2)  # Section 6


def rhs(z, tau1, tau2, d=(0.0, 0.0, 0.0)):
    """Eq. (28), with the disturbances of eq. (31) mapped to body-rate derivatives."""
    phi, th, psi, p, q, r, z7, al = z
    w = (d[0] - d[2] * math.sin(th),
         d[1] * math.cos(phi) + d[2] * math.sin(phi) * math.cos(th),
         -d[1] * math.sin(phi) + d[2] * math.cos(phi) * math.cos(th))
    return [
        p + q * math.sin(phi) * math.tan(th) + r * math.cos(phi) * math.tan(th),
        q * math.cos(phi) - r * math.sin(phi),
        q * math.sin(phi) / math.cos(th) + r * math.cos(phi) / math.cos(th),
        K1 * tau1 + w[0],
        K2 * tau2 * math.cos(al) + w[1],
        K2 * tau2 * math.sin(al) + w[2],
        -2 * K4 * tau1,
        p + z7,
    ]


def sgn(x):
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


def law(phi, th, psi, p, q, r, al, ref=TARGET, g=GAINS, k1=K1, k2=K2, corrected=False):
    """Eqs. (50) and (57) written out from the paper. Returns tau1, tau2, s1, s2, s3, S."""
    e12 = p + q * math.sin(phi) * math.tan(th) + r * math.cos(phi) * math.tan(th)  # eq. (5)
    e22 = q * math.cos(phi) - r * math.sin(phi)
    e32 = (q * math.sin(phi) + r * math.cos(phi)) / math.cos(th)
    f1 = e12 * e22 * math.tan(th) + e22 * e32 * math.sin(th) * math.tan(th) + e22 * e32 * math.cos(th)  # eq. (31)
    f2 = -e12 * e32 * (math.cos(th) if corrected else math.sin(th))
    f3 = e12 * e22 / math.cos(th) + e22 * e32 * math.tan(th)
    F1 = k2 * math.tan(th) * (math.sin(phi) * math.cos(al) + math.cos(phi) * math.sin(al))
    F2 = k2 * (math.cos(phi) * math.cos(al) - math.sin(phi) * math.sin(al))
    F3 = k2 / math.cos(th) * (math.sin(phi) * math.cos(al) + math.cos(phi) * math.sin(al))
    s1 = g["c1"] * (phi - ref[0]) + e12  # eq. (52)
    s2 = g["c2"] * (th - ref[1]) + e22  # eq. (35)
    s3 = g["c3"] * (psi - ref[2]) + e32
    S = g["C"] * s2 + s3  # eq. (43)
    C = g["C"]
    tau2 = -1.0 / (C * F2 + F3) * (g["c3"] * e32 + f3 + g["D3"] * sgn(s3) + C * g["c2"] * e22 + C * f2
                                  + C * g["D2"] * sgn(s2) + g["p1"] * sgn(S) + g["p2"] * S)  # eq. (50)
    tau1 = -1.0 / k1 * (g["p1_prime"] * sgn(s1) + g["p2_prime"] * s1 + g["c1"] * e12 + f1 + F1 * tau2)  # eq. (57)
    return tau1, tau2, s1, s2, s3, S


def closed_loop(stop_time, step=1e-3, corrected=False, rtol=1e-11, atol=1e-12):
    """Sampled-data loop: torques from the law at each communication point, held; the plant by
    scipy's adaptive DOP853 on eq. (28) between points."""
    z = np.array([*START, 0, 0, 0, 0, 0], dtype=float)
    n = int(round(stop_time / step))
    out = np.zeros((n + 1, 9))
    for i in range(n + 1):
        tau1, tau2, *_ = law(z[0], z[1], z[2], z[3], z[4], z[5], z[7], corrected=corrected)
        out[i] = [i * step, *z[:3], z[7], tau1, tau2, 0, 0]
        if i == n:
            break
        sol = solve_ivp(lambda t, y: rhs(y, tau1, tau2), (0, step), z, method="DOP853", rtol=rtol, atol=atol)
        z = sol.y[:, -1]
    return out
