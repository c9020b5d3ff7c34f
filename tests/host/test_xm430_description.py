"""The XM430 description (protocol/xm430.toml) is the one place of the servo's data-sheet facts:

- what it says is the e-Manual's: a few items, bits, codes and units checked by hand here
  against the XM430-W350 e-Manual ("Control Table", the item sections);
- the C++ header the firmware compiles (xm430_gen.h) and the Python module the host, the
  emulator and the simulation import hold the same table (both are generated; `pengu protocol
  check` keeps them fresh, tests/protocol/test_proto_check.py shows it sees a planted change);
- the firmware's hand-written present block (xm430.h) covers the items it decodes;
- the loader refuses a broken description with one line naming the place and the value.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from pengu.errors import XM430DescriptionError
from pengu.protocol.xm430 import XM430_PATH, load_xm430, parse_xm430
from pengu.servo.xm430 import control_table as ct
from pengu.servo.xm430 import generated as gen
from repo_files import code_sources, python_code

ROOT = Path(__file__).resolve().parents[2]
GEN_HEADER = ROOT / "firmware" / "include" / "pengu" / "xm430_gen.h"
HEADER = ROOT / "firmware" / "include" / "pengu" / "xm430.h"
TEXT = XM430_PATH.read_text(encoding="utf-8")

#: (e-Manual name, address, size, access, signed), copied by hand from the e-Manual's control table.
DATA_SHEET = [
    ("Model Number", 0, 2, "R", False), ("Firmware Version", 6, 1, "R", False), ("ID", 7, 1, "RW", False),
    ("Baud Rate", 8, 1, "RW", False), ("Return Delay Time", 9, 1, "RW", False),
    ("Operating Mode", 11, 1, "RW", False), ("Velocity Limit", 44, 4, "RW", False),
    ("Shutdown", 63, 1, "RW", False), ("Torque Enable", 64, 1, "RW", False),
    ("Hardware Error Status", 70, 1, "R", False), ("Bus Watchdog", 98, 1, "RW", False),
    ("Profile Velocity", 112, 4, "RW", False), ("Goal Position", 116, 4, "RW", True),
    ("Present Current", 126, 2, "R", True), ("Present Velocity", 128, 4, "R", True),
    ("Present Position", 132, 4, "R", True), ("Present Input Voltage", 144, 2, "R", False),
    ("Present Temperature", 146, 1, "R", False),
]


def header_constants(text: str) -> dict[str, str]:
    """name -> right-hand side of every ``constexpr <type> name = value;`` in a header."""
    return {m.group(1): m.group(2).strip() for m in re.finditer(r"constexpr\s+\w+\s+(k\w+)\s*=\s*([^;]+);", text)}


def _value(expr: str, known: dict[str, str]) -> int:
    """An integer constant expression of the headers (literals, ``1u << n``, names, + and -)."""
    expr = re.sub(r"(\d+)u\b", r"\1", expr)
    for name in sorted(known, key=len, reverse=True):
        if re.search(rf"\b{name}\b", expr):
            expr = re.sub(rf"\b{name}\b", f"({_value(known[name], known)})", expr)
    if not re.fullmatch(r"[\d\s()+\-<x0-9a-fA-F]*", expr):
        raise ValueError(expr)
    return int(eval(expr))  # noqa: S307 (digits and operators only, checked above)


@pytest.fixture(scope="module")
def header() -> dict[str, str]:
    known = header_constants(GEN_HEADER.read_text(encoding="utf-8"))
    known.update(header_constants(HEADER.read_text(encoding="utf-8")))
    return known


@pytest.mark.parametrize("name, addr, size, access, signed", DATA_SHEET)
def test_the_description_says_what_the_e_manual_says(name, addr, size, access, signed):
    it = ct.BY_NAME[name]
    assert (it.addr, it.size, it.access, it.signed) == (addr, size, access, signed)


def test_the_data_sheet_values():
    d = load_xm430()
    assert d.model_number == ct.MODEL_NUMBER_XM430_W350 == 1020
    assert (d.eeprom_end, d.table_size) == (64, 662)
    assert ct.BY_NAME["Operating Mode"].initial == ct.OP_POSITION == 3
    assert ct.OPERATING_MODES == (0, 1, 3, 4, 5, 16)
    assert ct.BY_NAME["Return Delay Time"].initial == 250 and ct.RETURN_DELAY_UNIT_S == 2e-6   # 500 us
    assert ct.BY_NAME["Shutdown"].initial == 0x34
    assert (ct.BY_NAME["Goal Position"].lo, ct.BY_NAME["Goal Position"].hi) == (-1_048_575, 1_048_575)
    assert (ct.BY_NAME["Min Voltage Limit"].lo, ct.BY_NAME["Max Voltage Limit"].hi) == (95, 160)
    assert (ct.HW_INPUT_VOLTAGE, ct.HW_OVERHEATING, ct.HW_MOTOR_ENCODER, ct.HW_ELECTRICAL_SHOCK,
            ct.HW_OVERLOAD) == (0x01, 0x04, 0x08, 0x10, 0x20)
    assert ct.STATUS_ALERT == 0x80 and ct.BUS_WATCHDOG_TRIPPED == 0xFF
    assert (ct.BAUD_RATES[1], ct.BAUD_RATES[3], ct.BAUD_RATES[7]) == (57_600, 1_000_000, 4_500_000)
    assert (ct.PULSES_PER_REV, ct.CENTER_TICK, ct.MAX_TICK) == (4096, 2048, 4095)
    assert (ct.VELOCITY_UNIT_RPM, ct.ACCELERATION_UNIT_RPM2, ct.CURRENT_UNIT_A, ct.VOLTAGE_UNIT_V) == \
        (0.229, 214.577, 0.00269, 0.1)
    assert (ct.RATED_SUPPLY_MIN_V, ct.RATED_SUPPLY_MAX_V) == (10.0, 14.8)
    # the indirect blocks: Indirect Address 1 at 168, Indirect Data 1 at 224, 29 at 578 / 634, 56 ends at 661
    assert ct.BY_NAME["Indirect Address 1"].addr == 168 and ct.BY_NAME["Indirect Data 1"].addr == 224
    assert ct.BY_NAME["Indirect Address 29"].addr == 578 and ct.BY_NAME["Indirect Data 56"].addr == 661


def test_the_emulator_takes_every_item_from_the_description():
    d = load_xm430()
    plain = [it for it in ct.ITEMS if it.key]
    assert [(it.addr, it.size, it.name, it.access, it.lo, it.hi, it.signed) for it in plain] == \
        [(it.addr, it.size, it.name, it.access, it.lo, it.hi, it.signed) for it in d.items]
    # an initial value the e-Manual leaves open ("-") is the emulator's: 0, or the firmware version it claims
    for it, row in zip(plain, d.items):
        want = row.initial if row.initial is not None else (
            ct.DEFAULT_FIRMWARE_VERSION if it.name == "Firmware Version" else 0)
        assert it.initial == want, it.name
    assert len(ct.ITEMS) == len(d.items) + 2 * d.indirect_per_block * len(d.indirect_blocks)


def test_the_firmware_header_holds_the_same_table(header):
    for it in load_xm430().items:
        camel = "".join(p.capitalize() for p in it.key.split("_"))
        assert _value(header[f"kAddr{camel}"], header) == it.addr == getattr(gen, it.key.upper()), it.name
        assert _value(header[f"kSize{camel}"], header) == it.size, it.name
    for key, bit in [("InputVoltage", ct.HW_INPUT_VOLTAGE), ("Overheating", ct.HW_OVERHEATING),
                     ("MotorEncoder", ct.HW_MOTOR_ENCODER), ("ElectricalShock", ct.HW_ELECTRICAL_SHOCK),
                     ("Overload", ct.HW_OVERLOAD)]:
        assert _value(header[f"kHw{key}"], header) == bit, key
    assert _value(header["kModelNumber"], header) == ct.MODEL_NUMBER_XM430_W350
    assert _value(header["kOpModePosition"], header) == ct.OP_POSITION
    assert _value(header["kStatusAlert"], header) == ct.STATUS_ALERT
    assert _value(header["kTicksPerRev"], header) == ct.PULSES_PER_REV
    assert _value(header["kCenterTick"], header) == ct.CENTER_TICK


def test_the_firmwares_present_block_covers_its_items(header):
    start, length = _value(header["kAddrPresentBlock"], header), _value(header["kPresentBlockLen"], header)
    assert (start, length) == (126, 21)
    for off, name in [("kOffCurrent", "Present Current"), ("kOffVelocity", "Present Velocity"),
                      ("kOffPosition", "Present Position"), ("kOffVoltage", "Present Input Voltage"),
                      ("kOffTemperature", "Present Temperature")]:
        it = ct.BY_NAME[name]
        assert start + _value(header[off], header) == it.addr, off
        assert it.end <= start + length, off
    assert _value(header["kServoAccessEnd"], header) == 147  # addr + size <= 147 (schema.toml, servo_read)


def test_a_planted_wrong_address_is_seen():
    planted = header_constants("constexpr uint16_t kAddrGoalPosition = 117;  // 4 B\n")
    assert _value(planted["kAddrGoalPosition"], planted) != ct.GOAL_POSITION


BAD = [
    # (what is replaced, by what, a piece of the one-line error)
    ('{ addr = 116, size = 4,', '{ addr = 116, size = 3,', "(Goal Position).size: 3 must be 1, 2 or 4"),
    ('{ addr = 132, size = 4,', '{ addr = 130, size = 4,', "130 overlaps or precedes Present Velocity (128..131)"),
    ('key = "torque_enable", name = "Torque Enable", access = "RW", initial = 0, min = 0, max = 1',
     'key = "torque_enable", name = "Torque Enable", access = "RW", initial = 2, min = 0, max = 1',
     "(Torque Enable).initial: 2 must be an integer in [0, 1]"),
    ('min = -885, max = 885, signed = true', 'min = -885, max = 885',
     "(Goal PWM).min: -885 must be an integer in [0, 65535]"),
    ('access = "R", initial = 0, doc = "the hardware-error bits"',
     'access = "R", initial = 0, min = 0, max = 1, doc = "the hardware-error bits"',
     "a read-only item has no write range"),
    ("overload = 5\n", "overload = 4\n", "[hardware_error].overload: bit 4 is already 'electrical_shock'"),
    ("pwm = 16\n", "pwm = 17\n", "[operating_mode].pwm: 17 must be an integer in [0, 16]"),
    ("bps = [9600, 57600,", "bps = [57600,", "7 codes but Baud Rate's range is [0, 7]"),
    ("{ address = 578, data = 634, first = 29 }", "{ address = 578, data = 634, first = 28 }",
     "[indirect].blocks[1].first: 28 must be 29"),
    ("{ address = 168, data = 224, first = 1 }", "{ address = 140, data = 224, first = 1 }",
     "Indirect Address 140 overlaps Position Trajectory"),
    ("pulses_per_rev = 4096", "pulses_per_rev = 4096\nticks = 1", "[units].ticks: unknown key"),
    ('key = "led",', 'key = "hw_led",', "'hw_led' is a name the generated module uses"),
    ('key = "led",', 'key = "moving",', "'moving' is already another item's"),
]


@pytest.mark.parametrize("old, new, message", BAD)
def test_a_broken_description_is_one_clear_error(old, new, message):
    assert TEXT.count(old) == 1, old
    with pytest.raises(XM430DescriptionError) as exc:
        parse_xm430(TEXT.replace(old, new))
    assert message in str(exc.value)
    assert str(exc.value).startswith("xm430.toml: ") and "\n" not in str(exc.value)


def test_the_real_file_loads_and_round_trips():
    assert parse_xm430(TEXT) == load_xm430()


# ---------------------------------------------------------------- no hand copies

#: Files that hold the description's values by design: the two generated from it.
GENERATED_FILES = {GEN_HEADER, ROOT / "host" / "pengu" / "servo" / "xm430" / "generated.py"}
#: An XM430 data-sheet value written as a literal in code (comments and prose strings are not code).
LITERAL_COPIES = {
    "the velocity unit 0.229 rev/min (VELOCITY_UNIT_RPM, units::kRpmPerVelocityUnit)": re.compile(r"(?<![\w.])0\.229(?!\d)"),
    "the current unit 2.69 mA (CURRENT_UNIT_A, units::kAmpPerCurrentUnit)": re.compile(r"(?<![\w.])(0\.00269|2\.69e-3)(?!\d)"),
    "the acceleration unit 214.577 rev/min^2 (ACCELERATION_UNIT_RPM2)": re.compile(r"(?<![\w.])214\.577(?!\d)"),
    "the model number 1020 (MODEL_NUMBER_XM430_W350, xm430::kModelNumber)": re.compile(r"(?<![\w.])1020(?!\d)"),
}
#: An address, tick unit or bit given a literal value in code.
PY_COPY = re.compile(r"^\s*(\w*(ADDR|PULSES_PER_REV|TICKS_PER_REV|CENTER_TICK|HW_[A-Z_]+)\w*)\s*(:[^=]*)?=\s*\d", re.M)
CPP_COPY = re.compile(r"\b(kAddr(?!Min\b|Max\b)\w+\s*=\s*\d|kTicksPerRev\s*=\s*\d|kCenterTick\s*=\s*\d|kHw\w+\s*=\s*(1u\s*<<\s*)?\d)")
CPP_TICKS = re.compile(r"(?<![\w.])(4096|2048)(\.0f?)?(?!\d)")


def cpp_code(source: str) -> str:
    """C++ source without // and /* */ comments and string literals."""
    source = re.sub(r"/\*.*?\*/", " ", source, flags=re.S)
    source = re.sub(r'"(\\.|[^"\\])*"', '""', source)
    return re.sub(r"//[^\n]*", "", source)


