"""Helpers shared by the protocol tests (imported by name: pytest puts this folder on sys.path)."""
from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
VECTORS = REPO / "protocol" / "vectors"

#: How many generated cases each property test tried (printed by conftest at the end).
TRIED: Counter = Counter()


def load(name: str) -> dict:
    return json.loads((VECTORS / name).read_text(encoding="utf-8"))


# ---------------------------------------------------------------- reference model
# A third, deliberately plain implementation of the parser rules of
# protocol/README.md (whole buffer at once, no state machine), used to check
# that both real parsers deliver exactly the frames that are valid.

import struct as _struct

from pengu.protocol.vectors import ref_crc16 as _crc

COUNTERS = ("frames", "oversize", "cobs_errors", "runts", "crc_errors", "unknown_id",
            "length_errors", "schema_mismatch", "lost_frames")


def reference_parse(data: bytes, sizes: dict[int, int], schema_hash: int, max_payload: int,
                    handshake=(0, 1)):
    """(frames [(id, seq, payload, foreign_hash|None)], counters dict) for a complete stream.

    Bytes after the last 0x00 are an unfinished frame and are ignored.
    """
    max_body = 3 + max_payload + 2
    counts = dict.fromkeys(COUNTERS, 0)
    frames = []
    expect = None
    chunks = data.split(b"\x00")[:-1]
    for chunk in chunks:
        if not chunk:
            continue
        # lenient COBS decode
        body = bytearray()
        i, truncated, first, prev = 0, False, True, 0xFF
        while i < len(chunk):
            code = chunk[i]
            if not first and prev != 0xFF:
                body.append(0)
            first = False
            block = chunk[i + 1:i + code]
            body += block
            if len(block) < code - 1:
                truncated = True
            i += code
            prev = code
        if len(body) > max_body:
            counts["oversize"] += 1
            continue
        if truncated:
            counts["cobs_errors"] += 1
            continue
        if len(body) < 5:
            counts["runts"] += 1
            continue
        msg_id, seq = body[0], body[1] | body[2] << 8
        payload = bytes(body[3:-2])
        crc = _crc(bytes(body[:-2]))
        if msg_id not in handshake:
            crc = _crc(_struct.pack("<I", schema_hash), crc)
        if crc != (body[-2] | body[-1] << 8):
            counts["crc_errors"] += 1
            continue
        if msg_id not in sizes:
            counts["unknown_id"] += 1
            continue
        foreign = None
        if msg_id in handshake and len(payload) >= 6:
            h = _struct.unpack_from("<I", payload, 2)[0]
            foreign = h if h != schema_hash else None
        if len(payload) != sizes[msg_id] and foreign is None:
            counts["length_errors"] += 1
            continue
        if foreign is not None:
            counts["schema_mismatch"] += 1
        if msg_id not in handshake and expect is not None:
            gap = (seq - expect) % 65536
            if gap < 32768:
                counts["lost_frames"] += gap
        expect = (seq + 1) % 65536
        counts["frames"] += 1
        frames.append((msg_id, seq, payload, foreign))
    return frames, counts


# ---------------------------------------------------------------- a copy of the tree


def copy_protocol_tree(dst: Path, generated) -> Path:
    """dst laid out like the repository: the schema, the robot constants, the XM430 description and
    the given generated files."""
    import shutil

    for rel in ["protocol/schema.toml", "protocol/robot.toml", "protocol/xm430.toml", *generated]:
        out = dst / rel
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(REPO / rel, out)
    return dst


def run_protocol(*args: str):
    """`pengu protocol ARGS` in this process (click's runner)."""
    from click.testing import CliRunner

    from pengu.cli.main import cli

    return CliRunner().invoke(cli, ["protocol", *args], catch_exceptions=False)
