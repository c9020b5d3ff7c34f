"""Load and validate ``protocol/schema.toml``; compute the schema hash.

The loader is strict in the mavgen tradition: anything it does not
understand (an unknown key, an unknown type, a duplicate id or name, a range
that does not fit its type, a payload over ``max_payload``, a handshake
message whose frozen prefix is not the one the runtimes rely on) raises
:class:`SchemaError` naming the place in the file. Nothing downstream (codegen,
codec) re-checks the schema.

API::

    schema = load_schema()                 # Schema, from protocol/schema.toml
    schema = load_schema(path)             # another file (tests use temp copies)
    schema = parse_schema(toml_text)       # from a string
    schema.hash                            # u32: first 4 bytes (LE) of SHA-256 of the canonical JSON
    schema.messages / .enums / .bitfields  # validated, in file order
    schema.message("set_gait").size        # payload size in bytes

Schema hash: the parsed TOML document with every ``doc`` key removed (at any
depth), serialised as JSON with sorted keys, ``separators=(",", ":")`` and
``ensure_ascii=True`` (Python's float repr for floats), then SHA-256; the hash
is the first 4 digest bytes read as a little-endian u32. Comments and
formatting never change it; any change to a name, id, type, unit, range,
count, order of fields or the protocol version does.
"""
from __future__ import annotations

import hashlib
import json
import keyword
import math
import re
import struct
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from pengu.errors import SchemaError

#: Repository root (host/pengu/protocol/schema.py -> ../../..).
REPO_ROOT = Path(__file__).resolve().parents[3]
SCHEMA_PATH = REPO_ROOT / "protocol" / "schema.toml"

#: Frame header before the payload: msg_id u8 + seq u16.
HEADER_SIZE = 3
#: CRC after the payload.
CRC_SIZE = 2

#: Scalar wire types: name -> (struct code, size, C++ type, min, max).
SCALARS: dict[str, tuple[str, int, str, float, float]] = {
    "u8": ("B", 1, "uint8_t", 0, 0xFF),
    "i8": ("b", 1, "int8_t", -0x80, 0x7F),
    "u16": ("H", 2, "uint16_t", 0, 0xFFFF),
    "i16": ("h", 2, "int16_t", -0x8000, 0x7FFF),
    "u32": ("I", 4, "uint32_t", 0, 0xFFFFFFFF),
    "i32": ("i", 4, "int32_t", -0x80000000, 0x7FFFFFFF),
    "f32": ("f", 4, "float", -math.inf, math.inf),
}

#: The handshake layout both runtimes hard-code (framing.py, link/frame.h):
#: the first fields of these messages, which must never change, and their
#: ids, whose CRC leaves out the schema hash.
FROZEN_PREFIX: dict[str, tuple[tuple[str, str], ...]] = {
    "hello": (("protocol_version", "u16"), ("schema_hash", "u32")),
    "info": (("protocol_version", "u16"), ("schema_hash", "u32")),
}
FROZEN_IDS = {"hello": 0, "info": 1}

DIRECTIONS = ("host_to_robot", "robot_to_host", "both")

_NAME_RE = re.compile(r"^[a-z][a-z0-9_]*$")
_TYPE_RE = re.compile(r"^[A-Z][A-Za-z0-9]*$")
_ENUM_VALUE_RE = re.compile(r"^[A-Z][A-Z0-9_]*$")
_CPP_KEYWORDS = frozenset(
    """alignas alignof and and_eq asm auto bitand bitor bool break case catch char
    char16_t char32_t class compl const constexpr const_cast continue decltype default
    delete do double dynamic_cast else enum explicit export extern false float for friend
    goto if inline int long mutable namespace new noexcept not not_eq nullptr operator or
    or_eq private protected public register reinterpret_cast return short signed sizeof
    static static_assert static_cast struct switch template this thread_local throw true
    try typedef typeid typename union unsigned using virtual void volatile wchar_t while
    xor xor_eq""".split()
)
# Names the generated Python message classes already use (methods of spec.Message).
_RESERVED = frozenset({"to_dict"})


