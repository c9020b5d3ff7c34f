# generated from protocol/robot.toml and protocol/schema.toml — do not edit
"""The robot constants for the host and the simulation (generated; protocol/README.md,
"Robot constants"). The firmware core has the same values in pengu/robot_gen.h.

Regenerate with `pengu protocol gen`; `pengu protocol check` fails when stale.
"""
# fmt: off
from __future__ import annotations

#: Joint names in enum Joint order: the order of every joint array.
JOINTS: tuple[str, ...] = ('torso_roll', 'hip_l', 'hip_r', 'leg_l', 'leg_r')
N_JOINTS = 5
#: Dynamixel id of each joint's servo out of the box (JOINTS order).
DEFAULT_SERVO_IDS: tuple[int, ...] = (1, 2, 3, 4, 5)
#: Range of each joint (rad, JOINTS order).
JOINT_MIN_RAD: tuple[float, ...] = (-0.5, -1.4, -1.4, -2.5, -2.5)
JOINT_MAX_RAD: tuple[float, ...] = (0.5, 1.7, 1.7, 2.5, 2.5)
#: enum Gait: gait letter -> code.
GAIT_CODES: dict[str, int] = {'U': 0, 'R': 1}

CONTROL_RATE_HZ = 100
STAND_UP_S = 1.0

#: The gait the firmware boots with, as declared (CLI units: Hz, deg, s) ...
DEFAULT_GAIT = 'U'
DEFAULT_FREQ_HZ = 1.6
DEFAULT_HIP_PHASE_DEG = 240.0
DEFAULT_LEG_AMP_DEG = 70.0
DEFAULT_HIP_AMP_DEG = 12.0
DEFAULT_HIP_OFFSET_DEG = 30.0
DEFAULT_TORSO_AMP_DEG = 4.0
DEFAULT_TORSO_PHASE_DEG = -50.0
DEFAULT_RAMP_S = 2.0
#: ... and as its set_gait fields (SI) but `gait`.
DEFAULT_GAIT_SI: dict[str, float] = {
    'freq_hz': 1.6,
    'hip_phase_rad': 4.1887902047863905,
    'leg_amp_rad': 1.2217304763960306,
    'hip_amp_rad': 0.20943951023931956,
    'hip_offset_rad': 0.5235987755982988,
    'torso_amp_rad': 0.06981317007977318,
    'torso_phase_rad': -0.8726646259971648,
    'ramp_s': 2.0,
}

#: Default safety limits, as declared (deg, deg/s, s) and as set_limits fields (SI).
DEFAULT_VEL_LIMIT_DEG_S = 354.0
DEFAULT_WATCHDOG_S = 1.0
DEFAULT_FALL_ANGLE_DEG = 45.0
DEFAULT_VEL_LIMIT_RAD_S = 6.178465552059927
DEFAULT_FALL_ANGLE_RAD = 0.7853981633974483

#: Torso-roll loop.
TORSO_KI_PER_S = 0.3
TORSO_INTEGRAL_MAX_RAD = 0.15
TORSO_FILTER_HZ = 0.1

#: The simulated trial's amplitude ramp into the gait (s).
SIM_TRIAL_RAMP_S = 1.0

#: The model's hip zero: the hip angle with the legs vertical under an upright torso.
HIP_VERTICAL_DEG = 30.0
HIP_VERTICAL_RAD = 0.5235987755982988

#: Per-joint excitation: envelope taper (s) and the multisine's largest harmonic.
EXCITE_TAPER_S = 1.0
EXCITE_MULTISINE_MAX_COMPONENTS = 16
