"""A broken install fails the run: with the shim (or any hard dependency) missing, pytest stops
at once naming it, instead of skipping the tests that need it (tests/conftest.py)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# Hide one module from the interpreter, then run pytest on a test that does not itself need it.
HIDE = r"""
import sys
import pytest

class Hide:
    def find_spec(self, name, path=None, target=None):
        if name == sys.argv[1]:
            raise ModuleNotFoundError(f"No module named {name!r} (hidden by the test)")
        return None

sys.meta_path.insert(0, Hide())
sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", "tests/test_layout.py"]))
"""


@pytest.mark.parametrize("module", ["pengu._shim", "mujoco", "ezc3d"])
def test_a_missing_hard_dependency_fails_the_run(module):
    r = subprocess.run([sys.executable, "-c", HIDE, module], capture_output=True, text=True, cwd=ROOT,
                       timeout=120)
    assert r.returncode not in (0, 5), r.stdout + r.stderr          # 5: nothing collected
    assert f"{module} does not import" in r.stdout + r.stderr
    assert "passed" not in r.stdout and "skipped" not in r.stdout


def test_the_same_run_passes_with_everything_installed():
    r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/test_layout.py"],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
