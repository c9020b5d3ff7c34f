"""What a test may skip for, and what it may not.

Hard dependencies (pyproject.toml, the shim) are checked once for the whole
run by tests/conftest.py: a broken install fails, never skips. What is left
are things the package does not install:

- ``optional(module, why)``: a Python package of the ``[test]``, ``[ray]`` or
  ``[warp]`` extras only, used by no command of the package without it;
- ``tool(name, install)``: a program from the system (compilers, QEMU).

Both skip on a developer machine, saying why, and fail under CI (CI=true),
where .ci/run installs them all: a CI run never passes by skipping.
"""
from __future__ import annotations

import importlib
import os
import shutil

import pytest


def _missing(what: str) -> None:
    if os.environ.get("CI") == "true":
        pytest.fail(f"{what} (CI=true: .ci/run installs it)", pytrace=False)
    pytest.skip(what)


def optional(module: str, why: str):
    """Import an optional module, or skip (fail under CI) saying why it is optional."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        _missing(f"{module} is not installed ({exc}); optional: {why}")


def tool(name: str, install: str) -> str:
    """The path of a system program, or skip (fail under CI) saying how to install it."""
    path = shutil.which(name)
    if path is None:
        _missing(f"{name} is not installed: {install}")
    return path
