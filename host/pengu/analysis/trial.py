"""One trial: markers (+ power) → COM, heading, strides, speeds, power, COT.

Definitions (docs/DESIGN.md §3), for accepted strides k = 1…N (see `strides`):

- h_k: stride heading — the circular mean of the torso heading over the
  stride's frames; n_k ⟂ h_k on the floor (sideways, +left);
- Δx_fwd,k = (x_COM(t_end) − x_COM(t_start)) · h_k, Δt_k = t_end − t_start;
- ``fwd_speed_m_s`` v = Σ Δx_fwd,k / Σ Δt_k;
- sideways speeds per stride (docs/DESIGN.md §3, the same reading as the simulation's
  runner): |net displacement along n_k over the stride| / Δt_k, averaged over
  strides — ``com_sideways_speed_m_s`` for the COM, ``foot_sideways_speed_m_s``
  for the feet (mean of left and right; per foot in ``…_l_…``/``…_r_…``);
  ``com_sideways_drift_m_s`` is the signed mean for the COM (+ left);
- sideways path speeds per stride: the path length of the sideways coordinate
  (position · n_k, after a zero-phase low-pass at `lowpass_hz`, default 6 Hz,
  so that marker noise adds no path) / Δt_k, i.e. the mean |sideways velocity|
  within the stride, averaged: ``com_sideways_path_speed_m_s`` and
  ``foot_sideways_path_speed_m_s`` — how much the body and feet move sideways
  back and forth, which the net measure (≈ the drift for a periodic gait) does
  not see;
- ``com_lateral_amp_m`` / ``torso_lateral_amp_m``: half the peak-to-peak
  sideways excursion within a stride (the line through its end points
  removed), averaged;
- ``heading_err_max_deg``: the largest angle between h_k and the stride's COM
  displacement;
- ``mean_power_w``: time-weighted mean electrical power over the span of the
  accepted strides (the whole record if it does not cover that span);
- ``cot`` = P / (m g v), m = 2.29 kg, g = 9.81 m/s².
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pengu.analysis.io import MocapTrial, PowerTrace, read_mocap, read_power
from pengu.analysis.kinematics import BodyKinematics, body_kinematics
from pengu.analysis.massmodel import G_M_S2, MassModel, load_mass_model
from pengu.study import TOTAL_MASS_KG
from pengu.analysis.signal import DEFAULT_MAX_GAP_S, Gap, filtfilt, fill_gaps, fill_nan_linear
from pengu.analysis.strides import Strides, detect_strides
from pengu.errors import AnalysisError, InvalidValue

DEFAULT_LOWPASS_HZ = 6.0


@dataclass
class TrialResult:
    source: str
    mass_model: str
    stride_method: str
    rate_hz: float
    duration_s: float
    n_strides: int
    stride_time_s: float
    stride_freq_hz: float
    fwd_speed_m_s: float
    com_sideways_speed_m_s: float
    com_sideways_drift_m_s: float
    foot_sideways_speed_m_s: float
    foot_sideways_speed_l_m_s: float
    foot_sideways_speed_r_m_s: float
    com_sideways_path_speed_m_s: float
    foot_sideways_path_speed_m_s: float
    com_lateral_amp_m: float
    torso_lateral_amp_m: float
    heading_err_max_deg: float
    mean_com_height_m: float
    mean_power_w: float | None
    cot: float | None
    gaps: list[Gap]
    warnings: list[str]
    per_stride: dict[str, np.ndarray]
    # full-rate series for plots and checks (not in the JSON)
    t_s: np.ndarray = field(repr=False, default=None)
    com: np.ndarray = field(repr=False, default=None)
    heading_xy: np.ndarray = field(repr=False, default=None)
    feet: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    kin: BodyKinematics | None = field(repr=False, default=None)
    strides: Strides | None = field(repr=False, default=None)

    def to_dict(self, per_stride: bool = True) -> dict:
        def num(x):
            if x is None:
                return None
            x = float(x)
            return x if math.isfinite(x) else None

        out = {
            "source": self.source, "mass_model": self.mass_model, "stride_method": self.stride_method,
            "rate_hz": num(self.rate_hz), "duration_s": num(self.duration_s),
            "n_strides": self.n_strides, "stride_time_s": num(self.stride_time_s),
            "stride_freq_hz": num(self.stride_freq_hz),
            "fwd_speed_m_s": num(self.fwd_speed_m_s),
            "com_sideways_speed_m_s": num(self.com_sideways_speed_m_s),
            "com_sideways_drift_m_s": num(self.com_sideways_drift_m_s),
            "foot_sideways_speed_m_s": num(self.foot_sideways_speed_m_s),
            "foot_sideways_speed_l_m_s": num(self.foot_sideways_speed_l_m_s),
            "foot_sideways_speed_r_m_s": num(self.foot_sideways_speed_r_m_s),
            "com_sideways_path_speed_m_s": num(self.com_sideways_path_speed_m_s),
            "foot_sideways_path_speed_m_s": num(self.foot_sideways_path_speed_m_s),
            "com_lateral_amp_m": num(self.com_lateral_amp_m),
            "torso_lateral_amp_m": num(self.torso_lateral_amp_m),
            "heading_err_max_deg": num(self.heading_err_max_deg),
            "mean_com_height_m": num(self.mean_com_height_m),
            "mean_power_w": num(self.mean_power_w), "cot": num(self.cot),
            "mass_kg": TOTAL_MASS_KG,
            "gaps_filled": sum(g.filled for g in self.gaps),
            "gaps_flagged": [g.to_dict() for g in self.gaps if not g.filled],
            "warnings": list(self.warnings),
        }
        if per_stride:
            out["strides"] = {k: [num(v) for v in vals] for k, vals in self.per_stride.items()}
        return out


def _circular_mean(h: np.ndarray) -> np.ndarray:
    m = np.nanmean(h, axis=0)
    return m / np.linalg.norm(m)


def _path_speed(y: np.ndarray, dt: float) -> float:
    return float(np.sum(np.abs(np.diff(y))) / dt)


def _half_ptp_detrended(t: np.ndarray, y: np.ndarray) -> float:
    if len(y) < 3:
        return float("nan")
    # remove the line through the stride's end points (the sideways drift), not a fit:
    # a least-squares line would take part of the sway itself
    r = y - (y[0] + (y[-1] - y[0]) * (t - t[0]) / (t[-1] - t[0]))
    return float(0.5 * (r.max() - r.min()))


def analyze_trial(mocap: MocapTrial | str | Path, mass_model: MassModel | str | Path | None = None,
                  power: PowerTrace | str | Path | None = None, *, stride_method: str = "com",
                  max_gap_s: float = DEFAULT_MAX_GAP_S, lowpass_hz: float = DEFAULT_LOWPASS_HZ,
                  config: str | None = None, allow_partial: bool = False) -> TrialResult:
    """Analyse one trial (see the module doc for every definition).

    A cut-off mocap or power file is refused (TrialFileError) unless
    ``allow_partial``; then what is there is analysed, with a warning that
    says how much is missing."""
    if not isinstance(mocap, MocapTrial):
        mocap = read_mocap(mocap, allow_partial=allow_partial)
    if config is None:
        config = mocap.meta.get("config")
    defaulted = False
    if not isinstance(mass_model, MassModel):
        defaulted = mass_model in (None, "", "default") and not config
        mass_model = load_mass_model(mass_model, config)
    if power is not None and not isinstance(power, PowerTrace):
        power = read_power(power, allow_partial=allow_partial)
    if max_gap_s < 0:
        raise InvalidValue(f"max_gap_s={max_gap_s} must be ≥ 0")
    name = Path(mocap.source).name if mocap.source else "trial"
    mass_model.check_markers(mocap.labels, name)
    warnings: list[str] = []
    if mocap.partial:
        warnings.append(f"{name}: {mocap.partial}")
    if power is not None and power.partial:
        warnings.append(f"{Path(power.source).name}: {power.partial}")
    if defaulted:
        warnings.append(f"no configuration given or in the file: using the default mass model {mass_model.name!r}")
    if abs(mass_model.mass_kg - TOTAL_MASS_KG) > 0.01 * TOTAL_MASS_KG:
        warnings.append(f"mass model totals {mass_model.mass_kg:.3f} kg; COT uses m = {TOTAL_MASS_KG} kg")

    t = np.asarray(mocap.t_s, dtype=float)
    rate = mocap.rate_hz
    if not 0 < lowpass_hz < 0.45 * rate:
        raise InvalidValue(f"lowpass_hz={lowpass_hz} must lie in (0, {0.45 * rate:.1f}) Hz at {rate:.0f} Hz")
    used = mass_model.marker_names
    idx = [mocap.labels.index(m) for m in used]
    xyz, gaps = fill_gaps(t, mocap.xyz[:, idx, :], used, max_gap_s)
    for g in gaps:
        if not g.filled:
            warnings.append(f"marker {g.marker}: {g.duration_s:.3f} s gap at {g.start_s:.3f} s left unfilled "
                            f"(longer than {max_gap_s:.3f} s or at an end)")
    kin = body_kinematics(mass_model, used, xyz)
    for seg_name, fit in kin.fits.items():
        rms = float(np.nanmedian(fit.rms_m)) if np.isfinite(fit.rms_m).any() else float("nan")
        if rms > 0.005:
            warnings.append(f"segment {seg_name}: the cluster fits the mass model's markers only to "
                            f"{1e3 * rms:.1f} mm RMS (median); a swapped or misplaced marker, or wrong units?")
    com_ok = np.all(np.isfinite(kin.com), axis=1)
    if com_ok.sum() < 0.5 * len(t):
        raise AnalysisError(f"{name}: the whole-body COM is defined on only {com_ok.sum()} of {len(t)} frames "
                            f"(clusters with fewer than 3 markers); check the marker gaps")
    foot_l = kin.feet.get("left")
    st = detect_strides(t, kin.com, kin.heading_xy, foot_l, stride_method)

    # Smoothed series for the sideways path measures.
    com_f = filtfilt(fill_nan_linear(kin.com), rate, lowpass_hz, "low")
    torso_f = filtfilt(fill_nan_linear(kin.segment_com[mass_model.heading_segment]), rate, lowpass_hz, "low")
    feet_f = {s: filtfilt(fill_nan_linear(p), rate, lowpass_hz, "low") for s, p in kin.feet.items()}
    com_interp = fill_nan_linear(kin.com)

    def at(series: np.ndarray, ts: float) -> np.ndarray:
        return np.array([np.interp(ts, t, series[:, j]) for j in range(series.shape[1])])

    keys = ("start_s", "end_s", "dt_s", "dx_fwd_m", "speed_m_s", "heading_deg", "com_sideways_speed_m_s",
            "com_sideways_drift_m_s", "foot_sideways_speed_l_m_s", "foot_sideways_speed_r_m_s",
            "com_sideways_path_speed_m_s", "foot_sideways_path_speed_l_m_s", "foot_sideways_path_speed_r_m_s",
            "com_lateral_amp_m", "torso_lateral_amp_m", "heading_err_deg")
    rows = {k: [] for k in keys}
    for a, b in zip(st.start_s, st.end_s):
        ia, ib = np.searchsorted(t, a), np.searchsorted(t, b, side="right")
        frames = slice(max(ia - 1, 0), min(ib + 1, len(t)))
        if not com_ok[frames].all():
            st.rejected.append((float(a), float(b), "whole-body COM missing on some frames"))
            continue
        inner = slice(ia, ib)
        h = _circular_mean(kin.heading_xy[inner])
        n = np.array([-h[1], h[0]])
        d = (at(com_interp, b) - at(com_interp, a))[:2]
        dt = b - a
        ti = np.concatenate([[a], t[inner], [b]])

        def side(series: np.ndarray) -> np.ndarray:
            pts = np.vstack([at(series, a)[None, :2], series[inner, :2], at(series, b)[None, :2]])
            return pts @ n

        y_com, y_torso = side(com_f), side(torso_f)
        rows["start_s"].append(a)
        rows["end_s"].append(b)
        rows["dt_s"].append(dt)
        rows["dx_fwd_m"].append(float(d @ h))
        rows["speed_m_s"].append(float(d @ h) / dt)
        rows["heading_deg"].append(math.degrees(math.atan2(h[1], h[0])))
        rows["com_sideways_speed_m_s"].append(abs(float(d @ n)) / dt)
        rows["com_sideways_drift_m_s"].append(float(d @ n) / dt)
        rows["com_sideways_path_speed_m_s"].append(_path_speed(y_com, dt))
        for side_name, sfx in (("left", "l"), ("right", "r")):
            if side_name in kin.feet:
                foot = fill_nan_linear(kin.feet[side_name])
                df = (at(foot, b) - at(foot, a))[:2]
                rows[f"foot_sideways_speed_{sfx}_m_s"].append(abs(float(df @ n)) / dt)
                rows[f"foot_sideways_path_speed_{sfx}_m_s"].append(_path_speed(side(feet_f[side_name]), dt))
            else:
                rows[f"foot_sideways_speed_{sfx}_m_s"].append(float("nan"))
                rows[f"foot_sideways_path_speed_{sfx}_m_s"].append(float("nan"))
        rows["com_lateral_amp_m"].append(_half_ptp_detrended(ti, y_com))
        rows["torso_lateral_amp_m"].append(_half_ptp_detrended(ti, y_torso))
        travel = math.atan2(d[1], d[0]) - math.atan2(h[1], h[0])
        rows["heading_err_deg"].append(abs(math.degrees(math.atan2(math.sin(travel), math.cos(travel)))))
    per = {k: np.asarray(v, dtype=float) for k, v in rows.items()}
    for a, b, why in st.rejected:
        warnings.append(f"stride {a:.3f}–{b:.3f} s not used: {why}")
    nstr = len(per["dt_s"])
    if nstr == 0:
        raise AnalysisError(f"{name}: no usable stride among {len(st.events_s)} stride events "
                            f"({len(st.rejected)} rejected); see the warnings")
    total_dt = float(per["dt_s"].sum())
    v = float(per["dx_fwd_m"].sum() / total_dt)

    def mean(k: str) -> float:
        vals = per[k][np.isfinite(per[k])]
        return float(vals.mean()) if len(vals) else float("nan")

    def both(kl: str, kr: str) -> tuple[float, float, float]:
        left, right = mean(kl), mean(kr)
        fin = [x for x in (left, right) if np.isfinite(x)]
        return (float(np.mean(fin)) if fin else float("nan")), left, right

    foot_v, foot_l_v, foot_r_v = both("foot_sideways_speed_l_m_s", "foot_sideways_speed_r_m_s")
    foot_path_v = both("foot_sideways_path_speed_l_m_s", "foot_sideways_path_speed_r_m_s")[0]

    p_mean = cot = None
    if power is not None:
        t0, t1 = float(per["start_s"][0]), float(per["end_s"][-1])
        if power.t_s[0] <= t0 + 1e-6 and power.t_s[-1] >= t1 - 1e-6:
            p_mean = power.mean_power_w(t0, t1)
        else:
            p_mean = power.mean_power_w()
            warnings.append(f"power record {power.t_s[0]:.2f}–{power.t_s[-1]:.2f} s does not cover the strides "
                            f"{t0:.2f}–{t1:.2f} s; mean power taken over the whole record")
        if v > 0:
            cot = p_mean / (TOTAL_MASS_KG * G_M_S2 * v)
        else:
            warnings.append(f"forward speed {v:.4f} m/s ≤ 0: no cost of transport")

    return TrialResult(
        source=mocap.source, mass_model=mass_model.name, stride_method=st.method, rate_hz=rate,
        duration_s=mocap.duration_s, n_strides=nstr, stride_time_s=total_dt / nstr,
        stride_freq_hz=nstr / total_dt, fwd_speed_m_s=v,
        com_sideways_speed_m_s=mean("com_sideways_speed_m_s"),
        com_sideways_drift_m_s=mean("com_sideways_drift_m_s"),
        foot_sideways_speed_m_s=foot_v, foot_sideways_speed_l_m_s=foot_l_v, foot_sideways_speed_r_m_s=foot_r_v,
        com_sideways_path_speed_m_s=mean("com_sideways_path_speed_m_s"), foot_sideways_path_speed_m_s=foot_path_v,
        com_lateral_amp_m=mean("com_lateral_amp_m"), torso_lateral_amp_m=mean("torso_lateral_amp_m"),
        heading_err_max_deg=float(np.max(per["heading_err_deg"])),
        mean_com_height_m=float(np.nanmean(kin.com[:, 2])),
        mean_power_w=p_mean, cot=cot, gaps=gaps, warnings=warnings, per_stride=per,
        t_s=t, com=kin.com, heading_xy=kin.heading_xy, feet=kin.feet, kin=kin, strides=st)
