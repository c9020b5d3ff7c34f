"""Feet under the hips with the contact patch (sim/pengu_sim/model/README.md, its tables).

    python docs/examples/patch_feet.py            # ~8 min on one core

The alternative model ``feet-under-hips-patch``: one ellipsoid foot under each
hip, the elliptic friction cone at the default floor's sinking (solref 0.018 s)
and the contact patch's resistance to rolling (condim 6, roll torque at most
0.01 m x the normal force). Part 1: C1..C6 at mu 0.1 on a plane of 36 gaits
(1.6 Hz, hip phase 0..330 deg by 30, A_leg 70/85/100 deg, A_hip 12 deg, offset
30 deg), seed 0. Part 2: C1 and C6 on the same plane with the solref time
constant (0.012 / 0.018 / 0.024 s) and the patch (0.005 / 0.01 / 0.015 /
0.02 m) moved, so that the support contrast can be seen not to hang on one
value of either.

"stands" = did not fall in the 13 s; "steps" = stands with a per-stride swing
clearance median of at least 3 mm and at most 4 contact changes per foot per
stride (the sensitivity check's "real steps"). Support fractions, clearance and
sideways foot speed are medians over the standing gaits.
"""
from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from pengu_sim.configs import CONFIGS
from pengu_sim.model.variants import get_variant
from pengu_sim.runner import rollout_batch

MU = 0.1
PLANE = list(itertools.product(range(0, 360, 30), (70.0, 85.0, 100.0)))


def plane(config: str, variant) -> dict:
    n = len(PLANE)
    return rollout_batch(config, MU, f_hz=np.full(n, 1.6), hip_phase_deg=np.array([p[0] for p in PLANE], float),
                         leg_amp_deg=np.array([p[1] for p in PLANE]), hip_amp_deg=np.full(n, 12.0),
                         hip_offset_deg=np.full(n, 30.0), variant=variant, early_stop=False)


def summary(r: dict) -> str:
    ok = ~np.asarray(r["fell"], bool)
    steps = ok & (r["clear_med_m"] >= 0.003) & (r["contact_changes_per_stride"] <= 4)
    def med(key, scale=1.0, fmt=".2f"):
        return format(scale * np.nanmedian(r[key][ok]), fmt) if ok.any() else "–"
    best = np.max(np.where(ok, r["fwd_speed_m_s"], -np.inf)) if ok.any() else float("nan")
    return (f"{ok.sum()}/{ok.size} | {steps.sum()} | {med('double_support_frac')} | {med('single_support_frac')} | "
            f"{med('clear_med_m', 1e3, '.1f')} | {med('contact_changes_per_stride', 1, '.1f')} | "
            f"{med('foot_sideways_speed_m_s', 1, '.3f')} | "
            f"{best:+.3f} |")


HEAD = ("stands | steps | double support | single support | clearance median [mm] | contact changes / foot / "
        "stride | sideways foot speed [m/s] | fastest standing [m/s] |")


def main() -> None:
    base = get_variant("feet-under-hips-patch")
    print("| config | " + HEAD)
    print("|" + " --- |" * 9)
    for cfg in CONFIGS:
        print(f"| {cfg} | " + summary(plane(cfg, base)), flush=True)
    print()
    print("| solref time constant [s] | patch [m] | config | " + HEAD)
    print("|" + " --- |" * 11)
    for tc, patch in itertools.product((0.012, 0.018, 0.024), (0.005, 0.01, 0.015, 0.02)):
        v = dataclasses.replace(base, name=f"patch-{tc}-{patch}", contact_timeconst_s=tc, rolling_patch_m=patch)
        for cfg in ("C1", "C6"):
            print(f"| {tc:g} | {patch:g} | {cfg} | " + summary(plane(cfg, v)), flush=True)


if __name__ == "__main__":
    main()
