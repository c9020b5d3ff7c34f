"""The generator: protocol/schema.toml -> C++ header, Python table, README table, vectors.

Deterministic (no timestamps, no dict-order surprises): running it twice
gives byte-identical files, which is what ``pengu protocol check`` relies on.

API::

    outputs = generate(schema=None, root=REPO_ROOT)   # {relative path: text}, every generated file
    stale = check(root=REPO_ROOT)                     # [relative paths that differ from the schema]
    write(root=REPO_ROOT)                             # (re)write them all; returns the paths written

Generated files:
    firmware/include/pengu/protocol_gen.h   C++ structs, encode/decode/validate, ranges
    host/pengu/protocol/generated.py        Python enums, dataclasses, message table
    protocol/README.md                      only the part between the message-table markers
    protocol/vectors/messages.json          golden frames (see pengu.protocol.vectors)
    protocol/vectors/bad_frames.json        frames both parsers must reject, and why
and, from protocol/robot.toml (pengu.protocol.robot_codegen):
    firmware/include/pengu/robot_gen.h      the core's robot constants
    host/pengu/constants.py                 the same for the host and the simulation
    sim/pengu_sim/model/pengu.xml           only the servo actuators' ctrlrange
"""
from __future__ import annotations

import json
from pathlib import Path

from pengu.errors import StaleMjcf, StaleReadme
from pengu.protocol import schema as sch
from pengu.protocol.schema import SCALARS, Field, Message, Schema, camel, const_camel

HEADER_LINE = "generated from protocol/schema.toml — do not edit"
CPP_HEADER = "firmware/include/pengu/protocol_gen.h"
PY_TABLE = "host/pengu/protocol/generated.py"
README = "protocol/README.md"
VECTORS = "protocol/vectors/messages.json"
BAD_VECTORS = "protocol/vectors/bad_frames.json"
TABLE_BEGIN = "<!-- BEGIN GENERATED MESSAGE TABLE (pengu protocol gen) -->"
TABLE_END = "<!-- END GENERATED MESSAGE TABLE -->"


# ---------------------------------------------------------------- C++


def _cpp_float(v: float) -> str:
    r = repr(float(v))
    if "e" not in r and "." not in r:
        r += ".0"
    return r + "f"


def _cpp_lit(f: Field, v: float | int) -> str:
    if f.scalar == "f32":
        return _cpp_float(v)
    if f.scalar == "u32":
        return f"{int(v)}u"
    if f.scalar == "i32" and v == -0x80000000:
        return "(-2147483647 - 1)"
    return str(int(v))


def _cpp_type(f: Field) -> str:
    return f.enum.name if f.enum is not None else SCALARS[f.scalar][2]


def _comment(text: str) -> str:
    return " ".join(text.split())


def _range_text(f: Field) -> str:
    if f.enum is not None:
        return f"enum {f.enum.name}"
    if not f.has_range:
        return ""
    lo = "-inf" if f.min is None else repr(f.min)
    hi = "inf" if f.max is None else repr(f.max)
    return f"[{lo}, {hi}]"


def _field_comment(f: Field) -> str:
    parts = []
    if f.unit:
        parts.append(f.unit)
    r = _range_text(f)
    if r and f.enum is None:
        parts.append(r)
    head = ", ".join(parts)
    doc = _comment(f.doc)
    if head and doc:
        return f"{head}: {doc}"
    return head or doc


def _checks(f: Field, expr: str, cls: str) -> list[str]:
    """C++ conditions that are true when `expr` is OUT of range (no tautologies)."""
    if f.enum is not None:
        return [f"!is_valid({expr})"]
    if not f.has_range:
        return []
    k = const_camel(f.name)
    if f.scalar == "f32":
        conds = []
        if f.min is not None:
            conds.append(f"{expr} >= {cls}::{k}Min")
        if f.max is not None:
            conds.append(f"{expr} <= {cls}::{k}Max")
        return ["!(" + " && ".join(conds) + ")"]  # NaN fails both
    tmin, tmax = SCALARS[f.scalar][3], SCALARS[f.scalar][4]
    conds = []
    if f.min is not None and f.min > tmin:
        conds.append(f"{expr} < {cls}::{k}Min")
    if f.max is not None and f.max < tmax:
        conds.append(f"{expr} > {cls}::{k}Max")
    return conds


