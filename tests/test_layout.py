"""The repository keeps the layout and the set-up contract the README promises."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

TOP_LEVEL = ["firmware", "firmware/src", "firmware/include", "host", "sim", "protocol",
             "tests", "platformio.ini", "pyproject.toml", "README.md", ".ci/run", "CMakeLists.txt"]


def test_top_level_layout():
    missing = [p for p in TOP_LEVEL if not (ROOT / p).exists()]
    assert not missing, f"missing from the repository layout: {missing}"


def _readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- setup-commands -->\s*```(?:bash|sh)?\n(.*?)```", text, re.S)
    assert block, "README must hold the set-up commands in a block after <!-- setup-commands -->"
    return [line.strip() for line in block.group(1).splitlines()
            if line.strip() and not line.strip().startswith("#")]


def test_readme_gives_exactly_two_setup_commands():
    commands = _readme_commands()
    assert len(commands) == 2, commands
    assert "pip install" in commands[0] and "pengu sim" in commands[0]
    assert "pip install" in commands[1] and "pytest" in commands[1]


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    test_command = _readme_commands()[1]
    assert test_command in ci, f".ci/run must call the README's test command: {test_command!r}"


def test_pengu_help_lists_every_group():
    out = subprocess.run([sys.executable, "-m", "pengu.cli.main", "--help"],
                         capture_output=True, text=True, check=True).stdout
    for group in ["ports", "flash", "info", "gait", "telemetry", "servo", "protocol", "sim", "analyze"]:
        assert group in out


def _shared_fakes(path: Path) -> list[str]:
    """The Fake* classes a shared helper module (not a test file, not a conftest) defines."""
    import ast

    if path.name.startswith("test_") or path.name == "conftest.py":
        return []
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [n.name for n in tree.body if isinstance(n, ast.ClassDef) and n.name.startswith("Fake")]


def test_shared_test_doubles_live_in_tests_doubles():
    """A fake that several test files share is a test double: tests/doubles/, where the suite's
    conftest puts it on the path of every test and of the processes a test starts."""
    doubles = ROOT / "tests" / "doubles"
    bad = {str(p.relative_to(ROOT)): names for p in sorted((ROOT / "tests").rglob("*.py"))
           if not p.is_relative_to(doubles) and "__pycache__" not in p.parts and (names := _shared_fakes(p))}
    assert not bad, f"test doubles outside tests/doubles/: {bad}"
    assert {"fake_dxl.py", "fake_robot.py", "fake_sweep_evaluator.py", "synthetic_trials.py"} <= {
        p.name for p in doubles.glob("*.py")}