@dataclass(frozen=True)
class Enum:
    name: str
    doc: str
    values: tuple[tuple[str, int], ...]  # (NAME, value), in file order


@dataclass(frozen=True)
class Bitfield:
    name: str
    doc: str
    type: str  # u8 / u16 / u32
    bits: tuple[tuple[str, int], ...]  # (NAME, bit index), in file order


@dataclass(frozen=True)
class Field:
    name: str
    type: str  # a scalar name or an enum name
    scalar: str  # the wire scalar ("u8" for enums)
    count: int  # 1 for a scalar, N for a fixed array
    is_array: bool
    unit: str
    doc: str
    min: float | int | None  # explicit range, or None
    max: float | int | None
    enum: Enum | None
    offset: int  # byte offset in the payload

    @property
    def size(self) -> int:
        return SCALARS[self.scalar][1] * self.count

    @property
    def has_range(self) -> bool:
        return self.min is not None or self.max is not None


@dataclass(frozen=True)
class Message:
    name: str
    id: int
    direction: str
    doc: str
    fields: tuple[Field, ...]
    size: int

    @property
    def struct_format(self) -> str:
        return "<" + "".join(
            (str(f.count) if f.is_array else "") + SCALARS[f.scalar][0] for f in self.fields
        )

    def field(self, name: str) -> Field:
        for f in self.fields:
            if f.name == name:
                return f
        raise KeyError(name)


@dataclass(frozen=True)
class Schema:
    name: str
    version: int
    max_payload: int
    hash: int
    enums: tuple[Enum, ...]
    bitfields: tuple[Bitfield, ...]
    messages: tuple[Message, ...]
    handshake_ids: tuple[int, ...]
    source: str = field(repr=False, default="")

    def message(self, key: str | int) -> Message:
        for m in self.messages:
            if m.name == key or m.id == key:
                return m
        raise KeyError(key)

    def enum(self, name: str) -> Enum:
        for e in self.enums:
            if e.name == name:
                return e
        raise KeyError(name)


def canonical_json(doc: dict[str, Any]) -> str:
    """The canonical JSON the schema hash is computed over (docs removed)."""

    def strip(obj: Any) -> Any:
        if isinstance(obj, dict):
            return {k: strip(v) for k, v in obj.items() if k != "doc"}
        if isinstance(obj, list):
            return [strip(v) for v in obj]
        return obj

    return json.dumps(strip(doc), sort_keys=True, separators=(",", ":"), ensure_ascii=True)


def schema_hash(doc: dict[str, Any]) -> int:
    digest = hashlib.sha256(canonical_json(doc).encode("ascii")).digest()
    return int.from_bytes(digest[:4], "little")


def load_schema(path: str | Path | None = None) -> Schema:
    """Read, validate and hash a schema file (default: protocol/schema.toml)."""
    p = Path(path) if path is not None else SCHEMA_PATH
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SchemaError(f"cannot read schema {p}: {exc}") from exc
    return parse_schema(text, where=str(p))


def parse_schema(text: str, where: str = "schema.toml") -> Schema:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SchemaError(f"{where}: not valid TOML: {exc}") from exc
    return _Validator(doc, where).run(text)


# ---------------------------------------------------------------- validation


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v: Any) -> bool:
    return (isinstance(v, (int, float))) and not isinstance(v, bool)


def _f32(v: float) -> float:
    return struct.unpack("<f", struct.pack("<f", v))[0]


