"""Frozen golden frames (protocol/vectors/frozen/v*.json, one per protocol version): the wire bytes, pinned.

messages.json is regenerated from the schema, so a codec change that changes
bytes on the wire would change it too and pass. The frozen sets are never
regenerated: both codecs (Python, and C++ through pengu._shim) must encode
each set's fields to its bytes exactly and decode its bytes to its fields,
and the set of the current protocol version must have been frozen at the
current schema hash, so a schema change without a version bump fails here.
"""
from __future__ import annotations

import json
import struct
from pathlib import Path

import pytest
from protocol_testlib import VECTORS

from pengu.protocol import codec, framing
from pengu.protocol.vectors import ref_cobs, ref_crc16

FROZEN_DIR = VECTORS / "frozen"
HANDSHAKE_IDS = (0, 1)  # hello, info: their CRC leaves the schema hash out


def _load_sets() -> dict[int, dict]:
    sets = {}
    for p in sorted(FROZEN_DIR.glob("v*.json")):
        d = json.loads(p.read_text(encoding="utf-8"))
        assert p.name == f"v{d['protocol_version']}.json", p.name
        sets[d["protocol_version"]] = d
    return sets


SETS = _load_sets()
CURRENT = SETS.get(codec.PROTOCOL_VERSION)


def vid(v: dict) -> str:
    return f"{v['message']}-{v['case']}"


def python_mismatches(vectors: list[dict]) -> list[str]:
    """Vectors the Python codec does not reproduce byte for byte (and back), with what differs."""
    bad = []
    for v in vectors:
        msg = codec.from_dict(v["message"], v["fields"])
        frame = codec.encode_message(msg, v["seq"]).hex()
        if frame != v["frame"]:
            bad.append(f"{vid(v)}: encodes to {frame}")
            continue
        p = framing.StreamParser()
        got = p.feed(bytes.fromhex(v["frame"]))
        if len(got) != 1 or p.counters.rx_errors:
            bad.append(f"{vid(v)}: parser delivered {len(got)} frame(s), {p.counters.as_dict()}")
        elif (got[0].seq, got[0].payload.hex()) != (v["seq"], v["payload"]):
            bad.append(f"{vid(v)}: parsed seq/payload {got[0].seq} {got[0].payload.hex()}")
        elif codec.decode(got[0].msg_id, got[0].payload).to_dict() != v["fields"]:
            bad.append(f"{vid(v)}: decodes to {codec.decode(got[0].msg_id, got[0].payload).to_dict()}")
    return bad


def cpp_mismatches(shim, vectors: list[dict]) -> list[str]:
    """The same for the firmware's C++ codec."""
    bad = []
    for v in vectors:
        payload = shim.encode_message(v["message"], v["fields"])
        frame = shim.encode_frame(v["message"], v["seq"], payload).hex()
        if frame != v["frame"]:
            bad.append(f"{vid(v)}: encodes to {frame}")
            continue
        p = shim.FrameParser()
        got = p.feed(bytes.fromhex(v["frame"]))
        if len(got) != 1 or p.rx_errors:
            bad.append(f"{vid(v)}: parser delivered {len(got)} frame(s), {p.rx_errors} rx errors")
            continue
        msg_id, seq, body, _ = got[0]
        if (seq, body.hex()) != (v["seq"], v["payload"]):
            bad.append(f"{vid(v)}: parsed seq/payload {seq} {body.hex()}")
        elif shim.decode_message(msg_id, body) != v["fields"]:
            bad.append(f"{vid(v)}: decodes to {shim.decode_message(msg_id, body)}")
    return bad


def test_the_current_protocol_version_is_frozen_at_the_current_schema_hash():
    assert CURRENT is not None, (
        f"no frozen set for protocol version {codec.PROTOCOL_VERSION}: freeze one "
        f"(protocol/README.md, 'Frozen vectors')")
    assert CURRENT["schema_hash"] == codec.SCHEMA_HASH, (
        f"the schema changed (hash 0x{codec.SCHEMA_HASH:08X}) but protocol_version is still "
        f"{codec.PROTOCOL_VERSION}, frozen at hash 0x{CURRENT['schema_hash']:08X}: a change of the wire "
        f"format needs a new protocol_version and a new frozen set (protocol/README.md, 'Frozen vectors')")


def test_the_frozen_set_covers_every_message_at_its_edges():
    names = {v["message"] for v in CURRENT["frames"]}
    assert names == set(codec.BY_NAME)
    assert all(v["id"] == codec.BY_NAME[v["message"]].id for v in CURRENT["frames"])
    for name in names:
        assert {v["case"] for v in CURRENT["frames"] if v["message"] == name} >= {"low", "high"}, name
    assert {v["seq"] for v in CURRENT["frames"]} >= {0, 0xFFFF}


@pytest.mark.parametrize("version", sorted(SETS))
def test_every_frozen_frame_is_well_formed(version):
    """COBS(id, seq, payload, CRC) + 0x00 with the reference CRC and COBS, for every set, old ones too."""
    s = SETS[version]
    for v in s["frames"]:
        body = bytes([v["id"]]) + struct.pack("<H", v["seq"]) + bytes.fromhex(v["payload"])
        crc = ref_crc16(body)
        if v["id"] not in HANDSHAKE_IDS:
            crc = ref_crc16(struct.pack("<I", s["schema_hash"]), crc)
        assert ref_cobs(body + struct.pack("<H", crc)) + b"\x00" == bytes.fromhex(v["frame"]), vid(v)


def test_python_codec_reproduces_every_frozen_frame():
    assert python_mismatches(CURRENT["frames"]) == []


def test_cpp_codec_reproduces_every_frozen_frame(shim):
    assert cpp_mismatches(shim, CURRENT["frames"]) == []


@pytest.mark.parametrize("where", ["payload", "crc"])
def test_a_one_byte_change_in_a_frozen_frame_is_caught_by_both_codecs(shim, where):
    """Change one byte of each frozen frame's bytes (in a copy): both checks name every one."""
    mutated = []
    for v in CURRENT["frames"]:
        frame = bytearray.fromhex(v["frame"])
        k = len(frame) // 2 if where == "payload" else len(frame) - 2   # mid-frame, or the CRC's last byte
        frame[k] = frame[k] % 255 + 1          # another non-zero byte: still one COBS frame
        mutated.append({**v, "frame": frame.hex()})
    for check in (python_mismatches, lambda vs: cpp_mismatches(shim, vs)):
        found = check(mutated)
        assert sorted(s.split(":")[0] for s in found) == sorted(map(vid, mutated))


def test_a_one_byte_codec_change_is_caught(monkeypatch):
    """A Python encoder that gets one byte of set_gait's payload wrong (as a changed field type or
    order would) fails the frozen check for set_gait and nothing else."""
    real_encode = codec.encode

    def off_by_one_byte(msg, check=True):
        data = real_encode(msg, check)
        if codec.spec(msg).name == "set_gait":
            data = data[:-1] + bytes([data[-1] ^ 0x01])
        return data

    monkeypatch.setattr(codec, "encode", off_by_one_byte)
    found = python_mismatches(CURRENT["frames"])
    assert sorted(s.split(":")[0] for s in found) == sorted(
        vid(v) for v in CURRENT["frames"] if v["message"] == "set_gait")
    assert len(found) >= 2


def test_the_frozen_sets_are_not_generated_files():
    from pengu.protocol import codegen

    assert not any(rel.startswith("protocol/vectors/frozen/") for rel in codegen.generate())
    assert Path(FROZEN_DIR / f"v{codec.PROTOCOL_VERSION}.json").is_file()
