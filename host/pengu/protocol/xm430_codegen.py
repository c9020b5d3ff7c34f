"""The XM430 description (protocol/xm430.toml) -> C++ header and Python module.

Called by :func:`pengu.protocol.codegen.generate`, so ``pengu protocol gen``
writes these files and ``pengu protocol check`` names each one that is stale,
like the wire code and the robot constants. Deterministic: the same input
gives the same bytes.

Generated:
    firmware/include/pengu/xm430_gen.h       namespace xm430: every item's kAddr*/kSize*, the bits, the
                                             baud codes, the operating modes, the rated supply; namespace
                                             units: the register units (pengu/units.h converts with them)
    host/pengu/servo/xm430/generated.py      the same for the host, the emulator and the simulation

A float is written as Python's repr (with an ``f`` in C++), so each number
is the one the file declares.
"""
from __future__ import annotations

from pengu.protocol.schema import const_camel
from pengu.protocol.xm430 import XM430, Item

HEADER_LINE = "generated from protocol/xm430.toml — do not edit"
CPP_HEADER = "firmware/include/pengu/xm430_gen.h"
PY_MODULE = "host/pengu/servo/xm430/generated.py"

#: [units] key -> the C++ name in namespace pengu::units (the names units.h has always used).
CPP_UNITS = {
    "pulses_per_rev": "kTicksPerRev",
    "velocity_unit_rpm": "kRpmPerVelocityUnit",
    "acceleration_unit_rpm2": "kRpm2PerAccelerationUnit",
    "current_unit_a": "kAmpPerCurrentUnit",
    "voltage_unit_v": "kVoltPerVoltageUnit",
    "return_delay_unit_s": "kSecondsPerReturnDelayUnit",
    "bus_watchdog_unit_s": "kSecondsPerBusWatchdogUnit",
}


def _f(v: float) -> str:
    r = repr(float(v))
    return (r if ("." in r or "e" in r) else r + ".0") + "f"


def _camel(key: str) -> str:
    return const_camel(key)[1:]


def _note(it: Item) -> str:
    """The item's comment: access, range, initial value, the e-Manual's note."""
    parts = [f"{it.size} B", it.access]
    if it.signed:
        parts.append("signed")
    if it.lo is not None:
        parts.append(f"{it.lo} ~ {it.hi}")
    if it.initial is not None:
        parts.append(f"initial {it.initial}")
    text = f"{it.name}: " + ", ".join(parts)
    return f"{text}; {it.doc}" if it.doc else text


def max_tick(d: XM430) -> int:
    """The largest Goal Position tick in position mode: Max Position Limit's range."""
    return d.item("max_position_limit").hi


# ---------------------------------------------------------------- C++


def gen_cpp(d: XM430) -> str:
    o: list[str] = []
    w = o.append
    w(f"// {HEADER_LINE}")
    w("// Regenerate with `pengu protocol gen`; `pengu protocol check` fails when this is stale.")
    w("//")
    w(f"// The {d.model_name}'s control table, bits and units (ROBOTIS e-Manual, {d.model_name},")
    w("// \"Control Table\"; Protocol 2.0, \"Status Packet\"), in raw register units.")
    w("// pengu/xm430.h adds what the firmware does with them; pengu/units.h converts units.")
    w("#pragma once")
    w("#include <cstdint>")
    w("")
    w("namespace pengu {")
    w("namespace xm430 {")
    w("")
    w(f"constexpr uint16_t kModelNumber = {d.model_number};  // {d.model_name} (Model Number, addr 0)")
    w(f"constexpr uint16_t kEepromEnd = {d.eeprom_end};  // below: EEPROM, written with torque off only")
    w(f"constexpr uint16_t kTableSize = {d.table_size};  // one past the last address")
    w("")
    w("// Every item: address and size (bytes).")
    area = ""
    for it in d.items:
        if area != ("RAM" if it.addr >= d.eeprom_end else "EEPROM"):
            area = "RAM" if it.addr >= d.eeprom_end else "EEPROM"
            w(f"// {area}")
        w(f"constexpr uint16_t kAddr{_camel(it.key)} = {it.addr};  // {_note(it)}")
        w(f"constexpr uint8_t kSize{_camel(it.key)} = {it.size};")
    w("")
    w("// Indirect Address n (2 B) and Indirect Data n (1 B): blocks of kIndirectPerBlock.")
    w(f"constexpr uint8_t kIndirectPerBlock = {d.indirect_per_block};")
    for b in d.indirect_blocks:
        w(f"constexpr uint16_t kAddrIndirectAddress{b.first} = {b.address};")
        w(f"constexpr uint16_t kAddrIndirectData{b.first} = {b.data};")
    w("")
    w("// Hardware Error Status (addr 70) and Shutdown (addr 63) bits.")
    for k, bit in d.hardware_error_bits:
        w(f"constexpr uint8_t kHw{_camel(k)} = 1u << {bit};")
    w("// Status packet Error field: the Alert bit, set while Hardware Error Status is not 0.")
    w(f"constexpr uint8_t kStatusAlert = 1u << {d.alert_bit};")
    w(f"constexpr uint8_t kBusWatchdogTripped = 0x{d.bus_watchdog_tripped:02X};  // Bus Watchdog once tripped (-1)")
    w("")
    w("// Baud Rate (addr 8): bits per second of each code.")
    w(f"constexpr int kNumBaudRates = {len(d.baud_rates_bps)};")
    w("constexpr uint32_t kBaudRateBps[kNumBaudRates] = {" + ", ".join(f"{b}u" for b in d.baud_rates_bps) + "};")
    w("// Operating Mode (addr 11) values.")
    for k, v in d.operating_modes:
        w(f"constexpr uint8_t kOpMode{_camel(k)} = {v};")
    w("")
    w("// Rated input voltage (V).")
    w(f"constexpr float kRatedMinV = {_f(d.rated_supply_min_v)};")
    w(f"constexpr float kRatedMaxV = {_f(d.rated_supply_max_v)};")
    w("")
    w("}  // namespace xm430")
    w("")
    w("namespace units {")
    w("")
    w("// The register units; pengu/units.h converts with them.")
    ppr = d.units["pulses_per_rev"]
    w(f"constexpr int32_t kTicksPerRev = {ppr};  // Present / Goal Position pulses per revolution")
    w(f"constexpr int32_t kCenterTick = {ppr // 2};  // half a turn: servo angle 0 rad (horn centred)")
    w(f"constexpr int32_t kMaxTick = {max_tick(d)};  // position mode range 0 .. Max Position Limit's max")
    for k in CPP_UNITS:
        if k != "pulses_per_rev":
            w(f"constexpr float {CPP_UNITS[k]} = {_f(d.units[k])};  // [units] {k}")
    w("")
    w("}  // namespace units")
    w("}  // namespace pengu")
    return "\n".join(o) + "\n"


