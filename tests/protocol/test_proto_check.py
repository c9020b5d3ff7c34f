"""`pengu protocol check` passes on the tree, and fails (naming the file) after a
hand edit of any generated file or a schema change without regeneration.

Every mutation happens in a temporary copy of the protocol files, never in
the real tree.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from pengu.cli.main import cli
from pengu.constants import JOINTS
from pengu.protocol import codegen
from pengu.protocol import robot_codegen as rcg
from pengu.protocol import xm430_codegen as xcg
from pengu.protocol.schema import REPO_ROOT
from protocol_testlib import copy_protocol_tree, run_protocol

#: Generated from the schema (whose hash they carry) ...
SCHEMA_GENERATED = [codegen.CPP_HEADER, codegen.PY_TABLE, codegen.README, codegen.VECTORS, codegen.BAD_VECTORS]
#: ... from the robot constants ...
ROBOT_GENERATED = [rcg.CPP_HEADER, rcg.PY_MODULE, rcg.MJCF]
#: ... and from the XM430 description.
XM430_GENERATED = [xcg.CPP_HEADER, xcg.PY_MODULE]
GENERATED = SCHEMA_GENERATED + ROBOT_GENERATED + XM430_GENERATED


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A copy of the schema, the robot constants and every generated file, laid out like the repository."""
    return copy_protocol_tree(tmp_path, GENERATED)


run = run_protocol


