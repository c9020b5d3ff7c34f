"""What the alternative models of sim/pengu_sim/model/README.md do, measured (its tables).

    python docs/examples/alternative_models.py            # ~7 min on one core

Part 1, "Feet under the hips": the model variants ``feet-under-hips`` and
``feet-under-hips-in5mm`` for C1..C6 at mu 0.1 over crank amplitudes 70..100 deg
at 1.6 Hz, A_hip 12 deg, offset 30 deg, hip phase 60 deg (the phase that walks
forward on these feet; the default 240 deg walks backward on them), seed 0.
Part 2, "Creep and the friction constraint": the default gait on the default
model and on ``friction-stiff`` for C1..C6 at mu 0.1.

Part 3, "The friction cone is not only a softer floor": the sensitivity walkers
(pengu_sim.report.sensitivity: the default gait, C1/C3/C4/C6 at mu 0.1 and C1/C4
at 0.5, seeds 0-2) on the pyramidal default and on the elliptic cone at solref
time constants 0.03 s (the variant ``cone-elliptic``), 0.018 s and 0.01 s: falls
and the walkers' foot penetration. Part 4: the ellipsoid feet of Part 1 (A_leg
70/85/100 deg, phase 60 deg) with the elliptic cone at those time constants.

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
    cone_part()


def cone_part() -> None:
    from pengu_sim.model.variants import Variant
    from pengu_sim.report import sensitivity

    fields = sensitivity.ROW_FIELDS
    sensitivity.ROW_FIELDS = fields + ("penetration_max_m",)
    try:
        print()
        print("| cone | solref time constant [s] | walkers fallen | penetration median / max [mm] |")
        print("| --- | --- | --- | --- |")
        for cone, tc in (("pyramidal", 0.03), ("elliptic", 0.03), ("elliptic", 0.018), ("elliptic", 0.01)):
            v = Variant(f"{cone}-{tc}", "cone experiment", cone=cone, contact_timeconst_s=tc)
            rows = sensitivity.run_variant(v, 3)
            pen = 1e3 * np.array([r["penetration_max_m"] for r in rows])
            print(f"| {cone} | {tc:g} | {sum(r['fell'] for r in rows)} / {len(rows)} | "
                  f"{np.nanmedian(pen):.1f} / {np.nanmax(pen):.1f} |", flush=True)
    finally:
        sensitivity.ROW_FIELDS = fields
    print()
    print("| feet, cone, time constant [s] | config | A_leg [°] | " + HEAD)
    print("|" + " --- |" * 11)
    for tc in (0.03, 0.018, 0.01):
        v = Variant(f"ellipsoids-elliptic-{tc}", "cone experiment", feet="ellipsoids", cone="elliptic",
                    contact_timeconst_s=tc)
        for cfg in ("C1", "C6"):
            r = _rows(cfg, v, (70.0, 85.0, 100.0), 60.0)
            for i, la in enumerate((70.0, 85.0, 100.0)):
                print(f"| ellipsoids, elliptic, {tc:g} | {cfg} | {la:.0f} | " + _fmt(r, i), flush=True)


if __name__ == "__main__":
    main()
