"""Dynamixel set-up tools over ROBOTIS ``dynamixel-sdk`` (Protocol 2.0), for a
U2D2-style USB adapter wired to the servos (not through the robot's board).

Control-table addresses of the XM430-W350-T (ROBOTIS e-Manual): ID 7, Baud
Rate 8, Return Delay Time 9 (1 B, 2 µs), Operating Mode 11 (EEPROM, torque
must be off), Torque Enable 64, Hardware Error Status 70, Present Position
132 (4 B, signed), Present Input Voltage 144 (2 B, 0.1 V), Present
Temperature 146 (1 B, °C).

Return Delay Time: a servo waits this long before each status packet. The
factory value 250 (500 µs) costs 5 x 0.5 ms = 2.5 ms per sync read of the
robot's five servos, more than the 2.2 ms of bytes that one read and one
write of goals put on the wire at 1 Mbps, in a 10 ms control tick.
``RETURN_DELAY_US`` (20 µs, the value the firmware also sets at configure)
keeps the five waits at 0.1 ms and still gives the host's half-duplex
transceiver time to turn round after its last byte.
"""
from __future__ import annotations

from dataclasses import dataclass

from pengu.errors import InvalidValue, LinkTimeout, PortError, ServoError
# the addresses, codes and units: the XM430 description (protocol/xm430.toml, generated)
from pengu.servo.xm430.control_table import BAUD_CODES as CODES_BY_BAUD_RATE
from pengu.servo.xm430.control_table import BAUD_RATE, BY_ADDR, ID, PRESENT_POSITION, RETURN_DELAY_TIME, TORQUE_ENABLE
from pengu.servo.xm430.control_table import BAUD_RATES as BAUD_RATES_BY_CODE
from pengu.servo.xm430.control_table import MODEL_NAME, MODEL_NUMBER_XM430_W350, RETURN_DELAY_UNIT_S

BROADCAST_ID = 0xFE
#: Return Delay Time the robot's servos get (µs); register unit 2 µs, range 0..254.
RETURN_DELAY_US = 20
RETURN_DELAY_UNIT_US = round(RETURN_DELAY_UNIT_S * 1e6)
RETURN_DELAY_MAX_US = BY_ADDR[RETURN_DELAY_TIME].hi * RETURN_DELAY_UNIT_US

#: Baud Rate register value -> bits per second (XM430 e-Manual, addr 8), and back: the control table's
BAUD_CODES = BAUD_RATES_BY_CODE
BAUD_BY_RATE = CODES_BY_BAUD_RATE
#: Rates `scan` tries by default: the factory default first, then the firmware's.
SCAN_BAUDS = (57600, 1_000_000, 115200, 2_000_000, 3_000_000, 4_000_000, 9600)
#: Model Number (addr 0) -> name, for the servos a Pengu builder meets.
MODELS = {MODEL_NUMBER_XM430_W350: MODEL_NAME, 1030: "XM430-W210", 1060: "XL430-W250", 1080: "XC430-W150",
          1070: "XC430-W240", 1120: "XM540-W270", 1110: "XM540-W150", 1200: "XL330-M288",
          1190: "XL330-M077"}


@dataclass(frozen=True)
class Found:
    id: int
    baud: int
    model_number: int
    firmware: int

    @property
    def model(self) -> str:
        return MODELS.get(self.model_number, f"model {self.model_number}")


