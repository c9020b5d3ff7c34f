"""The sweep's result columns (docs/DESIGN.md §4) and their Parquet types.

Names and units are fixed by docs/DESIGN.md §4; the runner may return more columns,
which are kept (after the fixed ones, in name order). The registered extra
columns (``EXTRA_COLUMNS``: the runner's extras, the gait check and the pose
perturbation) get their types fixed too. This is the only list of column names:
the runner, pengu_sim.gait_check and pengu_sim.perturb take theirs from here.
It sits beside the runner, below the sweep, so that the runner's parts never
import the sweep (tests/test_layers.py).
"""
from __future__ import annotations

import numpy as np

#: docs/DESIGN.md §4, in order: name -> numpy dtype of the column
COLUMNS: dict[str, str] = {
    "config": "str",
    "gait": "str",
    "com_ratio": "float64",
    "mu": "float64",
    "f_hz": "float64",
    "hip_phase_deg": "float64",
    "leg_amp_deg": "float64",
    "hip_amp_deg": "float64",
    "hip_offset_deg": "float64",
    "fell": "bool",
    "fall_time_s": "float64",
    "fwd_speed_m_s": "float64",
    "heading_err_max_deg": "float64",
    "vel_ok_frac": "float64",
    "flight": "bool",
    "success": "bool",
    "robust": "bool",
    "duty_factor": "float64",
    "double_support_frac": "float64",
    "single_support_frac": "float64",
    "com_lateral_amp_m": "float64",
    "torso_lateral_amp_m": "float64",
    "foot_sideways_speed_m_s": "float64",
    "sim_steps": "int64",
}

#: the gait check, every rollout (computed by pengu_sim.gait_check)
GAIT_CHECK_COLUMNS: dict[str, str] = {
    "clear_l_max_m": "float64",             # highest lowest-point of the left foot above the floor
    "clear_r_max_m": "float64",
    "clear_med_m": "float64",               # per-stride median of the stride's max clearance, smaller foot
    "contact_changes_per_stride": "float64",  # touchdowns + toe-offs per gait period, larger foot
    "torso_roll_rms_deg": "float64",        # world roll RMS (Gait U: upright)
    "single_load_frac": "float64",          # window fraction with one foot carrying most of the load
    "lean_loaded_frac": "float64",          # of that time: torso leaning toward the loaded foot (Gait R)
    "torso_pitch_range_deg": "float64",
    "loop_violation_max_m": "float64",      # crank-slider connect anchors apart
    "penetration_max_m": "float64",         # foot below the floor
    "vel_clip_frac": "float64",             # ticks the firmware's 354 deg/s goal limiter acted
    "torso_clamp_frac": "float64",          # ticks the torso servo goal sat at its joint range clamp
}

#: the seeded initial-pose perturbation drawn for the row (pengu_sim.perturb)
PERTURB_COLUMNS: dict[str, str] = {
    "perturb_roll_deg": "float64",
    "perturb_pitch_deg": "float64",
    "perturb_yaw_deg": "float64",
    "perturb_com_lateral_m": "float64",
}

#: the runner's other extras (pengu_sim.runner's module doc), typed as it returns them
RUNNER_EXTRA_COLUMNS: dict[str, str] = {
    "max_flight_s": "float64",
    "flight_frac": "float64",
    "duty_factor_raw": "float64",
    "single_support_frac_raw": "float64",
    "max_swing_s": "float64",
    "com_sideways_speed_m_s": "float64",
    "vel_ok_frac_peak_to_peak": "float64",
    "vel_ok_frac_literal": "float64",
    "vel_ok_frac_simulated": "float64",
    "vel_ok_frac_firmware": "float64",
    "net_displacement_m": "float64",
    "torso_roll_amp_deg": "float32",
    "nack": "uint8",
    "sim_warning": "bool",
    "fault_flags": "uint16",
    "decided_at_s": "float64",              # when success was decided false (fall, flight, turn); NaN if not
    # the stance foot's travel per foot per stride, at / inside the friction limit (pengu_sim.slip)
    "stance_slide_m_per_stride": "float64",
    "stance_creep_m_per_stride": "float64",
    "stance_creep_frac": "float64",         # creep / (creep + slide)
    # electrical model of the five XM430-W350 + board + IMU at the variant's supply (pengu_sim.electrical)
    "power_w": "float64",                   # mean supply power over the metric window
    "cot": "float64",                       # cost of transport P / (m g v); NaN unless v > 0
}

#: every extra column of the real runner with its type, in the order it returns
#: them (absent from other evaluators' rows)
EXTRA_COLUMNS: dict[str, str] = {**RUNNER_EXTRA_COLUMNS, **GAIT_CHECK_COLUMNS, **PERTURB_COLUMNS}

#: columns the sweep adds to every row (pengu_sim.sweep.shortcuts): was the row
#: simulated, and if not, why its failure was decided without simulating it;
#: the model variant the row was computed with (pengu_sim.model.variants) and its
#: seed replica (the IMU-noise and pose-perturbation seed; `pengu sim sweep --replicas`)
SWEEP_COLUMNS: dict[str, str] = {
    "simulated": "bool",
    "skip_reason": "str",
    "variant": "str",
    "replica": "int64",                     # the seed replica (grid replicas; 0 for a single run)
}

#: the columns the runner must return (all but `robust`, which the sweep adds)
RUNNER_COLUMNS = [c for c in COLUMNS if c != "robust"]

#: the columns that name a rollout (its grid point); a chunk is sorted by these
KEY_COLUMNS = ["config", "mu", "leg_amp_deg", "hip_amp_deg", "hip_offset_deg", "f_hz", "hip_phase_deg"]


def coerce(rows: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """Check the runner's output has every column with n rows; fix the dtypes."""
    from pengu.errors import SimError

    missing = [c for c in RUNNER_COLUMNS if c not in rows]
    if missing:
        raise SimError(f"the runner returned no column(s) {missing} (docs/DESIGN.md §4)")
    out: dict[str, np.ndarray] = {}
    for name in RUNNER_COLUMNS + sorted(set(rows) - set(COLUMNS)):
        a = np.asarray(rows[name])
        if a.ndim == 0:
            a = np.full(n, a.item())
        if a.shape != (n,):
            raise SimError(f"runner column {name!r} has shape {a.shape}, expected ({n},)")
        kind = COLUMNS.get(name) or EXTRA_COLUMNS.get(name) or SWEEP_COLUMNS.get(name)
        if kind == "str":
            a = a.astype(str).astype(object)
        elif kind is not None:
            a = a.astype(kind)
        out[name] = a
    return out
