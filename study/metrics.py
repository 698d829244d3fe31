"""Step-response and torque figures of merit for the study (definitions used in report.md)."""
import numpy as np


def crossing_time(t, y, level):
    """First time y >= level (linear interpolation between samples), or None."""
    idx = np.flatnonzero(y >= level)
    if idx.size == 0:
        return None
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    y0, y1 = y[i - 1], y[i]
    return float(t[i - 1] + (level - y0) / (y1 - y0) * (t[i] - t[i - 1]))


def step_response(t, x, x0, xd, band=0.02):
    """For a set-point change x0 -> xd: 10-90 % rise time, 2 % settling time, overshoot, final
    error, and the number of times the error crosses from one side of the +-band to the other.

    y = (x - x0)/(xd - x0) is the normalized response (0 at the start, 1 at the target).
    - rise time: t(y = 0.9) - t(y = 0.1), None if y never reaches 0.9;
    - settling time: the first time after which |x - xd| <= band |xd - x0| until the end of the run,
      None if the last sample is outside the band;
    - overshoot: max(y) - 1 in percent, 0 if y never exceeds 1;
    - band_crossings: how often the error jumps from above +band to below -band or back
      (0 for a monotone approach; each crossing is one swing through the target).
    """
    span = xd - x0
    y = (x - x0) / span
    t10, t90 = crossing_time(t, y, 0.1), crossing_time(t, y, 0.9)
    rise = (t90 - t10) if (t10 is not None and t90 is not None) else None
    err = x - xd
    tol = band * abs(span)
    outside = np.flatnonzero(np.abs(err) > tol)
    if outside.size == 0:
        settling = float(t[0])
    elif outside[-1] == len(t) - 1:
        settling = None
    else:
        settling = float(t[outside[-1] + 1])
    overshoot = max(0.0, float(np.max(y)) - 1.0) * 100.0
    side = np.where(err > tol, 1, np.where(err < -tol, -1, 0))
    side = side[side != 0]
    crossings = int(np.count_nonzero(np.diff(side) != 0)) if side.size > 1 else 0
    return {
        "rise": rise,
        "settling": settling,
        "overshoot": overshoot,
        "final_error": float(err[-1]),
        "band_crossings": crossings,
    }


def chattering_rate(t, tau, floor=1e-9):
    """Sign changes of d(tau)/dt per second: the number of local extrema of the sampled torque
    (steps with |delta tau| <= floor are ignored) divided by the duration. A smooth torque over a
    few seconds has a handful; a torque that zigzags every 1 ms sample gives up to 1000 per second."""
    d = np.diff(tau)
    s = np.sign(d[np.abs(d) > floor])
    changes = int(np.count_nonzero(s[1:] != s[:-1])) if s.size > 1 else 0
    return changes / float(t[-1] - t[0]) if t[-1] > t[0] else 0.0


def high_frequency_rms(t, tau, window=0.025, t_from=1.0):
    """RMS of tau minus its centred moving average over `window` seconds, for t >= t_from: the
    amplitude of the chattering (what the moving average cannot follow)."""
    h = float(t[1] - t[0])
    n = max(3, int(round(window / h)) | 1)
    if len(tau) < n:
        return float("nan")
    kernel = np.ones(n) / n
    smooth = np.convolve(tau, kernel, mode="same")
    half = n // 2
    sel = (t >= t_from)
    sel[:half] = False
    sel[len(sel) - half:] = False
    if not sel.any():
        return float("nan")
    return float(np.sqrt(np.mean((tau[sel] - smooth[sel]) ** 2)))
