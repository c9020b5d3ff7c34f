"""The XM430 control table has one Python description (pengu.servo.xm430.control_table, checked
against the e-Manual by test_xm430_emulator.py); the firmware's header (firmware/include/pengu/xm430.h)
and every Python user must agree with it: addresses, the present-values block, the hardware-error
bits and the model number."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from pengu.servo.xm430 import control_table as ct

ROOT = Path(__file__).resolve().parents[2]
HEADER = ROOT / "firmware" / "include" / "pengu" / "xm430.h"

#: the header's kAddr* constants -> the e-Manual item name in the Python table
ADDR_NAMES = {
    "kAddrModelNumber": "Model Number", "kAddrFirmwareVersion": "Firmware Version",
    "kAddrReturnDelayTime": "Return Delay Time", "kAddrDriveMode": "Drive Mode",
    "kAddrOperatingMode": "Operating Mode", "kAddrMinVoltageLimit": "Min Voltage Limit",
    "kAddrVelocityLimit": "Velocity Limit", "kAddrShutdown": "Shutdown", "kAddrTorqueEnable": "Torque Enable",
    "kAddrHardwareError": "Hardware Error Status", "kAddrBusWatchdog": "Bus Watchdog",
    "kAddrProfileVelocity": "Profile Velocity", "kAddrGoalPosition": "Goal Position",
}
PRESENT_OFFSETS = {"kOffCurrent": "Present Current", "kOffPosition": "Present Position",
                   "kOffVoltage": "Present Input Voltage", "kOffTemperature": "Present Temperature"}
HW_BITS = {"kHwInputVoltage": ct.HW_INPUT_VOLTAGE, "kHwOverheating": ct.HW_OVERHEATING,
           "kHwEncoder": ct.HW_MOTOR_ENCODER, "kHwElectricalShock": ct.HW_ELECTRICAL_SHOCK,
           "kHwOverload": ct.HW_OVERLOAD}


def header_constants(text: str) -> dict[str, str]:
    """name -> right-hand side of every ``constexpr <type> name = value;`` in a header."""
    return {m.group(1): m.group(2).strip() for m in re.finditer(r"constexpr\s+\w+\s+(k\w+)\s*=\s*([^;]+);", text)}


def _value(expr: str, known: dict[str, str]) -> int:
    """An integer constant expression of the header (literals, ``1u << n``, names, - and +)."""
    expr = re.sub(r"(\d+)u\b", r"\1", expr)
    for name in sorted(known, key=len, reverse=True):
        if name in expr:
            expr = expr.replace(name, f"({_value(known[name], known)})")
    if not re.fullmatch(r"[\d\s()+\-<x0-9a-fA-F]*", expr):
        raise ValueError(expr)
    return int(eval(expr))  # noqa: S307 (digits and operators only, checked above)


@pytest.fixture(scope="module")
def header():
    return header_constants(HEADER.read_text(encoding="utf-8"))


def test_the_header_addresses_are_the_tables(header):
    assert set(ADDR_NAMES) <= set(header), set(ADDR_NAMES) - set(header)
    for name, item in ADDR_NAMES.items():
        assert _value(header[name], header) == ct.BY_NAME[item].addr, name
    # every kAddr* of the header is checked here
    assert {n for n in header if n.startswith("kAddr")} == set(ADDR_NAMES) | {"kAddrPresentBlock"}


def test_the_present_block_covers_its_items(header):
    start, length = _value(header["kAddrPresentBlock"], header), _value(header["kPresentBlockLen"], header)
    for name, item in PRESENT_OFFSETS.items():
        it = ct.BY_NAME[item]
        assert start + _value(header[name], header) == it.addr, name
        assert it.end <= start + length, name


def test_the_hardware_error_bits_and_model_agree(header):
    for name, bit in HW_BITS.items():
        assert _value(header[name], header) == bit, name
    assert _value(header["kModelNumber"], header) == ct.MODEL_NUMBER_XM430_W350
    assert _value(header["kOpModePosition"], header) == ct.OP_POSITION


def test_a_planted_wrong_address_is_seen():
    planted = header_constants("constexpr uint16_t kAddrGoalPosition = 117;  // 4 B\n")
    assert _value(planted["kAddrGoalPosition"], planted) != ct.GOAL_POSITION
