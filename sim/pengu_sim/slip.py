"""The stance foot's travel, split into sliding (at the friction limit) and creep (inside it).

MuJoCo's contact is soft: a loaded sole moves over the floor a little even
while its friction force is well inside the friction cone (creep of the
contact's impedance), and it slides when the force is at the cone. The two
look alike in a foot's track; the contact force tells them apart.

Measured at every 1 ms physics step of the metric window, per foot, from
sensors the runner's models carry (``add_slip_sensors``, with the gait
check's foot-force sensors, which give each foot's net contact force and its
centre of pressure in one):

- **stance**: the foot's net normal force is at least ``STANCE_LOAD_FRAC``
  (10 %) of the robot's weight (a touching swing foot or a grazing toe is
  not the stance foot);
- **travel**: the speed over the floor of the sole's material point at its
  centre of pressure, v = v_site + ω × (p_cop − p_site), horizontal part
  (the foot site's linear and angular velocity, the force-weighted centroid
  of the foot's contact points); rolling the sole moves the contact point
  but not the material under it, so rolling is not travel. travel = ∫ |v| dt;
- **at the friction limit**: |f_t| ≥ (1 − ``LIMIT_EPS``) · μ · f_n for the
  foot's net contact force (f_n its normal and f_t its tangential part, the
  sum over the foot's contact points, world frame), ``LIMIT_EPS`` = 0.05,
  with |f_t| measured in the norm of the model's friction cone: Euclidean
  for the elliptic cone; for the pyramidal cone |f_x| + |f_y| (MuJoCo's
  pyramid bounds the sum of the tangential components in the contact
  frame, whose tangents on the floor plane are the world x and y axes:
  checked on the model's contacts), so that a slide along a diagonal of the
  pyramid counts as sliding. The torsional (spin) friction of condim 4 is
  not in the test on the soles: a sole spinning at its torsional limit and
  sliding a little counts as creep. On feet that touch the floor at one
  point (an ellipsoid) with the elliptic cone, the cone bounds the sliding
  force, the spin torque and (condim 6) the rolling torque together,
  ‖(f_t/μ, τ_spin/μ_spin, τ_roll/μ_roll)‖ ≤ f_n, so there the test uses that
  norm, from the foot's contact torque (sensors ``TORQUE_SENSORS``, added to
  such models only: the contact torque about the one contact point is its
  friction torque; with several contact points it is not, so the soles keep
  the force test). Feet with rolling resistance (condim 6) and no torque
  test (several contact points, as a mesh foot with the contact patch, or
  the pyramidal cone) have no test at all: the rolling torque shares the
  cone (or the pyramid) with the sliding force, so the force test would
  count a rolling foot as creeping; their three columns are NaN ("not
  measured"), not a number that looks like one.

Columns (per foot per stride: both feet's sums / 2 / the window's gait
periods, window × f; NaN without a window): ``stance_slide_m_per_stride``,
``stance_creep_m_per_stride`` and ``stance_creep_frac`` = creep / (creep +
slide), NaN when the stance foot did not move.
"""
from __future__ import annotations

import numpy as np

#: a foot is the stance foot while it carries at least this share of the robot's weight
STANCE_LOAD_FRAC = 0.1
#: the friction-limit test's margin: |f_t| >= (1 - LIMIT_EPS) mu f_n
LIMIT_EPS = 0.05
FEET = ("foot_l", "foot_r")
#: per foot: the foot site's linear and angular velocity (the centre of pressure is the foot-force
#: sensor's, pengu_sim.gait_check.FORCE_SENSORS)
SLIP_SENSORS = tuple(f"{f}_{k}" for f in FEET for k in ("linvel", "angvel"))
#: per foot, on one-point feet with the elliptic cone and condim > 3 only: the net contact torque
TORQUE_SENSORS = tuple(f"{f}_ctorque" for f in FEET)


def _cone_has_torques(spec) -> bool:
    """Whether the spec's foot contacts put friction torques in an elliptic cone at one point per foot."""
    import mujoco

    from pengu_sim.model import FOOT_PAIRS

    if int(spec.option.cone) != int(mujoco.mjtCone.mjCONE_ELLIPTIC):
        return False
    pairs = [spec.pair(p) for p in FOOT_PAIRS]
    if not all(pairs) or any(p.condim <= 3 for p in pairs):
        return False
    return all(spec.geom(g).type != mujoco.mjtGeom.mjGEOM_MESH for g in FEET)


def add_slip_sensors(spec, floor_geom: str = "floor") -> None:
    """Add the SLIP_SENSORS to an MjSpec, and the foot-force sensors when it has none (sensors do not
    change the dynamics)."""
    import mujoco

    from pengu_sim.gait_check import FORCE_SENSORS, add_foot_force_sensors

    if not all(spec.sensor(n) for n in FORCE_SENSORS):
        add_foot_force_sensors(spec, floor_geom=floor_geom)
    for foot in FEET:
        spec.add_sensor(name=f"{foot}_linvel", type=mujoco.mjtSensor.mjSENS_FRAMELINVEL,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=foot)
        spec.add_sensor(name=f"{foot}_angvel", type=mujoco.mjtSensor.mjSENS_FRAMEANGVEL,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=foot)
    if _cone_has_torques(spec):
        for name, foot in zip(TORQUE_SENSORS, FEET):
            spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=mujoco.mjtObj.mjOBJ_GEOM,
                            objname=floor_geom, reftype=mujoco.mjtObj.mjOBJ_GEOM, refname=foot,
                            intprm=[1 << 2, 3, 1])   # data = torque, reduce = netforce, num = 1