def gen_cpp(s: Schema) -> str:
    o: list[str] = []
    w = o.append
    w(f"// {HEADER_LINE}")
    w("// Regenerate with `pengu protocol gen`; `pengu protocol check` fails when this is stale.")
    w("//")
    w("// Per-message structs with encode / decode (exact length) / validate, field")
    w("// ranges and enum definitions. Framing (COBS, CRC, seq) lives in pengu/link/.")
    w("// Header-only, no heap, no exceptions; all values SI, little-endian on the wire.")
    w("#pragma once")
    w("#include <cstddef>")
    w("#include <cstdint>")
    w("#include <limits>")
    w("")
    w('#include "pengu/link/bytes.h"')
    w("")
    w("namespace pengu {")
    w("namespace proto {")
    w("")
    w(f"constexpr uint32_t kSchemaHash = 0x{s.hash:08X}u;  // first 4 bytes (LE) of SHA-256 of the canonical schema")
    w(f"constexpr uint16_t kProtocolVersion = {s.version};")
    w(f"constexpr size_t kMaxPayload = {s.max_payload};  // bytes of message fields")
    w(f"constexpr size_t kHeaderSize = {sch.HEADER_SIZE};  // msg_id u8 + seq u16")
    w(f"constexpr size_t kCrcSize = {sch.CRC_SIZE};")
    w(f"constexpr size_t kMessageCount = {len(s.messages)};")
    w(f"constexpr size_t kLargestMessage = {max(m.size for m in s.messages)};  // bytes")
    w("")
    w("// ---------------------------------------------------------------- enums")
    for e in s.enums:
        w("")
        if e.doc:
            w(f"// {_comment(e.doc)}")
        w(f"enum class {e.name} : uint8_t {{")
        for vn, vv in e.values:
            w(f"    {const_camel(vn)} = {vv},  // {vn}")
        w("};")
        w(f"constexpr size_t k{e.name}Count = {len(e.values)};")
        w(f"inline bool is_valid({e.name} v) {{")
        w("    switch (v) {")
        for vn, _ in e.values:
            w(f"        case {e.name}::{const_camel(vn)}:")
        w("            return true;")
        w("    }")
        w("    return false;")
        w("}")
        w(f"inline const char* to_string({e.name} v) {{")
        w("    switch (v) {")
        for vn, _ in e.values:
            w(f'        case {e.name}::{const_camel(vn)}: return "{vn}";')
        w("    }")
        w('    return "?";')
        w("}")
    w("")
    w("// ---------------------------------------------------------------- bitfields")
    for b in s.bitfields:
        ctype = SCALARS[b.type][2]
        w("")
        if b.doc:
            w(f"// {_comment(b.doc)}")
        w(f"struct {b.name} {{")
        mask = 0
        for bn, bv in b.bits:
            mask |= 1 << bv
            w(f"    static constexpr {ctype} {const_camel(bn)} = {ctype}(1u << {bv});  // {bn}")
        w(f"    static constexpr {ctype} kAll = 0x{mask:X}u;")
        w("};")
    w("")
    w("// ---------------------------------------------------------------- messages")
    for m in s.messages:
        _gen_cpp_message(m, w)
    w("")
    w("// ---------------------------------------------------------------- tables")
    w("")
    w("// Payload size of message `id`, or -1 for an id this schema does not define.")
    w("inline int payload_size(uint8_t id) {")
    w("    switch (id) {")
    for m in s.messages:
        w(f"        case {camel(m.name)}::kId: return static_cast<int>({camel(m.name)}::kSize);")
    w("        default: return -1;")
    w("    }")
    w("}")
    w("")
    w('// Schema name of message `id` ("set_gait"), or nullptr if unknown.')
    w("inline const char* message_name(uint8_t id) {")
    w("    switch (id) {")
    for m in s.messages:
        w(f"        case {camel(m.name)}::kId: return {camel(m.name)}::kName;")
    w("        default: return nullptr;")
    w("    }")
    w("}")
    w("")
    w("// Handshake ids: their CRC leaves out the schema hash, and their first fields")
    w("// are frozen (protocol_version u16, schema_hash u32) in every schema.")
    w("inline bool is_handshake(uint8_t id) {")
    w("    return " + " || ".join(f"id == {i}" for i in s.handshake_ids) + ";")
    w("}")
    w("constexpr size_t kHandshakePrefixSize = 6;")
    w("")
    w("// Decode payload `p[0..n)` of message `id` and call `v(msg)` with the typed")
    w("// message. Returns false (and calls nothing) for an unknown id or a payload")
    w("// of the wrong length. Values are not validated: call validate(msg) in `v`.")
    w("template <class Visitor>")
    w("inline bool visit(uint8_t id, const uint8_t* p, size_t n, Visitor&& v) {")
    w("    switch (id) {")
    for m in s.messages:
        c = camel(m.name)
        w(f"        case {c}::kId: {{")
        w(f"            {c} msg;")
        w("            if (!decode(p, n, msg)) return false;")
        w("            v(msg);")
        w("            return true;")
        w("        }")
    w("        default: return false;")
    w("    }")
    w("}")
    w("")
    w("// Call `f(msg)` with a default-constructed (all-zero) message of type `id`;")
    w("// false for an unknown id. Pairs with for_each_field to build a message.")
    w("template <class F>")
    w("inline bool visit_type(uint8_t id, F&& f) {")
    w("    switch (id) {")
    for m in s.messages:
        c = camel(m.name)
        w(f"        case {c}::kId: {{")
        w(f"            {c} msg;")
        w("            f(msg);")
        w("            return true;")
        w("        }")
    w("        default: return false;")
    w("    }")
    w("}")
    w("")
    w("}  // namespace proto")
    w("}  // namespace pengu")
    return "\n".join(o) + "\n"


