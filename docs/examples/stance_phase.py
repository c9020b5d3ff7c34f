"""Where in the gait cycle each foot is alone on the floor, and what Gait R's lean does there.

    python docs/examples/stance_phase.py                                  # feet-under-hips-patch-flat, ~1 min
    python docs/examples/stance_phase.py feet-under-hips-patch-deep --hip-amp 12

Gait R moves the torso "toward and over the stance leg". The firmware's torso target is
-A sin(phase - lead) (firmware/src/core/gait.cpp: the left leg is longest at phase 90 deg, and a
negative roll leans left), so the lean toward the left foot peaks at phase 90 deg + lead. The
firmware takes the longer leg for the stance leg; on feet under the hips the foot that is alone
on the floor need not be centred there. This script measures it and tries the lean both ways:

1. C4 and C6 at mu 0.1 with the torso roll off (amplitude 0), seeds 0-2, at the model's walker
   gait (1.65 Hz, hip phase 340 deg, A_leg 70, offset 30) and the hip amplitude given: per
   1 ms substep of the metric window (from 3 s after the gait start) the gait phase, from a fit
   of the left crank's goal to sin(2 pi f t + phase0), and which foot alone touches the floor;
   the circular mean phase of each foot's single support ("mid-stance").
2. The lead that puts the lean's peak over the stance foot at its mid-stance
   (lead = mid-stance_left - 90 deg), the opposite one (+180 deg: the lean over the swing
   foot) and the firmware's default, each at 4 and 8 deg: single support, clearance, contact
   changes per foot per stride, torso lateral amplitude (means over the seeds that stood).

model/README.md, "Torso loop and Gait R", gives what it measured.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from pengu import constants as C
from pengu_sim.model.variants import get_variant
from pengu_sim.runner import build_rollout_model, rollout_batch

MU = 0.1
F_HZ, PHASE_DEG, LEG_AMP_DEG, HIP_OFFSET_DEG = 1.65, 340.0, 70.0, 30.0
SEEDS = range(3)
WINDOW_FROM_S = 3.0      # after the gait start: past the ramp and the warm-up


def run(model, variant, config, hip_amp_deg, torso_amp_deg, lead_deg, seed, record=False):
    return rollout_batch(config, MU, f_hz=[F_HZ], hip_phase_deg=[PHASE_DEG], leg_amp_deg=[LEG_AMP_DEG],
                         hip_amp_deg=[hip_amp_deg], hip_offset_deg=[HIP_OFFSET_DEG], model=model, variant=variant,
                         seed=seed, torso_amp_deg=torso_amp_deg, torso_phase_deg=lead_deg, record=record,
                         early_stop=not record)


def mid_stance_deg(rows) -> tuple[float, float, float, float]:
    """(left-alone fraction, its mean phase deg, right-alone fraction, its mean phase deg) of one recorded rollout."""
    tr = rows["trace"]
    t = np.asarray(tr["t_s"])[0] - np.asarray(tr["t_s"])[0][0]
    goal = np.asarray(tr["goal_rad"])[0][:, list(C.JOINTS).index("leg_l")]
    contact = np.asarray(tr["contact"])[0]
    dt = float(np.asarray(tr["contact_dt_s"])[0])
    end = int(np.asarray(tr["k_end"])[0])
    w = 2.0 * math.pi * F_HZ
    sel = (t >= WINDOW_FROM_S) & (np.arange(t.size) <= end)
    a, b = np.linalg.lstsq(np.stack([np.sin(w * t[sel]), np.cos(w * t[sel])], 1),
                           goal[sel] - goal[sel].mean(), rcond=None)[0]
    phase0 = math.atan2(b, a)                       # goal ~ sin(w t + phase0): the firmware's phase
    ts = (np.arange(contact.shape[0]) + 1) * dt     # the state after each substep
    keep = (ts >= WINDOW_FROM_S) & (ts <= t[min(end, t.size - 1)])
    ph = (w * ts[keep] + phase0) % (2.0 * math.pi)
    c = contact[keep]
    out = []
    for alone in (c[:, 0] & ~c[:, 1], c[:, 1] & ~c[:, 0]):
        p = ph[alone]
        mean = math.degrees(math.atan2(np.sin(p).mean(), np.cos(p).mean())) % 360.0 if p.size else float("nan")
        out += [float(alone.mean()), mean]
    return tuple(out)


def cell(model, variant, config, hip, amp, lead) -> str:
    acc = []
    for seed in SEEDS:
        r = run(model, variant, config, hip, amp, lead, seed)
        acc.append({k: float(np.asarray(r[k])[0]) for k in ("fell", "single_support_frac", "clear_med_m",
                                                            "contact_changes_per_stride", "torso_lateral_amp_m")})
    stood = [a for a in acc if not a["fell"]]
    if not stood:
        return f"{len(acc)}/{len(acc)} fell"

    def mean(k, scale=1.0):
        return scale * float(np.mean([a[k] for a in stood]))

    return (f"{len(acc) - len(stood)}/{len(acc)} fell; ss {mean('single_support_frac'):.2f} "
            f"clr {mean('clear_med_m', 1e3):.1f} cc {max(a['contact_changes_per_stride'] for a in stood):.1f} "
            f"lat {mean('torso_lateral_amp_m', 1e3):.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model", nargs="?", default="feet-under-hips-patch-flat")
    ap.add_argument("--hip-amp", type=float, default=28.0)
    args = ap.parse_args()
    variant = get_variant(args.model)
    print(f"# {variant.name}: mu {MU:g}, {F_HZ:g} Hz, hip phase {PHASE_DEG:g}°, A_leg {LEG_AMP_DEG:g}°, "
          f"A_hip {args.hip_amp:g}°, seeds {SEEDS.start}-{SEEDS.stop - 1}\n")
    print("| config | seed | left alone (fraction, mid-stance phase °) | right alone | the lean over the stance "
          "foot at mid-stance: lead ° |")
    print("| --- | --- | --- | --- | --- |")
    models = {config: build_rollout_model(config, MU, variant=variant) for config in ("C4", "C6")}
    leads = {}
    for config, model in models.items():
        mids = []
        for seed in SEEDS:
            fl, pl, fr, pr = mid_stance_deg(run(model, variant, config, args.hip_amp, 0.0, 0.0, seed, record=True))
            mids.append(pl)
            print(f"| {config} | {seed} | {fl:.2f}, {pl:.0f} | {fr:.2f}, {pr:.0f} | {(pl - 90.0 + 180) % 360 - 180:+.0f} |")
        mean = math.degrees(math.atan2(np.mean(np.sin(np.radians(mids))), np.mean(np.cos(np.radians(mids)))))
        leads[config] = (mean - 90.0 + 180.0) % 360.0 - 180.0
    print("\n| config | torso amplitude ° | lead ° | what it is | rollouts |")
    print("| --- | --- | --- | --- | --- |")
    for config, model in models.items():
        print(f"| {config} | 0 | – | torso roll off | {cell(model, variant, config, args.hip_amp, 0.0, 0.0)} |",
              flush=True)
        over = round(leads[config])
        opposite = (over + 360) % 360 - 180
        for amp in (4.0, 8.0):
            for lead, what in ((over, "lean over the stance foot at its mid-stance"),
                               (opposite, "lean over the swing foot"),
                               (C.DEFAULT_TORSO_PHASE_DEG, "the firmware's default")):
                print(f"| {config} | {amp:g} | {lead:+.0f} | {what} | "
                      f"{cell(model, variant, config, args.hip_amp, amp, float(lead))} |", flush=True)


if __name__ == "__main__":
    main()
