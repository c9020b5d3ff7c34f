"""Model variants: the choices a finding should not depend on, as a named axis.

    from pengu_sim.model.variants import get_variant, VARIANTS, STANDARD_SET
    build_model("C1", 0.1, variant="cone-elliptic")
    pengu sim run --variant sole-radii-0.8
    pengu sim sweep --preset smoke --variant supply-7.4v --out runs/smoke-7v4

A variant changes the solver, the contact, the soles or the servos of the
model and nothing else (the firmware, the trial and the criteria are the
same). ``default`` is the model as documented in README.md and changes
nothing: its rows are bit-identical to those of a build without a variant.
The standard set (``STANDARD_SET``, README.md "Model variants") is the
sensitivity check: every other variant moves one choice by the
stated amount; the supply variants set the servos' speed–torque line at the
ends of the robot's supply, its four cells from the firmware's low-battery limit
(12.8 V) to full (16.8 V), around the nominal 14.8 V (pengu_sim.electrical: the
XM430-W350's data-sheet rows, linear between them; above 14.8 V that row scaled
by V / 14.8 V), and ``servo-study-figures`` is the servo model as it was before
the supply was settled (4.1 N·m with 354 deg/s). The supplies read before it
was settled (7.4, 11.1, 12 V), each below the low-battery limit, are
alternative models.

A sweep folder records its variant in the manifest (part of the folder's
identity: folders of different variants are never mixed) and in every row
(column ``variant``).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from pengu import constants, supply
from pengu.errors import InvalidValue
from pengu_sim import electrical
from pengu_sim.model.feet import GRID as SOLE_GRID

#: the model's own values (pengu.xml, scene.xml, feet.py; README.md)
DEFAULT_TIMECONST_S = 0.03
DEFAULT_DAMPRATIO = 2.0
#: the servos' supply: two 2S LiPo packs in series, 14.8 V nominal (README.md "Which supply the
#: servos see"); the default servo line is the XM430-W350 data sheet's row at it
DEFAULT_SUPPLY_V = supply.NOMINAL_V
DEFAULT_STALL_TORQUE_NM, DEFAULT_NO_LOAD_RAD_S = electrical.supply_servo_figures(DEFAULT_SUPPLY_V)  # 4.8, 342 deg/s
#: position error at which the XM430's default Position P Gain (800, i.e. 800/128 PWM units per tick)
#: reaches full PWM (885): 141.6 ticks. There the motor gives its stall torque at the supply, so the
#: servo's stiffness kp = stall torque / this (pengu.xml: 4.8 / 0.2172 = 22.1 N·m/rad at 14.8 V)
FULL_PWM_ERROR_RAD = 885.0 / (800.0 / 128.0) * 2.0 * math.pi / 4096.0
SERVO_JOINTS = constants.JOINTS
#: MuJoCo's noslip solver: a few iterations remove the soft contact's tangential creep; more only cost
MAX_NOSLIP_ITERATIONS = 100
#: ellipsoid feet (alternative model, README.md "Feet under the hips"): 120 mm long, 60 mm wide,
#: curvature radii at the bottom a_x**2 / a_z = 0.36 m fore-aft (the soles' fore-aft radius) and
#: a_y**2 / a_z = 0.09 m sideways, two centres at different heights ("non-concentric")
ELLIPSOID_FOOT_SEMI_AXES_M = (0.06, 0.03, 0.01)
#: how far the foot may sit inward of the hip (m): 0.05 m puts its centre 5 mm from the midline
MAX_FOOT_INWARD_M = 0.05


@dataclass(frozen=True)
class Variant:
    """One model variant; every field in SI, the defaults = the documented model."""

    name: str
    description: str
    cone: str = "pyramidal"                    # MuJoCo friction cone: "pyramidal" or "elliptic"
    impratio: float = 1.0                      # MuJoCo impratio (frictional-to-normal impedance ratio)
    contact_timeconst_s: float = DEFAULT_TIMECONST_S   # foot-floor solref time constant
    contact_dampratio: float = DEFAULT_DAMPRATIO       # foot-floor solref damping ratio
    sole_radius_scale: float = 1.0             # both sole radii (0.55 m sideways, 0.36 m fore-aft) × this
                                               # (ellipsoid feet: both curvature radii × this)
    sole_lateral_shift_m: float = 0.0          # each sole moved this far outward (+) / inward (−), shape unchanged
    sole_grid: int = SOLE_GRID                 # points per side of the sole mesh's cut (same surface)
    stall_torque_nm: float = DEFAULT_STALL_TORQUE_NM    # servo torque clamp
    no_load_speed_rad_s: float = DEFAULT_NO_LOAD_RAD_S  # servo damping = stall torque / this
    supply_v: float = DEFAULT_SUPPLY_V         # servo supply, for the electrical model (power_w, cot)
    timestep_s: float = 0.001                  # physics step
    noslip_iterations: int = 0                 # MuJoCo's noslip post-solver on the friction rows (0 = off)
    feet: str = "soles"                        # "soles" (the documented meshes), "ellipsoids" (one per leg) or
                                               # "hip-meshes" (a constant-radius mesh foot under each hip)
    foot_semi_axes_m: tuple = ELLIPSOID_FOOT_SEMI_AXES_M   # ellipsoid feet: fore-aft, lateral, vertical
    foot_inward_m: float = 0.0                 # ellipsoid feet: centre this far inward of the hip's vertical
    friction_solref: tuple | None = None       # pair solreffriction (time constant s, damping ratio); elliptic only
    torsional_patch_m: float | None = None     # spin friction = this × μ (None: the model's TORSIONAL_PATCH_M)
    contact_solimp_width_m: float | None = None   # foot-floor solimp width (None: MuJoCo's 0.001 m)
    #: the contact patch's resistance to rolling (m): condim 6, roll torque <= this x normal force
    #: (None: condim 4, no rolling resistance); README "Feet under the hips, with the contact patch"
    rolling_patch_m: float | None = None
    #: identified servos (a `pengu sim fit` parameter file): per joint in JOINTS order, the tuple
    #: (kp N·m/rad, damping N·m·s/rad, armature kg·m², frictionloss N·m, torque limit N·m); None = the XML's
    servo_table: tuple | None = None

    def __post_init__(self) -> None:
        if self.cone not in ("pyramidal", "elliptic"):
            raise InvalidValue(f"variant {self.name}: cone {self.cone!r}: pyramidal or elliptic")
        for name in ("impratio", "contact_timeconst_s", "contact_dampratio", "sole_radius_scale",
                     "stall_torque_nm", "no_load_speed_rad_s", "supply_v", "timestep_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InvalidValue(f"variant {self.name}: {name} {v} must be a positive number")
        if not (isinstance(self.noslip_iterations, int) and 0 <= self.noslip_iterations <= MAX_NOSLIP_ITERATIONS):
            raise InvalidValue(f"variant {self.name}: noslip_iterations {self.noslip_iterations!r}: "
                               f"an integer in [0, {MAX_NOSLIP_ITERATIONS}]")
        if self.feet not in ("soles", "ellipsoids", "hip-meshes"):
            raise InvalidValue(f"variant {self.name}: feet {self.feet!r}: soles, ellipsoids or hip-meshes")
        axes = tuple(self.foot_semi_axes_m)
        if len(axes) != 3 or not all(math.isfinite(a) and 0.0 < a <= 0.2 for a in axes):
            raise InvalidValue(f"variant {self.name}: foot_semi_axes_m {axes}: three semi-axes in (0, 0.2] m")
        if not (math.isfinite(self.foot_inward_m) and -MAX_FOOT_INWARD_M <= self.foot_inward_m <= MAX_FOOT_INWARD_M):
            raise InvalidValue(f"variant {self.name}: foot_inward_m {self.foot_inward_m} outside "
                               f"[-{MAX_FOOT_INWARD_M}, {MAX_FOOT_INWARD_M}] m")
        if not (isinstance(self.sole_grid, int) and 2 <= self.sole_grid <= 200):
            raise InvalidValue(f"variant {self.name}: sole_grid {self.sole_grid!r}: an integer in [2, 200]")
        if self.feet == "soles" and (axes != ELLIPSOID_FOOT_SEMI_AXES_M or self.foot_inward_m):
            raise InvalidValue(f"variant {self.name}: foot_semi_axes_m and foot_inward_m apply to feet under the hips")
        if self.feet == "hip-meshes" and axes != ELLIPSOID_FOOT_SEMI_AXES_M:
            raise InvalidValue(f"variant {self.name}: foot_semi_axes_m applies to feet='ellipsoids'")
        for name in ("torsional_patch_m", "contact_solimp_width_m", "rolling_patch_m"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and 0.0 < v <= 0.1):
                raise InvalidValue(f"variant {self.name}: {name} {v}: a length in (0, 0.1] m")
        if self.servo_table is not None:
            rows = tuple(tuple(r) for r in self.servo_table)
            if len(rows) != len(SERVO_JOINTS) or any(len(r) != 5 or not all(math.isfinite(x) and x >= 0 for x in r)
                                                     for r in rows):
                raise InvalidValue(f"variant {self.name}: servo_table needs one (kp, damping, armature, "
                                   f"frictionloss, torque limit) row of numbers >= 0 per joint of "
                                   f"{', '.join(SERVO_JOINTS)}")
        if self.friction_solref is not None:
            ref = tuple(self.friction_solref)
            if len(ref) != 2 or not all(math.isfinite(x) and x > 0 for x in ref):
                raise InvalidValue(f"variant {self.name}: friction_solref {ref}: (time constant s, damping ratio) > 0")
            if self.cone != "elliptic":   # MuJoCo applies solreffriction to elliptic cones only
                raise InvalidValue(f"variant {self.name}: friction_solref needs cone='elliptic', got {self.cone!r}")

    @property
    def is_default(self) -> bool:
        return self == Variant(name=self.name, description=self.description)

    @property
    def servo_damping(self) -> float:
        """Joint damping of the five servos (N·m·s/rad): stall torque / no-load speed (README "Servo model")."""
        return self.stall_torque_nm / self.no_load_speed_rad_s

    @property
    def servo_kp(self) -> float:
        """Position stiffness of the five servos (N·m/rad): the P gain's full-PWM error gives the stall torque."""
        return self.stall_torque_nm / FULL_PWM_ERROR_RAD

    def to_dict(self) -> dict:
        return asdict(self)


