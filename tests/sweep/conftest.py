"""Helpers for the sweep tests.

Most tests drive the sweep machinery with the TEST DOUBLE evaluator
(tests/doubles/fake_sweep_evaluator.py: closed-form rows, no physics; the
sweep's subprocesses import it through the PYTHONPATH tests/conftest.py sets);
test_sweep_real.py and test_sweep_shortcuts.py use the real runner.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

FAKE = "fake_sweep_evaluator:fake_rollout_batch"
ROOT = Path(__file__).resolve().parents[2]


def pengu(*args: str, env: dict | None = None, check: bool = True, timeout: float = 300,
          **kw) -> subprocess.CompletedProcess:
    full_env = {**os.environ, "COLUMNS": "120", **(env or {})}
    proc = subprocess.run([sys.executable, "-m", "pengu.cli.main", *args], capture_output=True,
                          text=True, env=full_env, timeout=timeout, **kw)
    if check and proc.returncode != 0:
        raise AssertionError(f"pengu {' '.join(args)} failed ({proc.returncode}):\n"
                             f"{proc.stdout}\n{proc.stderr}")
    return proc


def same_rows(a, b) -> bool:
    """Bit-identical tables (NaN equal to NaN; float bits compared, not values)."""
    import numpy as np

    if a.column_names != b.column_names or a.num_rows != b.num_rows:
        return False
    for name in a.column_names:
        x = a.column(name).to_numpy(zero_copy_only=False)
        y = b.column(name).to_numpy(zero_copy_only=False)
        if x.dtype.kind == "f":
            if not np.array_equal(x.view(np.uint64 if x.itemsize == 8 else np.uint32),
                                  y.view(np.uint64 if y.itemsize == 8 else np.uint32)):
                return False
        elif not np.array_equal(x, y):
            return False
    return True
