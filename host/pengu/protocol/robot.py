"""Load and validate ``protocol/robot.toml``, the robot constants, against the schema.

The file declares each number the firmware, the host and the simulation
share exactly once (joint ranges, control rate, stand-up time, the default
gait and limits, the torso loop's gains, the simulated trial's ramp, the
model's hip zero); the
joint names and their order are enum ``Joint`` of ``schema.toml`` and the
gait codes enum ``Gait``. ``pengu.protocol.codegen`` turns the result into
``firmware/include/pengu/robot_gen.h``, ``host/pengu/constants.py``, the
actuators' ``ctrlrange`` and the hips' ``ref`` in ``sim/pengu_sim/model/pengu.xml``.

The loader is strict like the schema's: an unknown or missing key, a joint
that is not enum Joint's (or out of its order), a default outside the schema
range of the field that carries it, or a default gait whose peak goals leave
a joint's range raises :class:`RobotConstantsError` naming the key, the value
and what is allowed.

API::

    rc = load_robot(schema)            # RobotConstants, from protocol/robot.toml
    rc = parse_robot(text, schema)     # from a string (tests)
    rc.joints                          # (JointLimits(name, servo_id, min_rad, max_rad), ...) in Joint order
    rc.default_gait                    # {key: value} as declared (deg keys stay deg)
    rc.default_gait_si()               # {set_gait field: SI value}
"""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from pengu.errors import RobotConstantsError
from pengu.protocol.schema import REPO_ROOT, Schema, _f32

ROBOT_PATH = REPO_ROOT / "protocol" / "robot.toml"

#: Every section and its keys, in the order the generators emit them. A key
#: ending in _deg / _deg_s is sent as the field named with _rad / _rad_s.
SECTIONS: dict[str, tuple[str, ...]] = {
    "control": ("rate_hz", "stand_up_s"),
    "default_gait": ("gait", "freq_hz", "hip_phase_deg", "leg_amp_deg", "hip_amp_deg", "hip_offset_deg",
                     "torso_amp_deg", "torso_phase_deg", "ramp_s"),
    "default_limits": ("vel_limit_deg_s", "watchdog_s", "fall_angle_deg"),
    "torso": ("ki_per_s", "integral_max_rad", "filter_hz"),
    "sim_trial": ("ramp_s",),
    "model": ("hip_vertical_deg",),
    "excite": ("taper_s", "multisine_max_components"),
}
#: The message whose fields each default section fills.
DEFAULT_MESSAGES = {"default_gait": "set_gait", "default_limits": "set_limits"}


@dataclass(frozen=True)
class JointLimits:
    name: str       # lower-case enum Joint name ("torso_roll")
    servo_id: int   # default Dynamixel id
    min_rad: float
    max_rad: float


@dataclass(frozen=True)
class RobotConstants:
    joints: tuple[JointLimits, ...]
    control: dict[str, Any]
    default_gait: dict[str, Any]
    default_limits: dict[str, Any]
    torso: dict[str, float]
    sim_trial: dict[str, float]
    model: dict[str, float]
    excite: dict[str, Any]
    gait_codes: tuple[tuple[str, int], ...]  # enum Gait, (name, value) by value

    def joint(self, name: str) -> JointLimits:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(name)

    def default_gait_si(self) -> dict[str, float]:
        """The default gait's set_gait fields (SI) but `gait`."""
        return {si_name(k): to_si(k, v) for k, v in self.default_gait.items() if k != "gait"}


def si_name(key: str) -> str:
    """hip_phase_deg -> hip_phase_rad, vel_limit_deg_s -> vel_limit_rad_s; others unchanged."""
    if key.endswith("_deg"):
        return key[:-4] + "_rad"
    if key.endswith("_deg_s"):
        return key[:-6] + "_rad_s"
    return key


def to_si(key: str, value: float) -> float:
    return math.radians(value) if si_name(key) != key else float(value)


def load_robot(schema: Schema, path: str | Path | None = None) -> RobotConstants:
    """Read and validate a robot-constants file (default: protocol/robot.toml)."""
    p = Path(path) if path is not None else ROBOT_PATH
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise RobotConstantsError(f"cannot read robot constants {p}: {exc}") from exc
    return parse_robot(text, schema, where=str(p))


