"""Helpers for the firmware-core tests (the core runs through pengu._shim).

A module of its own (not conftest.py): test folders without __init__.py share the
module name `conftest`, so `from conftest import ...` picks whichever loaded first.
"""
from __future__ import annotations

import math


from pengu import _shim as shim  # a hard dependency: tests/conftest.py fails the run without it

# enum values (protocol/schema.toml)
IDLE, STANDING, WALKING, STOPPING, FAULT = range(5)
(NACK_NONE, OUT_OF_RANGE, BAD_STATE, UNKNOWN_MESSAGE, NOT_CONNECTED, FAULT_LATCHED, BAD_LENGTH, SCHEMA_MISMATCH, BUSY,
 IMU_SIGN) = range(10)
(EV_STATE_CHANGE, EV_FAULT, EV_FAULT_CLEARED, EV_WATCHDOG, EV_FALL, EV_ESTOP, EV_GAIT_CHANGED,
 EV_LIMITS_CHANGED, EV_CALIBRATION_CHANGED, EV_BOOT) = range(10)
F_WATCHDOG, F_FALL, F_ESTOP, F_SERVO, F_IMU, F_LOWBAT, F_OVERTEMP, F_SERVO_VOLTAGE, F_IMU_SIGN = (1 << i for i in range(9))
MSG = dict(hello=0, info=1, ack=2, nack=3, set_gait=4, start=5, stop=6, estop=7, heartbeat=8,
           set_telemetry_rate=9, stand=10, relax=11, clear_fault=12, set_limits=13, set_calibration=14,
           telemetry=15, event=16, set_imu_mount=17, servo_read=18, servo_write=19, servo_reg=20,
           set_telemetry_profile=21, telemetry_sysid=22)
TORSO, HIP_L, HIP_R, LEG_L, LEG_R = range(5)
RATE = shim.CONTROL_RATE_HZ
DT = 1.0 / RATE
DEG = math.pi / 180.0

DEFAULT_GAIT = dict(gait=0, freq_hz=1.6, hip_phase_rad=40 * DEG, leg_amp_rad=60 * DEG, hip_amp_rad=20 * DEG,
                    hip_offset_rad=30 * DEG, torso_amp_rad=10 * DEG, torso_phase_rad=45 * DEG, ramp_s=1.0)


def quat_roll_pitch(roll: float, pitch: float = 0.0) -> list[float]:
    """World-from-torso quaternion (w, x, y, z) for roll about x then pitch about y (ZYX, yaw 0)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    return [cr * cp, sr * cp, cr * sp, -sr * sp]


class Rig:
    """One Controller ticked at the control rate against a simple plant.

    Servos follow their goals with a first-order lag `tau_s` (0 = perfect);
    the hip axis rolls by `hip_roll(t)`; the torso's world roll is hip roll
    + torso joint angle (the model the torso controller assumes).
    """

    def __init__(self, tau_s: float = 0.0, hip_roll=lambda t: 0.0, pitch=lambda t: 0.0):
        self.c = shim.Controller()
        self.t = 0.0
        self.pos = [0.0] * 5
        self.tau_s = tau_s
        self.hip_roll = hip_roll
        self.pitch = pitch
        self.kw: dict = {}
        self.out = None
        self.events: list[dict] = []
        self.replies: list[dict] = []

    def torso_world_roll(self) -> float:
        return self.hip_roll(self.t) + self.pos[TORSO]

    def tick(self, **kw) -> dict:
        args = dict(self.kw)
        args.update(kw)
        quat = args.pop("quat", quat_roll_pitch(self.torso_world_roll(), self.pitch(self.t)))
        self.out = self.c.tick(self.t, quat, [0.0, 0.0, 0.0], self.pos, **args)
        self.events += self.out["events"]
        self.replies += self.out["replies"]
        goal = self.out["goal_rad"]
        if self.out["torque_mask"]:
            a = 1.0 if self.tau_s <= 0 else 1.0 - math.exp(-DT / self.tau_s)
            self.pos = [p + (g - p) * a for p, g in zip(self.pos, goal)]
        self.t += DT
        return self.out

    def run(self, seconds: float, **kw) -> list[dict]:
        return [self.tick(**kw) for _ in range(int(round(seconds * RATE)))]

    def run_until(self, pred, timeout_s: float = 10.0, **kw) -> dict:
        for _ in range(int(timeout_s * RATE)):
            out = self.tick(**kw)
            if pred(out):
                return out
        raise AssertionError("condition not reached")

    def cmd(self, name: str, seq: int = 0) -> dict:
        return self.c.command(MSG[name], seq)

    def set_gait(self, **kw) -> dict:
        g = dict(DEFAULT_GAIT)
        g.update(kw)
        return self.c.set_gait(**g)

    def walk(self, **gait) -> None:
        """Set a gait, start, and tick until fully ramped up."""
        assert self.set_gait(**gait)["reason"] == NACK_NONE
        assert self.cmd("start")["reason"] == NACK_NONE
        self.run_until(lambda o: o["snapshot"]["state"] == WALKING and o["snapshot"]["amp_scale"] >= 1.0)

    def transitions(self) -> list[tuple[int, int]]:
        return [(e["state_from"], e["state_to"]) for e in self.events if e["kind"] == EV_STATE_CHANGE]
