"""Suite-wide setup: the hard dependencies must be there, and the test doubles are importable.

`pip install -e .` always builds the firmware shim (pengu._shim) and installs
every dependency in pyproject.toml, so a missing one is a broken install: the
run stops at once with one line naming it, instead of skipping every test that
needs it (a skip would read as a pass). Dependencies that are genuinely
optional go through `deps.optional` (tests/deps.py), which says why.

The test doubles (tests/doubles/: the sweep's fake evaluator, synthetic mocap
trials, the fake robot on a pseudo-terminal, the fake Dynamixel bus) are not part of the packages; this puts their folder on sys.path and on
PYTHONPATH, so that the `pengu` subprocesses and sweep workers a test starts can
import them by name too.
"""
from __future__ import annotations

import importlib
import os
import sys
from pathlib import Path

import pytest

# The dependency check below imports mujoco: choose its offscreen GL backend first, or the
# rendering tests (tests/sim/test_cli_run.py) fail and a second render aborts the process.
os.environ.setdefault("MUJOCO_GL", "egl")

DOUBLES = Path(__file__).resolve().parent / "doubles"

if str(DOUBLES) not in sys.path:
    sys.path.insert(0, str(DOUBLES))
if str(DOUBLES) not in os.environ.get("PYTHONPATH", "").split(os.pathsep):
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(DOUBLES), os.environ.get("PYTHONPATH")) if p)

#: module -> attributes it must have (pyproject.toml's dependencies, and the shim the install builds)
HARD_DEPENDENCIES = {
    "pengu._shim": ("Controller", "ControllerBatch", "Robot", "MainLoop", "FrameParser", "encode_message"),
    "pengu_sim.runner": ("rollout_batch",),
    "numpy": (), "click": (), "rich": (), "serial": (), "mujoco": (), "pyarrow": (), "matplotlib": (),
    "dynamixel_sdk": (), "platformio": (), "ezc3d": (), "imageio_ffmpeg": (),
}


def broken_hard_dependencies() -> list[str]:
    """One line per hard dependency that does not import or lacks what the tests use."""
    bad = []
    for name, attrs in HARD_DEPENDENCIES.items():
        try:
            mod = importlib.import_module(name)
        except Exception as exc:  # noqa: BLE001 - any import failure is a broken install
            bad.append(f"{name} does not import ({type(exc).__name__}: {exc})")
            continue
        missing = [a for a in attrs if not hasattr(mod, a)]
        if missing:
            bad.append(f"{name} lacks {', '.join(missing)} (an old build?)")
    return bad


def pytest_configure(config):
    bad = broken_hard_dependencies()
    if bad:
        raise pytest.UsageError("broken install, run `pip install -e '.[test]'`: " + "; ".join(bad))
