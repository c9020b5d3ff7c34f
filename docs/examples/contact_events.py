"""What a foot's contact changes are: swings, or 1 ms dropouts and touches.

    python docs/examples/contact_events.py feet-under-hips-mesh-patch C6 0.1 1.65 330 70 12
    #                                       variant                   cfg mu f    phase A_leg A_hip

The sweep's ``contact_changes_per_stride`` counts every change of the raw 1 ms contact
trace (the model's ``found`` contact sensors). This runs one rollout (hip offset 30 deg,
the default trial conditions) and splits each foot's trace after the settle and the ramp
(from 6 s) into its off- and on-intervals: long ones (>= 50 ms: a swing, a stance) and short
ones (a dropout of the contact, a touch). It prints the counts per foot, the shortest
intervals, and the left foot's trace from 8.0 to 10.5 s as ON<ms>/off<ms> runs.
model/README.md ("A foot of the soles' length with the patch") gives what it measured.
"""
from __future__ import annotations

import sys

import numpy as np

from pengu_sim.runner import rollout_batch

LONG_S = 0.05      # an interval this long is a swing or a stance, shorter a dropout or a touch
WINDOW_START_S = 6.0


def intervals(trace: np.ndarray, dt_s: float) -> list[tuple[bool, float]]:
    """(on, duration s) of each whole interval of a boolean trace (the cut ends dropped)."""
    edges = np.flatnonzero(trace[1:] != trace[:-1]) + 1
    runs = np.split(trace, edges)
    return [(bool(seg[0]), len(seg) * dt_s) for seg in runs[1:-1]]


def main(argv: list[str]) -> None:
    variant, config = argv[0], argv[1]
    mu, f_hz, phase, leg_amp, hip_amp = (float(a) for a in argv[2:7])
    r = rollout_batch(config, mu, f_hz=[f_hz], hip_phase_deg=[phase], leg_amp_deg=[leg_amp], hip_amp_deg=[hip_amp],
                      hip_offset_deg=[30.0], variant=variant, early_stop=False, record=True)
    tr = r["trace"]
    contact = tr["contact"][0].astype(bool)
    dt = float(tr["contact_dt_s"][0])
    start = int(round(WINDOW_START_S / dt))
    strides = (contact.shape[0] - start) * dt * f_hz
    print(f"{variant} {config} mu {mu:g}: fell {bool(r['fell'][0])}, contact changes per foot per stride "
          f"{float(r['contact_changes_per_stride'][0]):.1f}, clearance median {1e3 * float(r['clear_med_m'][0]):.1f} mm, "
          f"single support {float(r['single_support_frac'][0]):.2f}; {strides:.1f} strides from {WINDOW_START_S:g} s")
    for foot, name in ((0, "left"), (1, "right")):
        iv = intervals(contact[start:, foot], dt)
        off = [d for on, d in iv if not on]
        on = [d for on, d in iv if on]
        short = lambda xs: ", ".join(f"{1e3 * d:.0f}" for d in sorted(x for x in xs if x < LONG_S)[:8])  # noqa: E731
        print(f"  {name}: off long {sum(d >= LONG_S for d in off)}, off short {sum(d < LONG_S for d in off)} "
              f"[{short(off)} ms ...]; on long {sum(d >= LONG_S for d in on)}, on short {sum(d < LONG_S for d in on)} "
              f"[{short(on)} ms ...]")
    seg = contact[int(round(8.0 / dt)):int(round(10.5 / dt)), 0]
    print("  left, 8.0-10.5 s: " + " ".join(f"{'ON' if on else 'off'}{1e3 * d:.0f}" for on, d in intervals(seg, dt)))


if __name__ == "__main__":
    main(sys.argv[1:])
