"""Load and validate ``protocol/xm430.toml``, the one description of the XM430-W350 servo.

The file declares the control table (every item's address, size, identifier,
e-Manual name, access, initial value, write range, signedness, unit note), the
EEPROM boundary and the table's size, the indirect blocks, the hardware-error
and status bits, the baud-rate codes, the operating modes, the register units
and the rated supply. ``pengu.protocol.xm430_codegen`` turns the result into
``firmware/include/pengu/xm430_gen.h`` and ``host/pengu/servo/xm430/generated.py``.

The loader is strict like the other two: an unknown or missing key, a size
other than 1, 2 or 4, items out of address order or overlapping, a range
that the item's bytes cannot hold, an initial value outside its range, a bit
number twice or outside a byte raises :class:`XM430DescriptionError` naming
the place, the value and what is allowed.

API::

    d = load_xm430()                  # XM430, from protocol/xm430.toml
    d = parse_xm430(text)             # from a string (tests)
    d.items                           # (Item(addr, size, key, name, access, initial, lo, hi, signed, doc), ...)
    d.item("goal_position")           # by key
"""
from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from pengu.errors import XM430DescriptionError
from pengu.protocol.schema import REPO_ROOT

XM430_PATH = REPO_ROOT / "protocol" / "xm430.toml"

SECTIONS = ("model", "table", "indirect", "hardware_error", "status_error", "bus_watchdog", "baud_rate",
            "operating_mode", "units", "rated_supply")
ITEM_KEYS = ("addr", "size", "key", "name", "access", "initial", "min", "max", "signed", "doc")
ITEM_REQUIRED = ("addr", "size", "key", "name", "access")
#: [units] keys, in the order the generators emit them.
UNIT_KEYS = ("pulses_per_rev", "velocity_unit_rpm", "acceleration_unit_rpm2", "current_unit_a", "voltage_unit_v",
             "return_delay_unit_s", "bus_watchdog_unit_s")
_KEY = re.compile(r"[a-z][a-z0-9_]*\Z")
#: The generated Python module's other names: no item's KEY may be one of them.
RESERVED = frozenset({"MODEL_NAME", "EEPROM_END", "TABLE_SIZE", "ITEM_ROWS", "INDIRECT_BLOCKS", "INDIRECT_PER_BLOCK",
                      "HW_BITS", "STATUS_ALERT", "BUS_WATCHDOG_TRIPPED", "BAUD_RATES", "OPERATING_MODES",
                      "PULSES_PER_REV", "CENTER_TICK", "MAX_TICK", "RATED_SUPPLY_MIN_V", "RATED_SUPPLY_MAX_V",
                      *(k.upper() for k in UNIT_KEYS)})


@dataclass(frozen=True)
class Item:
    addr: int
    size: int
    key: str             # identifier: Python KEY, C++ kAddrKey
    name: str            # the e-Manual's name
    access: str          # "R" or "RW"
    initial: int | None  # None where the e-Manual gives "-"
    lo: int | None       # the range a WRITE may set (None: read-only)
    hi: int | None
    signed: bool
    doc: str

    @property
    def end(self) -> int:
        return self.addr + self.size


@dataclass(frozen=True)
class IndirectBlock:
    address: int  # Indirect Address n of the block's first n
    data: int     # Indirect Data n of the block's first n
    first: int    # that n


@dataclass(frozen=True)
class XM430:
    model_name: str
    model_key: str
    eeprom_end: int
    table_size: int
    items: tuple[Item, ...]
    indirect_per_block: int
    indirect_blocks: tuple[IndirectBlock, ...]
    hardware_error_bits: tuple[tuple[str, int], ...]  # (key, bit number) by bit
    alert_bit: int
    bus_watchdog_tripped: int
    baud_rates_bps: tuple[int, ...]                   # index = Baud Rate(8) code
    operating_modes: tuple[tuple[str, int], ...]      # (key, value) by value
    units: dict[str, float]
    rated_supply_min_v: float
    rated_supply_max_v: float

    def item(self, key: str) -> Item:
        for it in self.items:
            if it.key == key:
                return it
        raise KeyError(key)

    @property
    def model_number(self) -> int:
        return self.item("model_number").initial


