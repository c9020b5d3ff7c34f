"""The Dynamixel bus the servo tools' tests talk to: the XM430 emulator
(pengu.servo.xm430, written from the ROBOTIS e-Manual's control table and
"DYNAMIXEL Protocol 2.0", independently of dynamixel-sdk, and checked there
against the e-Manual's example packets) behind a pseudo-terminal, so that the
servo tools are tested against the specification and not against the SDK's
own idea of it. One emulator: this file only gives the tests their names.

Instruction packet: ``FF FF FD 00 | ID | LEN_L LEN_H | INST | PARAM… | CRC_L CRC_H``;
CRC-16/BUYPASS (check value 0xFEE8 for "123456789"); byte stuffing of
``FF FF FD`` inside INST..PARAMs. A servo answers only at its own baud rate
(read from the pseudo-terminal's termios, which the client side sets) and
applies ID / Baud Rate writes after sending its status packet.
"""
from __future__ import annotations

from pengu.servo.xm430.chain import XM430Chain
from pengu.servo.xm430.generated import CENTER_TICK
from pengu.servo.xm430.packets import build as packet  # noqa: F401 (the tests' name for it)
from pengu.servo.xm430.packets import crc16, stuff, unstuff  # noqa: F401
from pengu.servo.xm430.port import PtyBridge
from pengu.servo.xm430.servo import XM430

FACTORY_BAUD = 57600


def FakeServo(dxl_id: int, baud: int = FACTORY_BAUD, position: int = CENTER_TICK) -> XM430:  # noqa: N802 (a double's name)
    """One emulated XM430-W350 at id ``dxl_id`` and ``baud``, at Present Position ``position`` (ticks)."""
    return XM430(dxl_id, baud, position=position)


class FakeBus(PtyBridge):
    """The servos behind the master side of a pty; ``.port`` is the path, ``.servos`` the servos."""

    def __init__(self, servos: list[XM430]):
        chain = XM430Chain(ids=(), baud=FACTORY_BAUD)
        chain.servos = list(servos)
        super().__init__(chain)
        self.servos = chain.servos
