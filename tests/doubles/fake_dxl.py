"""A fake Dynamixel Protocol 2.0 bus on a pseudo-terminal, written from the
ROBOTIS Protocol 2.0 specification (e-Manual, "DYNAMIXEL Protocol 2.0"),
independently of dynamixel-sdk, so that the servo tools are tested against
the spec and not against the SDK's own idea of it.

Instruction packet: ``FF FF FD 00 | ID | LEN_L LEN_H | INST | PARAM… | CRC_L CRC_H``;
LEN counts INST + PARAMs + CRC. Status packet: INST = 0x55, then ERR, then
PARAMs. CRC-16 with polynomial 0x8005, initial value 0, not reflected
(CRC-16/BUYPASS; check value 0xFEE8 for "123456789"), over everything from
the first header byte to the last parameter. Byte stuffing: inside
INST..PARAMs, every ``FF FF FD`` is followed by an extra ``FD`` (LEN counts
it).

Each fake servo has a control table (XM430 addresses), answers only at its
own baud rate (read from the pseudo-terminal's termios, which the client side
sets), and applies ID / Baud Rate writes after sending its status packet, as
a real servo does.
"""
from __future__ import annotations

import os
import struct
import termios
import threading

from pengu.link.transport import open_pty
# CRC-16 and byte stuffing: the emulator's (checked there against the e-Manual's example packets)
from pengu.servo.xm430.packets import crc16, stuff, unstuff

HEADER = b"\xff\xff\xfd\x00"
INST_PING, INST_READ, INST_WRITE, INST_STATUS = 0x01, 0x02, 0x03, 0x55
ERR_INSTRUCTION, ERR_CRC, ERR_ACCESS = 0x02, 0x03, 0x07
BROADCAST = 0xFE
BAUD_CODES = {0: 9600, 1: 57600, 2: 115200, 3: 1_000_000, 4: 2_000_000, 5: 3_000_000, 6: 4_000_000}
_TERMIOS_BAUD = {getattr(termios, f"B{b}"): b for b in BAUD_CODES.values() if hasattr(termios, f"B{b}")}


def packet(dxl_id: int, inst: int, params: bytes) -> bytes:
    body = stuff(bytes([inst]) + params)
    head = HEADER + bytes([dxl_id]) + struct.pack("<H", len(body) + 2)
    crc = crc16(head + body)
    return head + body + struct.pack("<H", crc)


class FakeServo:
    def __init__(self, dxl_id: int, baud: int = 57600, model: int = 1020, firmware: int = 48,
                 position: int = 2048):
        self.table = bytearray(147)
        struct.pack_into("<H", self.table, 0, model)
        self.table[6] = firmware
        self.table[7] = dxl_id
        self.table[8] = {v: k for k, v in BAUD_CODES.items()}[baud]
        self.table[11] = 3
        struct.pack_into("<i", self.table, 132, position)
        struct.pack_into("<H", self.table, 144, 74)
        self.table[146] = 31

    @property
    def id(self) -> int:
        return self.table[7]

    @property
    def baud(self) -> int:
        return BAUD_CODES[self.table[8]]

    @property
    def position(self) -> int:
        return struct.unpack_from("<i", self.table, 132)[0]

    @position.setter
    def position(self, tick: int) -> None:
        struct.pack_into("<i", self.table, 132, tick)

    def status(self, error: int = 0, params: bytes = b"") -> bytes:
        return packet(self.id, INST_STATUS, bytes([error]) + params)

    def handle(self, inst: int, params: bytes) -> tuple[bytes, bytes | None]:
        """(status packet, pending table write applied after sending it)."""
        if inst == INST_PING:
            return self.status(0, bytes(self.table[0:2]) + bytes([self.table[6]])), None
        if inst == INST_READ and len(params) == 4:
            addr, n = struct.unpack("<HH", params)
            if addr + n > len(self.table):
                return self.status(ERR_ACCESS), None
            return self.status(0, bytes(self.table[addr:addr + n])), None
        if inst == INST_WRITE and len(params) >= 3:
            addr = struct.unpack_from("<H", params)[0]
            data = params[2:]
            if addr + len(data) > len(self.table):
                return self.status(ERR_ACCESS), None
            eeprom = addr < 64
            if eeprom and self.table[64]:
                return self.status(ERR_ACCESS), None  # EEPROM locked while torque is on
            return self.status(0), struct.pack("<H", addr) + data
        return self.status(ERR_INSTRUCTION), None


class FakeBus:
    """Fake servos behind the master side of a pty; ``.port`` is the path."""

    def __init__(self, servos: list[FakeServo]):
        self.servos = servos
        self.pty = open_pty()
        self.port = self.pty.slave_path
        self.packets_seen = 0
        self.crc_errors = 0
        self._stop = threading.Event()
        self._buf = bytearray()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _baud(self) -> int | None:
        try:
            return _TERMIOS_BAUD.get(termios.tcgetattr(self.pty.master_fd)[4])
        except termios.error:
            return None

    def _send(self, data: bytes) -> None:
        os.write(self.pty.master_fd, data)

    def _run(self) -> None:
        while not self._stop.is_set():
            data = self.pty.read(4096, 0.02)
            if data:
                self._buf += data
                self._parse()

    def _parse(self) -> None:
        while True:
            start = self._buf.find(HEADER)
            if start < 0:
                del self._buf[:-3]
                return
            del self._buf[:start]
            if len(self._buf) < 7:
                return
            length = struct.unpack_from("<H", self._buf, 5)[0]
            total = 7 + length
            if len(self._buf) < total:
                return
            pkt = bytes(self._buf[:total])
            del self._buf[:total]
            if crc16(pkt[:-2]) != struct.unpack_from("<H", pkt, total - 2)[0]:
                self.crc_errors += 1
                continue
            self.packets_seen += 1
            self._dispatch(pkt[4], unstuff(pkt[7:-2]))

    def _dispatch(self, dxl_id: int, body: bytes) -> None:
        inst, params = body[0], body[1:]
        baud = self._baud()
        here = [s for s in self.servos if s.baud == baud and (dxl_id in (s.id, BROADCAST))]
        for servo in sorted(here, key=lambda s: s.id):
            reply, pending = servo.handle(inst, params)
            if dxl_id == BROADCAST and inst != INST_PING:
                reply = b""  # only ping answers a broadcast
            if reply:
                self._send(reply)
            if pending is not None:
                addr = struct.unpack_from("<H", pending)[0]
                servo.table[addr:addr + len(pending) - 2] = pending[2:]

    def close(self) -> None:
        self._stop.set()
        self._thread.join(1.0)
        self.pty.close()

    def __enter__(self) -> "FakeBus":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
