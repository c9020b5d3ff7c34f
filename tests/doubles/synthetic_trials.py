"""TEST DOUBLE — synthetic walking trials with known answers, for the analysis tests.

A base frame moves along a floor path (straight, at any direction, or a
circular arc) at a constant speed `speed_m_s`; every segment is a rigid body
placed in that frame.  The upper body sways sideways with amplitude
`sway_m` at the stride frequency, the lower legs (feet) slide sideways with
amplitude `foot_sway_m` and lift `lift_m` in alternation, and every segment
can yaw-oscillate (`yaw_amp_deg`) about the path tangent, as a waddle does.

A straight path may also drift sideways at `side_drift_m_s` (crab walk:
heading unchanged, every segment drifts).

Known answers (for `yaw_amp_deg = 0` and a straight path): forward speed =
`speed_m_s`; net sideways speed of the COM and of each foot per stride =
|`side_drift_m_s`|; the COM's sideways offset is a_com·sin(2πft) with a_com
the mass-weighted sway amplitude, so its sideways *path* speed is 4·f·a_com,
and each foot's is 4·f·foot_sway_m (no drift).  The generator also returns
the exact whole-body COM per frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pengu.analysis.io import MocapTrial
from pengu.analysis.massmodel import FootPoint, MassModel, Segment
from pengu.study import TOTAL_MASS_KG


def example_mass_model() -> MassModel:
    """A Pengu-like mass model (2.29 kg, 75 % in the torso) for synthetic tests."""
    v = np.array
    segs = {
        "torso": Segment("torso", 1.72, v([0.0, 0.0, 0.12]), {
            "TRS_FL": v([0.05, 0.06, 0.25]), "TRS_FR": v([0.05, -0.06, 0.25]),
            "TRS_BL": v([-0.05, 0.06, 0.20]), "TRS_BR": v([-0.05, -0.06, 0.20]),
            "TRS_TOP": v([0.0, 0.0, 0.37])}),
        "hip_axis": Segment("hip_axis", 0.17, v([0.0, 0.0, 0.0]), {
            "HIP_L": v([0.0, 0.075, 0.0]), "HIP_R": v([0.0, -0.075, 0.0]), "HIP_F": v([0.03, 0.0, 0.01])}),
        "thigh_l": Segment("thigh_l", 0.06, v([0.0, 0.0, -0.03]), {
            "THL_F": v([0.02, 0.01, -0.02]), "THL_B": v([-0.02, 0.01, -0.02]), "THL_O": v([0.0, 0.02, -0.05])}),
        "thigh_r": Segment("thigh_r", 0.06, v([0.0, 0.0, -0.03]), {
            "THR_F": v([0.02, -0.01, -0.02]), "THR_B": v([-0.02, -0.01, -0.02]), "THR_O": v([0.0, -0.02, -0.05])}),
        "lower_leg_l": Segment("lower_leg_l", 0.14, v([0.0, 0.0, -0.05]), {
            "SHL_OUT": v([0.0, 0.015, -0.02]), "SHL_FRT": v([0.015, 0.0, -0.04]),
            "TOE_L": v([0.09, 0.0, -0.085]), "HEEL_L": v([-0.09, 0.0, -0.085])}),
        "lower_leg_r": Segment("lower_leg_r", 0.14, v([0.0, 0.0, -0.05]), {
            "SHR_OUT": v([0.0, -0.015, -0.02]), "SHR_FRT": v([0.015, 0.0, -0.04]),
            "TOE_R": v([0.09, 0.0, -0.085]), "HEEL_R": v([-0.09, 0.0, -0.085])}),
    }
    feet = {"left": FootPoint("lower_leg_l", v([0.0, 0.0, -0.09])),
            "right": FootPoint("lower_leg_r", v([0.0, 0.0, -0.09]))}
    model = MassModel("synthetic-pengu", segs, "torso", feet, TOTAL_MASS_KG, "synthetic")
    model.validate()
    return model


# segment origins in the base frame (x forward, y left, z up), neutral pose
_ORIGINS = {"torso": (0.0, 0.0, 0.17), "hip_axis": (0.0, 0.0, 0.15), "thigh_l": (0.0, 0.055, 0.14),
            "thigh_r": (0.0, -0.055, 0.14), "lower_leg_l": (0.0, 0.07, 0.09), "lower_leg_r": (0.0, -0.07, 0.09)}
_LOWER = {"lower_leg_l": 0.0, "lower_leg_r": math.pi}  # stepping phase of each lower leg


@dataclass
class SyntheticTrial:
    trial: MocapTrial
    com: np.ndarray           # (n, 3) exact whole-body COM
    heading_deg: np.ndarray   # (n,) exact torso heading
    truth: dict[str, float]


def _rz(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    r = np.zeros(a.shape + (3, 3))
    r[..., 0, 0], r[..., 0, 1], r[..., 1, 0], r[..., 1, 1], r[..., 2, 2] = c, -s, s, c, 1.0
    return r


def synthetic_trial(model: MassModel | None = None, *, duration_s: float = 8.0, rate_hz: float = 100.0,
                    speed_m_s: float = 0.12, stride_hz: float = 1.6, direction_deg: float = 0.0,
                    turn_radius_m: float | None = None, sway_m: float = 0.012, foot_sway_m: float = 0.004,
                    step_m: float = 0.03, lift_m: float = 0.02, yaw_amp_deg: float = 0.0,
                    noise_m: float = 0.0, seed: int = 0, start_xy: tuple[float, float] = (0.3, -0.2),
                    side_drift_m_s: float = 0.0,
                    drop: dict[str, tuple[float, float]] | None = None) -> SyntheticTrial:
    """Generate one trial (see the module doc). `drop`: marker → (start_s, duration_s) to blank."""
    model = model or example_mass_model()
    t = np.arange(int(round(duration_s * rate_hz)) + 1) / rate_hz
    w = 2 * math.pi * stride_hz
    s = speed_m_s * t
    a0 = math.radians(direction_deg)
    if turn_radius_m is None:
        theta = np.full_like(t, a0)
        bx = start_xy[0] + s * math.cos(a0) - side_drift_m_s * t * math.sin(a0)
        by = start_xy[1] + s * math.sin(a0) + side_drift_m_s * t * math.cos(a0)
    else:
        rho = turn_radius_m
        theta = a0 + s / rho
        bx = start_xy[0] + rho * (np.sin(theta) - math.sin(a0))
        by = start_xy[1] - rho * (np.cos(theta) - math.cos(a0))
    base = np.stack([bx, by, np.zeros_like(t)], axis=1)
    rb = _rz(theta)
    yaw = np.radians(yaw_amp_deg) * np.sin(w * t + math.pi / 2)
    rseg = _rz(theta + yaw)
    labels, cols = [], []
    com = np.zeros((len(t), 3))
    for seg in model.segments.values():
        off = np.tile(np.asarray(_ORIGINS.get(seg.name, (0.0, 0.0, 0.1)), dtype=float), (len(t), 1))
        if seg.name in _LOWER:
            ph = _LOWER[seg.name]
            off[:, 0] += step_m * np.sin(w * t + ph)
            off[:, 1] += foot_sway_m * np.sin(w * t)
            off[:, 2] += lift_m * np.clip(np.sin(w * t + ph), 0, None)
        else:
            off[:, 1] += sway_m * np.sin(w * t)
            off[:, 2] += 0.003 * np.cos(2 * w * t)
        origin = base + np.einsum("nij,nj->ni", rb, off)
        com += seg.mass_kg * (np.einsum("nij,j->ni", rseg, seg.com_m) + origin)
        for m, p in seg.markers.items():
            labels.append(m)
            cols.append(np.einsum("nij,j->ni", rseg, p) + origin)
    com /= model.mass_kg
    xyz = np.stack(cols, axis=1)
    rng = np.random.default_rng(seed)
    if noise_m:
        xyz = xyz + rng.normal(0.0, noise_m, xyz.shape)
    for m, (t0, dur) in (drop or {}).items():
        k = labels.index(m)
        xyz[(t >= t0 - 1e-9) & (t < t0 + dur - 1e-9), k, :] = np.nan
    m_up = sum(sg.mass_kg for sg in model.segments.values() if sg.name not in _LOWER)
    m_lo = model.mass_kg - m_up
    a_com = (m_up * sway_m + m_lo * foot_sway_m) / model.mass_kg
    truth = {"fwd_speed_m_s": speed_m_s, "stride_freq_hz": stride_hz,
             "com_sideways_speed_m_s": abs(side_drift_m_s), "foot_sideways_speed_m_s": abs(side_drift_m_s),
             "com_sideways_path_speed_m_s": 4 * stride_hz * a_com,
             "foot_sideways_path_speed_m_s": 4 * stride_hz * foot_sway_m,
             "com_lateral_amp_m": a_com, "heading_deg": direction_deg}
    trial = MocapTrial(t_s=t, labels=labels, xyz=xyz, source="synthetic")
    return SyntheticTrial(trial, com, np.degrees(theta + yaw), truth)