def _gen_cpp_message(m: Message, w) -> None:
    c = camel(m.name)
    w("")
    w(f"// {m.name} (id {m.id}, {m.direction}, {m.size} bytes): {_comment(m.doc)}")
    w(f"struct {c} {{")
    w(f"    static constexpr uint8_t kId = {m.id};")
    w(f"    static constexpr size_t kSize = {m.size};")
    w(f'    static constexpr const char* kName = "{m.name}";')
    if m.fields:
        w(f"    static constexpr size_t kFieldCount = {len(m.fields)};")
        for i, f in enumerate(m.fields):
            w(f"    static constexpr uint8_t kField{const_camel(f.name)[1:]} = {i};  // index in validate() / nack.field")
        for f in m.fields:
            k = const_camel(f.name)
            if f.is_array:
                w(f"    static constexpr size_t {k}Count = {f.count};")
            if f.enum is None and f.min is not None:
                w(f"    static constexpr {_cpp_type(f)} {k}Min = {_cpp_lit(f, f.min)};")
            if f.enum is None and f.max is not None:
                w(f"    static constexpr {_cpp_type(f)} {k}Max = {_cpp_lit(f, f.max)};")
        for f in m.fields:
            arr = f"[{f.count}]" if f.is_array else ""
            cm = _field_comment(f)
            w(f"    {_cpp_type(f)} {f.name}{arr}{{}};" + (f"  // {cm}" if cm else ""))
    w("};")
    # reflection: f(name, member) for every field, in order (arrays as C arrays)
    for const in ("const ", ""):
        if not m.fields:
            w(f"template <class F> inline void for_each_field({const}{c}&, F&&) {{}}")
            continue
        w(f"template <class F> inline void for_each_field({const}{c}& m, F&& f) {{")
        for f in m.fields:
            w(f'    f("{f.name}", m.{f.name});')
        w("}")
    # encode
    if not m.fields:
        w(f"inline size_t encode(const {c}&, uint8_t*) {{ return 0; }}")
        w(f"inline bool decode(const uint8_t*, size_t n, {c}&) {{ return n == 0; }}")
        w(f"inline int validate(const {c}&) {{ return -1; }}")
        w(f"inline int validate(const {c}&, float& bad_value) {{")
        w("    bad_value = std::numeric_limits<float>::quiet_NaN();")
        w("    return -1;")
        w("}")
        return
    w(f"inline size_t encode(const {c}& m, uint8_t* out) {{")
    w("    uint8_t* p = out;")
    for f in m.fields:
        put = f"wire::put_{f.scalar}"
        if f.is_array:
            val = f"static_cast<uint8_t>(m.{f.name}[i])" if f.enum else f"m.{f.name}[i]"
            w(f"    for (size_t i = 0; i < {f.count}; ++i) {put}(p, {val});")
        else:
            val = f"static_cast<uint8_t>(m.{f.name})" if f.enum else f"m.{f.name}"
            w(f"    {put}(p, {val});")
    w(f"    return {c}::kSize;")
    w("}")
    w(f"inline bool decode(const uint8_t* p, size_t n, {c}& out) {{")
    w(f"    if (n != {c}::kSize) return false;")
    for f in m.fields:
        get = f"wire::get_{f.scalar}(p)"
        if f.enum:
            get = f"static_cast<{f.enum.name}>({get})"
        if f.is_array:
            w(f"    for (size_t i = 0; i < {f.count}; ++i) out.{f.name}[i] = {get};")
        else:
            w(f"    out.{f.name} = {get};")
    w("    return true;")
    w("}")
    w(f"// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.")
    checked = [(i, f, _checks(f, f"m.{f.name}[i]" if f.is_array else f"m.{f.name}", c)) for i, f in enumerate(m.fields)]
    if not any(conds for _, _, conds in checked):
        w(f"inline int validate(const {c}&) {{ return -1; }}")
        w(f"inline int validate(const {c}&, float& bad_value) {{")
        w("    bad_value = std::numeric_limits<float>::quiet_NaN();")
        w("    return -1;")
        w("}")
        return
    for with_value in (False, True):
        if with_value:
            w("// The same, and the offending element's value as a float for nack.value (NaN if none).")
            w(f"inline int validate(const {c}& m, float& bad_value) {{")
            w("    bad_value = std::numeric_limits<float>::quiet_NaN();")
        else:
            w(f"inline int validate(const {c}& m) {{")
        for i, f, conds in checked:
            if not conds:
                continue
            cond = " || ".join(conds)
            expr = f"m.{f.name}[i]" if f.is_array else f"m.{f.name}"
            if f.enum is not None:
                expr = f"static_cast<uint8_t>({expr})"
            ret = f"return {i};"
            if with_value:
                ret = f"{{ bad_value = static_cast<float>({expr}); return {i}; }}"
            if f.is_array:
                w(f"    for (size_t i = 0; i < {f.count}; ++i)")
                w(f"        if ({cond}) {ret}")
            else:
                w(f"    if ({cond}) {ret}")
        w("    return -1;")
        w("}")


