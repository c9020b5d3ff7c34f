"""The preflight check of the robot's servos (`pengu servo check [--fix]`), through a U2D2
or through the robot's own board (its firmware's servo_read / servo_write, :mod:`.robot_bus`).

Reads every servo's EEPROM and the RAM fields that matter, compares each with what the firmware
needs, and, with ``fix``, writes what differs (torque off first: EEPROM is locked while Torque
Enable(64) is 1), then reads it back. Run it once on new servos, or on servos that were used in
another robot, before the robot stands for the first time.

Through the robot the servos are on the firmware's bus (1 Mbps, its id map), the robot must be
idle (torque off), and the firmware writes only the items below that have a fix, only with the
values that fix them (it refuses anything else itself); Baud Rate and ID are set through a U2D2.

What the firmware needs (firmware/include/pengu/xm430.h and servo_supervisor.h; XM430-W350
e-Manual, control table):

========================== ================================== =================================
item (address)             needed                             why
========================== ================================== =================================
ID (7)                     the joint's id (1-5 by default)    the firmware's id map
Model Number (0)           1020 (XM430-W350)                  the only table it knows
Firmware Version (6)       >= 38                              Bus Watchdog(98), Drive Mode(10)
Baud Rate (8)              3 (1 Mbps)                         a sync read of five at 57600 takes ~30 ms
Return Delay Time (9)      10 (20 us)                         factory 500 us costs 2.5 ms a tick
Drive Mode (10)            0                                  no reverse, velocity-based profile
Operating Mode (11)        3 (position)                       the firmware sends positions
Velocity Limit (44)        >= Profile Velocity at the fastest the firmware writes Profile Velocity
                           limit set_limits accepts (258)     no higher than this (older servo
                                                              firmware refuses more, newer moves
                                                              no faster)
Min / Max Position Limit   0 / 4095                           calibration may put a joint's
(52 / 48)                                                     range anywhere in the turn; a goal
                                                              outside is refused (Data Limit)
Min / Max Voltage Limit    <= 100 / >= 148 (0.1 V)            not narrower than the rated
(34 / 32)                                                     10.0-14.8 V the firmware checks
Shutdown (63)              overheating, shock, overload set;  an Input Voltage bit shuts every
                           Input Voltage (0x01) not set       servo down at once on a sagging
                                                              battery, mid-step
Temperature Limit (31)     72 .. 80 degC                      above the firmware's own 70 degC
                                                              warning, not above the factory 80
========================== ================================== =================================
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from pengu.constants import DEFAULT_SERVO_IDS, JOINTS
from pengu.errors import LinkTimeout, ServoError

from .bus import BAUD_BY_RATE, BAUD_CODES, Bus, RETURN_DELAY_US, RETURN_DELAY_UNIT_US
# the items, bits and units: the XM430 description (protocol/xm430.toml; the firmware's xm430_gen.h has the same)
from .xm430 import control_table as ct
from .xm430.control_table import HW_ELECTRICAL_SHOCK, HW_INPUT_VOLTAGE, HW_MOTOR_ENCODER, HW_OVERHEATING, HW_OVERLOAD

MODEL_XM430_W350 = ct.MODEL_NUMBER_XM430_W350
MIN_FIRMWARE = 38
FIRMWARE_BAUD = 1_000_000
def _max_vel_limit_rad_s() -> float:
    from pengu.protocol.generated import BY_NAME

    (f,) = [f for f in BY_NAME["set_limits"].fields if f.name == "vel_limit_rad_s"]
    return float(f.max)


#: The largest vel_limit_rad_s the firmware accepts (protocol/schema.toml set_limits), as
#: Profile Velocity units (0.229 rev/min), rounded as firmware/include/pengu/units.h does.
MAX_VEL_LIMIT_RAD_S = _max_vel_limit_rad_s()
VELOCITY_UNIT_RPM = ct.VELOCITY_UNIT_RPM


def profile_velocity(rad_s: float) -> int:
    u = rad_s * 60.0 / (2 * math.pi) / VELOCITY_UNIT_RPM + 0.5
    return max(1, int(u))


NEEDED_VELOCITY_LIMIT = profile_velocity(MAX_VEL_LIMIT_RAD_S)  # 258
VELOCITY_LIMIT_MAX = ct.BY_ADDR[ct.VELOCITY_LIMIT].hi
#: Rated supply of the XM430-W350, 0.1 V: the description's, as the firmware's xm430::kRatedMinV / kRatedMaxV
#: (the one place its supply thresholds come from; tests/host/test_servo_check.py holds these to them).
RATED_MIN_DV = round(ct.RATED_SUPPLY_MIN_V / ct.VOLTAGE_UNIT_V)
RATED_MAX_DV = round(ct.RATED_SUPPLY_MAX_V / ct.VOLTAGE_UNIT_V)
#: the registers' range (factory values)
VOLTAGE_LIMIT_LO_DV, VOLTAGE_LIMIT_HI_DV = ct.BY_ADDR[ct.MIN_VOLTAGE_LIMIT].lo, ct.BY_ADDR[ct.MAX_VOLTAGE_LIMIT].hi
SHUTDOWN_NEEDED = HW_OVERHEATING | HW_ELECTRICAL_SHOCK | HW_OVERLOAD  # 52, the factory value
HW_ENCODER = HW_MOTOR_ENCODER
#: The Shutdown bits a fix keeps: the needed ones and Encoder (never Input Voltage, nor the undefined 1, 6, 7).
SHUTDOWN_ALLOWED = SHUTDOWN_NEEDED | HW_ENCODER
FIRMWARE_OVERTEMP_C = 70  # the firmware's kOverTempC (held to it by a test)
TEMPERATURE_LIMIT_RANGE = (FIRMWARE_OVERTEMP_C + 2, 80)


@dataclass(frozen=True)
class Item:
    """One control-table item the check reads."""
    key: str
    name: str
    addr: int
    size: int
    ok: object  # value -> bool
    need: str  # what is needed, in words
    fix: object = None  # value -> value to write (None: no automatic fix)
    advice: str = ""  # what to do when there is no automatic fix


def _at(name: str) -> tuple[str, int, int]:
    """An item's name, address and size, from the XM430 description."""
    it = ct.BY_NAME[name]
    return it.name, it.addr, it.size


