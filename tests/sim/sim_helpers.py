"""Helpers of the simulation tests: the documented walkers (docs/walkers.md).

A module of its own, not conftest.py: test folders share the module name
`conftest`, so `from conftest import ...` would pick whichever loaded first.
"""
from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")   # offscreen rendering; before mujoco is imported

import mujoco  # noqa: E402,F401 - a hard dependency (tests/conftest.py fails the run without it)

# (config, mu, f_hz, hip_phase_deg, leg_amp_deg, hip_amp_deg, hip_offset_deg) — docs/walkers.md
# Both are robust (their four f/phase grid neighbours succeed too) with margin on every criterion.
WALKERS = {
    "C1": ("C1", 0.1, 1.60, 240.0, 70.0, 12.0, 30.0),
    "C6": ("C6", 0.1, 1.60, 240.0, 70.0, 12.0, 30.0),
}