def _supply(volts: float, note: str) -> Variant:
    torque, speed = electrical.supply_servo_figures(volts)
    return Variant(f"supply-{volts:g}v",
                   f"servos at {volts:g} V ({note}): {torque:.2f} N·m stall, {math.degrees(speed):.0f} deg/s no-load "
                   "(XM430-W350 data-sheet rows, linear between them; outside 11.1-14.8 V the nearest row scaled by "
                   "V/V_row)",
                   stall_torque_nm=torque, no_load_speed_rad_s=speed, supply_v=volts)


_ALL = [
    Variant("default", "the documented model (README.md): pyramidal cone, impratio 1, solref (0.03 s, 2), "
                       "sole radii 0.55/0.36 m, inner edges 3 mm from the midline, servos at 14.8 V (4.8 N·m, "
                       "342 deg/s), "
                       "1 ms step"),
    Variant("cone-elliptic", "elliptic friction cone instead of pyramidal", cone="elliptic"),
    Variant("impratio-10", "impratio 10 instead of 1 (stiffer friction than normal)", impratio=10.0),
    Variant("contact-tc-0.02", "foot-floor solref time constant 0.02 s (default 0.03 s x 2/3)",
            contact_timeconst_s=DEFAULT_TIMECONST_S * 2 / 3),
    Variant("contact-tc-0.04", "foot-floor solref time constant 0.04 s (default 0.03 s x 4/3)",
            contact_timeconst_s=DEFAULT_TIMECONST_S * 4 / 3),
    Variant("contact-dr-1.33", "foot-floor solref damping ratio 1.33 (default 2 x 2/3)",
            contact_dampratio=DEFAULT_DAMPRATIO * 2 / 3),
    Variant("contact-dr-2.67", "foot-floor solref damping ratio 2.67 (default 2 x 4/3)",
            contact_dampratio=DEFAULT_DAMPRATIO * 4 / 3),
    Variant("sole-radii-0.8", "both sole radii x 0.8 (0.44 m sideways, 0.288 m fore-aft)", sole_radius_scale=0.8),
    Variant("sole-radii-1.2", "both sole radii x 1.2 (0.66 m sideways, 0.432 m fore-aft)", sole_radius_scale=1.2),
    Variant("sole-out-10mm", "each sole moved 10 mm outward (inner edges 13 mm from the midline)",
            sole_lateral_shift_m=0.010),
    Variant("sole-in-10mm", "each sole moved 10 mm inward (inner edges 7 mm past the midline: the soles "
                            "overlap by 14 mm, possible only because robot geoms do not collide)",
            sole_lateral_shift_m=-0.010),
    # the supplies the robot walks on: its four cells from the firmware's low-battery limit to full
    _supply(supply.LOW_V, "four cells at 3.2 V: the firmware's low-battery limit, the lowest supply the robot "
                          "walks on"),
    _supply(supply.FULL_V, "four cells at 4.2 V: a full charge, above the servo's rated 14.8 V"),
    # the servo model before the supply was settled, its numbers exactly as pengu.xml had them: the
    # study's 4.1 N·m (the 12 V stall torque) with its 354 deg/s command limit as the no-load speed
    Variant("servo-study-figures", "the study's two servo figures paired: 4.1 N·m stall (12 V) with 354 deg/s "
                                   "no-load (about 14.8 V), kp 19 N·m/rad, 12 V for the electrical model: "
                                   "no single supply gives both (the model before the supply was settled)",
            stall_torque_nm=4.1, no_load_speed_rad_s=constants.DEFAULT_VEL_LIMIT_RAD_S, supply_v=12.0,
            servo_table=((19.0, 0.6636, 0.01, 0.0, 4.1),) * len(SERVO_JOINTS)),
    Variant("timestep-0.5ms", "physics step 0.5 ms instead of 1 ms", timestep_s=0.0005),
]
#: alternative models, not perturbations of the default: outside the standard set (README.md
#: "Feet under the hips" and "Creep and the friction constraint" give what was measured on them)
_ALTERNATIVES = [
    # the readings of the supply before it was settled (README.md "Which supply the servos see"): each is
    # below the firmware's low-battery limit, so the robot would not walk on it
    _supply(7.4, "one 2S LiPo alone, nominal; below the rated 10-14.8 V"),
    _supply(11.1, "a 3S LiPo, nominal"),
    _supply(12.0, "the data sheet's recommended point, a bench supply"),
    Variant("feet-under-hips", "one ellipsoid foot per leg centred under its hip (semi-axes 60 x 30 x 10 mm: "
                               "curvature radii 0.36 m fore-aft, 0.09 m sideways) instead of the two soles "
                               "meeting under the COM", feet="ellipsoids"),
    Variant("feet-under-hips-in5mm", "feet-under-hips with each foot 5 mm inward of its hip",
            feet="ellipsoids", foot_inward_m=0.005),
    Variant("feet-under-hips-patch", "feet-under-hips on the elliptic cone at the sinking of the default floor "
                                     "(solref 0.018 s) with the contact patch's resistance to rolling "
                                     "(condim 6, 0.01 m: a 20 mm wide patch)", feet="ellipsoids",
            cone="elliptic", contact_timeconst_s=0.018, rolling_patch_m=0.01),
    Variant("feet-under-hips-patch-deep", "feet-under-hips-patch with a deeper ellipsoid of the same curvature "
                                          "radii at its lowest point (semi-axes 120 x 60 x 40 mm): the curvature "
                                          "stays above the COM height further from the bottom", feet="ellipsoids",
            foot_semi_axes_m=(0.12, 0.06, 0.04), cone="elliptic", contact_timeconst_s=0.018, rolling_patch_m=0.01),
    Variant("feet-under-hips-patch-flat", "feet-under-hips-patch-deep flattened (semi-axes 120 x 60 x 16 mm: "
                                          "curvature radii 0.9 m fore-aft and 0.225 m sideways at the lowest "
                                          "point, the sideways one above both COM heights): the middle of the "
                                          "band of the deep foot's radii x1.75-3 in which every walker stands",
            feet="ellipsoids", foot_semi_axes_m=(0.12, 0.06, 0.016), cone="elliptic", contact_timeconst_s=0.018,
            rolling_patch_m=0.01),
    Variant("feet-under-hips-mesh-patch", "feet-under-hips-patch with a mesh foot of the soles' length instead of "
                                          "the ellipsoid (118 x 60 mm, constant radii 0.36 m fore-aft and 0.09 m "
                                          "sideways out to its edge): the footprint kept while the foot pitches",
            feet="hip-meshes", cone="elliptic", contact_timeconst_s=0.018, rolling_patch_m=0.01),
    Variant("sole-grid-20", "the same sole surfaces cut at 20 instead of 10 points per side (finer facets)",
            sole_grid=20),
    Variant("sole-grid-40", "the same sole surfaces cut at 40 instead of 10 points per side (finer facets)",
            sole_grid=40),
    Variant("friction-stiff", "elliptic cone with a stiff frictional constraint (solreffriction 0.005 s, 1): "
                              "the soft contact's tangential creep removed", cone="elliptic",
            friction_solref=(0.005, 1.0)),
    Variant("noslip-10", "MuJoCo's noslip post-solver, 10 iterations, on the default pyramidal cone: "
                         "the contact's tangential creep removed where the solver can", noslip_iterations=10),
]
VARIANTS: dict[str, Variant] = {v.name: v for v in _ALL + _ALTERNATIVES}
#: the standard set of the sensitivity check ("default" first; the alternative models are not in it)
STANDARD_SET: tuple[str, ...] = tuple(v.name for v in _ALL)
ALTERNATIVES: tuple[str, ...] = tuple(v.name for v in _ALTERNATIVES)
DEFAULT = "default"