def _rd_fix(_v):
    return RETURN_DELAY_US // RETURN_DELAY_UNIT_US


ITEMS: tuple[Item, ...] = (
    Item("model", *_at("Model Number"), lambda v: v == MODEL_XM430_W350, f"{MODEL_XM430_W350} ({ct.MODEL_NAME})",
         advice="another model: the firmware never drives it; fit an XM430-W350"),
    Item("firmware", *_at("Firmware Version"), lambda v: v >= MIN_FIRMWARE, f">= {MIN_FIRMWARE}",
         advice="update the servo's firmware (DYNAMIXEL Wizard 2.0, Firmware Recovery)"),
    Item("return_delay", *_at("Return Delay Time"), lambda v: v == RETURN_DELAY_US // RETURN_DELAY_UNIT_US,
         f"{RETURN_DELAY_US // RETURN_DELAY_UNIT_US} ({RETURN_DELAY_US} us)", _rd_fix),
    Item("drive_mode", *_at("Drive Mode"), lambda v: v == 0, "0 (normal, velocity-based profile)",
         lambda v: 0),
    Item("operating_mode", *_at("Operating Mode"), lambda v: v == ct.OP_POSITION,
         f"{ct.OP_POSITION} (position)", lambda v: ct.OP_POSITION),
    Item("temperature_limit", *_at("Temperature Limit"),
         lambda v: TEMPERATURE_LIMIT_RANGE[0] <= v <= TEMPERATURE_LIMIT_RANGE[1],
         f"{TEMPERATURE_LIMIT_RANGE[0]}..{TEMPERATURE_LIMIT_RANGE[1]} degC", lambda v: 80),
    Item("max_voltage_limit", *_at("Max Voltage Limit"), lambda v: v >= RATED_MAX_DV,
         f">= {RATED_MAX_DV} (0.1 V)", lambda v: VOLTAGE_LIMIT_HI_DV),
    Item("min_voltage_limit", *_at("Min Voltage Limit"), lambda v: v <= RATED_MIN_DV,
         f"<= {RATED_MIN_DV} (0.1 V)", lambda v: VOLTAGE_LIMIT_LO_DV),
    Item("velocity_limit", *_at("Velocity Limit"), lambda v: NEEDED_VELOCITY_LIMIT <= v <= VELOCITY_LIMIT_MAX,
         f">= {NEEDED_VELOCITY_LIMIT} (Profile Velocity at {MAX_VEL_LIMIT_RAD_S} rad/s)",
         lambda v: NEEDED_VELOCITY_LIMIT),
    Item("max_position_limit", *_at("Max Position Limit"), lambda v: v == ct.MAX_TICK, str(ct.MAX_TICK),
         lambda v: ct.MAX_TICK),
    Item("min_position_limit", *_at("Min Position Limit"), lambda v: v == 0, "0", lambda v: 0),
    Item("shutdown", *_at("Shutdown"),
         lambda v: (v & SHUTDOWN_NEEDED) == SHUTDOWN_NEEDED and not v & HW_INPUT_VOLTAGE,
         "0x34 set, 0x01 clear (52)", lambda v: (v | SHUTDOWN_NEEDED) & SHUTDOWN_ALLOWED),
)


