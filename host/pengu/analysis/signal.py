"""Small signal tools (numpy only): zero-phase Butterworth filters and marker gap filling.

Gap rule (`fill_gaps`): a run of missing samples of one marker that is at
most `max_gap_s` long and has valid samples on both sides is filled with a
cubic Hermite curve matching the position and the velocity at both edges
(second-order one-sided differences over the valid samples outside the gap)
— what mocap suites call a spline fill.  Longer gaps, and gaps at the very
start or end of a trial, are left missing and reported as *flagged*.  The
default, 0.10 s, is about a sixth of a stride at the study's 1.2–2.0 Hz
stride frequencies.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pengu.errors import InvalidValue

DEFAULT_MAX_GAP_S = 0.10


# --------------------------------------------------------------------------- filters
def _butter2(cutoff_hz: float, rate_hz: float, kind: str) -> tuple[np.ndarray, np.ndarray]:
    """Second-order Butterworth (bilinear transform, pre-warped): (b, a)."""
    if not 0 < cutoff_hz < rate_hz / 2:
        raise InvalidValue(f"cutoff {cutoff_hz} Hz must lie in (0, {rate_hz / 2}) Hz")
    k = math.tan(math.pi * cutoff_hz / rate_hz)
    q = 1 / math.sqrt(2)
    norm = 1 / (1 + k / q + k * k)
    if kind == "low":
        b = np.array([k * k, 2 * k * k, k * k]) * norm
    else:
        b = np.array([1.0, -2.0, 1.0]) * norm
    a = np.array([1.0, 2 * (k * k - 1) * norm, (1 - k / q + k * k) * norm])
    return b, a


def _lfilter(b: np.ndarray, a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Direct form II transposed along axis 0, started in steady state for x[0]."""
    y = np.empty_like(x)
    # steady-state initial conditions for a constant input x[0]
    dc = (b.sum() / a.sum()) if abs(a.sum()) > 1e-12 else 0.0
    # at steady state y = dc·x:  z2 = b2 x − a2 y,  z1 = b1 x − a1 y + z2
    z2 = x[0] * (b[2] - a[2] * dc)
    z1 = x[0] * (b[1] - a[1] * dc) + z2
    for i in range(len(x)):
        xi = x[i]
        yi = b[0] * xi + z1
        z1 = b[1] * xi - a[1] * yi + z2
        z2 = b[2] * xi - a[2] * yi
        y[i] = yi
    return y


def filtfilt(x: np.ndarray, rate_hz: float, cutoff_hz: float, kind: str = "low") -> np.ndarray:
    """Zero-phase (forward–backward) 2nd-order Butterworth along axis 0.

    The signal is padded by odd reflection at both ends (like scipy's
    `filtfilt`) so the edges do not ring.  NaN-free input expected.
    """
    x = np.asarray(x, dtype=float)
    if len(x) < 4:
        return x.copy()
    b, a = _butter2(cutoff_hz, rate_hz, kind)
    pad = min(len(x) - 1, int(3 * rate_hz / cutoff_hz))
    head = 2 * x[0] - x[pad:0:-1]
    tail = 2 * x[-1] - x[-2:-pad - 2:-1]
    xp = np.concatenate([head, x, tail], axis=0)
    y = _lfilter(b, a, xp)
    y = _lfilter(b, a, y[::-1])[::-1]
    return y[pad:pad + len(x)]


def bandpass(x: np.ndarray, rate_hz: float, low_hz: float, high_hz: float) -> np.ndarray:
    return filtfilt(filtfilt(x, rate_hz, high_hz, "low"), rate_hz, low_hz, "high")


def fill_nan_linear(x: np.ndarray) -> np.ndarray:
    """Linear interpolation over NaN samples along axis 0 (edges held); for detection only."""
    x = np.array(x, dtype=float)
    flat = x.reshape(len(x), -1)
    idx = np.arange(len(x))
    for j in range(flat.shape[1]):
        ok = np.isfinite(flat[:, j])
        if ok.all() or not ok.any():
            continue
        flat[:, j] = np.interp(idx, idx[ok], flat[ok, j])
    return flat.reshape(x.shape)


