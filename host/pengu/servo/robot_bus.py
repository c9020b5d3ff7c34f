"""The robot's own servo bus, through its firmware (``servo_read`` / ``servo_write`` ->
``servo_reg``, protocol/schema.toml): the same calls as :class:`pengu.servo.bus.Bus` (ping,
read, write, torque) for :mod:`pengu.servo.preflight`, so that ``pengu servo check --port
<robot port>`` needs no U2D2.

The firmware decides what may happen on its bus (firmware/include/pengu/xm430.h,
``kWritable``): register access only with torque off (robot IDLE or FAULT), reads anywhere in
the control table, writes only to the items the preflight check fixes and only with a value
that meets the firmware's needs, never while the servo's own Torque Enable is 1. This module
checks the same before sending (:data:`WRITABLE`, held to the firmware's table by a test), so
a bad value is one line naming the item, the value and the allowed range; the firmware's
refusal, should a host skip that, is the same line. ID and Baud Rate are not written through
the robot: after either the firmware would lose the servo (use a U2D2: ``pengu servo set-id``
/ ``set-baud``).

Servos are addressed by joint; the Dynamixel id is the firmware's id map (``pengu info``,
``pengu servo send-calibration``).
"""
from __future__ import annotations

from dataclasses import dataclass

from pengu.constants import JOINTS
from pengu.errors import InvalidValue, LinkTimeout, Nacked, ServoError
from pengu.servo.xm430 import control_table as ct


@dataclass(frozen=True)
class Writable:
    """A control-table item the firmware writes for the host, and the values it takes."""
    name: str
    size: int
    lo: int
    hi: int
    required: int = 0  # bit field: bits the value must have
    allowed: int | None = None  # bit field: bits it may have (None: any)

    def ok(self, value: int) -> bool:
        return (self.lo <= value <= self.hi and value & self.required == self.required
                and (self.allowed is None or value & ~self.allowed == 0))

    def allowed_text(self) -> str:
        if self.allowed is not None:
            return (f"bits 0x{self.required:02X} set and none outside 0x{self.allowed:02X} "
                    f"({', '.join(str(v) for v in range(self.lo, self.hi + 1) if self.ok(v))})")
        return str(self.lo) if self.lo == self.hi else f"{self.lo}..{self.hi}"


def _writable(name: str, lo: int, hi: int, **bits: int) -> tuple[int, Writable]:
    """addr, item: the address and size are the XM430 description's."""
    it = ct.BY_NAME[name]
    return it.addr, Writable(name, it.size, lo, hi, **bits)


#: addr -> item: the firmware's xm430::kWritable, as the host knows it.
WRITABLE: dict[int, Writable] = dict((
    _writable("Return Delay Time", 10, 10),
    _writable("Drive Mode", 0, 0),
    _writable("Operating Mode", 3, 3),
    _writable("Temperature Limit", 72, 80),
    _writable("Max Voltage Limit", 148, 160),
    _writable("Min Voltage Limit", 95, 100),
    _writable("Velocity Limit", 258, 1023),
    _writable("Max Position Limit", 4095, 4095),
    _writable("Min Position Limit", 0, 0),
    _writable("Shutdown", 0, 0xFF, required=0x34, allowed=0x3C),
))

#: States in which the firmware takes register access (torque off).
TORQUE_OFF_STATES = ("IDLE", "FAULT")
#: What servo_read / servo_write may address: below this (the firmware's xm430::kServoAccessEnd,
#: the items up to Present Temperature, the last it reads).
SERVO_ACCESS_END = ct.PRESENT_TEMPERATURE + ct.BY_ADDR[ct.PRESENT_TEMPERATURE].size


