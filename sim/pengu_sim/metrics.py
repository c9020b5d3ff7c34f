"""Gait metrics of the runner, vectorised over a batch of rollouts (numpy only).

- ``analytic_vel_ok_frac``: the velocity criterion's fraction of the cycle
  for the commanded sinusoids (readings "peak_to_peak", "literal", "hips_only").
- ``support_fractions``: duty factor and double/single support from the
  per-1-ms foot contacts, with contact chatter (short off-spells) debounced.
- ``trace_metrics``: forward speed, heading error, lateral sway of the COM and
  torso COM, per-stride sideways speeds and torso roll amplitude from
  control-rate traces.

The contact metrics (duty factor, support fractions, flight) are accumulated
online, every 1 ms substep, by the runner's measure stage
(``pengu_sim.rollout.measure``). Definitions of every metric: the module doc
of ``pengu_sim.runner``.
"""
from __future__ import annotations

import numpy as np

from pengu_sim.trace import PlanarTrace

# The XM430's commanded velocity limit, the firmware's default (docs/DESIGN.md §1).
from pengu.constants import DEFAULT_VEL_LIMIT_DEG_S as VEL_LIMIT_DEG_S

F_MAX_HZ = 4.0            # stride frequencies up to this give batch-independent stride sums


def wrap_pi(a):
    """Wrap angles (rad) to [-pi, pi)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


def analytic_vel_ok_frac(f_hz, leg_amp_deg, hip_amp_deg, hip_phase_deg, *, scale: float,
                         legs: bool = True, limit_deg_s: float = VEL_LIMIT_DEG_S,
                         samples: int = 720) -> np.ndarray:
    """Fraction of the cycle where every commanded sinusoid's speed is below the limit.

    scale multiplies the amplitudes (0.5 = read as peak-to-peak, 1 = literal).
    Legs L/R (phase 0, 180 deg) and hips L/R (phi, phi+180 deg) have the same
    speed magnitude pairwise, so two conditions per instant.
    """
    f = np.asarray(f_hz, float)[:, None]
    th = (np.arange(samples) + 0.5) * (2 * np.pi / samples)
    w = 2 * np.pi * f
    ok = np.abs(scale * np.asarray(hip_amp_deg, float)[:, None] * w
                * np.cos(th[None, :] + np.radians(np.asarray(hip_phase_deg, float))[:, None])) < limit_deg_s
    if legs:
        ok &= np.abs(scale * np.asarray(leg_amp_deg, float)[:, None] * w * np.cos(th)[None, :]) < limit_deg_s
    return ok.mean(axis=1)


def trace_metrics(tr, roll_tr, k_m0, k_end, f, dtc, n_w):
    """Trace-based metrics, vectorised over the rollouts.

    tr: the control-rate planar trace (a pengu_sim.trace.PlanarTrace, or its
    (n, n_w + 1, 10) array); roll_tr: (n, n_w + 1) torso world
    roll; k_m0: first window sample; k_end: (n,) last valid sample (fall);
    f: (n,) stride frequency; dtc: control period. Definitions in
    pengu_sim.runner's module doc.
    """
    tr = tr if isinstance(tr, PlanarTrace) else PlanarTrace(tr)
    n = tr.n
    idx = np.arange(n_w + 1)[None, :]
    valid = (idx >= k_m0) & (idx <= k_end[:, None])           # samples in the window
    has = k_end > k_m0
    last = np.clip(k_end, 0, n_w)
    rows_i = np.arange(n)
    com = tr.com_xy
    tcom = tr.torso_com_xy
    hx = tr.heading_xy
    hnorm = np.linalg.norm(hx, axis=2, keepdims=True)
    h = hx / np.where(hnorm > 1e-9, hnorm, 1.0)
    dur = np.maximum(last - k_m0, 1) * dtc

    p0 = com[:, min(k_m0, n_w)]
    p1 = com[rows_i, last]
    disp = p1 - p0
    dist = np.linalg.norm(disp, axis=1)
    psi = np.arctan2(h[:, :, 1], h[:, :, 0])
    travel = np.where(dist > 1e-3, np.arctan2(disp[:, 1], disp[:, 0]), psi[:, min(k_m0, n_w)])
    err = np.abs(wrap_pi(psi - travel[:, None]))
    head = np.where(has, np.degrees(np.where(valid, err, 0.0).max(axis=1)), np.nan)

    # lateral sway: position normal to the travel direction minus a one-period moving average
    nrm = np.stack([-np.sin(travel), np.cos(travel)], axis=1)
    w = np.maximum(np.round(1.0 / (f * dtc)).astype(np.int64), 2)
    a = w // 2
    b = w - a

    def sway(p):
        lat = ((p - p0[:, None, :]) * nrm[:, None, :]).sum(axis=2)
        lat = np.where(valid, lat, 0.0)
        cs = np.concatenate([np.zeros((n, 1)), np.cumsum(lat, axis=1)], axis=1)
        # the mean of the w samples idx - b + 1 .. idx + a (one period: zero for a sway at f)
        hi_i = np.clip(idx + a[:, None] + 1, 0, n_w + 1)
        lo_i = np.clip(idx - b[:, None] + 1, 0, n_w + 1)
        avg = (np.take_along_axis(cs, hi_i, 1) - np.take_along_axis(cs, lo_i, 1)) / w[:, None]
        ok = valid & (idx - b[:, None] + 1 >= k_m0) & (idx + a[:, None] <= k_end[:, None])
        cnt = ok.sum(axis=1)
        ms = np.where(ok, (lat - avg) ** 2, 0.0).sum(axis=1) / np.maximum(cnt, 1)
        return np.where(cnt > 0, np.sqrt(2.0 * ms), np.nan)

    com_amp = sway(com)
    torso_amp = sway(tcom)

    # Strides: whole gait periods from the window start (fixed width so the
    # sums do not depend on the other rows of the batch: a width set by the
    # batch's fastest gait would change the summation order and with it the
    # last bit; enough strides for F_MAX_HZ).
    period_ticks = 1.0 / (f * dtc)
    jmax = int(np.ceil(n_w * dtc * max(F_MAX_HZ, float(np.max(f))))) + 1
    kb = np.round(k_m0 + np.arange(jmax + 1)[None, :] * period_ticks[:, None]).astype(np.int64)
    sv = (kb[:, 1:] <= last[:, None]) & has[:, None]
    kb = np.clip(kb, 0, n_w)
    # Each stride's heading: the circular mean of the torso heading over the
    # stride (docs/DESIGN.md §3, as pengu.analysis does), so the heading's yaw wobble
    # within a stride, which goes with the sideways sway, is not read as
    # forward motion.
    ch = np.concatenate([np.zeros((n, 1, 2)), np.cumsum(h, axis=1)], axis=1)
    hs = (np.take_along_axis(ch, (kb[:, 1:] + 1)[:, :, None].repeat(2, 2), 1)
          - np.take_along_axis(ch, kb[:, :-1, None].repeat(2, 2), 1))
    hm = hs / np.maximum(np.linalg.norm(hs, axis=2, keepdims=True), 1e-9)
    nb = np.stack([-hm[:, :, 1], hm[:, :, 0]], axis=2)

    def stride_disp(p):
        pb = np.take_along_axis(p, kb[:, :, None].repeat(2, 2), 1)
        return pb[:, 1:] - pb[:, :-1]

    # forward speed v = sum_k dx_fwd,k / sum_k dt_k over whole strides; a
    # rollout with no whole stride in its window (an early fall) falls back
    # to the COM steps along the present heading.
    n_str = sv.sum(axis=1)
    d_fwd = np.where(sv, (stride_disp(com) * hm).sum(axis=2), 0.0).sum(axis=1)
    t_str = np.where(sv, (kb[:, 1:] - kb[:, :-1]) * dtc, 0.0).sum(axis=1)
    dp = np.diff(com, axis=1)
    step_valid = valid[:, 1:] & valid[:, :-1]
    along = ((dp * h[:, 1:]).sum(axis=2) * step_valid).sum(axis=1) / dur
    fwd = np.where(n_str > 0, d_fwd / np.maximum(t_str, 1e-12), np.where(has, along, np.nan))

    def side_speed(p):
        d = (stride_disp(p) * nb).sum(axis=2)
        s = np.abs(d) * f[:, None]
        cnt = sv.sum(axis=1)
        return np.where(cnt > 0, np.where(sv, s, 0.0).sum(axis=1) / np.maximum(cnt, 1), np.nan)

    foot = 0.5 * (side_speed(tr.foot_xy("l")) + side_speed(tr.foot_xy("r")))
    comside = side_speed(com)
    roll_hi = np.where(valid, roll_tr, -np.inf).max(axis=1)
    roll_lo = np.where(valid, roll_tr, np.inf).min(axis=1)
    roll_amp = np.where(has, np.degrees(0.5 * (roll_hi - roll_lo)), np.nan)
    return dict(fwd_speed_m_s=fwd, heading_err_max_deg=head, com_lateral_amp_m=com_amp,
                torso_lateral_amp_m=torso_amp, foot_sideways_speed_m_s=foot,
                com_sideways_speed_m_s=comside, net_displacement_m=np.where(has, dist, np.nan),
                torso_roll_amp_deg=roll_amp)


def off_spell_lengths(off: np.ndarray) -> np.ndarray:
    """Per sample of a (n, T) bool array: the length of the off-spell it belongs to (0 where on)."""
    off = np.asarray(off, dtype=bool)
    n, t = off.shape
    edge = np.zeros((n, 1), dtype=np.int8)
    d = np.diff(np.concatenate([edge, off.view(np.int8), edge], axis=1), axis=1).ravel()   # (n, t + 1)
    # the padding ends every row's last spell, so spells never join across rows
    lengths = np.flatnonzero(d == -1) - np.flatnonzero(d == 1)
    out = np.zeros((n, t), dtype=np.int64)
    out[off] = np.repeat(lengths, lengths)      # the True samples in row-major order, spell by spell
    return out


def support_fractions(contact: np.ndarray, s0: int, s_end: np.ndarray, max_gap: int) -> dict:
    """Duty factor and support fractions from (n, T, 2) per-substep foot contacts.

    Samples s0 .. s_end[i] - 1 of row i count; off-spells of at most max_gap
    samples (inside that window) are taken as contact. Returns duty_factor,
    double_support_frac, single_support_frac and max_swing_samples (the
    longest off-spell of either foot, in samples).
    """
    n, t, _ = contact.shape
    idx = np.arange(t)[None, :]
    win = (idx >= s0) & (idx < s_end[:, None])
    cnt = win.sum(axis=1)
    on = []
    longest = np.zeros(n, dtype=np.int64)
    for foot in range(2):
        off = ~np.ascontiguousarray(contact[:, :, foot]) & win
        length = off_spell_lengths(off)
        swing = off & (length > max_gap)
        longest = np.maximum(longest, length.max(axis=1) if t else 0)
        on.append(win & ~swing)
    l, r = on
    tot = np.maximum(cnt, 1)
    has = cnt > 0
    return dict(
        duty_factor=np.where(has, (l.sum(axis=1) + r.sum(axis=1)) / (2 * tot), np.nan),
        double_support_frac=np.where(has, (l & r).sum(axis=1) / tot, np.nan),
        single_support_frac=np.where(has, (l ^ r).sum(axis=1) / tot, np.nan),
        max_swing_samples=longest,
    )
