"""When a rollout is successful (docs/DESIGN.md §3.4): the ``Criteria`` and every rule that reads them.

This is the one place a success rule is evaluated. The other stages only measure
(pengu_sim.rollout.measure) and keep the books (pengu_sim.rollout.decide):

- ``fallen_substeps``: tilt and hip height, every 1 ms substep (with a MuJoCo
  warning or the firmware's torque-off, a fall: pengu_sim.rollout.decide);
- ``decided_unsuccessful``: the early stop's rules (a flight longer than any report
  needs, a turn through more than half a circle);
- ``flight``: the no-flight rule;
- ``velocity_ok_frac``: the velocity criterion in the chosen reading;
- ``success``: all of them together.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from pengu import constants
from pengu.errors import InvalidValue
from pengu_sim.configs import ROLLOUT_S
from pengu_sim.metrics import VEL_LIMIT_DEG_S, analytic_vel_ok_frac
from pengu_sim.perturb import PERTURB_MODES

VELOCITY_READINGS = ("peak_to_peak", "literal", "hips_only", "simulated", "firmware")
IMU_MODELS = ("bno055", "ideal")
#: early_stop ends a rollout whose flight is longer than this: the longest
#: flight rule any report needs (pengu_sim.report.analysis.FLIGHT_THRESHOLDS_S)
DECIDED_FLIGHT_S = 0.1
#: early_stop ends a rollout whose heading turned through more than half a circle (+ margin)
#: inside the window: its heading error then reaches 90 deg whatever the direction of travel
TURN_LIMIT_RAD = math.pi + 0.01
#: float slack of the duration comparisons (a flight of exactly min_flight_s is no flight)
_EPS_S = 1e-12


@dataclass(frozen=True)
class Criteria:
    """When a rollout counts as successful (docs/DESIGN.md §3), every reading named.

    velocity_reading — how "commanded servo velocities stay below 354 deg/s for
      at least three quarters of the gait cycle" is read:
        "peak_to_peak" (default): A_leg and A_hip are peak-to-peak amplitudes —
          the firmware's gait generator executes +-A/2 — so the commanded
          sinusoid's peak speed is (A/2)·ω. Over the grid this passes 39 of the
          221 (f, A_leg) cells on its own (A_leg·f <= ~122 deg·Hz);
        "literal": A read as the half-amplitude: A·ω, 528..1634 deg/s on the
          legs — no grid point passes (kept to show why it is not the reading);
        "hips_only": literal, hips only (legs exempt);
        "simulated": the servo velocities the simulation actually reached;
        "firmware": 1 − fraction of ticks the firmware clipped a goal's rate.
    min_flight_s — flight = both feet off the ground for longer than this (30 ms
      = 3 control ticks; contact chatter of a few ms is not flight).
    min_swing_s — for duty factor and support fractions a foot is off the
      ground only in off-spells longer than this (10 ms); shorter ones are
      contact chatter and count as contact (at mu = 0.1 the walkers' feet
      slide and chatter in 1-3 ms spells without ever lifting; their raw
      fractions are in duty_factor_raw / single_support_frac_raw).
    warmup_s — metrics skip this long after the gait starts (the amplitude ramp).

    Trial conditions (the study's success is evaluated "with friction and
    initial-pose perturbations"; the parameters are ``rollout_conditions()``):
    imu — "bno055" (default): the firmware reads the IMU as the BNO055
      delivers it (pengu_sim.bno055: 100 Hz, latency, quantisation, noise);
      "ideal": the exact state of the last 1 ms physics step.
    perturb — the seeded initial-pose perturbation (pengu_sim.perturb):
      "gait_start" (default), "reset" (before the settle) or "off".
    """

    velocity_reading: str = "peak_to_peak"
    min_vel_ok_frac: float = 0.75
    min_fwd_speed_m_s: float = 0.05
    max_heading_err_deg: float = 90.0
    min_flight_s: float = 0.03
    min_swing_s: float = 0.01
    fall_tilt_deg: float = constants.DEFAULT_FALL_ANGLE_DEG
    fall_height_m: float = 0.09
    warmup_s: float = 1.0
    vel_limit_deg_s: float = VEL_LIMIT_DEG_S
    imu: str = "bno055"
    perturb: str = "gait_start"

    def __post_init__(self) -> None:
        if self.velocity_reading not in VELOCITY_READINGS:
            raise InvalidValue(f"velocity_reading {self.velocity_reading!r}: one of {', '.join(VELOCITY_READINGS)}")
        if self.imu not in IMU_MODELS:
            raise InvalidValue(f"imu {self.imu!r}: one of {', '.join(IMU_MODELS)}")
        if self.perturb not in PERTURB_MODES:
            raise InvalidValue(f"perturb {self.perturb!r}: one of {', '.join(PERTURB_MODES)}")
        if not 0.0 <= self.warmup_s < ROLLOUT_S:
            raise InvalidValue(f"warmup_s {self.warmup_s} outside 0..{ROLLOUT_S}")

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def fallen_substeps(cr: Criteria, torso_z_up: np.ndarray, hip_height_m: np.ndarray) -> np.ndarray:
    """True at the substeps where the torso tilts past fall_tilt_deg or the hip axis is below fall_height_m.

    torso_z_up: the z component of the torso's z axis (cos of the tilt); hip_height_m: the hip axis' z."""
    return (torso_z_up < math.cos(math.radians(cr.fall_tilt_deg))) | (hip_height_m < cr.fall_height_m)


def decided_unsuccessful(cr: Criteria, turn_rad: np.ndarray, max_flight_s: np.ndarray) -> np.ndarray:
    """True where success is already decided false before the end (the early stop): a heading that
    turned through more than TURN_LIMIT_RAD, or a flight longer than every flight rule a report uses."""
    flight_limit_s = max(cr.min_flight_s, DECIDED_FLIGHT_S)
    return (turn_rad > TURN_LIMIT_RAD) | (max_flight_s > flight_limit_s + _EPS_S)


def flight(cr: Criteria, max_flight_s: np.ndarray) -> np.ndarray:
    """The no-flight rule: both feet off the ground for longer than min_flight_s."""
    return max_flight_s > cr.min_flight_s + _EPS_S


def velocity_ok_frac(cr: Criteria, readings: dict[str, np.ndarray], f_hz, leg_amp_deg, hip_amp_deg,
                     hip_phase_deg) -> np.ndarray:
    """The velocity criterion's fraction of the cycle in cr.velocity_reading.

    readings: the measured ones, {"peak_to_peak", "literal", "simulated", "firmware"}; "hips_only"
    (no column of its own) is computed here when chosen."""
    if cr.velocity_reading == "hips_only":
        return analytic_vel_ok_frac(f_hz, leg_amp_deg, hip_amp_deg, hip_phase_deg, scale=1.0, legs=False,
                                    limit_deg_s=cr.vel_limit_deg_s)
    return readings[cr.velocity_reading]


def success(cr: Criteria, *, fell, nack, fwd_speed_m_s, heading_err_max_deg, vel_ok_frac, flight,
            measured) -> np.ndarray:
    """docs/DESIGN.md §3.4: no fall, an accepted gait, forward speed, heading, velocity, no flight;
    measured: the rollout has samples in the metric window (one that fell in the warm-up has none)."""
    return (~fell & (nack == 0) & (fwd_speed_m_s > cr.min_fwd_speed_m_s)
            & (heading_err_max_deg < cr.max_heading_err_deg) & (vel_ok_frac >= cr.min_vel_ok_frac)
            & ~flight & measured)