@dataclass
class Row:
    joint: str
    id: int
    item: str
    value: object
    need: str
    ok: bool
    fix: str = ""  # what --fix writes / wrote, or what to do
    fixed: bool = False


@dataclass
class Report:
    port: str
    baud: int
    rows: list[Row] = field(default_factory=list)
    via: str = "u2d2"  # or "robot": the robot's board and its firmware

    @property
    def problems(self) -> list[Row]:
        return [r for r in self.rows if not r.ok and not r.fixed]

    @property
    def changed(self) -> list[Row]:
        return [r for r in self.rows if r.fixed]

    def as_dict(self) -> dict:
        return {"port": self.port, "baud": self.baud, "via": self.via, "ok": not self.problems,
                "rows": [vars(r) for r in self.rows]}


def _read(bus: Bus, dxl_id: int, it: Item) -> int:
    v = bus.read(dxl_id, it.addr, it.size, f"read {it.name}")
    return v & ((1 << 8 * it.size) - 1)


def check(port: str, baud: int = FIRMWARE_BAUD, ids=DEFAULT_SERVO_IDS, *, fix: bool = False) -> Report:
    """Check (and with ``fix`` set) the servos of ``ids`` (JOINTS order) that answer at ``baud``, through a U2D2."""
    report = Report(port, baud)
    with Bus(port, baud) as bus:
        _check_servos(bus, report, ids, fix, via_robot=False)
    return report


def check_robot(port: str, ids=None, *, fix: bool = False, timeout_s: float = 0.5) -> Report:
    """The same check through the robot on ``port`` (its firmware's servo bus and id map;
    ``ids``, when given, must be that map). The robot must be idle (torque off)."""
    from .robot_bus import RobotBus

    with RobotBus(port, timeout_s=timeout_s) as bus:
        if ids is not None and tuple(ids) != bus.ids:
            from pengu.errors import InvalidValue

            raise InvalidValue(f"--ids {','.join(map(str, ids))}: the robot's id map is "
                               f"{','.join(map(str, bus.ids))} ({', '.join(f'{j}={i}' for j, i in zip(JOINTS, bus.ids))}); "
                               "through the robot the check uses it (change it with `pengu servo send-calibration`)")
        report = Report(port, bus.baud, via="robot")
        _check_servos(bus, report, bus.ids, fix, via_robot=True)
    return report


