"""DYNAMIXEL Protocol 2.0 framing: CRC-16, byte stuffing, packets, wire time.

Instruction packet (e-Manual, "Protocol 2.0", Instruction Packet)::

    FF FF FD 00 | ID | LEN_L LEN_H | INST | PARAM ... | CRC_L CRC_H

LEN counts INST, the (stuffed) parameters and the two CRC bytes. A status
packet has INST 0x55 and an ERR byte before its parameters. The CRC is the
DYNAMIXEL CRC-16: polynomial 0x8005, initial value 0, MSB first, no final
xor, over every byte from the first header byte to the last parameter (after
stuffing). Byte stuffing: inside INST..PARAMs, every ``FF FF FD`` gets an
extra ``FD`` ("Processing Order of Transmission").
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

from .generated import STATUS_ALERT

HEADER = b"\xff\xff\xfd\x00"
BROADCAST_ID = 0xFE

# Instructions (e-Manual, Protocol 2.0, "Instruction").
PING, READ, WRITE, REG_WRITE, ACTION, FACTORY_RESET, REBOOT, CLEAR = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x08, 0x10
STATUS = 0x55
SYNC_READ, SYNC_WRITE, BULK_READ, BULK_WRITE = 0x82, 0x83, 0x92, 0x93
FAST_SYNC_READ, FAST_BULK_READ = 0x8A, 0x9A

# Status packet error field: bit 7 Alert (protocol/xm430.toml, [status_error]), bits 0-6 an error number.
ALERT = STATUS_ALERT
ERR_RESULT_FAIL, ERR_INSTRUCTION, ERR_CRC = 0x01, 0x02, 0x03
ERR_DATA_RANGE, ERR_DATA_LENGTH, ERR_DATA_LIMIT, ERR_ACCESS = 0x04, 0x05, 0x06, 0x07

#: One byte on the wire: start bit, 8 data bits, stop bit (8N1).
BITS_PER_BYTE = 10


def _crc_table() -> list[int]:
    table = []
    for i in range(256):
        crc = i << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return table


_CRC_TABLE = _crc_table()


def crc16(data: bytes, crc: int = 0) -> int:
    """DYNAMIXEL CRC-16 (poly 0x8005, init 0, not reflected; = CRC-16/BUYPASS)."""
    for byte in data:
        crc = ((crc << 8) ^ _CRC_TABLE[((crc >> 8) ^ byte) & 0xFF]) & 0xFFFF
    return crc


def stuff(body: bytes) -> bytes:
    """Insert an 0xFD after every FF FF FD inside INST..PARAMs."""
    out = bytearray()
    for b in body:
        out.append(b)
        if len(out) >= 3 and out[-3:] == b"\xff\xff\xfd":
            out.append(0xFD)
    return bytes(out)


def unstuff(body: bytes) -> bytes:
    """Drop the 0xFD that follows each FF FF FD."""
    out = bytearray()
    i = 0
    while i < len(body):
        out.append(body[i])
        if out[-3:] == b"\xff\xff\xfd" and i + 1 < len(body) and body[i + 1] == 0xFD:
            i += 1
        i += 1
    return bytes(out)


def build(dxl_id: int, inst: int, params: bytes = b"") -> bytes:
    """One packet (instruction, or status when ``inst`` is STATUS and params start with ERR)."""
    body = stuff(bytes([inst]) + bytes(params))
    head = HEADER + bytes([dxl_id]) + struct.pack("<H", len(body) + 2)
    return head + body + struct.pack("<H", crc16(head + body))


def status(dxl_id: int, error: int, params: bytes = b"") -> bytes:
    return build(dxl_id, STATUS, bytes([error]) + bytes(params))


@dataclass(frozen=True)
class Packet:
    id: int
    inst: int
    params: bytes  # unstuffed; for a status packet, params[0] is ERR
    raw: bytes

    @property
    def error(self) -> int:
        return self.params[0] if self.inst == STATUS and self.params else 0

    @property
    def data(self) -> bytes:
        return self.params[1:] if self.inst == STATUS else self.params


class BadPacket(ValueError):
    """A framed packet whose CRC or length does not check.

    Internal to the emulator, not a PenguError: the emulated bus counts it as a
    CRC error and stays silent, as a real servo does, so it never reaches a user."""


def parse_one(raw: bytes) -> Packet:
    """One whole packet, header to CRC; BadPacket when it does not check."""
    if len(raw) < 10 or raw[:4] != HEADER:
        raise BadPacket("no header or too short")
    length = struct.unpack_from("<H", raw, 5)[0]
    if len(raw) != 7 + length or length < 3:
        raise BadPacket(f"length field {length} does not match {len(raw)} bytes")
    if crc16(raw[:-2]) != struct.unpack_from("<H", raw, len(raw) - 2)[0]:
        raise BadPacket("CRC mismatch")
    body = unstuff(raw[7:-2])
    return Packet(raw[4], body[0], body[1:], bytes(raw))


def split(stream: bytes) -> tuple[list[Packet], bytes, int]:
    """Every whole packet in ``stream`` -> (packets, unparsed tail, bad-CRC count).

    Looks for the header FF FF FD 00 (a stuffed FF FF FD FD inside a body is
    never a header because the reserved byte is 0x00), skips noise before it.
    """
    packets: list[Packet] = []
    bad = 0
    buf = bytes(stream)
    while True:
        start = buf.find(HEADER)
        if start < 0:
            return packets, buf[-3:] if len(buf) > 3 else buf, bad
        buf = buf[start:]
        if len(buf) < 7:
            return packets, buf, bad
        total = 7 + struct.unpack_from("<H", buf, 5)[0]
        if len(buf) < total:
            return packets, buf, bad
        try:
            packets.append(parse_one(buf[:total]))
            buf = buf[total:]
        except BadPacket:
            bad += 1
            buf = buf[1:]  # resynchronise on the next header


def wire_time_s(n_bytes: int, baud: int) -> float:
    """Seconds that ``n_bytes`` take on an 8N1 line at ``baud``."""
    return n_bytes * BITS_PER_BYTE / baud