# ---------------------------------------------------------------- Python


def _py_num(f: Field, v: float | int | None) -> str:
    if v is None:
        return "None"
    return repr(float(v)) if f.scalar == "f32" else str(int(v))


def _py_default(f: Field) -> str:
    if f.enum is not None:
        vals = dict((vv, vn) for vn, vv in f.enum.values)
        one = f"{f.enum.name}.{vals[0]}" if 0 in vals else f"{f.enum.name}.{f.enum.values[0][0]}"
    elif f.scalar == "f32":
        one = "0.0"
    else:
        one = "0"
    if f.is_array:
        return "(" + ", ".join([one] * f.count) + ("," if f.count == 1 else "") + ")"
    return one


def _py_ann(f: Field) -> str:
    base = f.enum.name if f.enum is not None else ("float" if f.scalar == "f32" else "int")
    return f"tuple[{base}, ...]" if f.is_array else base


def gen_py(s: Schema) -> str:
    o: list[str] = []
    w = o.append
    w(f"# {HEADER_LINE}")
    w('"""The message table of the Python codec (generated; use pengu.protocol.codec).')
    w("")
    w("Regenerate with `pengu protocol gen`; `pengu protocol check` fails when stale.")
    w('"""')
    w("# fmt: off")
    w("from __future__ import annotations")
    w("")
    w("from dataclasses import dataclass")
    w("from enum import IntEnum, IntFlag")
    w("")
    w("from pengu.protocol.spec import FieldSpec, Message, MessageSpec")
    w("")
    w(f"SCHEMA_HASH = 0x{s.hash:08X}")
    w(f"PROTOCOL_VERSION = {s.version}")
    w(f"MAX_PAYLOAD = {s.max_payload}")
    w(f"HANDSHAKE_IDS = frozenset({{{', '.join(str(i) for i in s.handshake_ids)}}})")
    w('HANDSHAKE_PREFIX_FORMAT = "<HI"  # protocol_version u16, schema_hash u32 (frozen)')
    for e in s.enums:
        w("")
        w("")
        w(f"class {e.name}(IntEnum):")
        w(f"    {json.dumps(_comment(e.doc) or e.name, ensure_ascii=False)}")
        w("")
        for vn, vv in e.values:
            w(f"    {vn} = {vv}")
    for b in s.bitfields:
        w("")
        w("")
        w(f"class {b.name}(IntFlag):")
        w(f"    {json.dumps(_comment(b.doc) or b.name, ensure_ascii=False)}")
        w("")
        for bn, bv in b.bits:
            w(f"    {bn} = 1 << {bv}")
    for m in s.messages:
        c = camel(m.name)
        w("")
        w("")
        w("@dataclass(frozen=True)")
        w(f"class {c}(Message):")
        w(f"    {json.dumps(f'{m.name} (id {m.id}, {m.direction}): ' + _comment(m.doc), ensure_ascii=False)}")
        w("")
        w(f'    NAME = "{m.name}"')
        w(f"    ID = {m.id}")
        w(f"    SIZE = {m.size}")
        if m.fields:
            w("")
        for f in m.fields:
            cm = _field_comment(f)
            w(f"    {f.name}: {_py_ann(f)} = {_py_default(f)}" + (f"  # {cm}" if cm else ""))
    w("")
    w("")
    w("MESSAGES: tuple[MessageSpec, ...] = (")
    for m in s.messages:
        c = camel(m.name)
        w("    MessageSpec(")
        w(f"        id={m.id}, name={m.name!r}, cls={c}, format={m.struct_format!r}, size={m.size},")
        w(f"        direction={m.direction!r},")
        w(f"        doc={json.dumps(_comment(m.doc), ensure_ascii=False)},")
        if not m.fields:
            w("        fields=(),")
        else:
            w("        fields=(")
            for i, f in enumerate(m.fields):
                enum = f.enum.name if f.enum is not None else "None"
                w(
                    f"            FieldSpec({i}, {f.name!r}, {f.type!r}, {f.scalar!r}, {f.count}, {f.is_array}, "
                    f"{f.unit!r}, {_py_num(f, f.min)}, {_py_num(f, f.max)}, {enum}, "
                    f"{json.dumps(_comment(f.doc), ensure_ascii=False)}),"
                )
            w("        ),")
        w("    ),")
    w(")")
    w("BY_ID: dict[int, MessageSpec] = {m.id: m for m in MESSAGES}")
    w("BY_NAME: dict[str, MessageSpec] = {m.name: m for m in MESSAGES}")
    w("for _m in MESSAGES:")
    w("    _m.cls.SPEC = _m")
    w("del _m")
    return "\n".join(o) + "\n"


