"""What the servo fit takes from a log recorded with the SYSID telemetry profile
(`pengu telemetry log --profile sysid`: a ``telemetry_sysid`` frame after every
telemetry frame, same tick).

- **The command input**: the goals as written to the servos (``servo_goal_rad``:
  after the joint clamps, the velocity limit and the calibration, servo side),
  brought back to the joint side the model works in. The calibration comes from
  the log itself: on every frame the firmware writes servo = zero + direction ×
  goal (the telemetry frame's goal of the same tick), so each joint's direction
  and zero are read off the pair (:func:`joint_side_goals`); the host's
  ``set_calibration`` need not be in the log (`pengu servo` sends it, usually in
  another session). A goal not written (NaN: that joint's torque off) is held at
  the joint's present position, as SITL's plants hold it.
- **Their time, and the readings'**: the tick clock (``tick_us``, the board's
  microsecond clock at the tick, unwrapped at 2^32 µs), counted from the
  window's first tick and placed at that frame's firmware time, instead of the
  telemetry's whole milliseconds.
- **Present Velocity** (``vel_rad_s``, joint side, the XM430's 0.229 rpm units):
  a third measured signal.
- **Which readings are fresh** (``ok_mask``): a servo that did not answer a
  tick repeats its last reading, so that joint's readings of that frame are
  left out of the residual (:attr:`SysidInput.fresh`).

A window whose frames lack their sysid frame, or whose tick count skips, is
refused in one line (a fit drives the model with every tick's goal).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pengu.constants import JOINTS
from pengu.errors import LogFormatError

#: Largest spread of servo goal − direction × telemetry goal that is still one calibration [rad]:
#: float32 rounding of the two is below 1e-6 rad; one encoder tick is 1.5e-3 rad.
CALIBRATION_TOL_RAD = 1e-4
TICK_US_WRAP = 1 << 32


@dataclass
class SysidInput:
    t_s: np.ndarray          # tick clock of each frame of the window [s], on the firmware time axis
    goal_rad: np.ndarray     # (n, 5) the goals as written, joint side
    vel_rad_s: np.ndarray    # (n, 5) Present Velocity, joint side
    fresh: np.ndarray        # (n, 5) bool: the joint's servo answered that tick (ok_mask)
    direction: np.ndarray    # (5,) the calibration read off the log: servo = zero + direction * joint
    zero_rad: np.ndarray     # (5,)


def sysid_input(log, window: slice) -> SysidInput | None:
    """The SYSID fields of the window, or None for a log recorded without the profile."""
    s = log.sysid
    if s is None:
        return None
    tick = np.asarray(s["tick"][window])
    missing = np.flatnonzero(tick < 0)
    if missing.size:
        k = int(missing[0])
        raise LogFormatError(
            f"{log.path}: {missing.size} of {tick.size} telemetry frames with the torque on have no "
            f"telemetry_sysid frame (the first at firmware time {log.fw_t_s[window][k]:.3f} s); a SYSID fit "
            f"needs every tick's (record with `pengu telemetry log --profile sysid --rate 100`)")
    skips = np.flatnonzero(np.diff(tick) != 1)
    if skips.size:
        k = int(skips[0])
        raise LogFormatError(
            f"{log.path}: the tick count goes from {tick[k]} to {tick[k + 1]} at firmware time "
            f"{log.fw_t_s[window][k]:.3f} s; a SYSID fit needs every control tick's goal (`--rate 100`)")
    us = np.asarray(s["tick_us"][window], np.int64)
    elapsed_us = np.r_[0, np.cumsum(np.mod(np.diff(us), TICK_US_WRAP))]
    t = float(log.fw_t_s[window][0]) + elapsed_us * 1e-6
    goals, direction, zero = joint_side_goals(log, window)
    vel = np.stack([np.asarray(s[f"vel_{j}_rad_s"][window], float) for j in JOINTS], axis=1)
    ok = np.asarray(s["ok_mask"][window], np.int64)
    fresh = ((ok[:, None] >> np.arange(len(JOINTS))[None, :]) & 1).astype(bool)
    return SysidInput(t_s=t, goal_rad=goals, vel_rad_s=vel, fresh=fresh, direction=direction, zero_rad=zero)


def joint_side_goals(log, window: slice):
    """(goals written to the servos on the joint side (n, 5), direction (5,), zero (5,))."""
    s = log.sysid
    servo = np.stack([np.asarray(s[f"servo_goal_{j}_rad"][window], float) for j in JOINTS], axis=1)
    joint = np.asarray(log.goal_rad[window], float)
    pos = np.asarray(log.pos_rad[window], float)
    direction = np.ones(len(JOINTS))
    zero = np.zeros(len(JOINTS))
    out = np.empty_like(servo)
    for i, name in enumerate(JOINTS):
        ok = np.isfinite(servo[:, i]) & np.isfinite(joint[:, i])
        if ok.any():
            spreads = {}
            for d in (1.0, -1.0):
                off = servo[ok, i] - d * joint[ok, i]
                spreads[d] = (float(np.ptp(off)), float(np.median(off)))
            d = min(spreads, key=lambda k: spreads[k][0])
            spread, z = spreads[d]
            if spread > CALIBRATION_TOL_RAD:
                raise LogFormatError(
                    f"{log.path}: {name}'s goals as written to the servo (telemetry_sysid) are not its telemetry "
                    f"goals through one calibration (servo = zero ± joint spreads by {spread:.2e} rad, allowed "
                    f"{CALIBRATION_TOL_RAD:g}); the fit cannot bring them to the joint side")
            direction[i], zero[i] = d, z
        out[:, i] = np.where(np.isfinite(servo[:, i]), direction[i] * (servo[:, i] - zero[i]), pos[:, i])
    return out, direction, zero