def xm430_copies(path: Path, text: str) -> list[str]:
    """The hand copies of an XM430 data-sheet value in one source file."""
    if path.suffix == ".py":
        code = python_code(text)
        found = [m.group(1) for m in PY_COPY.finditer(text)]
    else:
        code = cpp_code(text)
        found = [m.group(1) for m in CPP_COPY.finditer(code)] + [f"tick literal {m.group(0)}" for m in CPP_TICKS.finditer(code)]
    return found + [name for name, p in LITERAL_COPIES.items() if p.search(code)]


def test_no_hand_copy_of_an_xm430_value():
    bad = {str(p.relative_to(ROOT)): c for p in code_sources(GENERATED_FILES) if (c := xm430_copies(p, p.read_text(encoding="utf-8")))}
    assert not bad, f"hand copies of XM430 values (import pengu.servo.xm430 / include pengu/xm430.h instead): {bad}"


@pytest.mark.parametrize("name, text", [
    ("bus.py", "GOAL_ADDR = 116\n"),
    ("sensors.py", "TICKS_PER_REV = 4096  # XM430\n"),
    ("servo.py", "HW_OVERLOAD = 0x20\n"),
    ("session.py", "lsb = 0.00269\n"),
    ("server.py", "unit = 0.229 * 2 * math.pi / 60\n"),
    ("bus.py", "MODELS = {1020: 'XM430-W350'}\n"),
    ("units.h", "constexpr int32_t kTicksPerRev = 4096;\n"),
    ("xm430.h", "constexpr uint16_t kAddrGoalPosition = 116;\n"),
    ("xm430.h", "constexpr uint8_t kHwOverload = 1u << 5;\n"),
    ("harness.cpp", "const float r = (t - 2048) * (6.2831853f / 4096.0f);\n"),
])
def test_the_scan_sees_a_planted_copy(name, text):
    assert xm430_copies(Path(name), text)


@pytest.mark.parametrize("name, text", [
    ("port.py", "data = self.pty.read(4096, 0.02)\n"),  # a buffer size, not ticks
    ("servo.py", "# Unit conversions (0.229 rev/min, 4096 pulses/rev)\n"),
    ("units.h", "// servo angle 0 rad at tick 2048\nconstexpr float k = kRpmPerVelocityUnit * 2.0f;\n"),
])
def test_the_scan_leaves_comments_and_other_numbers(name, text):
    assert not xm430_copies(Path(name), text)