#: fields a moved choice scales relative to the default (the base's value x moved / default) and
#: shifts (base + moved - default); every other field it changes, it sets
_SCALED = ("contact_timeconst_s", "contact_dampratio", "sole_radius_scale")
_SHIFTED = ("sole_lateral_shift_m",)
#: joins a base model and a moved choice in a composed variant's name: "BASE+MOVED"
COMPOSE_SEP = "+"


def compose(base: Variant, moved: Variant) -> Variant:
    """moved's change of the default model applied to base instead ("BASE+MOVED"): what moved
    changes relative to the default, base gets, scaled (the contact's time constant and damping
    ratio, the radius scale: base x moved / default), shifted (the feet's placement) or set (any
    other field); a moved cone flips base's (an elliptic base goes pyramidal). The standard set
    composed on an alternative model is that model's sensitivity check (README.md "Model
    variants"). compose(default, moved) is moved itself."""
    if base.is_default:
        return moved
    default = Variant(DEFAULT, "")
    changes = {}
    for name in Variant.__dataclass_fields__:
        if name in ("name", "description"):
            continue
        m, d, b = getattr(moved, name), getattr(default, name), getattr(base, name)
        if m == d:
            continue
        if name == "cone":
            changes[name] = d if b == m else m
        elif name in _SCALED:
            changes[name] = b * m / d
        elif name in _SHIFTED:
            changes[name] = b + m - d
        else:
            changes[name] = m
    return replace(base, name=f"{base.name}{COMPOSE_SEP}{moved.name}",
                   description=f"{base.description}; moved: {moved.description}", **changes)