# ---------------------------------------------------------------- README table


def _md(text: str) -> str:
    return _comment(text).replace("|", "\\|")


def gen_readme_table(s: Schema) -> str:
    o: list[str] = []
    w = o.append
    w(TABLE_BEGIN)
    w(f"<!-- {HEADER_LINE} -->")
    w("")
    w(f"Protocol `{s.name}` version {s.version}, schema hash `0x{s.hash:08X}`, "
      f"max payload {s.max_payload} bytes.")
    w("")
    w("| id | message | direction | bytes | description |")
    w("| ---: | --- | --- | ---: | --- |")
    for m in s.messages:
        w(f"| {m.id} | `{m.name}` | {m.direction.replace('_', ' ')} | {m.size} | {_md(m.doc)} |")
    for m in s.messages:
        w("")
        w(f"#### {m.id} `{m.name}` ({m.size} bytes)")
        w("")
        w(_md(m.doc))
        w("")
        if not m.fields:
            w("No fields.")
            continue
        w("| # | offset | field | type | unit | range | description |")
        w("| ---: | ---: | --- | --- | --- | --- | --- |")
        for i, f in enumerate(m.fields):
            typ = f.type + (f"[{f.count}]" if f.is_array else "")
            rng = _range_text(f)
            w(f"| {i} | {f.offset} | `{f.name}` | {typ} | {f.unit} | {rng} | {_md(f.doc)} |")
    w("")
    w("### Enums and flags")
    for e in s.enums:
        w("")
        vals = ", ".join(f"{vn} = {vv}" for vn, vv in e.values)
        w(f"- **{e.name}** (u8): {vals}. {_md(e.doc)}")
    for b in s.bitfields:
        w("")
        bits = ", ".join(f"{bn} = bit {bv}" for bn, bv in b.bits)
        w(f"- **{b.name}** ({b.type} flags): {bits}. {_md(b.doc)}")
    w("")
    if any(m.name == "set_telemetry_rate" for m in s.messages):
        w("### Worked example")
        w("")
        w(_example(s))
        w("")
    w(TABLE_END)
    return "\n".join(o)