def test_check_passes_on_the_real_tree_via_the_installed_command():
    r = subprocess.run([sys.executable, "-m", "pengu.cli.main", "protocol", "check"],
                       capture_output=True, text=True, cwd=REPO_ROOT, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "up to date" in r.stdout


def test_check_passes_on_a_copy(tree):
    r = run("check", "--root", str(tree))
    assert r.exit_code == 0, r.output


def _gen_in_fresh_process(root: Path, hash_seed: str) -> None:
    env = {**os.environ, "PYTHONHASHSEED": hash_seed}
    r = subprocess.run([sys.executable, "-m", "pengu.cli.main", "protocol", "gen", "--root", str(root)],
                       capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr


def _empty_copy(dst: Path, schema_text: str) -> Path:
    """protocol/ without any generated output: the schema (as given), the robot constants and the
    other hand-written files; of the two files generation splices into, the README with nothing
    between its table markers and the MJCF with every servo's ctrlrange blanked."""
    shutil.copytree(REPO_ROOT / "protocol", dst / "protocol")
    for rel in codegen.generate():
        (dst / rel).unlink(missing_ok=True)
    (dst / "protocol" / "schema.toml").write_text(schema_text, encoding="utf-8")
    readme = (REPO_ROOT / codegen.README).read_text(encoding="utf-8")
    b, e = readme.index(codegen.TABLE_BEGIN), readme.index(codegen.TABLE_END)
    (dst / codegen.README).write_text(readme[:b] + codegen.TABLE_BEGIN + "\n" + readme[e:], encoding="utf-8")
    mjcf = (REPO_ROOT / rcg.MJCF).read_text(encoding="utf-8")
    blank, n = re.subn(r'(<position\b[^>]*\bctrlrange=")[^"]*(")', r"\g<1>0 0\g<2>", mjcf)
    assert n == len(JOINTS) and blank != mjcf
    (dst / rcg.MJCF).parent.mkdir(parents=True, exist_ok=True)
    (dst / rcg.MJCF).write_text(blank, encoding="utf-8")
    return dst


def test_generation_from_scratch_reproduces_the_committed_files(tmp_path):
    """`pengu protocol gen` from the schema alone, in two fresh processes with different hash
    seeds (set iteration order), writes the committed files byte for byte; from a schema with one
    range changed, it writes different ones (so this comparison can fail)."""
    schema = (REPO_ROOT / "protocol" / "schema.toml").read_text(encoding="utf-8")
    outputs = list(codegen.generate())
    assert set(GENERATED) <= set(outputs)
    for seed in ("0", "4242"):
        root = _empty_copy(tmp_path / f"seed{seed}", schema)
        _gen_in_fresh_process(root, seed)
        for rel in outputs:
            text = (root / rel).read_text(encoding="utf-8")
            assert (root / rel).read_bytes() == (REPO_ROOT / rel).read_bytes(), f"{rel} (PYTHONHASHSEED={seed})"
            mark = {rcg.MJCF: rcg.MJCF_MARK, rcg.CPP_HEADER: rcg.HEADER_LINE, rcg.PY_MODULE: rcg.HEADER_LINE,
                    xcg.CPP_HEADER: xcg.HEADER_LINE, xcg.PY_MODULE: xcg.HEADER_LINE}
            assert mark.get(rel, codegen.HEADER_LINE) in text, rel
            assert "20" + "26-" not in text  # no dates
            assert text.endswith("\n")
    mutated = schema.replace("min = 0.2, max = 2.5", "min = 0.2, max = 2.4")
    assert mutated != schema
    root = _empty_copy(tmp_path / "mutated", mutated)
    _gen_in_fresh_process(root, "0")
    differ = [rel for rel in outputs if (root / rel).read_bytes() != (REPO_ROOT / rel).read_bytes()]
    assert set(SCHEMA_GENERATED) <= set(differ)   # the hash changes, so every file that carries it does


@pytest.mark.parametrize("rel", GENERATED)
def test_check_fails_after_hand_edit(tree, rel):
    p = tree / rel
    text = p.read_text(encoding="utf-8")
    lines = text.splitlines(keepends=True)
    lines.insert(len(lines) // 2, " \n" if rel.endswith((".h", ".py", ".md")) else "")
    if rel == codegen.README:
        edited = text.replace("| `set_gait` |", "| `set-gait` |", 1)
    elif rel == rcg.MJCF:  # a hand edit of a servo's range: the MJCF disagrees with the robot constants
        edited = text.replace('joint="hip_l" ctrlrange="-1.4 1.7"', 'joint="hip_l" ctrlrange="-1.4 1.8"', 1)
    elif rel.endswith(".json"):
        edited = text.replace('"seq": 0', '"seq": 1', 1) if '"seq": 0' in text else text.replace('"frames": 1', '"frames": 2', 1)
    else:
        edited = "".join(lines)
    assert edited != text
    p.write_text(edited, encoding="utf-8")
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0
    assert f"stale: {rel}" in r.output
    assert sum(line.startswith("stale:") for line in r.output.splitlines()) == 1
    # gen repairs it
    assert run("gen", "--root", str(tree)).exit_code == 0
    assert run("check", "--root", str(tree)).exit_code == 0
    assert p.read_text(encoding="utf-8") == text


def test_check_fails_after_schema_change_without_regeneration(tree):
    schema = tree / "protocol" / "schema.toml"
    text = schema.read_text(encoding="utf-8")
    schema.write_text(text.replace("min = 0.2, max = 2.5", "min = 0.2, max = 2.6"), encoding="utf-8")
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0
    for rel in SCHEMA_GENERATED:
        assert f"stale: {rel}" in r.output, rel  # the hash changes, so every file does
    assert run("gen", "--root", str(tree)).exit_code == 0
    assert run("check", "--root", str(tree)).exit_code == 0
    assert "kFreqHzMax = 2.6f" in (tree / codegen.CPP_HEADER).read_text(encoding="utf-8")


def test_check_fails_after_xm430_change_without_regeneration(tree):
    """A planted change of the XM430 description (the velocity unit) makes exactly its two
    generated files stale; gen writes the new value into both."""
    desc = tree / "protocol" / "xm430.toml"
    text = desc.read_text(encoding="utf-8")
    old = "velocity_unit_rpm = 0.229\n"
    assert text.count(old) == 1
    desc.write_text(text.replace(old, "velocity_unit_rpm = 0.23\n"), encoding="utf-8")
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0
    stale = {line.split("stale: ", 1)[1] for line in r.output.splitlines() if line.startswith("stale: ")}
    assert stale == set(XM430_GENERATED)
    assert run("gen", "--root", str(tree)).exit_code == 0
    assert run("check", "--root", str(tree)).exit_code == 0
    assert "constexpr float kRpmPerVelocityUnit = 0.23f;" in (tree / xcg.CPP_HEADER).read_text(encoding="utf-8")
    assert "\nVELOCITY_UNIT_RPM = 0.23\n" in (tree / xcg.PY_MODULE).read_text(encoding="utf-8")


def test_broken_xm430_description_is_a_clear_error(tree):
    desc = tree / "protocol" / "xm430.toml"
    text = desc.read_text(encoding="utf-8")
    desc.write_text(text.replace('{ addr = 64, size = 1, key = "torque_enable"', '{ addr = 64, size = 3, key = "torque_enable"'),
                    encoding="utf-8")
    r = CliRunner().invoke(cli, ["protocol", "check", "--root", str(tree)])
    assert r.exit_code != 0
    assert "(Torque Enable).size: 3 must be 1, 2 or 4" in r.output


def test_doc_only_change_is_stale_but_keeps_the_hash(tree):
    schema = tree / "protocol" / "schema.toml"
    text = schema.read_text(encoding="utf-8")
    schema.write_text(text.replace('doc = "Stride frequency f"', 'doc = "Stride frequency"'), encoding="utf-8")
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0
    assert f"stale: {codegen.CPP_HEADER}" in r.output
    assert f"stale: {codegen.VECTORS}" not in r.output  # vectors do not carry docs or change hash


def test_readme_without_markers_is_stale(tree):
    p = tree / codegen.README
    p.write_text(p.read_text(encoding="utf-8").replace(codegen.TABLE_END, ""), encoding="utf-8")
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0 and f"stale: {codegen.README}" in r.output


def test_missing_generated_file_is_stale(tree):
    (tree / codegen.PY_TABLE).unlink()
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0 and f"stale: {codegen.PY_TABLE}" in r.output


def test_broken_schema_is_a_clear_error(tree):
    schema = tree / "protocol" / "schema.toml"
    schema.write_text(schema.read_text(encoding="utf-8").replace('type = "f32", unit = "Hz", min = 0.2',
                                                                 'type = "f16", unit = "Hz", min = 0.2'), encoding="utf-8")
    r = CliRunner().invoke(cli, ["protocol", "check", "--root", str(tree)])
    assert r.exit_code != 0
    assert "unknown type 'f16'" in r.output
