"""Where an ellipsoid foot touches the floor, in the foot's own frame: inside the footprint
of a real foot of the soles' length (118 x 60 mm) or past it?

    python docs/examples/foot_footprint.py                              # feet-under-hips-patch-deep, 1 min
    python docs/examples/foot_footprint.py feet-under-hips-patch

An ellipsoid collision shape has no toe: a foot pitched by the hip swing keeps rolling on
its curved surface where a real foot would tip over its toe edge. For each gait below
(the slice's fastest robust C1 and C6 controllers of the deep foot at mu 0.1, a C3 one,
and gaits at the hardware's mu 0.12 with the study's hip amplitudes, 24-32 deg, at the
phases where these feet walk forward) this steps the model in its own mj_step loop with
the firmware's controller and collects every foot contact of the metric window (1 s
after the gait start to 15 s) in the foot geom's frame: the 99th percentile and the
largest distance from the foot's centre, fore-aft and sideways, and the share of the
normal load carried past 59 mm (a 118 mm foot's toe or heel) and past 30 mm sideways.
model/README.md, "Feet under the hips, with the contact patch", gives what it measured.
"""
from __future__ import annotations

import sys

import mujoco
import numpy as np

from firmware_loop import firmware_steps
from pengu import constants as C
from pengu_sim.configs import SETTLE_S
from pengu_sim.model import build_model
from pengu_sim.model.feet import HIP_FOOT_HALF_WIDTH_M, SOLE_HALF_LENGTH_M
from pengu_sim.model.variants import get_variant
from pengu_sim.rollout.criteria import Criteria

def run(config, mu, f, ph, al, ah, off, variant, end_s=15.0):
    """One rollout in its own mj_step loop (the firmware's controller, ideal IMU, no pose
    perturbation); every foot contact of the metric window in the foot geom's frame."""
    model = build_model(config, mu, variant=get_variant(variant))
    feet = [model.geom(f"foot_{s}").id for s in ("l", "r")]
    fall = Criteria().fall_height_m
    gait = (f, ph, al, ah, off, C.DEFAULT_TORSO_AMP_DEG, C.DEFAULT_TORSO_PHASE_DEG)
    xs, ys, ws = [], [], []
    force = np.zeros(6)
    fell = False
    for t, data in firmware_steps(model, config, gait, end_s):
        if data.qpos[2] < fall:
            fell = True
            break
        if t < SETTLE_S + 1.0:       # the metric window starts 1 s after the gait start
            continue
        for i in range(data.ncon):
            c = data.contact[i]
            g = c.geom1 if c.geom1 in feet else (c.geom2 if c.geom2 in feet else None)
            if g is None:
                continue
            mujoco.mj_contactForce(model, data, i, force)
            rot = data.geom_xmat[g].reshape(3, 3)
            p = rot.T @ (c.pos - data.geom_xpos[g])      # in the foot geom's frame
            xs.append(p[0])
            ys.append(p[1])
            ws.append(abs(force[0]))
    xs, ys, ws = map(np.asarray, (xs, ys, ws))
    if not len(xs):
        return dict(fell=fell)
    ax, ay = np.abs(xs), np.abs(ys)
    return dict(fell=fell, x99=np.percentile(ax, 99), xmax=ax.max(), y99=np.percentile(ay, 99), ymax=ay.max(),
                out_x=float(ws[ax > SOLE_HALF_LENGTH_M].sum() / ws.sum()),
                out_y=float(ws[ay > HIP_FOOT_HALF_WIDTH_M].sum() / ws.sum()))


def main(argv):
    var = argv[0] if argv else "feet-under-hips-patch-deep"
    # (config, mu, f Hz, hip phase, A_leg, A_hip, hip offset deg)
    cases = [("C1", 0.1, 1.65, 350, 70, 12, 30), ("C6", 0.1, 1.65, 330, 70, 12, 30), ("C3", 0.1, 1.6, 0, 70, 12, 30),
             ("C1", 0.12, 1.5, 0, 70, 24, 30), ("C3", 0.12, 1.5, 340, 70, 24, 30), ("C4", 0.12, 1.5, 0, 70, 24, 30),
             ("C6", 0.12, 1.5, 0, 70, 24, 30), ("C1", 0.12, 1.4, 20, 80, 32, 30), ("C6", 0.12, 1.4, 340, 75, 28, 30),
             ("C3", 0.12, 1.4, 340, 75, 28, 30)]
    print("| config | μ | f [Hz] | hip phase [°] | A_leg [°] | A_hip [°] | fell | contact fore-aft 99th pct / max [mm] "
          "| sideways 99th pct / max [mm] | load share past the toe or heel (> 59 mm) | past the side (> 30 mm) |")
    print("|" + " --- |" * 11)
    for cs in cases:
        r = run(*cs, var)
        if "x99" not in r:
            print(f"| {' | '.join(str(c) for c in cs[:6])} | {'yes' if r['fell'] else 'no'} | – | – | – | – |")
            continue
        print(f"| {' | '.join(f'{c:g}' if not isinstance(c, str) else c for c in cs[:6])} | {'yes' if r['fell'] else 'no'} "
              f"| {1e3 * r['x99']:.0f} / {1e3 * r['xmax']:.0f} | {1e3 * r['y99']:.0f} / {1e3 * r['ymax']:.0f} "
              f"| {r['out_x']:.2f} | {r['out_y']:.2f} |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