class SlipMeter:
    """Accumulates each foot's stance travel at and inside the friction limit over a batch's window."""

    def __init__(self, model, layout, n: int, mu: float) -> None:
        import mujoco

        from pengu_sim.gait_check import COP_OFFSET, FORCE_SENSORS

        names = {model.sensor(i).name for i in range(model.nsensor)}
        self.ok = (all(s in names for s in (*SLIP_SENSORS, *FORCE_SENSORS))
                   and all(int(model.sensor(s).dim[0]) >= COP_OFFSET + 3 for s in FORCE_SENSORS))
        self.slide = np.zeros((n, 2))
        self.creep = np.zeros((n, 2))
        if not self.ok:
            return

        def adr(name):
            return int(model.sensor(name).adr[0])

        self.force = np.array([adr(s) for s in FORCE_SENSORS])
        self.cop = self.force + COP_OFFSET
        self.lin = np.array([adr(f"{f}_linvel") for f in FEET])
        self.ang = np.array([adr(f"{f}_angvel") for f in FEET])
        self.site = np.array([layout.foot_l_pos, layout.foot_r_pos])
        self.elliptic = int(model.opt.cone) == int(mujoco.mjtCone.mjCONE_ELLIPTIC)
        self.torque = (np.array([adr(s) for s in TORQUE_SENSORS]) if all(s in names for s in TORQUE_SENSORS)
                       else None)
        if self.torque is not None:   # the cone's weights of the spin and rolling torques (pair friction)
            from pengu_sim.model import FOOT_PAIRS

            fr = np.array([model.pair_friction[model.pair(p).id] for p in FOOT_PAIRS])
            self.spin_w = 1.0 / fr[:, 2]
            self.roll_w = np.where(np.array([int(model.pair_dim[model.pair(p).id]) for p in FOOT_PAIRS]) >= 6,
                                   1.0 / fr[:, 3], 0.0)
            self._take_tq = (self.torque[:, None] + np.arange(3)).ravel()   # per foot: torque x, y, z
        if self.torque is None:   # rolling in the cone without its torque: no test (module doc)
            from pengu_sim.model import FOOT_PAIRS

            names = {model.pair(i).name for i in range(model.npair)}
            if any(int(model.pair_dim[model.pair(p).id]) >= 6 for p in FOOT_PAIRS if p in names):
                self.ok = False
                return
        root = int(model.jnt_bodyid[0])
        weight = float(model.body_subtreemass[root]) * float(-model.opt.gravity[2])
        self.min_load_n = STANCE_LOAD_FRAC * weight
        self.mu = float(mu)
        # sensordata columns per foot: force, COP, site position, angular and linear velocity (3 each)
        self._take = np.array([[a + k for a in (self.force[i], self.cop[i], self.site[i], self.ang[i], self.lin[i])
                                for k in range(3)] for i in range(2)]).ravel()

    def add(self, rec: np.ndarray, ids: np.ndarray, dt_s: float) -> None:
        """rec (len(ids), substeps, nsensordata): every physics step of a control tick, one row per
        (rollout, tick); an id may repeat (several ticks, added in row order)."""
        if not self.ok:
            return
        g = rec[:, :, self._take]                          # one gather: (na, sub, 2 feet, 5 vectors, 3)
        g = g.reshape(g.shape[0], g.shape[1], 2, 5, 3)
        f, cop, site, w, v = (g[:, :, :, k] for k in range(5))
        fn = f[..., 2]
        ft = np.hypot(f[..., 0], f[..., 1]) if self.elliptic else np.abs(f[..., 0]) + np.abs(f[..., 1])
        if self.torque is None:
            at_limit = ft >= (1.0 - LIMIT_EPS) * self.mu * fn
        else:   # one contact point per foot on the elliptic cone: its whole cone (module doc)
            tq = rec[:, :, self._take_tq].reshape(g.shape[0], g.shape[1], 2, 3)
            cone = np.sqrt((ft / self.mu) ** 2 + (self.spin_w * tq[..., 2]) ** 2
                           + (self.roll_w * np.hypot(tq[..., 0], tq[..., 1])) ** 2)
            at_limit = cone >= (1.0 - LIMIT_EPS) * fn
        r = cop - site
        vx = v[..., 0] + w[..., 1] * r[..., 2] - w[..., 2] * r[..., 1]
        vy = v[..., 1] + w[..., 2] * r[..., 0] - w[..., 0] * r[..., 2]
        d = np.where(fn >= self.min_load_n, np.hypot(vx, vy) * dt_s, 0.0)
        slide = np.where(at_limit, d, 0.0)
        np.add.at(self.slide, ids, slide.sum(axis=1))      # in row order: ids may repeat (ticks of a block)
        np.add.at(self.creep, ids, (d - slide).sum(axis=1))

    def columns(self, strides: np.ndarray) -> dict[str, np.ndarray]:
        """The slip columns (module doc); strides (n,): whole gait periods of each row's window."""
        n = self.slide.shape[0]
        if not self.ok:
            nan = np.full(n, np.nan)
            return {"stance_slide_m_per_stride": nan, "stance_creep_m_per_stride": nan.copy(),
                    "stance_creep_frac": nan.copy()}
        per = np.where(strides > 0, 0.5 / np.maximum(strides, 1e-12), np.nan)
        slide = self.slide.sum(axis=1) * per
        creep = self.creep.sum(axis=1) * per
        tot = slide + creep
        return {"stance_slide_m_per_stride": slide, "stance_creep_m_per_stride": creep,
                "stance_creep_frac": np.where(tot > 0, creep / np.where(tot > 0, tot, 1.0), np.nan)}
