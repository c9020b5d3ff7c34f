"""The servo calibration file: which Dynamixel id drives each joint, the servo
angle at the joint's zero, and the servo's sense relative to the joint's.

The firmware receives it in a ``set_calibration`` message (schema:
``servo_ids``, ``zero_offset_rad``, ``direction``, each in Joint order) and
converts with::

    servo_angle_rad = zero_offset_rad + direction * joint_angle_rad
    servo_angle_rad = (tick - 2048) * 2π / 4096          (firmware/include/pengu/units.h)

File (TOML, written by ``pengu servo calibrate``, sent by
``pengu servo send-calibration``)::

    format = 1
    [joints.torso_roll]
    id = 1
    zero_offset_rad = 0.0123   # servo angle at the joint's zero
    direction = 1              # +1 or -1
    zero_tick = 2056           # the Present Position it was read from (information)

Every joint must be present: a missing calibration is an error, never a
default guess.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from pengu.constants import DEFAULT_SERVO_IDS, JOINTS
from pengu.errors import InvalidValue
from pengu.servo.xm430 import control_table as ct

#: Dynamixel ids the firmware expects out of the box (Joint order; protocol/robot.toml).
DEFAULT_IDS = DEFAULT_SERVO_IDS
TICKS_PER_REV = ct.PULSES_PER_REV   # the XM430 description's (protocol/xm430.toml)
CENTER_TICK = ct.CENTER_TICK
FORMAT = 1


def tick_to_rad(tick: int) -> float:
    return (tick - CENTER_TICK) * 2.0 * math.pi / TICKS_PER_REV


def wrap_pi(angle_rad: float) -> float:
    """Angle to [-π, π)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class JointCalibration:
    joint: str
    id: int
    zero_offset_rad: float
    direction: int = 1
    zero_tick: int | None = None

    def __post_init__(self) -> None:
        if self.joint not in JOINTS:
            raise InvalidValue(f"unknown joint {self.joint!r} (one of {', '.join(JOINTS)})")
        if not (isinstance(self.id, int) and 0 <= self.id <= 252):
            raise InvalidValue(f"{self.joint}: servo id {self.id!r} outside 0..252")
        if not (isinstance(self.zero_offset_rad, (int, float))
                and -math.pi <= self.zero_offset_rad <= math.pi):
            raise InvalidValue(f"{self.joint}: zero_offset_rad {self.zero_offset_rad!r} "
                               f"outside -3.1416..3.1416 rad")
        if isinstance(self.direction, bool) or self.direction not in (-1, 1):
            raise InvalidValue(f"{self.joint}: direction {self.direction!r} must be +1 or -1")


@dataclass(frozen=True)
class Calibration:
    joints: tuple[JointCalibration, ...]
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        names = [j.joint for j in self.joints]
        missing = [j for j in JOINTS if j not in names]
        if missing:
            raise InvalidValue(f"calibration has no entry for {', '.join(missing)} "
                               f"(run `pengu servo calibrate`)")
        if sorted(names) != sorted(JOINTS):
            raise InvalidValue(f"calibration lists joints {names}; expected each of {list(JOINTS)} once")
        ids = [j.id for j in self.joints]
        if len(set(ids)) != len(ids):
            raise InvalidValue(f"calibration gives two joints the same servo id: {ids}")
        # Keep Joint order whatever the file order.
        object.__setattr__(self, "joints", tuple(sorted(self.joints, key=lambda j: JOINTS.index(j.joint))))

    @property
    def servo_ids(self) -> list[int]:
        return [j.id for j in self.joints]

    @property
    def zero_offset_rad(self) -> list[float]:
        return [j.zero_offset_rad for j in self.joints]

    @property
    def direction(self) -> list[int]:
        return [j.direction for j in self.joints]

    def set_calibration_fields(self) -> dict:
        """Fields of the ``set_calibration`` message."""
        return {"servo_ids": self.servo_ids, "zero_offset_rad": self.zero_offset_rad,
                "direction": self.direction}

    def to_toml(self) -> str:
        lines = ["# Pengu servo calibration (written by `pengu servo calibrate`).",
                 "# servo_angle = zero_offset_rad + direction * joint_angle; servo angle 0 at tick 2048.",
                 "# Send it to the robot with `pengu servo send-calibration FILE --port P`.",
                 f"format = {FORMAT}", ""]
        for j in self.joints:
            lines += [f"[joints.{j.joint}]", f"id = {j.id}",
                      f"zero_offset_rad = {j.zero_offset_rad!r}", f"direction = {j.direction}"]
            if j.zero_tick is not None:
                lines.append(f"zero_tick = {j.zero_tick}")
            lines.append("")
        return "\n".join(lines)

    def save(self, path: str | os.PathLike) -> None:
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(self.to_toml())
        os.replace(tmp, path)  # never a half-written calibration

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Calibration":
        from pengu.files import read_toml

        path, doc = read_toml("calibration", path, "calibration TOML",
                              missing_hint=f"run `pengu servo calibrate -o {path}`")
        if doc.get("format") != FORMAT:
            raise InvalidValue(f"{path}: calibration format {doc.get('format')!r}, expected {FORMAT}")
        table = doc.get("joints") or {}
        if not isinstance(table, dict):
            raise InvalidValue(f"{path}: joints must be a table of [joints.<name>] entries")
        joints = []
        for name, entry in table.items():
            if not isinstance(entry, dict):
                raise InvalidValue(f"{path}: joints.{name} must be a table (id, zero_offset_rad, direction)")
            unknown = set(entry) - {"id", "zero_offset_rad", "direction", "zero_tick"}
            if unknown:
                raise InvalidValue(f"{path}: [joints.{name}] has unknown keys {sorted(unknown)}")
            missing = [k for k in ("id", "zero_offset_rad") if k not in entry]
            if missing:
                raise InvalidValue(f"{path}: [joints.{name}] has no {missing[0]}")
            offset = entry["zero_offset_rad"]
            if isinstance(offset, bool) or not isinstance(offset, (int, float)):
                raise InvalidValue(f"{path}: [joints.{name}] zero_offset_rad {offset!r} is not a number")
            tick = entry.get("zero_tick")
            if tick is not None and (isinstance(tick, bool) or not isinstance(tick, int)):
                raise InvalidValue(f"{path}: [joints.{name}] zero_tick {tick!r} is not an integer")
            if isinstance(entry["id"], bool):
                raise InvalidValue(f"{path}: [joints.{name}] id {entry['id']!r} is not an integer")
            try:
                joints.append(JointCalibration(name, entry["id"], float(offset),
                                               entry.get("direction", 1), tick))
            except InvalidValue as exc:
                raise InvalidValue(f"{path}: {exc}") from exc
        try:
            return cls(tuple(joints), source=str(path))
        except InvalidValue as exc:
            raise InvalidValue(f"{path}: {exc}") from exc