class Bus:
    """One adapter port at one baud rate (context manager)."""

    def __init__(self, port: str, baud: int = 57600):
        import dynamixel_sdk as sdk

        if baud not in BAUD_BY_RATE and baud not in (38400, 230400, 460800, 500000, 576000,
                                                      921600, 1152000, 2500000, 3500000):
            raise InvalidValue(f"baud {baud} is not a Dynamixel rate ({', '.join(map(str, BAUD_CODES.values()))})")
        self.port_name = port
        self.sdk = sdk
        self.port = sdk.PortHandler(port)
        self.packet = sdk.PacketHandler(2.0)
        self.baud = baud
        try:
            ok = self.port.openPort() and self.port.setBaudRate(baud)
        except Exception as exc:  # pyserial's SerialException, OSError
            from pengu.link.transport import _describe_os_error

            raise PortError(_describe_os_error(port, exc)) from exc
        if not ok:
            raise PortError(f"cannot open {port} at {baud} baud")

    def set_baud(self, baud: int) -> None:
        if not self.port.setBaudRate(baud):
            raise PortError(f"{self.port_name} does not support {baud} baud")
        self.baud = baud

    def close(self) -> None:
        try:
            self.port.closePort()
        except Exception:
            pass

    def __enter__(self) -> "Bus":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------ primitives
    def _check(self, what: str, dxl_id: int, result: int, error: int) -> None:
        if result != self.sdk.COMM_SUCCESS:
            if result == self.sdk.COMM_RX_TIMEOUT:
                raise LinkTimeout(f"servo {dxl_id} did not answer ({what}) at {self.baud} baud on "
                                  f"{self.port_name}: check power, wiring and `pengu servo scan`")
            raise ServoError(f"servo {dxl_id}, {what}: {self.packet.getTxRxResult(result)}")
        if error & 0x7F:
            raise ServoError(f"servo {dxl_id}, {what}: {self.packet.getRxPacketError(error)}")

    def ping(self, dxl_id: int) -> int | None:
        model, result, _ = self.packet.ping(self.port, dxl_id)
        return model if result == self.sdk.COMM_SUCCESS else None

    def broadcast_ping(self) -> dict[int, tuple[int, int]]:
        data, result = self.packet.broadcastPing(self.port)
        return dict(data) if result == self.sdk.COMM_SUCCESS else {}

    def read(self, dxl_id: int, addr: int, size: int, what: str) -> int:
        fn = {1: self.packet.read1ByteTxRx, 2: self.packet.read2ByteTxRx, 4: self.packet.read4ByteTxRx}[size]
        value, result, error = fn(self.port, dxl_id, addr)
        self._check(what, dxl_id, result, error)
        if size == 4 and value >= 1 << 31:
            value -= 1 << 32
        return value

    def write(self, dxl_id: int, addr: int, size: int, value: int, what: str) -> None:
        fn = {1: self.packet.write1ByteTxRx, 2: self.packet.write2ByteTxRx, 4: self.packet.write4ByteTxRx}[size]
        result, error = fn(self.port, dxl_id, addr, value & ((1 << (8 * size)) - 1))
        self._check(what, dxl_id, result, error)

    # ------------------------------------------------------------ tools
    def present_position(self, dxl_id: int) -> int:
        return self.read(dxl_id, PRESENT_POSITION, BY_ADDR[PRESENT_POSITION].size, "read Present Position")

    def torque(self, dxl_id: int, on: bool) -> None:
        self.write(dxl_id, TORQUE_ENABLE, 1, int(on), "write Torque Enable")

    def set_id(self, old: int, new: int) -> None:
        lo, hi = BY_ADDR[ID].lo, BY_ADDR[ID].hi
        if not lo <= new <= hi:
            raise InvalidValue(f"new id {new} outside {lo}..{hi}")
        if old == new:
            return
        if self.ping(new) is not None:
            raise ServoError(f"id {new} is already taken on this bus: give that servo another id first")
        self.torque(old, False)  # EEPROM is writable only with torque off
        self.write(old, ID, 1, new, "write ID")
        if self.ping(new) is None:
            raise ServoError(f"servo {old} took the write but does not answer as id {new}")

    def set_servo_baud(self, dxl_id: int, baud: int) -> None:
        if baud not in BAUD_BY_RATE:
            raise InvalidValue(f"baud {baud} is not an XM430 rate (one of "
                               f"{', '.join(str(b) for b in BAUD_CODES.values())})")
        self.torque(dxl_id, False)
        self.write(dxl_id, BAUD_RATE, 1, BAUD_BY_RATE[baud], "write Baud Rate")
        old = self.baud
        self.set_baud(baud)
        try:
            if self.ping(dxl_id) is None:
                raise ServoError(f"servo {dxl_id} does not answer at {baud} baud after the change")
        finally:
            self.set_baud(old)

    def return_delay_us(self, dxl_id: int) -> int:
        return self.read(dxl_id, RETURN_DELAY_TIME, 1, "read Return Delay Time") * RETURN_DELAY_UNIT_US

    def set_return_delay(self, dxl_id: int, delay_us: int = RETURN_DELAY_US) -> None:
        """Return Delay Time (EEPROM, so torque goes off first), read back."""
        if not 0 <= delay_us <= RETURN_DELAY_MAX_US or delay_us % RETURN_DELAY_UNIT_US:
            raise InvalidValue(f"return delay {delay_us} µs: an even number of µs in 0..{RETURN_DELAY_MAX_US}")
        self.torque(dxl_id, False)
        self.write(dxl_id, RETURN_DELAY_TIME, 1, delay_us // RETURN_DELAY_UNIT_US, "write Return Delay Time")
        got = self.return_delay_us(dxl_id)
        if got != delay_us:
            raise ServoError(f"servo {dxl_id} took Return Delay Time {delay_us} µs but reads back {got} µs")


def scan(port: str, bauds: tuple[int, ...] = SCAN_BAUDS, ids: range | None = None) -> list[Found]:
    """Every servo that answers, at each baud rate in ``bauds``.

    Uses a broadcast ping per rate (one packet, every servo answers), or a
    ping per id when ``ids`` is given.
    """
    found: list[Found] = []
    with Bus(port, bauds[0]) as bus:
        for baud in bauds:
            bus.set_baud(baud)
            if ids is None:
                for dxl_id, (model, fw) in sorted(bus.broadcast_ping().items()):
                    found.append(Found(dxl_id, baud, model, fw))
            else:
                for dxl_id in ids:
                    model = bus.ping(dxl_id)
                    if model is not None:
                        fw = bus.read(dxl_id, 6, 1, "read Firmware Version")
                        found.append(Found(dxl_id, baud, model, fw))
    return found
