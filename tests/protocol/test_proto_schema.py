"""The schema loader fails loudly on anything it does not understand; the hash is as documented."""
from __future__ import annotations

import hashlib
import json
import re
import sys

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the tomli backport (a dependency there, see pyproject.toml)
    import tomli as tomllib

from pengu.protocol import codec
from pengu.protocol.schema import SCHEMA_PATH, SchemaError, load_schema, parse_schema

MINIMAL = '''
[protocol]
name = "t"
version = 1
max_payload = 40
frozen_prefix = { hello = ["protocol_version", "schema_hash"], info = ["protocol_version", "schema_hash"] }

[enums.Mode]
doc = "A mode."
values = { OFF = 0, ON = 1 }

[[messages]]
name = "hello"
id = 0
direction = "host_to_robot"
fields = [
  { name = "protocol_version", type = "u16" },
  { name = "schema_hash", type = "u32" },
]

[[messages]]
name = "info"
id = 1
direction = "robot_to_host"
fields = [
  { name = "protocol_version", type = "u16" },
  { name = "schema_hash", type = "u32" },
  { name = "mode", type = "Mode" },
]

[[messages]]
name = "set_x"
id = 2
direction = "host_to_robot"
doc = "Set x."
fields = [
  { name = "x_m", type = "f32", unit = "m", min = -1.0, max = 1.0, doc = "x" },
  { name = "n", type = "u8", count = 3, min = 0, max = 9 },
]
'''


def test_minimal_schema_parses():
    s = parse_schema(MINIMAL)
    assert [m.name for m in s.messages] == ["hello", "info", "set_x"]
    assert s.message("set_x").size == 4 + 3
    assert s.message("set_x").struct_format == "<f3B"


@pytest.mark.parametrize(
    "old, new, complaint",
    [
        ('type = "f32", unit = "m"', 'type = "f64", unit = "m"', "unknown type 'f64'"),
        ('name = "set_x"\nid = 2', 'name = "set_x"\nid = 1', "duplicate id 1"),
        ('name = "set_x"', 'name = "info"', "duplicate message name"),
        ('{ name = "n", type = "u8"', '{ name = "x_m", type = "u8"', "duplicate field name"),
        ("min = -1.0, max = 1.0", "min = 1.0, max = -1.0", "above max"),
        ("min = 0, max = 9", "min = 0, max = 300", "does not fit u8"),
        ("min = 0, max = 9", "min = 0, max = 9.5", "must be an integer"),
        ("count = 3", "count = 37", "over max_payload"),
        ("count = 3", "count = 0", "count must be"),
        ('unit = "m"', 'units = "m"', "unknown key(s) ['units']"),
        ('direction = "host_to_robot"\ndoc', 'direction = "sideways"\ndoc', "direction must be"),
        ('{ name = "mode", type = "Mode" }', '{ name = "mode", type = "Mode", min = 0 }', "enum field takes no min/max"),
        ("OFF = 0, ON = 1", "OFF = 0, ON = 0", "share the value"),
        ("OFF = 0, ON = 1", "OFF = 0, ON = 256", "0..255"),
        ("max_payload = 40", "max_payload = 400", "max_payload"),
        ("version = 1", 'version = "1"', "version"),
        # frozen handshake prefix
        ('{ name = "protocol_version", type = "u16" },\n  { name = "schema_hash", type = "u32" },\n]\n\n[[messages]]\nname = "info"',
         '{ name = "schema_hash", type = "u32" },\n  { name = "protocol_version", type = "u16" },\n]\n\n[[messages]]\nname = "info"',
         "frozen prefix violated"),
        ('{ name = "schema_hash", type = "u32" },\n  { name = "mode"', '{ name = "schema_hash", type = "u16" },\n  { name = "mode"',
         "frozen prefix violated"),
        ('name = "hello"\nid = 0', 'name = "hello"\nid = 7', "id must stay 0"),
        ('info = ["protocol_version", "schema_hash"]', 'info = ["schema_hash"]', "may never change"),
        ("frozen_prefix = {", "frozen_prefixes = {", "missing key(s) ['frozen_prefix']"),
        ('name = "n", type = "u8"', 'name = "class", type = "u8"', "reserved word"),
        ('name = "set_x"', 'name = "SetX"', "snake_case"),
    ],
)
def test_loader_rejects(old, new, complaint):
    assert old in MINIMAL, old
    with pytest.raises(SchemaError, match=re.escape(complaint)):
        parse_schema(MINIMAL.replace(old, new, 1))


def test_not_toml():
    with pytest.raises(SchemaError, match="not valid TOML"):
        parse_schema("[protocol\n")


def _independent_hash(text: str) -> int:
    def strip(o):
        if isinstance(o, dict):
            return {k: strip(v) for k, v in o.items() if k != "doc"}
        if isinstance(o, list):
            return [strip(v) for v in o]
        return o

    canon = json.dumps(strip(tomllib.loads(text)), sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return int.from_bytes(hashlib.sha256(canon.encode()).digest()[:4], "little")


def test_hash_is_as_documented():
    text = SCHEMA_PATH.read_text(encoding="utf-8")
    s = load_schema()
    assert s.hash == _independent_hash(text) == codec.SCHEMA_HASH


def test_hash_ignores_docs_comments_and_key_order():
    h = parse_schema(MINIMAL).hash
    assert parse_schema(MINIMAL.replace('doc = "Set x."', 'doc = "Something else."')).hash == h
    assert parse_schema("# a comment\n" + MINIMAL.replace('"x" },', '"other" }, # note')).hash == h
    assert parse_schema(MINIMAL.replace('name = "t"\nversion = 1', 'version = 1\nname = "t"')).hash == h


@pytest.mark.parametrize("old, new", [
    ('unit = "m"', 'unit = "mm"'),
    ("max = 1.0", "max = 2.0"),
    ("version = 1", "version = 2"),
    ("count = 3", "count = 4"),
    ("OFF = 0, ON = 1", "OFF = 0, ON = 2"),
])
def test_hash_changes_with_meaning(old, new):
    assert parse_schema(MINIMAL.replace(old, new)).hash != parse_schema(MINIMAL).hash


def test_real_schema():
    s = load_schema()
    assert s.handshake_ids == (0, 1)
    assert all(m.size <= s.max_payload for m in s.messages)
    # Names other parts code against.
    for name in ("hello", "info", "ack", "nack", "set_gait", "start", "stop", "estop", "heartbeat",
                 "set_telemetry_rate", "telemetry", "event", "set_limits", "set_calibration"):
        s.message(name)
