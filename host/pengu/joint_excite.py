"""Per-joint excitation (the firmware's excite message, firmware/include/pengu/excite.h):
the host's checks and the command program of `pengu gait excite --signal ...`.

The firmware checks the same bounds against the pose it holds and the velocity limit in
force, whatever the host sends; the host checks them first against the nominal standing
pose (torso 0, hips at the default gait's hip offset, legs 0) and the default velocity
limit, so a bad value is named with its allowed range before anything is sent.
"""
from __future__ import annotations

import math

from pengu.errors import InvalidValue

SIGNALS = ("chirp", "multisine")
#: Time after `stand` before the excite (the stand-up, then settle).
SETTLE_S = 0.3
STAND_AT_S = 0.1
#: smoothstep's largest slope (the envelope's and the offset ramp's, times the taper).
SMOOTHSTEP_MAX_SLOPE = 1.5


def standing_pose_rad() -> tuple[float, ...]:
    """The nominal pose the firmware holds when standing (JOINTS order)."""
    from pengu import constants as C

    return tuple(C.DEFAULT_GAIT_SI["hip_offset_rad"] if n.startswith("hip") else 0.0 for n in C.JOINTS)


def peak_speed_rad_s(amp_rad: float, offset_rad: float, f_end_hz: float) -> float:
    """The firmware's bound on the goal speed: amp (2 pi f_end + 1.5 / T) + |offset| 1.5 / T."""
    from pengu.constants import EXCITE_TAPER_S

    ramp = SMOOTHSTEP_MAX_SLOPE / EXCITE_TAPER_S
    return amp_rad * (2 * math.pi * f_end_hz + ramp) + abs(offset_rad) * ramp


def joint_mask(joint: str) -> int:
    from pengu.constants import JOINTS

    if joint == "all":
        return (1 << len(JOINTS)) - 1
    if joint not in JOINTS:
        raise InvalidValue(f"--joint {joint!r}: allowed {', '.join(JOINTS)} or all")
    return 1 << JOINTS.index(joint)


def check(joint: str, amp_deg: float, offset_deg: float, f_start_hz: float, f_end_hz: float,
          duration_s: float) -> int:
    """The joint mask; InvalidValue naming the first bad value and its allowed range."""
    from pengu import constants as C

    mask = joint_mask(joint)
    for name, v in (("--amp", amp_deg), ("--offset", offset_deg), ("--f-start", f_start_hz),
                    ("--f-end", f_end_hz), ("--duration", duration_s)):
        if not math.isfinite(v):
            raise InvalidValue(f"{name} must be a finite number, got {v}")
    from pengu.protocol import codec

    rng = {f.name: (f.min, f.max) for f in codec.spec("excite").fields}
    (lo_f, hi_f), (lo_d, hi_d) = rng["f_start_hz"], rng["duration_s"]
    if not lo_f <= f_start_hz <= hi_f:
        raise InvalidValue(f"--f-start {f_start_hz:g} Hz outside [{lo_f:g}, {hi_f:g}] Hz")
    if not f_start_hz <= f_end_hz <= hi_f:
        raise InvalidValue(f"--f-end {f_end_hz:g} Hz outside [{f_start_hz:g} (--f-start), {hi_f:g}] Hz")
    if not lo_d <= duration_s <= hi_d:
        raise InvalidValue(f"--duration {duration_s:g} s outside [{lo_d:g}, {hi_d:g}] s")
    if amp_deg < 0:
        raise InvalidValue(f"--amp {amp_deg:g}° must be >= 0")
    amp, off = math.radians(amp_deg), math.radians(offset_deg)
    pose = standing_pose_rad()
    for j, name in enumerate(C.JOINTS):
        if not mask >> j & 1:
            continue
        lo, hi = C.JOINT_MIN_RAD[j], C.JOINT_MAX_RAD[j]
        c = pose[j] + off
        if not lo <= c <= hi:
            raise InvalidValue(f"--offset {offset_deg:g}° puts {name}'s centre at {math.degrees(c):.1f}°, outside "
                               f"its range [{math.degrees(lo):.1f}, {math.degrees(hi):.1f}]°: allowed "
                               f"[{math.degrees(lo - pose[j]):.1f}, {math.degrees(hi - pose[j]):.1f}]°")
        room = min(c - lo, hi - c)
        if amp > room:
            raise InvalidValue(f"--amp {amp_deg:g}° takes {name} outside its range [{math.degrees(lo):.1f}, "
                               f"{math.degrees(hi):.1f}]° about {math.degrees(c):.1f}°: allowed [0, "
                               f"{math.degrees(room):.1f}]°")
    speed, limit = peak_speed_rad_s(amp, off, f_end_hz), C.DEFAULT_VEL_LIMIT_RAD_S
    if speed > limit:
        ramp = SMOOTHSTEP_MAX_SLOPE / C.EXCITE_TAPER_S
        f_max = (limit - abs(off) * ramp - amp * ramp) / (2 * math.pi * amp) if amp > 0 else float("inf")
        raise InvalidValue(f"--f-end {f_end_hz:g} Hz with --amp {amp_deg:g}°: peak speed "
                           f"{math.degrees(speed):.0f} deg/s over the {C.DEFAULT_VEL_LIMIT_DEG_S:g} deg/s velocity "
                           f"limit: allowed f_end <= {max(f_max, 0.0):.2f} Hz")
    return mask


def joint_program(signal: str, joint: str, amp_deg: float, offset_deg: float, f_start_hz: float,
                  f_end_hz: float, duration_s: float):
    """([(t_s, message)], duration_s): stand, excite, then stop (the offset back) after the signal."""
    from pengu.constants import EXCITE_TAPER_S, STAND_UP_S
    from pengu.protocol import codec
    from pengu.protocol import generated as g

    if signal not in SIGNALS:
        raise InvalidValue(f"--signal {signal!r}: allowed {', '.join(SIGNALS)}")
    mask = check(joint, amp_deg, offset_deg, f_start_hz, f_end_hz, duration_s)
    msg = g.Excite(joint_mask=mask, signal=g.ExciteSignal[signal.upper()], amp_rad=math.radians(amp_deg),
                   offset_rad=math.radians(offset_deg), f_start_hz=float(f_start_hz), f_end_hz=float(f_end_hz),
                   duration_s=float(duration_s))
    codec.validate(msg)
    t = STAND_AT_S + float(STAND_UP_S) + SETTLE_S
    end = t + duration_s + 0.1
    cmds = [(STAND_AT_S, g.Stand()), (t, msg), (end, g.Stop())]
    return cmds, end + EXCITE_TAPER_S + 0.3