def _example(s: Schema) -> str:
    """set_telemetry_rate(rate_hz=50), seq 1, byte by byte (independent reference code)."""
    import struct

    from pengu.protocol import vectors

    m = s.message("set_telemetry_rate")
    payload = struct.pack("<H", 50)
    body = bytes([m.id]) + struct.pack("<H", 1) + payload
    crc0 = vectors.ref_crc16(body)
    hash_le = struct.pack("<I", s.hash)
    crc = vectors.ref_crc16(hash_le, crc0)
    full = body + struct.pack("<H", crc)
    frame = vectors.ref_cobs(full) + b"\x00"
    return "\n".join([
        f"`set_telemetry_rate` (id {m.id}) with `rate_hz = 50`, seq 1, schema hash `0x{s.hash:08X}`:",
        "",
        "```",
        f"body   {body[:1].hex()} | {body[1:3].hex(' ')} | {payload.hex(' ')} | {full[-2:].hex(' ')}"
        "    id, seq (LE), payload (u16 LE), crc (LE)",
        f"crc    crc16({body.hex(' ')}) = 0x{crc0:04X}, continued over {hash_le.hex(' ')} = 0x{crc:04X}",
        f"frame  {frame.hex(' ')}    COBS(body), then the 0x00 delimiter",
        "```",
    ])


README_STUB = f"""# Pengu wire protocol

{TABLE_BEGIN}
{TABLE_END}
"""


def splice_readme(current: str | None, table: str) -> str:
    text = current if current is not None else README_STUB
    b, e = text.find(TABLE_BEGIN), text.find(TABLE_END)
    if b < 0 or e < 0 or e < b:
        raise StaleReadme(f"{README}: the markers {TABLE_BEGIN!r} … {TABLE_END!r} are missing")
    return text[:b] + table + text[e + len(TABLE_END):]


# ---------------------------------------------------------------- driver


def generate(s: Schema | None = None, root: Path | None = None) -> dict[str, str]:
    """Every generated file's text, keyed by path relative to the repository root."""
    from pengu.protocol import robot_codegen as rcg
    from pengu.protocol import vectors
    from pengu.protocol.robot import load_robot

    root = Path(root) if root is not None else sch.REPO_ROOT
    if s is None:
        s = sch.load_schema(root / "protocol" / "schema.toml")
    rc = load_robot(s, root / "protocol" / "robot.toml")
    readme_path = root / README
    current = readme_path.read_text(encoding="utf-8") if readme_path.exists() else None
    mjcf_path = root / rcg.MJCF
    if not mjcf_path.exists():
        raise StaleMjcf(f"{rcg.MJCF}: missing (the servo actuators' ranges are written into it)")
    return {
        CPP_HEADER: gen_cpp(s),
        PY_TABLE: gen_py(s),
        README: splice_readme(current, gen_readme_table(s)),
        VECTORS: vectors.gen_message_vectors(s),
        BAD_VECTORS: vectors.gen_bad_vectors(s),
        rcg.CPP_HEADER: rcg.gen_cpp(rc, s),
        rcg.PY_MODULE: rcg.gen_py(rc, s),
        rcg.MJCF: rcg.splice_mjcf(mjcf_path.read_text(encoding="utf-8"), rc),
    }


def check(root: Path | None = None) -> list[str]:
    """Relative paths of generated files that are missing or differ from the schema."""
    root = Path(root) if root is not None else sch.REPO_ROOT
    from pengu.protocol.robot_codegen import MJCF

    try:
        outputs = generate(root=root)
    except StaleReadme:
        return [README]
    except StaleMjcf:
        return [MJCF]
    stale = []
    for rel, text in outputs.items():
        p = root / rel
        if not p.exists() or p.read_bytes() != text.encode("utf-8"):
            stale.append(rel)
    return stale


def write(root: Path | None = None) -> list[str]:
    """Regenerate every file; returns the relative paths whose content changed."""
    root = Path(root) if root is not None else sch.REPO_ROOT
    changed = []
    for rel, text in generate(root=root).items():
        p = root / rel
        data = text.encode("utf-8")
        if p.exists() and p.read_bytes() == data:
            continue
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data)
        changed.append(rel)
    return changed

