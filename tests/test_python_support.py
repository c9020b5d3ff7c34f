"""The Python versions pyproject.toml allows are really supported: on the oldest one every
source parses, and `tomllib` (new in 3.11) always has the `tomli` backport as its fallback,
which pyproject.toml installs exactly where tomllib is missing."""
from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the tomli backport (see pyproject.toml)
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted(p for d in ("host", "sim", "tests") for p in (ROOT / d).rglob("*.py") if "__pycache__" not in p.parts)


def _oldest_python() -> tuple[int, int]:
    spec = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["requires-python"]
    m = re.fullmatch(r">=\s*3\.(\d+)", spec.strip())
    assert m, f"requires-python {spec!r}: expected '>=3.N'"
    return 3, int(m.group(1))


def test_every_source_parses_on_the_oldest_allowed_python():
    oldest = _oldest_python()
    bad = []
    for p in SOURCES:
        try:
            ast.parse(p.read_text(encoding="utf-8"), str(p), feature_version=oldest)
        except SyntaxError as exc:
            bad.append(f"{p.relative_to(ROOT)}:{exc.lineno}: {exc.msg}")
    assert not bad, f"syntax newer than Python {oldest[0]}.{oldest[1]}: {bad}"


def test_tomllib_always_falls_back_to_tomli_where_it_is_missing():
    oldest = _oldest_python()
    if oldest >= (3, 11):
        return  # tomllib is in every allowed Python
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]["dependencies"]
    assert any(re.fullmatch(r"tomli\s*>=\s*[\d.]+\s*;\s*python_version\s*<\s*['\"]3\.11['\"]", d) for d in deps), deps
    bare = []
    for p in SOURCES:
        tree = ast.parse(p.read_text(encoding="utf-8"))
        guarded = set()
        for node in ast.walk(tree):   # `try: import tomllib / except: import tomli as tomllib`, or an `if` on the version
            if isinstance(node, (ast.Try, ast.If)):
                branches = [node.body, node.orelse] + ([h.body for h in node.handlers] if isinstance(node, ast.Try) else [])
                names = [{a.name for s in b if isinstance(s, ast.Import) for a in s.names} for b in branches]
                if any("tomllib" in n for n in names) and any("tomli" in n for n in names):
                    guarded |= {id(s) for b in branches for s in b}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import) and any(a.name == "tomllib" for a in node.names) and id(node) not in guarded:
                bare.append(f"{p.relative_to(ROOT)}:{node.lineno}")
    assert not bare, f"`import tomllib` without the tomli fallback (Python {oldest[0]}.{oldest[1]} lacks it): {bare}"
