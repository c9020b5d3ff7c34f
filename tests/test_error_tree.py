"""One error tree: every PenguError subclass lives in pengu.errors with its
exit code, and the README's exit-code table lists exactly the codes in use."""
from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from pengu import errors

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = (ROOT / "host" / "pengu", ROOT / "sim" / "pengu_sim")


def _tree() -> list[type[errors.PenguError]]:
    """Every class of the error tree that is loaded, base first."""
    out, todo = [], [errors.PenguError]
    while todo:
        cls = todo.pop(0)
        if cls not in out:
            out.append(cls)
            todo.extend(cls.__subclasses__())
    return out


def _codes_in_use() -> set[int]:
    return {cls.exit_code for cls in _tree()} | {errors.OK_EXIT, errors.INTERRUPTED_EXIT}


def _table_codes(doc: Path) -> list[int]:
    """The exit codes of the first `| exit | meaning |` table in a Markdown file."""
    text = doc.read_text(encoding="utf-8")
    m = re.search(r"^\| exit \| meaning \|\n\| --- \| --- \|\n((?:\|.*\|\n)+)", text, re.M)
    assert m, f"{doc} has no '| exit | meaning |' table"
    return [int(row.split("|")[1]) for row in m.group(1).splitlines()]


def test_every_error_class_is_in_errors_py():
    """No module outside pengu.errors subclasses the tree (a class defined
    elsewhere would carry an exit code the table does not see)."""
    names = {cls.__name__ for cls in _tree()}
    outside = []
    for pkg in PACKAGES:
        for path in pkg.rglob("*.py"):
            if path == ROOT / "host" / "pengu" / "errors.py":
                continue
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                if not isinstance(node, ast.ClassDef):
                    continue
                bases = {b.attr if isinstance(b, ast.Attribute) else getattr(b, "id", None) for b in node.bases}
                if bases & names:
                    outside.append(f"{path.relative_to(ROOT)}: class {node.name}")
    assert not outside, f"error classes outside host/pengu/errors.py: {outside}"


def test_every_error_class_names_its_exit_code():
    for cls in _tree():
        assert cls.__module__ == "pengu.errors", cls
        assert "exit_code" in vars(cls), f"{cls.__name__} inherits its exit code instead of naming it"
        assert isinstance(cls.exit_code, int) and 1 <= cls.exit_code <= 125, cls


def test_the_tree_keeps_value_error_compatibility():
    assert issubclass(errors.InvalidValue, ValueError)
    assert issubclass(errors.FieldOutOfRange, errors.InvalidValue)
    assert issubclass(errors.TrialFileError, errors.AnalysisError)
    assert errors.TrialFileError.exit_code == errors.InvalidValue.exit_code


@pytest.mark.parametrize("doc", ["README.md", "docs/first-hour.md"])
def test_exit_code_tables_match_errors_py(doc):
    rows = _table_codes(ROOT / doc)
    assert len(rows) == len(set(rows)), f"{doc}: a code listed twice: {rows}"
    missing = _codes_in_use() - {errors.OK_EXIT} - set(rows)  # the walkthrough lists failures only
    assert not missing, f"{doc}: exit codes used in pengu.errors but not in the table: {sorted(missing)}"
    if doc == "README.md":  # the reference table has no code nothing uses
        assert set(rows) == _codes_in_use(), f"README lists codes nothing raises: {sorted(set(rows) - _codes_in_use())}"


def test_the_table_test_catches_a_missing_code(tmp_path):
    """The table check is not vacuous: drop one row and it fails."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    cut = re.sub(r"^\| 6 \|.*\n", "", text, count=1, flags=re.M)
    assert cut != text
    (tmp_path / "README.md").write_text(cut, encoding="utf-8")
    assert 6 not in _table_codes(tmp_path / "README.md")
    assert 6 in _codes_in_use()


def _raised_system_exits(source: str) -> list[int]:
    """Lines of source that raise SystemExit by hand (the error tree's exit codes are bypassed)."""
    lines = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Raise) and node.exc is not None:
            target = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
            if isinstance(target, ast.Name) and target.id == "SystemExit":
                lines.append(node.lineno)
    return lines


def test_no_module_raises_a_bare_system_exit():
    """A command fails by raising a PenguError (its class names the exit code), never SystemExit."""
    bad = {}
    for pkg in PACKAGES:
        for p in pkg.rglob("*.py"):
            if (hits := _raised_system_exits(p.read_text(encoding="utf-8"))):
                bad[str(p.relative_to(ROOT))] = hits
    assert not bad, f"raise a PenguError instead of SystemExit: {bad}"


def test_the_system_exit_scan_sees_one():
    assert _raised_system_exits("def f():\n    raise SystemExit(1)\n") == [2]
    assert _raised_system_exits("raise SystemExit\n") == [1]
    assert _raised_system_exits("raise PenguError('x')\ntry:\n    pass\nexcept SystemExit:\n    pass\n") == []