def parse_robot(text: str, schema: Schema, where: str = "robot.toml") -> RobotConstants:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RobotConstantsError(f"{where}: not valid TOML: {exc}") from exc
    return _Validator(doc, schema, where).run()


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class _Validator:
    def __init__(self, doc: dict[str, Any], schema: Schema, where: str) -> None:
        self.doc, self.schema, self.where = doc, schema, where

    def fail(self, place: str, what: str) -> None:
        raise RobotConstantsError(f"{self.where}: {place}: {what}")

    def run(self) -> RobotConstants:
        allowed = ("joints", *SECTIONS)
        for k in self.doc:
            if k not in allowed:
                self.fail(f"[{k}]", f"unknown section (allowed: {', '.join(allowed)})")
        joints = self.joints()
        sections = {name: self.section(name, keys) for name, keys in SECTIONS.items()}
        gait = self.schema.enum("Gait")
        gait_codes = tuple(sorted(gait.values, key=lambda nv: nv[1]))
        rc = RobotConstants(joints=joints, gait_codes=gait_codes, **sections)
        self.check_control(rc)
        self.check_gait_code(rc, gait_codes)
        for sec, msg in DEFAULT_MESSAGES.items():
            self.check_against_message(sec, getattr(rc, sec), msg)
        self.check_gait_peaks(rc)
        for k, v in rc.torso.items():
            if not v > 0:
                self.fail(f"[torso].{k}", f"{v} must be > 0")
        if not rc.sim_trial["ramp_s"] > 0:
            self.fail("[sim_trial].ramp_s", f"{rc.sim_trial['ramp_s']} must be > 0")
        if not rc.excite["taper_s"] > 0:
            self.fail("[excite].taper_s", f"{rc.excite['taper_s']} must be > 0")
        hip, vertical = rc.joint("hip_l"), math.radians(rc.model["hip_vertical_deg"])
        if not hip.min_rad < vertical < hip.max_rad:
            self.fail("[model].hip_vertical_deg", f"{rc.model['hip_vertical_deg']} deg must lie inside the hips' "
                      f"range ({hip.min_rad}, {hip.max_rad}) rad")
        return rc

    def section(self, name: str, keys: tuple[str, ...]) -> dict[str, Any]:
        sec = self.doc.get(name)
        if not isinstance(sec, dict):
            self.fail(f"[{name}]", "missing section")
        for k in sec:
            if k not in keys:
                self.fail(f"[{name}].{k}", f"unknown key (allowed: {', '.join(keys)})")
        out: dict[str, Any] = {}
        for k in keys:
            if k not in sec:
                self.fail(f"[{name}]", f"missing key {k!r}")
            v = sec[k]
            if k == "gait":
                if not isinstance(v, str):
                    self.fail(f"[{name}].gait", f"{v!r} must be a string naming a value of enum Gait")
            elif k == "multisine_max_components":
                if not (isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= 64):
                    self.fail(f"[{name}].{k}", f"{v!r} must be an integer in [1, 64]")
            elif k == "rate_hz":
                if not (isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= 0xFFFF):
                    self.fail(f"[{name}].rate_hz", f"{v!r} must be an integer in [1, 65535]")
            elif not _is_num(v):
                self.fail(f"[{name}].{k}", f"{v!r} must be a finite number")
            else:
                v = float(v)
            out[k] = v
        return out

    def joints(self) -> tuple[JointLimits, ...]:
        sec = self.doc.get("joints")
        if not isinstance(sec, dict):
            self.fail("[joints]", "missing section")
        want = [n.lower() for n, _ in sorted(self.schema.enum("Joint").values, key=lambda nv: nv[1])]
        if list(sec) != want:
            self.fail("[joints]", f"joints {list(sec)} must be enum Joint's, in its order: {want}")
        out = []
        for name in want:
            j = sec[name]
            place = f"[joints.{name}]"
            if not isinstance(j, dict) or sorted(j) != ["max_rad", "min_rad", "servo_id"]:
                self.fail(place, f"needs exactly servo_id, min_rad and max_rad, got {sorted(j) if isinstance(j, dict) else j!r}")
            sid = j["servo_id"]
            hi_id = self.schema.message("set_calibration").field("servo_ids").max
            if not (isinstance(sid, int) and not isinstance(sid, bool) and 0 <= sid <= hi_id):
                self.fail(f"{place}.servo_id", f"{sid!r} must be an integer in [0, {hi_id}] (set_calibration.servo_ids)")
            if sid in [o.servo_id for o in out]:
                self.fail(f"{place}.servo_id", f"{sid} is already another joint's servo")
            lo, hi = j["min_rad"], j["max_rad"]
            if not (_is_num(lo) and _is_num(hi)):
                self.fail(place, f"min_rad {lo!r} and max_rad {hi!r} must be finite numbers")
            if not lo < hi:
                self.fail(place, f"min_rad {lo} must be below max_rad {hi}")
            if not (-math.pi <= lo and hi <= math.pi):
                self.fail(place, f"range [{lo}, {hi}] rad must lie within [-pi, pi] (one servo turn)")
            out.append(JointLimits(name, sid, float(lo), float(hi)))
        return tuple(out)

    def check_control(self, rc: RobotConstants) -> None:
        rate = rc.control["rate_hz"]
        tel = self.schema.message("set_telemetry_rate").field("rate_hz")
        if tel.max is not None and tel.max > rate:
            self.fail("[control].rate_hz", f"{rate} Hz is below the schema's largest telemetry rate "
                      f"(set_telemetry_rate.rate_hz max {tel.max}): telemetry cannot outrun the control loop")
        if not 0 < rc.control["stand_up_s"] <= 10.0:
            self.fail("[control].stand_up_s", f"{rc.control['stand_up_s']} s outside (0, 10]")

    def check_gait_code(self, rc: RobotConstants, gait_codes) -> None:
        names = [n for n, _ in gait_codes]
        if rc.default_gait["gait"] not in names:
            self.fail("[default_gait].gait", f"{rc.default_gait['gait']!r} is not a value of enum Gait ({', '.join(names)})")

    def check_against_message(self, sec: str, values: dict[str, Any], msg_name: str) -> None:
        """Every field of the message (but an enum) has a default, inside its schema range."""
        msg = self.schema.message(msg_name)
        have = {si_name(k): k for k in values if k != "gait"}
        want = [f.name for f in msg.fields if f.enum is None]
        if sorted(have) != sorted(want):
            self.fail(f"[{sec}]", f"keys {sorted(values)} must give every field of {msg_name} "
                      f"({', '.join(want)}; a _rad field is declared as _deg)")
        for f in msg.fields:
            if f.enum is not None:
                continue
            key = have[f.name]
            si = _f32(to_si(key, values[key]))
            lo = -math.inf if f.min is None else _f32(f.min)
            hi = math.inf if f.max is None else _f32(f.max)
            if not lo <= si <= hi:
                self.fail(f"[{sec}].{key}", f"{values[key]} ({si:.6g} {f.unit}) is outside the schema's "
                          f"{msg_name}.{f.name} range [{f.min}, {f.max}] {f.unit}")

    def check_gait_peaks(self, rc: RobotConstants) -> None:
        """The firmware refuses a gait whose peak goals leave a joint's range: never the default."""
        g = rc.default_gait_si()
        leg, hip, torso = rc.joint("leg_l"), rc.joint("hip_l"), rc.joint("torso_roll")
        half_leg, half_hip = g["leg_amp_rad"] / 2, g["hip_amp_rad"] / 2
        if not (leg.min_rad <= -half_leg and half_leg <= leg.max_rad):
            self.fail("[default_gait].leg_amp_deg", f"peaks +-{math.degrees(half_leg):.6g} deg leave leg range "
                      f"[{leg.min_rad}, {leg.max_rad}] rad")
        lo, hi = g["hip_offset_rad"] - half_hip, g["hip_offset_rad"] + half_hip
        if not (hip.min_rad <= lo and hi <= hip.max_rad):
            self.fail("[default_gait].hip_offset_deg", f"hip peaks [{lo:.6g}, {hi:.6g}] rad leave hip range "
                      f"[{hip.min_rad}, {hip.max_rad}] rad")
        if g["torso_amp_rad"] > torso.max_rad:
            self.fail("[default_gait].torso_amp_deg", f"{rc.default_gait['torso_amp_deg']} deg leaves torso range "
                      f"[{torso.min_rad}, {torso.max_rad}] rad")