def dominant_frequency(x: np.ndarray, rate_hz: float, f_min: float, f_max: float) -> float:
    """Frequency of the largest spectral peak of x in [f_min, f_max] (Hann window, zero padded)."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = len(x)
    nfft = 1 << max(12, int(math.ceil(math.log2(8 * n))))
    spec = np.abs(np.fft.rfft(x * np.hanning(n), nfft))
    f = np.fft.rfftfreq(nfft, 1 / rate_hz)
    band = (f >= f_min) & (f <= f_max)
    if not band.any():
        return float("nan")
    return float(f[band][np.argmax(spec[band])])


# --------------------------------------------------------------------------- gaps
@dataclass
class Gap:
    """One run of missing samples of one marker (frames [start, stop))."""

    marker: str
    start: int
    stop: int
    start_s: float
    duration_s: float
    filled: bool

    def to_dict(self) -> dict:
        return {"marker": self.marker, "start_s": round(self.start_s, 4),
                "duration_s": round(self.duration_s, 4), "frames": self.stop - self.start,
                "filled": self.filled}


def _runs(missing: np.ndarray) -> list[tuple[int, int]]:
    d = np.diff(np.concatenate([[0], missing.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def fill_gaps(t_s: np.ndarray, xyz: np.ndarray, labels: list[str],
              max_gap_s: float = DEFAULT_MAX_GAP_S) -> tuple[np.ndarray, list[Gap]]:
    """Fill short gaps of each marker (see the module doc); return (filled copy, gaps)."""
    out = np.array(xyz, dtype=float)
    gaps: list[Gap] = []
    n = len(t_s)
    dt = float(np.median(np.diff(t_s))) if n > 1 else 0.0
    for m, name in enumerate(labels):
        missing = ~np.all(np.isfinite(out[:, m, :]), axis=1)
        if not missing.any():
            continue
        out[missing, m, :] = np.nan
        for s, e in _runs(missing):
            # a gap's length is the time between the last sample before and the first after
            dur = (e - s) * dt
            inner = s > 0 and e < n
            ok = inner and (t_s[e] - t_s[s - 1] - dt) <= max_gap_s + 1e-9
            if ok:
                out[s:e, m, :] = _hermite(t_s, out[:, m, :], s, e)
            gaps.append(Gap(name, int(s), int(e), float(t_s[s]), float(dur), bool(ok)))
    return out, gaps


def _hermite(t: np.ndarray, p: np.ndarray, s: int, e: int) -> np.ndarray:
    """Cubic Hermite over frames [s, e) between valid samples s-1 and e."""
    i0, i1 = s - 1, e
    t0, t1 = t[i0], t[i1]
    p0, p1 = p[i0], p[i1]

    def valid(j: int) -> bool:
        return 0 <= j < len(t) and bool(np.all(np.isfinite(p[j])))

    def slope(i: int, j: int) -> np.ndarray:
        """Velocity at edge sample i from the valid samples outside the gap (j, then 2j − i)."""
        k = 2 * j - i
        if valid(j) and valid(k):  # second-order one-sided difference (quadratic through i, j, k)
            d1, d2 = t[j] - t[i], t[k] - t[i]
            return ((p[j] - p[i]) * d2 * d2 - (p[k] - p[i]) * d1 * d1) / (d1 * d2 * (d2 - d1))
        if valid(j):
            return (p[i] - p[j]) / (t[i] - t[j])
        return (p1 - p0) / (t1 - t0)

    m0 = slope(i0, i0 - 1)
    m1 = slope(i1, i1 + 1)
    h = t1 - t0
    u = ((t[s:e] - t0) / h)[:, None]
    h00 = 2 * u**3 - 3 * u**2 + 1
    h10 = u**3 - 2 * u**2 + u
    h01 = -2 * u**3 + 3 * u**2
    h11 = u**3 - u**2
    return h00 * p0 + h10 * h * m0 + h01 * p1 + h11 * h * m1
