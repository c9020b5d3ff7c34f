"""Where the slip meter's "creep" comes from: each contact of the stance foot against its own cone.

    python docs/examples/creep_diagnosis.py                 # C4 and C6 at mu 0.1, four contact models
    python docs/examples/creep_diagnosis.py C6 0.1 noslip-10

The meter (pengu_sim.slip) splits the stance foot's travel by the foot's *net* contact
force: at the friction limit (sliding) or inside it (creep). A foot touches the floor at
several points (the sole mesh's vertices), and a net force inside the cone can hide
contacts that slide at their own limits in different directions. This script steps the
model in its own mj_step loop with the firmware's controller (the default gait, ideal IMU,
no pose perturbation, so no noise stream is involved), and for every physics step of the
metric window with a loaded foot it computes, per contact: the normal and tangential
force (mj_contactForce) and the sole's material velocity at the contact point. It prints
the meter's creep share (net-force test, as the sweep column ``stance_creep_frac``), the
share of the creep travel carried by contacts at their own limit (force-weighted), and the
median speed of the foot's material point at the centre of pressure while it "creeps".
"""
from __future__ import annotations

import math
import sys

import mujoco
import numpy as np

from firmware_loop import firmware_steps
from pengu_sim.configs import SETTLE_S
from pengu_sim.model import build_model
from pengu_sim.model.variants import Variant, get_variant
from pengu_sim.rollout.criteria import Criteria
from pengu_sim.slip import LIMIT_EPS, STANCE_LOAD_FRAC

ROLLOUT_END_S = 15.0
WARMUP_S = 1.0           # the metric window starts 1 s after the gait start, as the runner's
VARIANTS = ("default", "noslip-10", "cone-elliptic", "elliptic-noslip-10")


def _variant(name: str) -> Variant:
    if name == "elliptic-noslip-10":   # not a named variant: the elliptic cone with the noslip solver
        return Variant(name, "elliptic cone + noslip 10", cone="elliptic", noslip_iterations=10)
    return get_variant(name)


def diagnose(config: str, mu: float, variant: str) -> dict:
    model = build_model(config, mu, variant=_variant(variant))
    feet = [model.geom(f"foot_{s}").id for s in ("l", "r")]
    weight_n = float(model.body_subtreemass[0]) * -model.opt.gravity[2]
    fall_height_m = Criteria().fall_height_m
    dt = model.opt.timestep
    slide = creep = creep_at_own_limit = 0.0
    creep_speeds = []
    force = np.zeros(6)
    vel = np.zeros(6)
    for t, data in firmware_steps(model, config, end_s=ROLLOUT_END_S):
        if t < SETTLE_S + WARMUP_S or data.qpos[2] < fall_height_m:
            continue
        for gid in feet:
            cons = [i for i in range(data.ncon) if gid in (data.contact[i].geom1, data.contact[i].geom2)]
            if not cons:
                continue
            body = model.geom_bodyid[gid]
            mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
            omega, v_com, com = vel[:3].copy(), vel[3:].copy(), data.xipos[body]   # at the body's COM
            n_sum, f_net, cop, own_limit_n = 0.0, np.zeros(3), np.zeros(3), 0.0
            for i in cons:
                c = data.contact[i]
                mujoco.mj_contactForce(model, data, i, force)
                fn, ft = abs(force[0]), abs(force[1]) + abs(force[2])   # pyramid norm in the contact frame
                n_sum += fn
                f_net += force[:3] @ c.frame.reshape(3, 3)
                cop += fn * c.pos
                if ft >= (1.0 - LIMIT_EPS) * mu * fn:
                    own_limit_n += fn
            if n_sum < STANCE_LOAD_FRAC * weight_n:
                continue
            cop /= n_sum
            v_cop = v_com + np.cross(omega, cop - com)
            step_m = math.hypot(v_cop[0], v_cop[1]) * dt
            if abs(f_net[0]) + abs(f_net[1]) >= (1.0 - LIMIT_EPS) * mu * n_sum:
                slide += step_m
            else:
                creep += step_m
                creep_at_own_limit += step_m * own_limit_n / n_sum
                creep_speeds.append(step_m / dt)
    travel = slide + creep
    return {"config": config, "mu": mu, "variant": variant, "fell": bool(data.qpos[2] < fall_height_m),
            "travel_m": travel, "creep_share": creep / travel if travel else math.nan,
            "creep_on_contacts_at_own_limit": creep_at_own_limit / creep if creep else math.nan,
            "creep_speed_median_m_s": float(np.median(creep_speeds)) if creep_speeds else math.nan}


def main(argv: list[str]) -> None:
    cases = ([(argv[0], float(argv[1]), argv[2] if len(argv) > 2 else "default")] if argv else
             [(c, 0.1, v) for c in ("C4", "C6") for v in VARIANTS])
    print("| config | μ | contact model | fell | creep share (net force) | of the creep, on contacts at their "
          "own limit | material-point speed while creeping, median [mm/s] |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for config, mu, variant in cases:
        r = diagnose(config, mu, variant)
        print(f"| {config} | {mu:g} | `{variant}` | {'yes' if r['fell'] else 'no'} | {r['creep_share']:.2f} | "
              f"{r['creep_on_contacts_at_own_limit']:.3f} | {1000 * r['creep_speed_median_m_s']:.1f} |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