class RobotBus:
    """The servos of the robot on ``port`` (context manager), through its firmware."""

    def __init__(self, port: str, *, timeout_s: float = 0.5):
        from pengu.link.session import connect
        from pengu.protocol import generated as g

        self.g = g
        self.port_name = port
        self._session = connect(port, timeout_s=timeout_s)
        self.client = self._session.__enter__()
        info = self.client.info
        #: The firmware's id map, Joint order.
        self.ids = tuple(int(i) for i in info.servo_ids)
        self.baud = 1_000_000  # the firmware's bus (firmware/src/arduino/dxl_bus.h)
        state = g.State(info.state).name if info.state in g.State._value2member_map_ else str(info.state)
        if state not in TORQUE_OFF_STATES:
            self.close()
            raise ServoError(f"the robot on {port} is {state}: the firmware reads and writes servo registers "
                             f"only with torque off ({' or '.join(TORQUE_OFF_STATES)}); `pengu gait relax` "
                             "(or `pengu gait stop`, then relax) first")

    def close(self) -> None:
        if self._session is not None:
            session, self._session = self._session, None
            session.__exit__(None, None, None)

    def __enter__(self) -> "RobotBus":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------ primitives
    def joint_of(self, dxl_id: int) -> int:
        if dxl_id not in self.ids:
            raise InvalidValue(f"servo id {dxl_id} is not in the robot's id map "
                               f"({', '.join(f'{j}={i}' for j, i in zip(JOINTS, self.ids))})")
        return self.ids.index(dxl_id)

    def _request(self, msg, dxl_id: int, what: str):
        """The servo_reg answering msg; the firmware's refusal as one ServoError line."""
        try:
            return self.client.servo_access(msg)
        except Nacked as exc:
            if "BAD_STATE" in str(exc):
                raise ServoError(f"servo {dxl_id}, {what}: refused, the robot is not idle (the firmware reads "
                                 "and writes servo registers only with torque off, IDLE or FAULT): "
                                 "`pengu gait relax` first") from exc
            raise ServoError(f"servo {dxl_id}, {what}: {exc}") from exc

    def _access(self, msg, dxl_id: int, what: str):
        g = self.g
        reg = self._request(msg, dxl_id, what)
        if reg.result == g.ServoResult.TIMEOUT:
            raise LinkTimeout(f"servo {dxl_id} did not answer the robot's firmware ({what}) on {self.port_name}: "
                              "check its power and cable (`pengu info` shows which servos it found)")
        if reg.result == g.ServoResult.TORQUE_ON:
            raise ServoError(f"servo {dxl_id}, {what}: not written, its Torque Enable(64) is 1 (the firmware "
                             "writes only with torque off)")
        if reg.result != g.ServoResult.OK:
            raise ServoError(f"servo {dxl_id}, {what}: {g.ServoResult(reg.result).name} on the robot's bus "
                             f"(status error 0x{reg.servo_error:02X})")
        return reg

    def ping(self, dxl_id: int) -> int | None:
        """The Model Number, or None when the servo does not answer the firmware."""
        g = self.g
        reg = self._request(g.ServoRead(joint=g.Joint(self.joint_of(dxl_id)), addr=0, size=2), dxl_id, "ping")
        if reg.result == g.ServoResult.TIMEOUT:
            return None
        if reg.result != g.ServoResult.OK:
            raise ServoError(f"servo {dxl_id}, ping: {g.ServoResult(reg.result).name} on the robot's bus")
        return int(reg.value)

    def read(self, dxl_id: int, addr: int, size: int, what: str) -> int:
        if size not in (1, 2, 4) or not 0 <= addr <= SERVO_ACCESS_END - size:
            raise InvalidValue(f"{what}: {size} bytes at address {addr} (size 1, 2 or 4 inside 0..{SERVO_ACCESS_END - 1})")
        g = self.g
        reg = self._access(g.ServoRead(joint=g.Joint(self.joint_of(dxl_id)), addr=addr, size=size), dxl_id, what)
        value = int(reg.value)
        if size == 4 and value >= 1 << 31:
            value -= 1 << 32
        return value

    def write(self, dxl_id: int, addr: int, size: int, value: int, what: str) -> None:
        item = WRITABLE.get(addr)
        if item is None:
            raise InvalidValue(f"servo {dxl_id}, {what}: address {addr} is not written through the robot "
                               f"(only {', '.join(f'{w.name} ({a})' for a, w in WRITABLE.items())}); "
                               "use a U2D2 for the others")
        raw = value & ((1 << (8 * size)) - 1)
        if size != item.size or not item.ok(raw):
            raise InvalidValue(f"servo {dxl_id}, {what}: {raw} ({size} B) is not what the firmware writes to "
                               f"{item.name} ({addr}): allowed {item.allowed_text()} ({item.size} B)")
        g = self.g
        self._access(g.ServoWrite(joint=g.Joint(self.joint_of(dxl_id)), addr=addr, size=size, value=raw),
                     dxl_id, what)

    def torque(self, dxl_id: int, on: bool) -> None:
        """The robot's torque is the firmware's: it is off in IDLE and FAULT, and a servo whose
        Torque Enable still reads 1 is refused rather than switched from here."""
        raise ServoError(f"servo {dxl_id}: Torque Enable(64) is 1 although the robot is idle; the firmware "
                         "writes no EEPROM item then: `pengu gait estop`, `pengu gait clear-fault`, "
                         "then check again (or use a U2D2)")


__all__ = ["RobotBus", "WRITABLE", "Writable"]