def get_variant(variant: "str | Variant | None") -> Variant:
    """A Variant from its name (or itself; None = default), "BASE+MOVED" for a moved choice
    composed on a base (compose); an unknown name is one InvalidValue line."""
    if variant is None:
        return VARIANTS[DEFAULT]
    if isinstance(variant, Variant):
        return variant
    key = str(variant).strip().lower()
    if key in VARIANTS:
        return VARIANTS[key]
    parts = key.split(COMPOSE_SEP)
    if len(parts) > 1 and all(p in VARIANTS for p in parts):
        out = VARIANTS[parts[0]]
        for p in parts[1:]:
            out = compose(out, VARIANTS[p])
        return out
    text = str(variant).strip()
    if text.lower().endswith(".json") or FILE_HASH_SEP in text:
        return fit_file_variant(text)
    raise InvalidValue(f"unknown model variant {variant!r}; one of {', '.join(VARIANTS)}, "
                       "or a servo or contact parameter file of `pengu sim fit` (FILE.json)")


#: a file variant's name is "PATH@SHA": the file's content hash is part of the name, so the rows, the
#: sweep folder's identity and every worker process name the same numbers, and a changed file is refused
FILE_HASH_SEP = "@"


def fit_file_variant(ref: str) -> Variant:
    """The variant of a `pengu sim fit` parameter file. A servo file: the identified kp, damping,
    armature, frictionloss and torque limit per joint replace the XML's (docs/sim-to-real.md). A
    contact file (pengu_sim.model.contact_params): the contact parameters its profiles determined.

    ref: "PATH" or "PATH@SHA" (the name this returns; a worker or a resumed sweep passes it back, and
    the file must still hash to SHA). The command delay is not a model field: the rollouts of the
    runner step the goals without a delay, so a file with delay_s > 0 is refused rather than run
    without it."""
    import hashlib
    from pathlib import Path

    from pengu.files import input_file, read_text_file
    from pengu_sim.model.servo_params import ServoParams

    path_text, _, want = ref.partition(FILE_HASH_SEP)
    if not Path(path_text).is_file():
        raise InvalidValue(f"--variant {ref}: no such parameter file {path_text!r} "
                           f"(or an unknown variant name; the names: {', '.join(VARIANTS)})")
    input_file("--variant", path_text, "parameter file")
    text = read_text_file("--variant", path_text, "parameter")      # read once: hashed and parsed
    sha = hashlib.sha256(text.encode("utf-8")).hexdigest()[:12]
    if want and want != sha:
        raise InvalidValue(f"--variant {ref}: {path_text} has changed since (its content hash is now {sha}); "
                           "rows of the old and the new numbers are never mixed")
    from pengu_sim.model import contact_params

    if contact_params.is_contact_file(text):
        fields, said = contact_params.variant_fields(text, f"--variant {path_text}")
        return Variant(f"{path_text}{FILE_HASH_SEP}{sha}",
                       f"contact identified in {path_text} (sha256 {sha}): {said}", **fields)
    params = ServoParams.from_json(text, f"--variant {path_text}")
    if params.delay_s > 0.0:
        raise InvalidValue(f"--variant {ref}: delay_s {params.delay_s:g} s: the runner applies no command delay "
                           "(pengu sim replay --params does); set delay_s to 0 in a copy to run the rest")
    table = tuple(tuple(float(getattr(params, k)[i]) for k in ("kp", "damping", "armature", "frictionloss",
                                                                 "torque_limit_nm"))
                  for i in range(len(SERVO_JOINTS)))
    return Variant(f"{path_text}{FILE_HASH_SEP}{sha}", f"servos identified in {path_text} (sha256 {sha})",
                   servo_table=table)


