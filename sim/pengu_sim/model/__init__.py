"""The MuJoCo model of Pengu: robot file + scene file, built per configuration.

Public API (used by the runner, the sweep, SITL and the analysis)::

    from pengu_sim.model import build_model, build_spec, JOINTS, NEUTRAL_GOALS_RAD
    model = build_model("C6", mu=0.1)       # mujoco.MjModel, keyframe "neutral"
    data = mujoco.MjData(model); reset_neutral(model, data)

    body_names(model)                       # every body, e.g. "torso", "hip_l_link", "leg_l_shin"
    segment_positions(model, data)          # {body: (xpos, xipos, mass)} for virtual mocap markers

    from pengu_sim.sensors import SimRobot  # one robot stepped at the control rate (SITL)

Files: ``pengu.xml`` (robot: bodies, joints, the crank-slider loops, servos,
sensors) and ``scene.xml`` (floor, light, cameras, the foot-floor contact pairs
and foot contact sensors). ``build_spec`` loads the scene, places the torso
ballast for the configuration's COM ratio (solved from MuJoCo's own subtree COM
in the neutral pose, so the ratio holds exactly whatever the geometry), sets
the friction of both foot-floor pairs to mu and adds the keyframe ``neutral``.
See README.md in this folder for every number and where it comes from.

Names derive from each other: joint ``hip_l``, its body ``hip_l_link``, its
actuator ``hip_l_act``, its sensor ``hip_l_pos``; the crank of ``leg_l`` is body
``leg_l_link``, its rod ``leg_l_rod``, the sliding lower leg ``leg_l_shin``,
the foot geom ``foot_l``.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

from pengu import constants
from pengu.constants import JOINTS
from pengu_sim.configs import HIP_AXIS_HEIGHT_M, TOTAL_MASS_KG, Config, get_config

if TYPE_CHECKING:  # mujoco is imported inside the functions (heavy)
    import mujoco

MODEL_DIR = Path(__file__).resolve().parent
ROBOT_XML = MODEL_DIR / "pengu.xml"
SCENE_XML = MODEL_DIR / "scene.xml"

# JOINTS: the joint order everywhere (enum Joint of protocol/schema.toml, via pengu.constants).
ACTUATORS = tuple(f"{j}_act" for j in JOINTS)
# Hip angle at which the legs are vertical under an upright torso (rad): the
# hip zero sits 30 deg from it, so that the sweep's hip-offset range 20..40 deg
# is centred on the upright pose (README "Joint zeros").
HIP_VERTICAL_RAD = constants.HIP_VERTICAL_RAD      # protocol/robot.toml [model] hip_vertical_deg
# Servo goals of the neutral standing pose (rad, JOINTS order).
NEUTRAL_GOALS_RAD = (0.0, HIP_VERTICAL_RAD, HIP_VERTICAL_RAD, 0.0, 0.0)

# Crank-slider geometry (m): crank radius, rod length; crank zero at mid-stroke.
CRANK_RADIUS_M = 0.020
ROD_LENGTH_M = 0.050
# Crank angle from bottom dead centre at mid-stroke: cos(beta0) = r / (2 L).
CRANK_MIDSTROKE_FROM_BDC_RAD = math.acos(CRANK_RADIUS_M / (2.0 * ROD_LENGTH_M))

BALLAST_BODY = "ballast"
FOOT_GEOMS = ("foot_l", "foot_r")
FOOT_PAIRS = ("foot_l_floor", "foot_r_floor")
# condim 4 spin friction: a sole pressed on the floor over a patch of radius a
# resists spinning with (2/3)·mu·N·a; a ~15 mm patch under the robot's weight
# gives 0.01 m per unit mu (README "Contact"), so spin friction scales with mu.
TORSIONAL_PATCH_M = 0.01
ROLLING_FRICTION_M = 1e-4     # unused by condim 4, kept small (a variant's rolling_patch_m replaces it)


def torsional_friction_m(mu: float) -> float:
    """The torsional (spin) friction coefficient for floor friction mu (m)."""
    return TORSIONAL_PATCH_M * mu


def build_spec(config: "str | Config", mu: float, *, torsional_m: float | None = None,
               contact_timeconst_s: float | None = None, variant=None) -> "mujoco.MjSpec":
    """The scene's MjSpec for one configuration and floor friction mu.

    torsional_m overrides the spin friction (default torsional_friction_m(mu));
    contact_timeconst_s overrides the foot-floor solref time constant (0.03 s);
    variant: a model variant's name or Variant (pengu_sim.model.variants; None or
    "default" = the documented model, unchanged).
    """
    from pengu_sim.model.variants import apply_variant, get_variant

    import mujoco
    import numpy as np

    from pengu.errors import InvalidValue  # a ValueError: callers that catch ValueError still do

    cfg = get_config(config)
    var = get_variant(variant)
    if not 0.0 < mu <= 2.0:  # also refuses NaN
        raise InvalidValue(f"mu {mu} outside (0, 2]")
    spec = mujoco.MjSpec.from_file(str(SCENE_XML))
    apply_variant(spec, var)
    if torsional_m is not None:
        spin = torsional_m
    elif var.torsional_patch_m is not None:
        spin = var.torsional_patch_m * mu
    else:
        spin = torsional_friction_m(mu)
    roll = ROLLING_FRICTION_M if var.rolling_patch_m is None else var.rolling_patch_m
    for name in FOOT_PAIRS:
        pair = spec.pair(name)
        pair.friction = [mu, mu, spin, roll, roll]
        if contact_timeconst_s is not None:
            pair.solref = [contact_timeconst_s, pair.solref[1]]

    # Ballast height for the COM ratio: the COM height is linear in it.
    ballast = spec.body(BALLAST_BODY)
    ballast.pos = [0.0, 0.0, 0.0]
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    root = model.body("hip_axis").id
    mass = float(model.body_subtreemass[root])
    m_ballast = float(model.body(BALLAST_BODY).mass[0])
    com0 = float(data.subtree_com[root][2])
    hip_z = float(data.xpos[root][2])
    target = cfg.com_ratio * hip_z
    z_ballast = (target - com0) * mass / m_ballast
    ballast.pos = [0.0, 0.0, z_ballast]

    spec.add_key(name="neutral", qpos=np.array(model.qpos0), ctrl=np.array(NEUTRAL_GOALS_RAD))
    spec.modelname = f"pengu {cfg.name} mu={mu:g}" + ("" if var.is_default else f" variant={var.name}")
    return spec


def build_model(config: "str | Config", mu: float, **kwargs) -> "mujoco.MjModel":
    """Compile the scene for a configuration (name or Config) and friction mu."""
    return build_spec(config, mu, **kwargs).compile()


def reset_neutral(model: "mujoco.MjModel", data: "mujoco.MjData") -> None:
    """Reset data to the neutral standing pose with the neutral servo goals."""
    import mujoco

    mujoco.mj_resetDataKeyframe(model, data, model.key("neutral").id)
    mujoco.mj_forward(model, data)


def ballast_height_m(model: "mujoco.MjModel") -> float:
    """Height of the ballast centre above the hip axis in this model (m)."""
    return float(model.body(BALLAST_BODY).pos[2])


def com_ratio(model: "mujoco.MjModel") -> float:
    """Whole-robot COM height / hip-axis height in the neutral pose (MuJoCo's subtree COM)."""
    import mujoco

    data = mujoco.MjData(model)
    reset_neutral(model, data)
    root = model.body("hip_axis").id
    return float(data.subtree_com[root][2] / data.xpos[root][2])


def model_hash() -> str:
    """SHA-256 (hex, 16 chars) over the model files and this builder: identifies sweep results."""
    import hashlib

    h = hashlib.sha256()
    for path in (ROBOT_XML, SCENE_XML, Path(__file__), MODEL_DIR / "variants.py", MODEL_DIR / "feet.py",
                 *sorted((MODEL_DIR / "assets").glob("*.obj"))):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def body_names(model: "mujoco.MjModel") -> list[str]:
    """Names of the robot's bodies (world excluded), in model order."""
    return [model.body(i).name for i in range(1, model.nbody)]


def segment_positions(model: "mujoco.MjModel", data: "mujoco.MjData") -> dict[str, tuple]:
    """Per robot body: (frame origin xpos[3], COM xipos[3], mass kg), world frame (m).

    For placing virtual markers and checking a mocap mass model: the
    whole-body COM is sum(mass * xipos) / sum(mass).
    """
    out = {}
    for i in range(1, model.nbody):
        out[model.body(i).name] = (data.xpos[i].copy(), data.xipos[i].copy(), float(model.body_mass[i]))
    return out


__all__ = [
    "ACTUATORS", "BALLAST_BODY", "CRANK_MIDSTROKE_FROM_BDC_RAD", "CRANK_RADIUS_M", "FOOT_GEOMS",
    "HIP_AXIS_HEIGHT_M", "HIP_VERTICAL_RAD", "JOINTS", "NEUTRAL_GOALS_RAD", "ROBOT_XML",
    "ROD_LENGTH_M", "SCENE_XML", "TORSIONAL_PATCH_M", "TOTAL_MASS_KG", "ballast_height_m", "body_names", "build_model",
    "build_spec", "com_ratio", "model_hash", "reset_neutral", "segment_positions", "torsional_friction_m",
]
