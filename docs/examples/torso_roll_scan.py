"""How much weight the torso roll can move, and what Gait R's torso target does on feet under the hips.

    python docs/examples/torso_roll_scan.py                                  # feet-under-hips-patch-deep, ~1.5 min
    python docs/examples/torso_roll_scan.py feet-under-hips-patch

Gait R moves the torso toward the stance leg (the firmware's torso target: amplitude and lead,
protocol/robot.toml [default_gait]). Two measurements on the model named:

1. Mechanics, from the model at its neutral pose, for C4 and C6 (the two Gait R
   configurations): the torso subtree's mass, its COM's distance from the torso-roll axis, its
   inertia about the axis. For a sinusoidal roll of amplitude A at f = 1.6 Hz the torso servo's
   peak torque is (I w^2 + m g h) A (the torso an inverted pendulum on the axis, w = 2 pi f);
   its reaction on the legs is what shifts load between the feet, against m g d to carry the
   whole weight on one foot (d the half distance between the feet: 55 mm under the hips). The
   torso COM's sideways swing relative to the hips is h A, and the horizontal force that swing
   needs, m h A w^2, is set beside the floor's mu m g at mu 0.1.
2. Rollouts: the walkers of docs/examples/patch_sensitivity.py (1.6 Hz, A_leg 70, A_hip 12,
   offset 30 deg, the twelve hip phases, seed 0) at mu 0.1. C1 and C3 (Gait U) once; C4 and C6
   with the torso amplitude 0-16 deg at the default lead, then with the lead scanned over the
   circle at 4 and 8 deg. Per row: rollouts standing of 12, medians over those of single
   support, clearance, contact changes per foot per stride, torso lateral amplitude; and the
   rollouts with real steps (<= 4 changes, clearance >= 2 mm).

model/README.md, "Torso loop and Gait R", gives what it measured.
"""
from __future__ import annotations

import math
import sys

import mujoco
import numpy as np

from pengu import constants as C
from pengu_sim.model import build_model
from pengu_sim.runner import rollout_batch

VARIANT = sys.argv[1] if len(sys.argv) > 1 else "feet-under-hips-patch-deep"
MU = 0.1
F_HZ = 1.6
HALF_STANCE_M = 0.055        # the hips' (and these feet's) distance from the midline
PHASES = np.arange(0.0, 360.0, 30.0)


def subtree_inertia_about_axis(model, data, joint: str) -> tuple[float, float, float]:
    """(mass kg, COM distance from the joint axis m, inertia about the axis kg m^2) of the joint's subtree."""
    j = model.joint(joint).id
    root = int(model.jnt_bodyid[j])
    anchor, axis = data.xanchor[j], data.xaxis[j]

    def perp(r):
        return r - (r @ axis) * axis

    inertia = 0.0
    for k in range(model.nbody):
        p = k
        while p not in (0, root):
            p = int(model.body_parentid[p])
        if p != root:
            continue
        rot = data.ximat[k].reshape(3, 3)
        inertia += axis @ (rot @ np.diag(model.body_inertia[k]) @ rot.T) @ axis
        inertia += model.body_mass[k] * float(perp(data.xipos[k] - anchor) @ perp(data.xipos[k] - anchor))
    mass = float(model.body_subtreemass[root])
    return mass, float(np.linalg.norm(perp(data.subtree_com[root] - anchor))), float(inertia)


def mechanics() -> None:
    w = 2.0 * math.pi * F_HZ
    for config in ("C4", "C6"):
        model = build_model(config, MU, variant=VARIANT)
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, model.key("neutral").id)
        mujoco.mj_forward(model, data)
        m, h, inertia = subtree_inertia_about_axis(model, data, "torso_roll")
        weight = float(model.body_subtreemass[1]) * 9.81
        print(f"{config}: torso {m:.2f} kg, COM {1e3 * h:.0f} mm from the roll axis, inertia {inertia:.4f} kg m^2")
        for amp_deg in (4.0, 8.0, 16.0):
            a = math.radians(amp_deg)
            torque = (inertia * w * w + m * 9.81 * h) * a
            print(f"  A {amp_deg:4.1f} deg: servo torque {torque:.2f} N m = {torque / (weight * HALF_STANCE_M):.0%} of "
                  f"the weight onto one foot; torso COM swing {1e3 * h * a:.1f} mm; horizontal force "
                  f"{m * h * a * w * w:.2f} N against mu m g {MU * weight:.2f} N")


def scan_row(config: str, amp_deg: float, lead_deg: float) -> str:
    n = PHASES.size
    r = rollout_batch(config, MU, f_hz=np.full(n, F_HZ), hip_phase_deg=PHASES, leg_amp_deg=np.full(n, 70.0),
                      hip_amp_deg=np.full(n, 12.0), hip_offset_deg=np.full(n, 30.0), variant=VARIANT,
                      torso_amp_deg=amp_deg, torso_phase_deg=lead_deg, early_stop=False)
    ok = ~np.asarray(r["fell"], bool)

    def med(key: str, scale: float = 1.0) -> str:
        return f"{scale * float(np.nanmedian(r[key][ok])):.2f}" if ok.any() else "–"

    real = int((ok & (r["contact_changes_per_stride"] <= 4) & (r["clear_med_m"] >= 0.002)).sum())
    return (f"| {config} | {amp_deg:g} | {lead_deg:+.0f} | {int(ok.sum())} | {med('single_support_frac')} "
            f"| {med('clear_med_m', 1e3)} | {med('contact_changes_per_stride')} | {real} "
            f"| {med('torso_lateral_amp_m', 1e3)} |")


def main() -> None:
    print(f"{VARIANT}, mu {MU}\n")
    mechanics()
    lead = C.DEFAULT_TORSO_PHASE_DEG
    print("\n| config | torso amplitude [deg] | lead [deg] | stand of 12 | single support | clearance [mm] "
          "| contact changes | real steps | torso lateral [mm] |")
    print("| --- " * 9 + "|")
    for config in ("C1", "C3"):
        print(scan_row(config, C.DEFAULT_TORSO_AMP_DEG, lead), flush=True)
    for config in ("C4", "C6"):
        for amp in (0.0, 2.0, 4.0, 8.0, 16.0):
            print(scan_row(config, amp, lead), flush=True)
    for config in ("C4", "C6"):
        for amp in (4.0, 8.0):
            for ph in np.arange(-180.0, 180.0, 30.0):
                print(scan_row(config, amp, float(ph)), flush=True)


if __name__ == "__main__":
    main()