def apply_variant(spec, variant: Variant) -> None:
    """Change an MjSpec of the scene (pengu_sim.model.build_spec) for a variant; default: no change at all."""
    if variant.is_default:
        return
    import mujoco
    import numpy as np

    from pengu_sim.model import FOOT_PAIRS, feet

    base = Variant(name=variant.name, description=variant.description)   # the documented values
    # only what the variant changes is touched, so a variant differs from the model in its one choice
    if variant.timestep_s != base.timestep_s:
        spec.option.timestep = variant.timestep_s
    if variant.impratio != base.impratio:
        spec.option.impratio = variant.impratio
    if variant.noslip_iterations != base.noslip_iterations:
        spec.option.noslip_iterations = variant.noslip_iterations
    if variant.cone != base.cone:
        spec.option.cone = (mujoco.mjtCone.mjCONE_ELLIPTIC if variant.cone == "elliptic"
                            else mujoco.mjtCone.mjCONE_PYRAMIDAL)
    if (variant.contact_timeconst_s, variant.contact_dampratio) != (base.contact_timeconst_s, base.contact_dampratio):
        for name in FOOT_PAIRS:
            spec.pair(name).solref = [variant.contact_timeconst_s, variant.contact_dampratio]
    if (variant.stall_torque_nm, variant.no_load_speed_rad_s) != (base.stall_torque_nm, base.no_load_speed_rad_s):
        for joint in SERVO_JOINTS:
            spec.joint(joint).damping[0] = variant.servo_damping
            act = spec.actuator(f"{joint}_act")
            act.forcerange = [-variant.stall_torque_nm, variant.stall_torque_nm]
            act.gainprm[0], act.biasprm[1] = variant.servo_kp, -variant.servo_kp
    if variant.servo_table is not None:
        for joint, (kp, damping, armature, frictionloss, torque) in zip(SERVO_JOINTS, variant.servo_table):
            act = spec.actuator(f"{joint}_act")
            act.gainprm[0] = kp
            act.biasprm[1] = -kp
            act.forcerange = [-torque, torque]
            jnt = spec.joint(joint)
            jnt.damping[0], jnt.armature, jnt.frictionloss = damping, armature, frictionloss
    if (variant.sole_radius_scale != 1.0 or variant.sole_grid != base.sole_grid) and variant.feet == "soles":
        for side in ("l", "r"):   # (ellipsoid feet scale in _ellipsoid_feet)
            verts = feet.sole_vertices(side, feet.SOLE_RADIUS_LATERAL_M * variant.sole_radius_scale,
                                       feet.SOLE_RADIUS_FORE_AFT_M * variant.sole_radius_scale, variant.sole_grid)
            mesh = spec.mesh(f"foot_{side}")
            mesh.file = ""
            mesh.uservert = np.asarray(verts, dtype=np.float64).ravel().tolist()
    if variant.friction_solref is not None:
        for name in FOOT_PAIRS:
            spec.pair(name).solreffriction = list(variant.friction_solref)
    if variant.contact_solimp_width_m is not None:
        for name in FOOT_PAIRS:
            imp = list(spec.pair(name).solimp)
            imp[2] = variant.contact_solimp_width_m
            spec.pair(name).solimp = imp
    if variant.rolling_patch_m is not None:
        for name in FOOT_PAIRS:   # the coefficients themselves are set with mu (build_spec)
            spec.pair(name).condim = 6
    if variant.feet == "ellipsoids":
        _ellipsoid_feet(spec, variant)
    if variant.feet == "hip-meshes":
        _hip_mesh_feet(spec, variant)
    if variant.sole_lateral_shift_m:
        for side, sign in (("l", 1.0), ("r", -1.0)):   # + y is the left side
            for obj in (spec.geom(f"foot_{side}"), spec.geom(f"foot_{side}_visual"), spec.site(f"foot_{side}")):
                pos = list(obj.pos)
                pos[1] += sign * variant.sole_lateral_shift_m
                obj.pos = pos


