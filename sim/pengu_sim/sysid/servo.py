"""The servo model that identification fits, and the MuJoCo model it lives in.

A Pengu servo (XM430-W350-T, position control) in the model is a MuJoCo
``position`` actuator on its joint (gain ``kp``) plus the joint's ``damping``,
``armature`` and ``frictionloss`` (model/README.md "Servo model"), and here
one more number the model did not have: the **command delay** of bus and
firmware, the time from the firmware's tick (when it computes the goal that
telemetry logs) to the moment the servo acts on it.

:class:`ServoParams` (pengu_sim.model.servo_params) holds those numbers per joint (JOINTS order) and writes
them into a compiled ``MjModel`` in place (no recompile: they are model
fields). The delay is applied to the goal sequence (:func:`delayed_controls`):
the control of a 1 ms physics step is the goal in force at ``t - delay``,
averaged over the step, so the rollout is a smooth function of the delay (a
least-squares fit needs that) and integer milliseconds reproduce a pure
shift exactly.

Fixed base (:func:`build_servo_model`): the free joint of ``hip_axis`` is
removed and the robot is lifted clear of the floor, as on a stand (bench
procedure, docs/sim-to-real.md).
"""
from __future__ import annotations

import numpy as np

from pengu.constants import JOINTS
# the parameters and their file live beside the model (its variants read them); re-exported here
from pengu_sim.model.servo_params import (  # noqa: F401
    ALL_PER_JOINT, BOUNDS, FILE_FORMAT, FILE_KIND, PER_JOINT, UNITS, ServoParams,
)

#: Height the stand lifts the hip axis by [m]: the soles hang 0.10 m above the
#: floor, more than the 0.04 m crank stroke plus the hip swing can lower them.
STAND_LIFT_M = 0.10

def build_servo_model(config: str = "C6", mu: float = 0.1, fixed_base: bool = True):
    """The scene's model; fixed_base: the hip axis bolted to a stand, soles off the floor."""
    import mujoco

    from pengu_sim.model import build_spec

    spec = build_spec(config, mu)
    if not fixed_base:
        return spec.compile()
    spec.delete(spec.key("neutral"))
    root = spec.body("hip_axis")
    for j in list(root.joints):
        if j.type == mujoco.mjtJoint.mjJNT_FREE:
            spec.delete(j)
    root.pos = [root.pos[0], root.pos[1], root.pos[2] + STAND_LIFT_M]
    model = spec.compile()
    from pengu_sim.model import NEUTRAL_GOALS_RAD

    spec.add_key(name="neutral", qpos=np.array(model.qpos0), ctrl=np.array(NEUTRAL_GOALS_RAD))
    spec.modelname = spec.modelname + " fixed-base"
    return spec.compile()


def servo_qpos_adr(model) -> np.ndarray:
    return np.array([int(model.joint(j).qposadr[0]) for j in JOINTS])


def delayed_controls(goal_t_s: np.ndarray, goals: np.ndarray, step_t_s: np.ndarray, delay_s: float,
                     dt_s: float) -> np.ndarray:
    """Controls of physics steps starting at step_t_s: the goal held from goal_t_s[k]
    (zero-order hold), seen ``delay_s`` later, averaged over each step [t, t + dt).

    goals (K, 5), goal_t_s (K,) increasing; before the first goal the first one holds.
    """
    goal_t_s = np.asarray(goal_t_s, float)
    goals = np.asarray(goals, float)
    a = np.asarray(step_t_s, float) - delay_s          # window start of each step
    b = a + dt_s
    # a goal index switch can fall inside [a, b) at most once (goal periods > dt)
    ka = np.clip(np.searchsorted(goal_t_s, a + 1e-12, side="right") - 1, 0, len(goal_t_s) - 1)
    kb = np.clip(np.searchsorted(goal_t_s, b - 1e-12, side="right") - 1, 0, len(goal_t_s) - 1)
    t_switch = goal_t_s[kb]
    frac_b = np.where(kb > ka, np.clip((b - t_switch) / dt_s, 0.0, 1.0), 0.0)
    return goals[ka] * (1.0 - frac_b)[:, None] + goals[kb] * frac_b[:, None]
