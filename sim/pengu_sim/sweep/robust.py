"""The `robust` column: a successful controller whose immediate f × hip-phase
neighbours are all successful too (docs/DESIGN.md §3).

Edge rule (documented in docs/sweep.md):

- neighbours are the 4 grid points ±1 step in f (±0.05 Hz on the paper grid)
  and ±1 step in hip phase (±10°) at the same amplitudes and offset — not the
  diagonals;
- hip phase is circular when the swept phases are evenly spaced and close
  the circle (e.g. 0…350 step 10: 350° neighbours 0°); otherwise (a partial
  phase range) its ends are edges like f's;
- f is never circular: a controller at f = 1.20 or 2.00 Hz needs only the
  neighbours that exist (3 instead of 4).
- an axis with a single value contributes no neighbours.

The rule is applied to one complete plane at a time: a work unit *is* one
plane, so `robust` is computed before the unit's chunk is written.
"""
from __future__ import annotations

import numpy as np

from pengu.errors import InvalidValue


def robust_plane(success: np.ndarray, phase_circular: bool) -> np.ndarray:
    """success[n_f, n_phase] (bool) -> robust[n_f, n_phase] (bool)."""
    s = np.asarray(success, dtype=bool)
    if s.ndim != 2:
        raise InvalidValue(f"robust_plane needs a 2-D plane, got shape {s.shape}")
    r = s.copy()
    # f neighbours: only the ones that exist
    r[1:, :] &= s[:-1, :]
    r[:-1, :] &= s[1:, :]
    # hip-phase neighbours
    if phase_circular and s.shape[1] >= 3:
        r &= np.roll(s, 1, axis=1)
        r &= np.roll(s, -1, axis=1)
    else:
        r[:, 1:] &= s[:, :-1]
        r[:, :-1] &= s[:, 1:]
    return r