# ---------------------------------------------------------------- Python


def gen_py(d: XM430) -> str:
    o: list[str] = []
    w = o.append
    w(f"# {HEADER_LINE}")
    w(f'"""The {d.model_name}\'s control table, bits and units (generated from protocol/xm430.toml,')
    w(f'ROBOTIS e-Manual, {d.model_name}, "Control Table"). The firmware core has the same in')
    w("pengu/xm430_gen.h; the emulator's view of them is pengu.servo.xm430.control_table.")
    w("")
    w("Regenerate with `pengu protocol gen`; `pengu protocol check` fails when stale.")
    w('"""')
    w("# fmt: off")
    w("from __future__ import annotations")
    w("")
    w(f"MODEL_NAME = {d.model_name!r}")
    w(f"MODEL_NUMBER_{d.model_key.upper()} = {d.model_number}")
    w(f"EEPROM_END = {d.eeprom_end}  # addresses below are EEPROM")
    w(f"TABLE_SIZE = {d.table_size}  # one past the last address")
    w("")
    w("#: (addr, size, key, name, access, initial, lo, hi, signed, doc) of every item, by address:")
    w("#: initial None where the e-Manual gives \"-\"; lo, hi (the write range) None when read-only.")
    w("ITEM_ROWS: tuple[tuple, ...] = (")
    for it in d.items:
        w(f"    ({it.addr}, {it.size}, {it.key!r}, {it.name!r}, {it.access!r}, {it.initial!r}, {it.lo!r}, "
          f"{it.hi!r}, {it.signed!r}, {it.doc!r}),")
    w(")")
    w("")
    w("# The address of each item.")
    for it in d.items:
        w(f"{it.key.upper()} = {it.addr}")
    w("")
    w("#: (Indirect Address n, Indirect Data n, first n) of each block, and the items per block.")
    w("INDIRECT_BLOCKS: tuple[tuple[int, int, int], ...] = ("
      + "".join(f"({b.address}, {b.data}, {b.first})," + ("" if i == len(d.indirect_blocks) - 1 else " ")
                for i, b in enumerate(d.indirect_blocks)) + ")")
    w(f"INDIRECT_PER_BLOCK = {d.indirect_per_block}")
    w("")
    w("# Hardware Error Status(70) / Shutdown(63) bits.")
    for k, bit in d.hardware_error_bits:
        w(f"HW_{k.upper()} = 0x{1 << bit:02X}")
    w("HW_BITS: dict[int, str] = {" + ", ".join(f"HW_{k.upper()}: {k.replace('_', ' ')!r}"
                                                  for k, _ in d.hardware_error_bits) + "}")
    w("#: Status packet Error field: the Alert bit, set while Hardware Error Status is not 0.")
    w(f"STATUS_ALERT = 0x{1 << d.alert_bit:02X}")
    w(f"BUS_WATCHDOG_TRIPPED = 0x{d.bus_watchdog_tripped:02X}  # Bus Watchdog once tripped (-1)")
    w("")
    w("#: Baud Rate(8) code -> bits per second.")
    w("BAUD_RATES: dict[int, int] = {" + ", ".join(f"{i}: {b}" for i, b in enumerate(d.baud_rates_bps)) + "}")
    w("# Operating Mode(11) values.")
    for k, v in d.operating_modes:
        w(f"OP_{k.upper()} = {v}")
    w("OPERATING_MODES: tuple[int, ...] = (" + ", ".join(str(v) for _, v in d.operating_modes) + ")")
    w("")
    w("# The register units.")
    ppr = d.units["pulses_per_rev"]
    w(f"PULSES_PER_REV = {ppr}")
    w(f"CENTER_TICK = {ppr // 2}  # half a turn: servo angle 0 rad (the firmware's units.h agrees)")
    w(f"MAX_TICK = {max_tick(d)}  # position mode range 0 .. Max Position Limit's max")
    for k in d.units:
        if k != "pulses_per_rev":
            w(f"{k.upper()} = {d.units[k]!r}")
    w("")
    w("#: Rated input voltage (V).")
    w(f"RATED_SUPPLY_MIN_V = {d.rated_supply_min_v!r}")
    w(f"RATED_SUPPLY_MAX_V = {d.rated_supply_max_v!r}")
    return "\n".join(o) + "\n"
