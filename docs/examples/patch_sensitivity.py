"""The standard set's choices moved on the alternative model feet-under-hips-patch, or on the
one named (sim/pengu_sim/model/README.md, "Feet under the hips, with the contact patch").

    python docs/examples/patch_sensitivity.py        # ~6 min on one core
    python docs/examples/patch_sensitivity.py feet-under-hips-patch-deep   # the deeper foot
    python docs/examples/patch_sensitivity.py feet-under-hips-patch-deep -90   # Gait R's torso lead -90 deg

Each variant of the standard set (pengu_sim.model.variants.STANDARD_SET) moves
one choice of the default model; here the same choice is moved on
feet-under-hips-patch instead: the cone flipped (to pyramidal, at the same
solref and at the 0.03 s that sinks as deep), impratio 10, the solref time
constant and damping ratio x 2/3 and x 4/3 of the patch model's, both foot
radii x 0.8 and x 1.2 (the ellipsoid's vertical semi-axis divided, footprint
kept), the feet 10 mm outward and inward, the supply rows, the old servo
figures, the 0.5 ms step; and the patch itself x 1/2 and x 2.

Walkers: 1.6 Hz, A_leg 70 deg, A_hip 12 deg, offset 30 deg, the twelve hip
phases 0..330 deg by 30 deg, seed 0; C1, C3, C4, C6 at mu 0.1 and C1, C4 at
mu 0.5. Columns are medians over the gaits that stood. Findings: C1 in double
support for more than half the cycle; C6's single support at least 1.5 x C1's
(and above it: two zeros do not count);
C6's torso lateral amplitude larger than C1's; C6's steps real (contact
changes <= 4 per foot per stride, clearance median >= 2 mm); creep under 25 %
of the stance travel at mu 0.1 (mean over the standing walkers). A second argument sets Gait R's
torso lead in degrees (the firmware's torso phase; default the default gait's, -50 deg).
"""
from __future__ import annotations

import dataclasses
import sys

import numpy as np

from pengu import constants as C
from pengu_sim.model.variants import STANDARD_SET, Variant, compose, get_variant
from pengu_sim.runner import rollout_batch

BASE = get_variant(sys.argv[1] if len(sys.argv) > 1 else "feet-under-hips-patch")
TORSO_LEAD_DEG = float(sys.argv[2]) if len(sys.argv) > 2 else C.DEFAULT_TORSO_PHASE_DEG
PHASES = np.arange(0.0, 360.0, 30.0)
CASES = (("C1", 0.1), ("C3", 0.1), ("C4", 0.1), ("C6", 0.1), ("C1", 0.5), ("C4", 0.5))


def composed() -> list[Variant]:
    """The base, then each moved choice of the standard set composed on it (variants.compose), labelled
    by the choice; the flipped cone also at the 0.03 s that sinks as deep; then the patch x 1/2 and x 2."""
    out = [BASE]
    for name in STANDARD_SET[1:]:
        var = compose(BASE, get_variant(name))
        if var.cone != BASE.cone:
            out.append(dataclasses.replace(var, name=f"cone-{var.cone} (0.03 s)", contact_timeconst_s=0.03))
            name = f"cone-{var.cone} ({var.contact_timeconst_s:g} s)"
        out.append(dataclasses.replace(var, name=name))
    for k in (0.5, 2.0):
        out.append(dataclasses.replace(BASE, name=f"patch x {k:g}", rolling_patch_m=BASE.rolling_patch_m * k))
    return out


def run(variant: Variant) -> dict:
    rows = {}
    for config, mu in CASES:
        n = PHASES.size
        rows[config, mu] = rollout_batch(config, mu, f_hz=np.full(n, 1.6), hip_phase_deg=PHASES,
                                         leg_amp_deg=np.full(n, 70.0), hip_amp_deg=np.full(n, 12.0),
                                         hip_offset_deg=np.full(n, 30.0), variant=variant, early_stop=False,
                                         torso_phase_deg=TORSO_LEAD_DEG)
    return rows


def med(r: dict, key: str) -> float:
    ok = ~np.asarray(r["fell"], bool)
    return float(np.nanmedian(r[key][ok])) if ok.any() else float("nan")


def yes(flag) -> str:
    return "–" if flag is None else ("yes" if flag else "no")


def main() -> None:
    print("| variant | stand | C1 single / double | C6 single / double | C6 clearance [mm] / changes | "
          "torso lateral C1 / C6 [mm] | creep share μ0.1 | sideways C3 / C6 [m/s] | C1 mostly double | "
          "C6 single ≥ 1.5 × C1 | C6 larger torso sway | C6 real steps | creep < 25 % |")
    print("|" + " --- |" * 13)
    for v in composed():
        rows = run(v)
        stand = sum(int((~r["fell"]).sum()) for r in rows.values())
        total = sum(r["fell"].size for r in rows.values())
        c1, c6 = rows["C1", 0.1], rows["C6", 0.1]
        s1, d1, s6, d6 = (med(c1, "single_support_frac"), med(c1, "double_support_frac"),
                          med(c6, "single_support_frac"), med(c6, "double_support_frac"))
        t1, t6 = med(c1, "torso_lateral_amp_m"), med(c6, "torso_lateral_amp_m")
        clr6, chg6 = med(c6, "clear_med_m"), med(c6, "contact_changes_per_stride")
        # NaN where the slip meter has no friction-limit test (pengu_sim.slip): "–", not measured
        creep = [x for (cfg, mu), r in rows.items() if mu == 0.1 for x in r["stance_creep_frac"][~r["fell"]]
                 if np.isfinite(x)]
        creep_mean = float(np.nanmean(creep)) if creep else float("nan")
        both = not (np.isnan(s1) or np.isnan(s6))
        print(f"| {v.name} | {stand}/{total} | {s1:.2f} / {d1:.2f} | {s6:.2f} / {d6:.2f} | {1e3 * clr6:.1f} / {chg6:.1f} | "
              f"{1e3 * t1:.1f} / {1e3 * t6:.1f} | {creep_mean:.2f} | {med(rows['C3', 0.1], 'foot_sideways_speed_m_s'):.3f} / "
              f"{med(c6, 'foot_sideways_speed_m_s'):.3f} | {yes(d1 > 0.5 if not np.isnan(d1) else None)} | "
              f"{yes(s6 >= 1.5 * s1 and s6 > s1 if both else None)} | {yes(t6 > t1 if both else None)} | "
              f"{yes(chg6 <= 4 and clr6 >= 0.002 if not np.isnan(s6) else None)} | "
              f"{yes(creep_mean < 0.25 if creep else None)} |", flush=True)


if __name__ == "__main__":
    main()
