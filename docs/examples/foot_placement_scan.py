"""How the feet under the hips walk when each foot sits a few millimetres in or out of its hip.

    python docs/examples/foot_placement_scan.py                          # feet-under-hips-patch-deep, ~1.7 min
    python docs/examples/foot_placement_scan.py feet-under-hips-patch
    python docs/examples/foot_placement_scan.py --radius-scales 1.75,2,2.5,3 --hip-amps 24,28,32 \
        --inward-mm=-2,0,2,5 --no-frequency-check                     # flatter feet, ~5 min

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

``--radius-scales`` adds the feet's curvature as an axis: both curvature radii at the lowest point
times each scale (the variant field `sole_radius_scale`: the vertical semi-axis divided, the
footprint kept), so that x2 on the deep foot is 180 mm sideways and 720 mm fore-aft. Each row
then names its scale.

Then (unless ``--no-frequency-check``) a check of the reading the README gives, that a foot
unloads by the robot's rolling momentum, which the stride frequency drives: C1 and C6 at the
model's own placement, the first hip amplitude, the stride frequency 1.4-2.0 Hz, the same seeds;
falls, speed, single support, clearance, contact changes, torso lateral amplitude.

model/README.md, "Where the foot sits under the hip" and "Flatter feet: the low COM steps, the
contrast goes", gives what it measured.
"""
from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from pengu_sim.model.variants import get_variant
from pengu_sim.report.sensitivity import FINDINGS, ROW_FIELDS, findings
from pengu_sim.runner import build_rollout_model, rollout_batch

MU = 0.1
CONFIGS = ("C1", "C3", "C4", "C6")
SEEDS = 5
F_HZ, PHASE_DEG, LEG_AMP_DEG, HIP_OFFSET_DEG = 1.65, 340.0, 70.0, 30.0
HIP_AMPS_DEG = (12.0, 20.0, 28.0)
INWARD_MM = (-10.0, -5.0, -2.0, 0.0, 2.0, 5.0, 10.0)
FREQS_HZ = (1.4, 1.5, 1.6, 1.65, 1.7, 1.8, 1.9, 2.0)


def walker_rows(variant, hip_amp_deg: float, seeds: int = SEEDS, configs=CONFIGS, f_hz: float = F_HZ) -> list[dict]:
    """One row per (config, seed) in the sensitivity check's row format (its ``findings`` reads them)."""
    out = []
    for config in configs:
        model = build_rollout_model(config, MU, variant=variant)
        for seed in range(seeds):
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


def moved(base, scale: float, inward_mm: float):
    """base with its curvature radii x scale and its feet inward_mm further inward (base itself at 1, 0)."""
    if scale == 1.0 and inward_mm == 0.0:
        return base
    return replace(base, name=f"{base.name}-radii-x{scale:g}-inward-{inward_mm:g}mm",
                   sole_radius_scale=base.sole_radius_scale * scale, foot_inward_m=base.foot_inward_m + inward_mm / 1e3)


def floats(text: str) -> tuple[float, ...]:
    return tuple(float(x) for x in text.split(","))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model", nargs="?", default="feet-under-hips-patch-deep")
    ap.add_argument("--radius-scales", type=floats, default=(1.0,))
    ap.add_argument("--hip-amps", type=floats, default=HIP_AMPS_DEG)
    ap.add_argument("--inward-mm", type=floats, default=INWARD_MM)
    ap.add_argument("--seeds", type=int, default=SEEDS)
    ap.add_argument("--no-frequency-check", dest="frequency_check", action="store_false")
    args = ap.parse_args()
    base = get_variant(args.model)

    def mark(v):
        return "–" if v is None else ("yes" if v else "no")

    print(f"# {base.name}: foot centre inward of the hip (mm; negative = outward), mu {MU:g}, "
          f"{F_HZ:g} Hz, phase {PHASE_DEG:g}°, A_leg {LEG_AMP_DEG:g}°, seeds 0-{args.seeds - 1}\n")
    head = ["radii ×", "A_hip", "inward mm"] + list(CONFIGS) + [name for name, _ in FINDINGS[:5]]
    print("| " + " | ".join(head) + " |")
    print("| " + " | ".join("---" for _ in head) + " |")
    for scale in args.radius_scales:
        for hip in args.hip_amps:
            for inward_mm in args.inward_mm:
                rows = walker_rows(moved(base, scale, inward_mm), hip, args.seeds)
                found = findings(rows)
                print(f"| {scale:g} | {hip:g}° | {inward_mm:+g} | " + " | ".join(cell(rows, c) for c in CONFIGS)
                      + " | " + " | ".join(mark(found[name]) for name, _ in FINDINGS[:5]) + " |", flush=True)
    if not args.frequency_check:
        return
    hip = args.hip_amps[0]
    print(f"\n# the stride frequency at the model's placement, A_hip {hip:g}°\n")
    print("| f [Hz] | C1 | C6 | speed C1 / C6 [m/s] |")
    print("| --- | --- | --- | --- |")
    for f_hz in FREQS_HZ:
        rows = walker_rows(base, hip, args.seeds, ("C1", "C6"), f_hz)
        speed = [np.mean([r["fwd_speed_m_s"] for r in rows if r["config"] == c and not r["fell"]] or [np.nan])
                 for c in ("C1", "C6")]
        print(f"| {f_hz:g} | {cell(rows, 'C1')} | {cell(rows, 'C6')} | {speed[0]:.3f} / {speed[1]:.3f} |", flush=True)


if __name__ == "__main__":
    main()
