"""The generator: protocol/schema.toml -> C++ header, Python table, README table, vectors.

Deterministic (no timestamps, no dict-order surprises): running it twice
gives byte-identical files, which is what ``pengu protocol check`` relies on.

Backends, one per output language: codegen_cpp, codegen_py, codegen_readme (and
vectors, robot_codegen, xm430_codegen); this module is the driver.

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
and, from protocol/xm430.toml (pengu.protocol.xm430_codegen):
    firmware/include/pengu/xm430_gen.h      the XM430's control table, bits and units for the core
    host/pengu/servo/xm430/generated.py     the same for the host, the emulator and the simulation
"""
from __future__ import annotations

from pathlib import Path

from pengu.errors import StaleMjcf, StaleReadme
from pengu.protocol import schema as sch
from pengu.protocol.codegen_cpp import gen_cpp
from pengu.protocol.codegen_py import gen_py
from pengu.protocol.codegen_readme import README, TABLE_BEGIN, TABLE_END, gen_readme_table, splice_readme
from pengu.protocol.codegen_text import HEADER_LINE
from pengu.protocol.schema import Schema

__all__ = ["HEADER_LINE", "CPP_HEADER", "PY_TABLE", "README", "VECTORS", "BAD_VECTORS", "TABLE_BEGIN",
           "TABLE_END", "gen_cpp", "gen_py", "gen_readme_table", "splice_readme", "generate", "check", "write"]

CPP_HEADER = "firmware/include/pengu/protocol_gen.h"
PY_TABLE = "host/pengu/protocol/generated.py"
VECTORS = "protocol/vectors/messages.json"
BAD_VECTORS = "protocol/vectors/bad_frames.json"


# ---------------------------------------------------------------- driver


def generate(s: Schema | None = None, root: Path | None = None) -> dict[str, str]:
    """Every generated file's text, keyed by path relative to the repository root."""
    from pengu.protocol import robot_codegen as rcg
    from pengu.protocol import vectors
    from pengu.protocol import xm430_codegen as xcg
    from pengu.protocol.robot import load_robot
    from pengu.protocol.xm430 import load_xm430

    root = Path(root) if root is not None else sch.REPO_ROOT
    if s is None:
        s = sch.load_schema(root / "protocol" / "schema.toml")
    rc = load_robot(s, root / "protocol" / "robot.toml")
    xm = load_xm430(root / "protocol" / "xm430.toml")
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
        xcg.CPP_HEADER: xcg.gen_cpp(xm),
        xcg.PY_MODULE: xcg.gen_py(xm),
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