def _check_servos(bus, report: Report, ids, fix: bool, *, via_robot: bool) -> None:
    baud = bus.baud
    where = "the robot's bus" if via_robot else f"{baud} baud"
    for joint, dxl_id in zip(JOINTS, ids):
        model = bus.ping(dxl_id)
        if model is None:
            report.rows.append(Row(joint, dxl_id, "ID", "no answer", f"id {dxl_id} on {where}", False,
                                   ("not found by the firmware: check its power and cable (`pengu info`); with a "
                                    "U2D2, `pengu servo scan` finds it at another id or baud" if via_robot else
                                    "not found: check power and cable; `pengu servo scan` finds it at "
                                    "another id or baud, then `pengu servo set-id` / `set-baud`")))
            continue
        report.rows.append(Row(joint, dxl_id, "ID", dxl_id, f"{dxl_id}", True))
        values = {it.key: _read(bus, dxl_id, it) for it in ITEMS}
        torque = bus.read(dxl_id, 64, 1, "read Torque Enable")
        for it in ITEMS:
            v = values[it.key]
            ok = bool(it.ok(v))
            row = Row(joint, dxl_id, it.name, v, it.need, ok)
            if not ok:
                if it.fix is None or values["model"] != MODEL_XM430_W350:
                    row.fix = it.advice or "no automatic fix"
                else:
                    new = it.fix(v)
                    row.fix = f"write {new}"
                    if fix:
                        if torque:
                            bus.torque(dxl_id, False)  # EEPROM is locked while torque is on
                            torque = 0
                        bus.write(dxl_id, it.addr, it.size, new, f"write {it.name}")
                        got = _read(bus, dxl_id, it)
                        if got != new:
                            raise ServoError(f"servo {dxl_id}: {it.name} took {new} but reads back {got}")
                        row.fix = f"wrote {new} (was {v})"
                        row.fixed = True
            report.rows.append(row)
        if via_robot:
            # It answered the firmware, so it listens at the firmware's rate; shown as the servo holds it.
            code = bus.read(dxl_id, 8, 1, "read Baud Rate")
            rate = BAUD_CODES.get(code)
            report.rows.append(Row(joint, dxl_id, "Baud Rate", rate or f"code {code}", f"{FIRMWARE_BAUD}",
                                   rate == FIRMWARE_BAUD,
                                   "" if rate == FIRMWARE_BAUD else "set it through a U2D2: `pengu servo set-baud`"))
            continue
        # The bus rate last: after it changes, the servo answers only at the new rate.
        row = Row(joint, dxl_id, "Baud Rate", baud, f"{FIRMWARE_BAUD}", baud == FIRMWARE_BAUD)
        if not row.ok and values["model"] == MODEL_XM430_W350:
            row.fix = f"write {BAUD_BY_RATE[FIRMWARE_BAUD]} ({FIRMWARE_BAUD} baud)"
            if fix:
                if torque:
                    bus.torque(dxl_id, False)
                bus.write(dxl_id, 8, 1, BAUD_BY_RATE[FIRMWARE_BAUD], "write Baud Rate")
                bus.set_baud(FIRMWARE_BAUD)
                try:
                    if bus.ping(dxl_id) is None:
                        raise LinkTimeout(f"servo {dxl_id} does not answer at {FIRMWARE_BAUD} baud after "
                                          "the change")
                finally:
                    bus.set_baud(baud)
                row.fix = f"wrote {BAUD_BY_RATE[FIRMWARE_BAUD]} (was {BAUD_BY_RATE.get(baud, '?')}: "\
                          f"{baud} baud)"
                row.fixed = True
        report.rows.append(row)


__all__ = ["ITEMS", "NEEDED_VELOCITY_LIMIT", "Report", "Row", "check", "check_robot", "BAUD_CODES"]
