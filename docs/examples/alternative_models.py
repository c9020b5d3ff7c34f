"""What the alternative models of sim/pengu_sim/model/README.md do, measured (its tables).

    python docs/examples/alternative_models.py            # ~3 min on one core

Part 1, "Feet under the hips": the model variants ``feet-under-hips`` and
``feet-under-hips-in5mm`` for C1..C6 at mu 0.1 over crank amplitudes 70..100 deg
at 1.6 Hz, A_hip 12 deg, offset 30 deg, hip phase 60 deg (the phase that walks
forward on these feet; the default 240 deg walks backward on them), seed 0.
Part 2, "Creep and the friction constraint": the default gait on the default
model and on ``friction-stiff`` for C1..C6 at mu 0.1.

One rollout per row (pengu_sim.runner.rollout_batch with early_stop off, so that
a fall's row still carries the metrics up to the fall).
"""
from __future__ import annotations

import numpy as np

from pengu import constants
from pengu_sim.configs import CONFIGS
from pengu_sim.runner import rollout_batch

MU = 0.1
COLUMNS = ("fell", "fwd_speed_m_s", "double_support_frac", "single_support_frac", "clear_med_m",
           "clear_l_max_m", "contact_changes_per_stride", "torso_lateral_amp_m", "stance_creep_frac",
           "foot_sideways_speed_m_s")


def _rows(config: str, variant: str, leg_amps_deg, phase_deg: float) -> dict:
    n = len(leg_amps_deg)
    return rollout_batch(config, MU, f_hz=np.full(n, constants.DEFAULT_FREQ_HZ),
                         hip_phase_deg=np.full(n, phase_deg), leg_amp_deg=np.asarray(leg_amps_deg, float),
                         hip_amp_deg=np.full(n, constants.DEFAULT_HIP_AMP_DEG),
                         hip_offset_deg=np.full(n, constants.DEFAULT_HIP_OFFSET_DEG),
                         variant=variant, early_stop=False)


def _fmt(r: dict, i: int) -> str:
    def mm(key):
        return f"{1e3 * r[key][i]:.1f}"
    return (f"{'fell' if r['fell'][i] else 'stands'} | {r['fwd_speed_m_s'][i]:+.3f} | "
            f"{r['double_support_frac'][i]:.2f} / {r['single_support_frac'][i]:.2f} | "
            f"{mm('clear_med_m')} / {mm('clear_l_max_m')} | {r['contact_changes_per_stride'][i]:.0f} | "
            f"{mm('torso_lateral_amp_m')} | {r['stance_creep_frac'][i]:.2f} | {r['foot_sideways_speed_m_s'][i]:.3f} |")


HEAD = ("outcome | speed [m/s] | double / single support | clearance median / max [mm] | contact changes "
        "/ foot / stride | torso lateral amp [mm] | creep share | foot sideways speed [m/s] |")


def main() -> None:
    leg_amps = (70.0, 85.0, 100.0)
    print("| variant | config | A_leg [°] | " + HEAD)
    print("|" + " --- |" * 11)
    for variant in ("feet-under-hips", "feet-under-hips-in5mm"):
        for cfg in CONFIGS:
            r = _rows(cfg, variant, leg_amps, 60.0)
            for i, la in enumerate(leg_amps):
                print(f"| {variant} | {cfg} | {la:.0f} | " + _fmt(r, i), flush=True)
    print()
    print("| variant | config | " + HEAD)
    print("|" + " --- |" * 10)
    for variant in ("default", "friction-stiff"):
        for cfg in CONFIGS:
            r = _rows(cfg, variant, (constants.DEFAULT_LEG_AMP_DEG,), constants.DEFAULT_HIP_PHASE_DEG)
            print(f"| {variant} | {cfg} | " + _fmt(r, 0), flush=True)


if __name__ == "__main__":
    main()
