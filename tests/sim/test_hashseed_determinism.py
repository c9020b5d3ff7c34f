"""Rollout rows do not depend on Python's hash seed (set and dict-of-str iteration order).

The sweep evaluates rows in many worker processes, each with its own random
PYTHONHASHSEED unless one is set; its resume and shard guarantees need a row
to be the same bits in any of them. Three gaits (one of them falling), short
rollouts with the default criteria (BNO055 noise and seeded pose
perturbations on), run in fresh interpreters with different hash seeds.
"""
from __future__ import annotations

import os
import pickle
import subprocess
import sys

import numpy as np

SCRIPT = r"""
import pickle, sys
from pengu_sim.runner import rollout_batch
rows = rollout_batch("C6", 0.1, f_hz=[1.6, 1.65, 2.5], hip_phase_deg=[240, 270, 90], leg_amp_deg=[70, 70, 143],
                     hip_amp_deg=[12, 12, 40], hip_offset_deg=[30, 30, 40], rollout_s=1.5)
sys.stdout.buffer.write(pickle.dumps(rows))
"""


def _rows(hash_seed: str) -> dict:
    env = {**os.environ, "PYTHONHASHSEED": hash_seed}
    r = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr.decode(errors="replace")
    return pickle.loads(r.stdout)


def _bits(a: np.ndarray):
    a = np.asarray(a)
    return a.view(np.uint64 if a.itemsize == 8 else np.uint32) if a.dtype.kind == "f" else a


def test_rows_are_bit_identical_for_any_pythonhashseed():
    a, b = _rows("1"), _rows("2718")
    assert list(a) == list(b)                                  # same columns, same order
    assert len(a["f_hz"]) == 3
    for name in a:
        x, y = np.asarray(a[name]), np.asarray(b[name])
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert np.array_equal(_bits(x), _bits(y)), name
    assert a["fell"].any() and not a["fell"].all()           # both kinds of row are compared
