"""How the feet under the hips walk when each foot sits a few millimetres in or out of its hip.

    python docs/examples/foot_placement_scan.py                          # feet-under-hips-patch-deep, ~1.5 min
    python docs/examples/foot_placement_scan.py feet-under-hips-patch

The study gives its feet as "ellipsoidal ... with non-concentric curvature centers", one on each
leg, and no dimensions: where a foot's lowest point sits relative to its hip is not published.
The standard set moves the placement by ±10 mm (`sole-out-10mm`, `sole-in-10mm`); this scan
moves the ellipsoid's centre inward of the hip's vertical (the variant field `foot_inward_m`;
negative = outward) in steps of a few millimetres, on the model named, everything else fixed.

Walkers: C1, C3, C4, C6 at mu 0.1, seeds 0-4 (the IMU noise and the pose perturbation), the
firmware in the loop, at that model's own walker gait (1.65 Hz, hip phase 340 deg, A_leg 70,
offset 30: `pengu sim sensitivity --base feet-under-hips-patch-deep --f 1.65 --phase 340`) with
A_hip 12 deg, and the same with A_hip 20 and 28 deg (inside the study's 12-32 deg axis).

Per placement and amplitude, per configuration: falls of 5, and over the seeds that stood the
single and double support, the clearance median, the largest contact changes per foot per
stride and the torso lateral amplitude. Then the sensitivity check's findings on those rows
(pengu_sim.report.sensitivity.findings: no walker falls, C1 mostly in double support, C6's single
support >= 1.5 x C1's, C6's larger torso sway, real steps for C1 and C6); creep is not measured
on these feet (the elliptic cone's boundary holds the rolling torque), so it reads "-".

Then a check of the reading the README gives (that a foot unloads by the robot's rolling
momentum, which the stride frequency drives): C1 and C6 at the model's own placement, A_hip 12
deg, the stride frequency 1.4-2.0 Hz, the same seeds; falls, speed, single support, clearance,
contact changes, torso lateral amplitude.

model/README.md, "Where the foot sits under the hip", gives what it measured.
"""
from __future__ import annotations

import sys
from dataclasses import replace

import numpy as np

from pengu_sim.model.variants import get_variant
from pengu_sim.report.sensitivity import FINDINGS, ROW_FIELDS, findings
from pengu_sim.runner import build_rollout_model, rollout_batch

BASE = get_variant(sys.argv[1] if len(sys.argv) > 1 else "feet-under-hips-patch-deep")
MU = 0.1
CONFIGS = ("C1", "C3", "C4", "C6")
SEEDS = range(5)
F_HZ, PHASE_DEG, LEG_AMP_DEG, HIP_OFFSET_DEG = 1.65, 340.0, 70.0, 30.0
HIP_AMPS_DEG = (12.0, 20.0, 28.0)
INWARD_MM = (-10.0, -5.0, -2.0, 0.0, 2.0, 5.0, 10.0)
FREQS_HZ = (1.4, 1.5, 1.6, 1.65, 1.7, 1.8, 1.9, 2.0)


def walker_rows(variant, hip_amp_deg: float, configs=CONFIGS, f_hz: float = F_HZ) -> list[dict]:
    """One row per (config, seed) in the sensitivity check's row format (its ``findings`` reads them)."""
    out = []
    for config in configs:
        model = build_rollout_model(config, MU, variant=variant)
        for seed in SEEDS:
            r = rollout_batch(config, MU, f_hz=[f_hz], hip_phase_deg=[PHASE_DEG], leg_amp_deg=[LEG_AMP_DEG],
                              hip_amp_deg=[hip_amp_deg], hip_offset_deg=[HIP_OFFSET_DEG], model=model,
                              variant=variant, seed=seed)
            row = {"config": config, "mu": MU, "seed": seed}
            for k in ROW_FIELDS:
                v = np.asarray(r[k])[0]
                row[k] = bool(v) if isinstance(v, np.bool_) else float(v)
            out.append(row)
    return out


def cell(rows: list[dict], config: str) -> str:
    """falls, then over the seeds that stood: single / double support, clearance mm, max changes, torso mm."""
    mine = [r for r in rows if r["config"] == config]
    stood = [r for r in mine if not r["fell"]]
    falls = f"{len(mine) - len(stood)}/{len(mine)}"
    if not stood:
        return f"{falls} fell"

    def mean(k, scale=1.0):
        v = [r[k] for r in stood if np.isfinite(r[k])]
        return scale * float(np.mean(v)) if v else float("nan")

    cc = max((r["contact_changes_per_stride"] for r in stood), default=float("nan"))
    return (f"{falls} fell; ss {mean('single_support_frac'):.2f} ds {mean('double_support_frac'):.2f} "
            f"clr {mean('clear_med_m', 1e3):.1f} cc {cc:.1f} lat {mean('torso_lateral_amp_m', 1e3):.1f}")


def main() -> None:
    def mark(v):
        return "–" if v is None else ("yes" if v else "no")

    print(f"# {BASE.name}: foot centre inward of the hip (mm; negative = outward), mu {MU:g}, "
          f"{F_HZ:g} Hz, phase {PHASE_DEG:g}°, A_leg {LEG_AMP_DEG:g}°, seeds {SEEDS.start}-{SEEDS.stop - 1}\n")
    head = ["A_hip", "inward mm"] + list(CONFIGS) + [name for name, _ in FINDINGS[:5]]
    print("| " + " | ".join(head) + " |")
    print("| " + " | ".join("---" for _ in head) + " |")
    for hip in HIP_AMPS_DEG:
        for inward_mm in INWARD_MM:
            variant = BASE if inward_mm == 0 else replace(
                BASE, name=f"{BASE.name}-inward-{inward_mm:g}mm", foot_inward_m=BASE.foot_inward_m + inward_mm / 1e3)
            rows = walker_rows(variant, hip)
            found = findings(rows)
            print(f"| {hip:g}° | {inward_mm:+g} | " + " | ".join(cell(rows, c) for c in CONFIGS) + " | "
                  + " | ".join(mark(found[name]) for name, _ in FINDINGS[:5]) + " |", flush=True)

    print(f"\n# the stride frequency at the model's placement, A_hip {HIP_AMPS_DEG[0]:g}°\n")
    print("| f [Hz] | C1 | C6 | speed C1 / C6 [m/s] |")
    print("| --- | --- | --- | --- |")
    for f_hz in FREQS_HZ:
        rows = walker_rows(BASE, HIP_AMPS_DEG[0], ("C1", "C6"), f_hz)
        speed = [np.mean([r["fwd_speed_m_s"] for r in rows if r["config"] == c and not r["fell"]] or [np.nan])
                 for c in ("C1", "C6")]
        print(f"| {f_hz:g} | {cell(rows, 'C1')} | {cell(rows, 'C6')} | {speed[0]:.3f} / {speed[1]:.3f} |", flush=True)


if __name__ == "__main__":
    main()