def load_xm430(path: str | Path | None = None) -> XM430:
    """Read and validate an XM430 description (default: protocol/xm430.toml)."""
    p = Path(path) if path is not None else XM430_PATH
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise XM430DescriptionError(f"cannot read the XM430 description {p}: {exc}") from exc
    return parse_xm430(text, where=str(p))


def parse_xm430(text: str, where: str = "xm430.toml") -> XM430:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise XM430DescriptionError(f"{where}: not valid TOML: {exc}") from exc
    return _Validator(doc, where).run()


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def size_range(size: int, signed: bool) -> tuple[int, int]:
    """The values ``size`` bytes hold."""
    bits = 8 * size
    return (-(1 << bits - 1), (1 << bits - 1) - 1) if signed else (0, (1 << bits) - 1)


class _Validator:
    def __init__(self, doc: dict[str, Any], where: str) -> None:
        self.doc, self.where = doc, where

    def fail(self, place: str, what: str) -> None:
        raise XM430DescriptionError(f"{self.where}: {place}: {what}")

    def section(self, name: str, keys: tuple[str, ...] | None = None) -> dict[str, Any]:
        sec = self.doc.get(name)
        if not isinstance(sec, dict):
            self.fail(f"[{name}]", "missing section")
        if keys is not None:
            for k in sec:
                if k not in keys:
                    self.fail(f"[{name}].{k}", f"unknown key (allowed: {', '.join(keys)})")
            for k in keys:
                if k not in sec:
                    self.fail(f"[{name}]", f"missing key {k!r}")
        return sec

    def int_in(self, place: str, v: Any, lo: int, hi: int) -> int:
        if not (_is_int(v) and lo <= v <= hi):
            self.fail(place, f"{v!r} must be an integer in [{lo}, {hi}]")
        return v

    def run(self) -> XM430:
        for k in self.doc:
            if k not in SECTIONS:
                self.fail(f"[{k}]", f"unknown section (allowed: {', '.join(SECTIONS)})")
        model = self.section("model", ("name", "key"))
        for k in ("name", "key"):
            if not isinstance(model[k], str) or not model[k]:
                self.fail(f"[model].{k}", f"{model[k]!r} must be a non-empty string")
        if not _KEY.match(model["key"]):
            self.fail("[model].key", f"{model['key']!r} must be lower_snake_case")
        table = self.section("table", ("eeprom_end", "size", "items"))
        size = self.int_in("[table].size", table["size"], 1, 0xFFFF)
        eeprom_end = self.int_in("[table].eeprom_end", table["eeprom_end"], 1, size)
        items = self.items(table["items"], size)
        if "model_number" not in [it.key for it in items] or items[0].initial is None:
            self.fail("[table].items", "needs the model_number item at address 0 with its initial value (the model's number)")
        per_block, blocks = self.indirect(items, eeprom_end, size)
        bits = self.bits("hardware_error")
        status = self.section("status_error", ("alert_bit",))
        alert = self.int_in("[status_error].alert_bit", status["alert_bit"], 0, 7)
        wd = self.section("bus_watchdog", ("tripped",))
        tripped = self.int_in("[bus_watchdog].tripped", wd["tripped"], 0, 255)
        bauds = self.bauds(items)
        modes = self.modes(items)
        units = self.units()
        rated = self.section("rated_supply", ("min_v", "max_v"))
        lo_v, hi_v = rated["min_v"], rated["max_v"]
        if not (_is_num(lo_v) and _is_num(hi_v) and 0 < lo_v < hi_v):
            self.fail("[rated_supply]", f"min_v {lo_v!r} and max_v {hi_v!r} must be numbers with 0 < min_v < max_v")
        return XM430(model_name=model["name"], model_key=model["key"], eeprom_end=eeprom_end, table_size=size,
                     items=items, indirect_per_block=per_block, indirect_blocks=blocks, hardware_error_bits=bits,
                     alert_bit=alert, bus_watchdog_tripped=tripped, baud_rates_bps=bauds, operating_modes=modes,
                     units=units, rated_supply_min_v=float(lo_v), rated_supply_max_v=float(hi_v))

    def items(self, rows: Any, table_size: int) -> tuple[Item, ...]:
        if not isinstance(rows, list) or not rows:
            self.fail("[table].items", "must be a non-empty array of inline tables")
        out: list[Item] = []
        for i, row in enumerate(rows):
            place = f"[table].items[{i}]"
            if not isinstance(row, dict):
                self.fail(place, f"{row!r} must be an inline table")
            place = f"[table].items[{i}] ({row.get('name', '?')})"
            for k in row:
                if k not in ITEM_KEYS:
                    self.fail(f"{place}.{k}", f"unknown key (allowed: {', '.join(ITEM_KEYS)})")
            for k in ITEM_REQUIRED:
                if k not in row:
                    self.fail(place, f"missing key {k!r}")
            addr = self.int_in(f"{place}.addr", row["addr"], 0, table_size - 1)
            size = row["size"]
            if size not in (1, 2, 4) or not _is_int(size):
                self.fail(f"{place}.size", f"{size!r} must be 1, 2 or 4")
            if addr + size > table_size:
                self.fail(place, f"addresses {addr}..{addr + size - 1} leave the table (size {table_size})")
            key, name, access = row["key"], row["name"], row["access"]
            if not (isinstance(key, str) and _KEY.match(key)):
                self.fail(f"{place}.key", f"{key!r} must be lower_snake_case")
            if key.upper() in RESERVED or key.startswith(("hw_", "op_", "model_number_")):
                self.fail(f"{place}.key", f"{key!r} is a name the generated module uses for something else")
            if not (isinstance(name, str) and name.strip()):
                self.fail(f"{place}.name", f"{name!r} must be a non-empty string")
            if access not in ("R", "RW"):
                self.fail(f"{place}.access", f"{access!r} must be \"R\" or \"RW\"")
            signed = row.get("signed", False)
            if not isinstance(signed, bool):
                self.fail(f"{place}.signed", f"{signed!r} must be true or false")
            doc = row.get("doc", "")
            if not isinstance(doc, str):
                self.fail(f"{place}.doc", f"{doc!r} must be a string")
            held = size_range(size, signed)
            lo, hi = row.get("min"), row.get("max")
            if access == "RW":
                if lo is None or hi is None:
                    self.fail(place, "a writable item needs min and max (its write range)")
                lo = self.int_in(f"{place}.min", lo, *held)
                hi = self.int_in(f"{place}.max", hi, *held)
                if lo > hi:
                    self.fail(place, f"min {lo} must not exceed max {hi}")
            elif lo is not None or hi is not None:
                self.fail(place, "a read-only item has no write range (min / max)")
            initial = row.get("initial")
            if initial is not None:
                lo_i, hi_i = (lo, hi) if access == "RW" else held
                initial = self.int_in(f"{place}.initial", initial, lo_i, hi_i)
            if out and addr < out[-1].end:
                self.fail(f"{place}.addr", f"{addr} overlaps or precedes {out[-1].name} "
                          f"({out[-1].addr}..{out[-1].end - 1}): items go in address order, without overlap")
            if key in [o.key for o in out]:
                self.fail(f"{place}.key", f"{key!r} is already another item's")
            if name in [o.name for o in out]:
                self.fail(f"{place}.name", f"{name!r} is already another item's")
            out.append(Item(addr, size, key, name, access, initial, lo, hi, signed, doc))
        return tuple(out)

    def indirect(self, items: tuple[Item, ...], eeprom_end: int, size: int) -> tuple[int, tuple[IndirectBlock, ...]]:
        sec = self.section("indirect", ("per_block", "blocks"))
        per = self.int_in("[indirect].per_block", sec["per_block"], 1, 255)
        if not isinstance(sec["blocks"], list) or not sec["blocks"]:
            self.fail("[indirect].blocks", "must be a non-empty array of {address, data, first}")
        blocks: list[IndirectBlock] = []
        taken = {a: it.name for it in items for a in range(it.addr, it.end)}
        first_want = 1
        for i, b in enumerate(sec["blocks"]):
            place = f"[indirect].blocks[{i}]"
            if not isinstance(b, dict) or sorted(b) != ["address", "data", "first"]:
                self.fail(place, f"needs exactly address, data and first, got {b!r}")
            a = self.int_in(f"{place}.address", b["address"], eeprom_end, size - 2 * per)
            d = self.int_in(f"{place}.data", b["data"], eeprom_end, size - per)
            if b["first"] != first_want:
                self.fail(f"{place}.first", f"{b['first']!r} must be {first_want} (the blocks number on)")
            spans = [(a, a + 2 * per, "Indirect Address"), (d, d + per, "Indirect Data")]
            for lo, hi, what in spans:
                for x in range(lo, hi):
                    if x in taken:
                        self.fail(place, f"{what} {x} overlaps {taken[x]}")
                    taken[x] = f"{what} (block {i})"
            blocks.append(IndirectBlock(a, d, first_want))
            first_want += per
        return per, tuple(blocks)

    def bits(self, name: str) -> tuple[tuple[str, int], ...]:
        sec = self.section(name)
        if not sec:
            self.fail(f"[{name}]", "needs at least one bit")
        seen: dict[int, str] = {}
        for k, v in sec.items():
            if not _KEY.match(k):
                self.fail(f"[{name}].{k}", "must be lower_snake_case")
            self.int_in(f"[{name}].{k}", v, 0, 7)
            if v in seen:
                self.fail(f"[{name}].{k}", f"bit {v} is already {seen[v]!r}")
            seen[v] = k
        return tuple(sorted(sec.items(), key=lambda kv: kv[1]))

    def bauds(self, items: tuple[Item, ...]) -> tuple[int, ...]:
        sec = self.section("baud_rate", ("bps",))
        bps = sec["bps"]
        if not isinstance(bps, list) or not bps:
            self.fail("[baud_rate].bps", "must be a non-empty list of bits per second")
        for i, v in enumerate(bps):
            self.int_in(f"[baud_rate].bps[{i}]", v, 1, 100_000_000)
        if len(set(bps)) != len(bps):
            self.fail("[baud_rate].bps", f"{bps} names a rate twice")
        it = self._item(items, "baud_rate")
        if (it.lo, it.hi) != (0, len(bps) - 1):
            self.fail("[baud_rate].bps", f"{len(bps)} codes but Baud Rate's range is [{it.lo}, {it.hi}]")
        return tuple(bps)

    def modes(self, items: tuple[Item, ...]) -> tuple[tuple[str, int], ...]:
        sec = self.section("operating_mode")
        it = self._item(items, "operating_mode")
        seen: dict[int, str] = {}
        for k, v in sec.items():
            if not _KEY.match(k):
                self.fail(f"[operating_mode].{k}", "must be lower_snake_case")
            self.int_in(f"[operating_mode].{k}", v, it.lo, it.hi)
            if v in seen:
                self.fail(f"[operating_mode].{k}", f"{v} is already {seen[v]!r}")
            seen[v] = k
        if "position" not in sec:
            self.fail("[operating_mode]", "needs position (the mode the firmware runs)")
        if it.initial not in seen:
            self.fail("[operating_mode]", f"Operating Mode's initial value {it.initial} is none of its modes")
        return tuple(sorted(sec.items(), key=lambda kv: kv[1]))

    def units(self) -> dict[str, float]:
        sec = self.section("units", UNIT_KEYS)
        out: dict[str, float] = {}
        for k in UNIT_KEYS:
            v = sec[k]
            if k == "pulses_per_rev":
                self.int_in("[units].pulses_per_rev", v, 2, 1 << 24)
                if v % 2:
                    self.fail("[units].pulses_per_rev", f"{v} must be even (servo angle 0 is half a turn)")
            elif not (_is_num(v) and v > 0):
                self.fail(f"[units].{k}", f"{v!r} must be a number > 0")
            out[k] = v
        return out

    def _item(self, items: tuple[Item, ...], key: str) -> Item:
        for it in items:
            if it.key == key:
                return it
        self.fail("[table].items", f"needs the item {key!r}")
        raise AssertionError  # unreachable