def _ellipsoid_feet(spec, variant: Variant) -> None:
    """Replace each sole by an ellipsoid whose lowest point is where the sole's was below the shin
    (0.070 m below the slider pin), centred under the hip (foot_inward_m inward of it).
    sole_radius_scale scales both curvature radii at the lowest point (a_x²/a_z, a_y²/a_z) by
    dividing the vertical semi-axis, so the footprint stays, as the soles' outline does."""
    import mujoco

    from pengu_sim.model.feet import FOOT_BELOW_PIN_M

    ax, ay, az = (float(a) for a in variant.foot_semi_axes_m)
    az /= variant.sole_radius_scale
    for side, inward_y in (("l", -1.0), ("r", 1.0)):     # +y is the left side: inward is -y for the left foot
        y = inward_y * variant.foot_inward_m
        for geom in (spec.geom(f"foot_{side}"), spec.geom(f"foot_{side}_visual")):
            geom.type = mujoco.mjtGeom.mjGEOM_ELLIPSOID
            geom.meshname = ""
            geom.size = [ax, ay, az]
            geom.pos = [0.0, y, -FOOT_BELOW_PIN_M + az]
        spec.site(f"foot_{side}").pos = [0.0, y, -FOOT_BELOW_PIN_M]


def _hip_mesh_feet(spec, variant: Variant) -> None:
    """Replace each sole by feet.hip_foot_vertices, its lowest point where the sole's was below the
    shin, centred under the hip (foot_inward_m inward of it); sole_radius_scale scales both radii
    and sole_grid is its grid."""
    import numpy as np

    from pengu_sim.model import feet

    verts = feet.hip_foot_vertices(feet.HIP_FOOT_RADIUS_LATERAL_M * variant.sole_radius_scale,
                                   feet.SOLE_RADIUS_FORE_AFT_M * variant.sole_radius_scale, variant.sole_grid)
    for side, inward_y in (("l", -1.0), ("r", 1.0)):
        mesh = spec.mesh(f"foot_{side}")
        mesh.file = ""
        mesh.uservert = np.asarray(verts, dtype=np.float64).ravel().tolist()
        y = inward_y * variant.foot_inward_m
        for obj in (spec.geom(f"foot_{side}"), spec.geom(f"foot_{side}_visual"), spec.site(f"foot_{side}")):
            obj.pos = [0.0, y, -feet.FOOT_BELOW_PIN_M]
