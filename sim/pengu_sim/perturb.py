"""Seeded initial-pose perturbations, one per rollout (the study evaluates success
"over a controller sweep with friction and initial-pose perturbations").

    from pengu_sim.perturb import PosePerturbation, draw, apply
    offsets = draw(PosePerturbation(), seed, streams)     # per-rollout values
    qpos, com_lat = apply(model, qpos, offsets)           # the perturbed poses, re-seated

Each rollout's values are uniform in ±magnitude, drawn from the counter-based
hash of ``pengu_sim.sensors`` keyed by (seed, stream): the stream is the hash
of the row's controller inputs, so a grid point always gets the same
perturbation, whichever batch it runs in (and the same one for every
configuration and μ: the comparison between them is paired).

Magnitudes (``PosePerturbation``), about what a hand setting the robot down
or a slightly different standing pose gives:

- whole robot, about the hip-axis centre: roll ±1.5°, pitch ±1.5°, yaw ±5°;
- servo joints outside the crank–slider loops (torso_roll, hip_l, hip_r):
  ±1.5° each. The cranks are not perturbed: a crank offset without moving
  its rod and lower leg would break the loop's ``connect`` constraint, and the
  solver would snap it shut with an impulse, not a pose.
- The lateral COM offset this gives (roll of the whole robot and of the
  torso joint, hips) is measured, not set: ``perturb_com_lateral_m`` is the
  sideways shift of the whole-robot COM relative to the midpoint of the
  feet, against the unperturbed pose (typically a few mm).

After the rotation the robot is re-seated: moved vertically so that its
lowest foot point is where the unperturbed one was, so a perturbation starts
no contact impulse — a foot lifted by it falls back under gravity.

When (``Criteria.perturb``): ``"gait_start"`` (default) applies it to the
standing robot at the gait start, t = settle; ``"reset"`` to the neutral pose
at t = 0, before the 2 s settle; ``"off"``. The default is the gait start:

- there the gait meets exactly the drawn perturbation, so its magnitudes mean
  what they say. At the reset the settle filters it, in a way that depends on
  the model: measured on C6 at μ = 0.1 (8 controllers, curved-sole model), at
  the gait start the whole-robot roll differs from the unperturbed run by
  0.14° RMS (drawn 0.84°; on other draws up to 0.47° of 1.46°: the two inner
  edges of the soles leave a near-neutral band), the servo joints by 0.1–0.3° (drawn ~0.9°), but the
  pitch by 2.0° RMS (drawn 0.92°) — the fore-aft rocker has not come to rest
  after 2 s — and the yaw by 2.7° (drawn 2.1°, it slides); with the earlier
  ellipsoid feet the settle removed roll and pitch entirely (0.000° and
  0.016° RMS). tests/sim/test_perturb.py checks both modes.
- Every rollout of a configuration and μ then runs the same settle (the same
  simulation up to the gait start for equal hip offsets), so rollouts can
  share one settle and branch at the gait start.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from pengu_sim.columns import PERTURB_COLUMNS as _REGISTERED

PERTURB_MODES = ("gait_start", "reset", "off")
_SALT = 0x9E27B
PERTURB_COLUMNS = tuple(_REGISTERED)   # names and types: pengu_sim.columns


@dataclass(frozen=True)
class PosePerturbation:
    """Half-widths of the uniform perturbations (module doc)."""

    root_roll_deg: float = 1.5
    root_pitch_deg: float = 1.5
    root_yaw_deg: float = 5.0
    joint_deg: float = 1.5
    joints: tuple = ("torso_roll", "hip_l", "hip_r")

    def to_dict(self) -> dict:
        d = asdict(self)
        d["joints"] = list(self.joints)
        return d


def draw(p: PosePerturbation, seed: int, streams: np.ndarray) -> dict:
    """Per-rollout values (rad): roll, pitch, yaw (n,) and joints (n, len(p.joints))."""
    from pengu_sim.seeded import hash_uniform

    u = hash_uniform(int(seed) ^ _SALT, streams, 0, 3 + len(p.joints))
    return dict(roll=math.radians(p.root_roll_deg) * u[:, 0], pitch=math.radians(p.root_pitch_deg) * u[:, 1],
                yaw=math.radians(p.root_yaw_deg) * u[:, 2], joints=math.radians(p.joint_deg) * u[:, 3:],
                joint_names=tuple(p.joints))


def _quat_rpy(roll, pitch, yaw) -> np.ndarray:
    """(n, 4) wxyz of Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.stack([cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
                     cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr], axis=1)


def _quat_mul(a, b):
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], axis=1)


def apply(model, qpos: np.ndarray, offsets: dict, foot_geoms=("foot_l", "foot_r")):
    """Perturbed, re-seated copies of qpos rows (n, nq); returns (qpos, com_lateral_m (n,)).

    One mj_kinematics per rollout and pose (at the start of a rollout, never per tick).
    """
    import mujoco

    from pengu_sim.gait_check import GaitProbe, lowest_point, lowest_vertex

    probe = GaitProbe(model, foot_geoms)
    free = probe.root_body
    jroot = int(model.body_jntadr[free])
    qa = int(model.jnt_qposadr[jroot])
    adrs = [int(model.jnt_qposadr[model.joint(j).id]) for j in offsets["joint_names"]]
    data = mujoco.MjData(model)
    out = np.array(qpos, dtype=np.float64, copy=True)
    dq = _quat_rpy(offsets["roll"], offsets["pitch"], offsets["yaw"])
    out[:, qa + 3:qa + 7] = _quat_mul(dq, out[:, qa + 3:qa + 7])
    for k, a in enumerate(adrs):
        out[:, a] += offsets["joints"][:, k]

    def pose(q):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        low = np.stack([lowest_vertex(v, data.geom_xpos[g], data.geom_xmat[g]) if k == "mesh"
                        else lowest_point(k, s, data.geom_xpos[g], data.geom_xmat[g])
                        for k, s, g, v in zip(probe.kinds, probe.sizes, probe.feet, probe.verts)])
        side = data.xmat[free].reshape(3, 3)[:, 1].copy()
        side[2] = 0.0
        side /= max(np.linalg.norm(side), 1e-12)
        lat = float((data.subtree_com[free] - low.mean(axis=0)) @ side)
        return float(low[:, 2].min()), lat

    com_lat = np.zeros(len(out))
    for i in range(len(out)):
        z0, lat0 = pose(qpos[i])
        z1, _ = pose(out[i])
        out[i, qa + 2] += z0 - z1
        _, lat1 = pose(out[i])
        com_lat[i] = lat1 - lat0
    return out, com_lat