class _Validator:
    def __init__(self, doc: dict[str, Any], where: str) -> None:
        self.doc = doc
        self.where = where

    def fail(self, place: str, what: str) -> None:
        raise SchemaError(f"{self.where}: {place}: {what}")

    def keys(self, place: str, table: Any, required: set[str], optional: set[str]) -> None:
        if not isinstance(table, dict):
            self.fail(place, f"expected a table, got {type(table).__name__}")
        missing = required - table.keys()
        if missing:
            self.fail(place, f"missing key(s) {sorted(missing)}")
        unknown = table.keys() - required - optional
        if unknown:
            self.fail(place, f"unknown key(s) {sorted(unknown)} (allowed: {sorted(required | optional)})")

    def doc_of(self, place: str, table: dict[str, Any]) -> str:
        d = table.get("doc", "")
        if not isinstance(d, str):
            self.fail(place, "doc must be a string")
        return d

    def run(self, text: str) -> Schema:
        doc = self.doc
        self.keys("top level", doc, {"protocol", "messages"}, {"enums", "bitfields"})
        proto = doc["protocol"]
        self.keys("[protocol]", proto, {"name", "version", "max_payload", "frozen_prefix"}, {"doc"})
        if not isinstance(proto["name"], str) or not _NAME_RE.match(proto["name"]):
            self.fail("[protocol].name", f"bad name {proto['name']!r}")
        version = proto["version"]
        if not _is_int(version) or not 0 < version <= 0xFFFF:
            self.fail("[protocol].version", f"must be an integer 1..65535, got {version!r}")
        max_payload = proto["max_payload"]
        if not _is_int(max_payload) or not 0 < max_payload <= 250:
            # 3 header + 250 + 2 CRC stays within one COBS block pair and a u8 length.
            self.fail("[protocol].max_payload", f"must be an integer 1..250, got {max_payload!r}")

        type_names: dict[str, str] = {}
        enums = self.enums(doc.get("enums", {}), type_names)
        bitfields = self.bitfields(doc.get("bitfields", {}), type_names)
        enum_by_name = {e.name: e for e in enums}

        raw_msgs = doc["messages"]
        if not isinstance(raw_msgs, list) or not raw_msgs:
            self.fail("messages", "must be a non-empty array of tables ([[messages]])")
        messages: list[Message] = []
        ids: dict[int, str] = {}
        names: set[str] = set()
        for i, rm in enumerate(raw_msgs):
            m = self.message(i, rm, enum_by_name, max_payload)
            if m.name in names:
                self.fail(f"messages[{i}]", f"duplicate message name {m.name!r}")
            if m.id in ids:
                self.fail(f"message {m.name}", f"duplicate id {m.id} (also {ids[m.id]!r})")
            cname = camel(m.name)
            if cname in type_names:
                self.fail(f"message {m.name}", f"its C++ name {cname} collides with {type_names[cname]}")
            type_names[cname] = f"message {m.name}"
            names.add(m.name)
            ids[m.id] = m.name
            messages.append(m)

        self.frozen(proto["frozen_prefix"], {m.name: m for m in messages})
        handshake = tuple(sorted(FROZEN_IDS.values()))
        return Schema(
            name=proto["name"],
            version=version,
            max_payload=max_payload,
            hash=schema_hash(doc),
            enums=tuple(enums),
            bitfields=tuple(bitfields),
            messages=tuple(messages),
            handshake_ids=handshake,
            source=text,
        )

    def enums(self, raw: Any, type_names: dict[str, str]) -> list[Enum]:
        if not isinstance(raw, dict):
            self.fail("enums", "must be a table of tables")
        out = []
        for name, t in raw.items():
            place = f"[enums.{name}]"
            if not _TYPE_RE.match(name):
                self.fail(place, "enum names are CamelCase")
            if name in SCALARS or name in type_names:
                self.fail(place, f"name {name!r} is already taken")
            self.keys(place, t, {"values"}, {"doc"})
            vals = t["values"]
            if not isinstance(vals, dict) or not vals:
                self.fail(place, "values must be a non-empty table NAME = integer")
            seen: dict[int, str] = {}
            items = []
            for vn, vv in vals.items():
                if not _ENUM_VALUE_RE.match(vn):
                    self.fail(place, f"value name {vn!r} must be UPPER_CASE")
                if not _is_int(vv) or not 0 <= vv <= 255:
                    self.fail(place, f"{vn} = {vv!r}: enum values are integers 0..255 (sent as u8)")
                if vv in seen:
                    self.fail(place, f"{vn} and {seen[vv]} share the value {vv}")
                seen[vv] = vn
                items.append((vn, vv))
            type_names[name] = f"enum {name}"
            out.append(Enum(name, self.doc_of(place, t), tuple(items)))
        return out

    def bitfields(self, raw: Any, type_names: dict[str, str]) -> list[Bitfield]:
        if not isinstance(raw, dict):
            self.fail("bitfields", "must be a table of tables")
        out = []
        for name, t in raw.items():
            place = f"[bitfields.{name}]"
            if not _TYPE_RE.match(name):
                self.fail(place, "bitfield names are CamelCase")
            if name in SCALARS or name in type_names:
                self.fail(place, f"name {name!r} is already taken")
            self.keys(place, t, {"bits"}, {"doc", "type"})
            typ = t.get("type", "u16")
            if typ not in ("u8", "u16", "u32"):
                self.fail(place, f"type must be u8, u16 or u32, got {typ!r}")
            width = SCALARS[typ][1] * 8
            bits = t["bits"]
            if not isinstance(bits, dict) or not bits:
                self.fail(place, "bits must be a non-empty table NAME = bit index")
            seen: dict[int, str] = {}
            items = []
            for bn, bv in bits.items():
                if not _ENUM_VALUE_RE.match(bn):
                    self.fail(place, f"bit name {bn!r} must be UPPER_CASE")
                if not _is_int(bv) or not 0 <= bv < width:
                    self.fail(place, f"{bn} = {bv!r}: bit index must be 0..{width - 1}")
                if bv in seen:
                    self.fail(place, f"{bn} and {seen[bv]} share bit {bv}")
                seen[bv] = bn
                items.append((bn, bv))
            type_names[name] = f"bitfield {name}"
            out.append(Bitfield(name, self.doc_of(place, t), typ, tuple(items)))
        return out

    def message(self, i: int, rm: Any, enums: dict[str, Enum], max_payload: int) -> Message:
        place = f"messages[{i}]"
        self.keys(place, rm, {"name", "id", "direction", "fields"}, {"doc"})
        name = rm["name"]
        if not isinstance(name, str) or not _NAME_RE.match(name):
            self.fail(place, f"message name {name!r} must be snake_case")
        place = f"message {name}"
        mid = rm["id"]
        if not _is_int(mid) or not 0 <= mid <= 255:
            self.fail(place, f"id must be an integer 0..255, got {mid!r}")
        if rm["direction"] not in DIRECTIONS:
            self.fail(place, f"direction must be one of {DIRECTIONS}, got {rm['direction']!r}")
        raw_fields = rm["fields"]
        if not isinstance(raw_fields, list):
            self.fail(place, "fields must be an array of inline tables")
        fields: list[Field] = []
        offset = 0
        for j, rf in enumerate(raw_fields):
            f = self.field(f"{place}.fields[{j}]", rf, enums, offset)
            if any(g.name == f.name for g in fields):
                self.fail(place, f"duplicate field name {f.name!r}")
            fields.append(f)
            offset += f.size
        if offset > max_payload:
            self.fail(place, f"payload is {offset} bytes, over max_payload = {max_payload}")
        return Message(name, mid, rm["direction"], self.doc_of(place, rm), tuple(fields), offset)

    def field(self, place: str, rf: Any, enums: dict[str, Enum], offset: int) -> Field:
        self.keys(place, rf, {"name", "type"}, {"doc", "unit", "min", "max", "count"})
        name = rf["name"]
        if not isinstance(name, str) or not _NAME_RE.match(name):
            self.fail(place, f"field name {name!r} must be snake_case")
        if keyword.iskeyword(name) or name in _CPP_KEYWORDS or name in _RESERVED:
            self.fail(place, f"field name {name!r} is a reserved word in Python or C++")
        place = f"{place} ({name})"
        typ = rf["type"]
        enum = None
        if typ in SCALARS:
            scalar = typ
        elif typ in enums:
            enum = enums[typ]
            scalar = "u8"
        else:
            self.fail(place, f"unknown type {typ!r} (scalars: {sorted(SCALARS)}, enums: {sorted(enums)})")
        unit = rf.get("unit", "")
        if not isinstance(unit, str):
            self.fail(place, "unit must be a string")
        is_array = "count" in rf
        count = rf.get("count", 1)
        if not _is_int(count) or not 1 <= count <= 255:
            self.fail(place, f"count must be an integer 1..255, got {count!r}")
        lo, hi = rf.get("min"), rf.get("max")
        if enum is not None and (lo is not None or hi is not None):
            self.fail(place, "an enum field takes no min/max (its values are the range)")
        tmin, tmax = SCALARS[scalar][3], SCALARS[scalar][4]
        for key, v in (("min", lo), ("max", hi)):
            if v is None:
                continue
            if scalar == "f32":
                if not _is_num(v) or not math.isfinite(v):
                    self.fail(place, f"{key} = {v!r} must be a finite number")
                if abs(v) > 3.4e38:
                    self.fail(place, f"{key} = {v!r} does not fit f32")
            else:
                if not _is_int(v):
                    self.fail(place, f"{key} = {v!r} must be an integer for type {scalar}")
                if not tmin <= v <= tmax:
                    self.fail(place, f"{key} = {v} does not fit {scalar} [{tmin}, {tmax}]")
        if scalar == "f32":
            lo = float(lo) if lo is not None else None
            hi = float(hi) if hi is not None else None
        if lo is not None and hi is not None:
            if lo > hi or (scalar == "f32" and _f32(lo) > _f32(hi)):
                self.fail(place, f"min = {lo} is above max = {hi}")
        return Field(
            name=name, type=typ, scalar=scalar, count=count, is_array=is_array, unit=unit,
            doc=self.doc_of(place, rf), min=lo, max=hi, enum=enum, offset=offset,
        )

    def frozen(self, raw: Any, msgs: dict[str, Message]) -> None:
        place = "[protocol].frozen_prefix"
        if not isinstance(raw, dict):
            self.fail(place, "must be a table message = [field names]")
        if set(raw) != set(FROZEN_PREFIX):
            self.fail(place, f"must name exactly {sorted(FROZEN_PREFIX)} (the runtimes hard-code the handshake), got {sorted(raw)}")
        for mname, expected in FROZEN_PREFIX.items():
            names = raw[mname]
            want = [n for n, _ in expected]
            if names != want:
                self.fail(place, f"{mname} = {names!r}: the frozen prefix is {want!r} and may never change")
            m = msgs.get(mname)
            if m is None:
                self.fail(place, f"message {mname!r} is missing")
            if m.id != FROZEN_IDS[mname]:
                self.fail(f"message {mname}", f"id must stay {FROZEN_IDS[mname]} (frozen handshake), got {m.id}")
            got = [(f.name, f.type, f.count if f.is_array else None) for f in m.fields[: len(expected)]]
            exp = [(n, t, None) for n, t in expected]
            if got != exp:
                self.fail(
                    f"message {mname}",
                    f"frozen prefix violated: its first fields must be {exp_str(expected)}, got {got!r}",
                )


def exp_str(expected: tuple[tuple[str, str], ...]) -> str:
    return ", ".join(f"{n}: {t}" for n, t in expected)


def camel(name: str) -> str:
    """snake_case -> CamelCase (set_gait -> SetGait)."""
    return "".join(part.capitalize() for part in name.split("_"))


def const_camel(name: str) -> str:
    """UPPER_CASE or snake_case -> kCamelCase (OUT_OF_RANGE -> kOutOfRange)."""
    return "k" + "".join(part.capitalize() for part in name.lower().split("_"))
