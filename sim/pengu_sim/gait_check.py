"""The gait check: what the feet, the torso and the contacts do, on every rollout.

Two parts, both vectorised over the batch (numpy only, no loop per rollout):

- ``GaitProbe(model).sample(...)``: per control tick, from MuJoCo's own
  kinematics and constraint forces of each live rollout — each foot's lowest
  point above the floor (clearance; negative = penetration), the largest
  crank–slider loop violation and the right foot's share of the normal load.
- ``gait_check_metrics(...)``: the sweep columns over the metric window.

How each quantity is measured (the names are the sweep's columns):

- Foot clearance (``clear_l_max_m``, ``clear_r_max_m``, ``clear_med_m``): the
  lowest point of the foot geom above the floor plane. A mesh foot (MuJoCo
  collides its convex hull): its lowest vertex. For an ellipsoid with centre c,
  world rotation R and semi-axes a, the lowest point lies sqrt(Σ_i a_i² R_zi²)
  below c_z (the support function in −z); a sphere, capsule or box foot has
  its own closed form. ``clear_*_max_m`` is the
  highest the foot got in the window; ``clear_med_m`` is, per foot, the median
  over whole strides of the stride's highest clearance, the smaller foot's.
  Sampled at the control rate (10 ms), ample for swings of 0.1 s and more.
- ``penetration_max_m``: the largest depth of a foot's lowest point below the
  floor in the window (MuJoCo's soft contact lets a loaded foot sink a little).
- ``contact_changes_per_stride``: per foot, the touchdowns plus toe-offs of
  the raw 1 ms contact trace in the window, divided by the window's gait
  periods (window × f); the larger foot's. A clean step is 2 (one touchdown,
  one toe-off); 4 allows one bounce.
- ``loop_violation_max_m``: the largest distance in the window between the two
  anchor points of any active ``connect`` equality (the crank–slider loops).
- Load: with the contact-force sensors ``FORCE_SENSORS`` in the model (MuJoCo
  contact sensors with ``data="force pos" reduce="netforce"``: the net world-frame
  force of all of a foot's contacts, then their force-weighted centre, which
  pengu_sim.slip reads — one sensor, so MuJoCo goes through the foot's
  contacts once for both; ``add_foot_force_sensors`` adds them to
  a spec, and the runner's models — ``pengu_sim.runner.build_rollout_model``,
  used by the sweep and ``pengu sim run`` — carry them), each foot's normal
  force is read directly. Without them (a model a caller built without the
  sensors), a fallback: MuJoCo's constraint force on the free root joint is the resultant
  wrench of the foot–floor contacts alone (every other constraint — loops,
  limits — acts inside the robot and cancels there). With one contact point
  per foot (an ellipsoid on a plane gives one), taken at each foot's lowest
  point, the right foot's normal force follows from the moment of that
  wrench about the left contact point: F_r = (M_l × Δ) / |Δ|², Δ = p_r − p_l,
  exact when both contacts are at one height (the lateral "squeeze" along Δ
  is undetermined and drops out of the normal force). A mesh foot touches at
  several points; its point is then the depth-weighted centre of its vertices
  below the floor, an approximation (measured against mj_contactForce on the
  curved mesh soles, C6 rocking at μ 0.1 / 0.5: 90 % of samples within 0.12 /
  0.18 of the right foot's share, the single-load class — right, left or
  shared — the same in 83 / 90 % of samples) — the force sensors make it exact. A foot whose contact is not
  found carries nothing. ``single_load_frac`` is the fraction of the
  window in which one foot carries at least ``SINGLE_LOAD_SHARE`` of a normal
  force of at least ``MIN_LOAD_FRAC`` of the robot's weight.
- ``lean_loaded_frac`` (Gait R: lean toward and over the stance leg): the
  fraction of that single-load time in which the torso's world roll leans
  toward the loaded foot (+ roll = leaning right, toward the right foot).
- ``torso_roll_rms_deg`` (Gait U: upright torso): the RMS of the torso's world
  roll over the window; ``torso_pitch_range_deg``: max − min of its world
  pitch (+ = leaning forward) over the window.
- ``vel_clip_frac``: fraction of the window's control ticks in which the
  firmware's 354 deg/s goal limiter changed a goal (its counter in the shim).
"""
from __future__ import annotations

import numpy as np

from pengu.errors import SimError
from pengu_sim.columns import GAIT_CHECK_COLUMNS as _REGISTERED

#: per-foot contact-force sensors (contact, data="force pos", reduce="netforce": world-frame net force on the
#: foot, then the contacts' force-weighted centre: its centre of pressure, for pengu_sim.slip)
FORCE_SENSORS = ("foot_l_force", "foot_r_force")
#: the centre of pressure's offset in a force sensor's data
COP_OFFSET = 3
#: a foot "carries most of the load" at this share of the total normal force or more
SINGLE_LOAD_SHARE = 0.8
#: ... of a total normal force of at least this fraction of the robot's weight (not an impact or a hop)
MIN_LOAD_FRAC = 0.3

GAIT_CHECK_COLUMNS = tuple(_REGISTERED)   # names and types: pengu_sim.columns


def lowest_point(kind: str, size: np.ndarray, pos: np.ndarray, mat: np.ndarray) -> np.ndarray:
    """World position (..., 3) of the lowest point of geoms of one kind.

    kind: "ellipsoid", "sphere", "capsule" or "box"; size: the MuJoCo size, (3,) or
    broadcastable to pos; pos: (..., 3) centres; mat: (..., 9) world rotation matrices (row-major).
    """
    r = mat.reshape(mat.shape[:-1] + (3, 3))
    rz = r[..., 2, :]                                  # world z of each local axis
    size = np.asarray(size, float)
    if kind in ("ellipsoid", "sphere"):
        a = size[..., 0:1] if kind == "sphere" else size[..., 0:3]
        h = np.sqrt(((a * rz) ** 2).sum(axis=-1, keepdims=True))
        # point of the ellipsoid with the most negative z: c - R a² R^T z / h
        return pos - (r @ ((a ** 2) * rz)[..., None])[..., 0] / np.maximum(h, 1e-12)
    if kind == "capsule":
        axis = r[..., :, 2]
        end = np.where(axis[..., 2:3] > 0, -1.0, 1.0) * size[..., 1:2] * axis
        return pos + end - np.stack([0.0 * size[..., 0], 0.0 * size[..., 0], size[..., 0]], axis=-1)
    if kind == "box":
        corner = -np.sign(rz) * size[..., 0:3]
        return pos + (r @ corner[..., None])[..., 0]
    raise SimError(f"foot geom type {kind!r}: the gait check knows ellipsoid, sphere, capsule, box")


def lowest_vertex(verts: np.ndarray, pos: np.ndarray, mat: np.ndarray) -> np.ndarray:
    """World position (..., 3) of the lowest vertex of a mesh geom (its convex hull's lowest point).

    verts: (V, 3) in the geom frame; pos: (..., 3); mat: (..., 9) row-major.
    """
    r = mat.reshape(mat.shape[:-1] + (3, 3))
    z = (r[..., 2, :] @ verts.T)                       # (..., V) world z of every vertex, less pos_z
    v = verts[np.argmin(z, axis=-1)]                   # (..., 3)
    return pos + (r @ v[..., None])[..., 0]


#: the most multiply-adds (rows x columns x inner size) of one matrix product: OpenBLAS runs larger
#: products on every core (spinning threads, which a sweep's one-core workers must not start), and the
#: runner's blocks of ticks have thousands of rows
GEMM_MAX_MADDS = 65536


def _rows_times(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b for a of 2 rows or more, by blocks of at least 2 of a's rows small enough for one thread
    (GEMM_MAX_MADDS). A row's result does not depend on the other rows of the product as long as
    there are at least two (a single row takes BLAS's matrix-vector path, whose last bits differ):
    so each row gets the value the one product gives."""
    m = a.shape[0]
    per = max(2, GEMM_MAX_MADDS // max(1, b.shape[0] * b.shape[1]))
    if m <= per:
        return a @ b
    k = -(-m // per)                    # blocks of even size, every one of 2 rows or more
    cuts = [m * i // k for i in range(k + 1)]
    return np.concatenate([a[i:j] @ b for i, j in zip(cuts, cuts[1:])])


def mesh_support(verts: np.ndarray, pos: np.ndarray, mat: np.ndarray, floor_z: float, centre: bool = True):
    """(lowest point (n, 3), centre of support (n, 3)) of a mesh foot on a horizontal floor.

    verts: (V, 3) in the geom frame; pos: (n, 3); mat: (n, 9) row-major. The centre of
    support is the depth-weighted mean of the vertices below the floor (MuJoCo's
    mesh–plane contact presses at those; the soft contact's force grows with the
    depth), or the lowest vertex when none is below. centre=False skips it (the
    lowest point twice; the foot-force sensors give the load without it).
    """
    r = mat.reshape(-1, 3, 3)
    z = pos[:, 2:3] + _rows_times(r[:, 2, :], verts.T)  # (n, V) world z of every vertex: GEMMs
    low_v = verts[np.argmin(z, axis=1)]
    if centre:
        depth = np.maximum(floor_z - z, 0.0)
        w = depth.sum(axis=1, keepdims=True)
        cop_v = np.where(w > 0, _rows_times(depth, verts) / np.where(w > 0, w, 1.0), low_v)
    else:
        cop_v = low_v   # one product for both, so the lowest point is the same to the last bit
    pts = pos[:, :, None] + r @ np.stack([low_v, cop_v], axis=2)   # (n, 3, 2)
    return pts[:, :, 0], pts[:, :, 1]


def _cross(a, b):
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


class GaitProbe:
    """Per-tick gait-check samples of a batch (the MjData fields it needs are named in FIELDS)."""

    FIELDS = ("geom_xpos", "geom_xmat", "xpos", "xmat", "site_xpos", "qfrc_constraint")

    def __init__(self, model, foot_geoms=("foot_l", "foot_r"), floor_geom: str = "floor") -> None:
        import mujoco

        names = {int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid", int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
                 int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule", int(mujoco.mjtGeom.mjGEOM_BOX): "box",
                 int(mujoco.mjtGeom.mjGEOM_MESH): "mesh"}
        self.feet = [int(model.geom(g).id) for g in foot_geoms]
        self.kinds = [names.get(int(model.geom_type[g]), str(int(model.geom_type[g]))) for g in self.feet]
        for k in self.kinds:
            if k not in names.values():
                raise SimError(f"foot geom type {k}: the gait check knows {', '.join(names.values())}")
        self.sizes = [model.geom_size[g].copy() for g in self.feet]
        self.verts = [None] * len(self.feet)            # a mesh foot: its vertices in the geom frame
        for i, g in enumerate(self.feet):
            if self.kinds[i] == "mesh":
                m = int(model.geom_dataid[g])
                a, k = int(model.mesh_vertadr[m]), int(model.mesh_vertnum[m])
                self.verts[i] = model.mesh_vert[a:a + k].astype(np.float64)
        try:
            self.floor_z = float(model.geom(floor_geom).pos[2])
        except KeyError:
            self.floor_z = 0.0
        free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        if len(free) != 1:
            raise SimError(f"the gait check needs one free root joint, the model has {len(free)}")
        self.root_body = int(model.jnt_bodyid[free[0]])
        self.root_dof = int(model.jnt_dofadr[free[0]])
        self.weight_n = float(model.body_subtreemass[self.root_body]) * float(-model.opt.gravity[2])
        # crank-slider loops: every connect equality, its anchors in each body (or its two sites)
        self.loops = []
        for e in range(model.neq):
            if model.eq_type[e] != mujoco.mjtEq.mjEQ_CONNECT or not model.eq_active0[e]:
                continue
            site = model.eq_objtype[e] == mujoco.mjtObj.mjOBJ_SITE
            self.loops.append((bool(site), int(model.eq_obj1id[e]), int(model.eq_obj2id[e]),
                               model.eq_data[e, 0:3].copy(), model.eq_data[e, 3:6].copy()))
        self.needs_sites = any(loop[0] for loop in self.loops)
        names = {model.sensor(i).name for i in range(model.nsensor)}
        self.force_adr = None                            # sensordata addresses of the feet's net forces
        if all(n in names for n in FORCE_SENSORS):
            self.force_adr = np.array([int(model.sensor(n).adr[0]) for n in FORCE_SENSORS])
        # compact index lists: the rows of each field that sample() reads
        body_loops = [lp for lp in self.loops if not lp[0]]
        site_loops = [lp for lp in self.loops if lp[0]]
        self._bodies = np.array([self.root_body] + [b for lp in body_loops for b in lp[1:3]], dtype=np.int64)
        self._sites = np.array([b for lp in site_loops for b in lp[1:3]], dtype=np.int64)
        self._anchors = np.array([[lp[3], lp[4]] for lp in body_loops]).reshape(-1, 2, 3)
        self._feet = np.array(self.feet, dtype=np.int64)
        same = len(set(self.kinds)) == 1 and self.kinds[0] != "mesh"
        self._foot_kind = self.kinds[0] if same else None

        self._foot_sizes = np.stack(self.sizes)

    def gather(self, fields: dict, ids=None, load_from_sensors: bool = False) -> dict:
        """The rows of the MjData fields (nsim, ...) that sample() needs, for the rollouts ids.

        load_from_sensors: sample() will be given the sensordata and the model has the foot-force
        sensors, so the root's constraint force (the load's fallback) is not gathered."""
        ids = slice(None) if ids is None else np.asarray(ids)

        def rows(name, idx, width):
            a = fields[name]
            a = a.reshape(a.shape[0], -1, width)
            return a[ids][:, idx] if isinstance(ids, slice) else a[ids[:, None], idx]

        out = {"foot_pos": rows("geom_xpos", self._feet, 3), "foot_mat": rows("geom_xmat", self._feet, 9),
               "body_pos": rows("xpos", self._bodies, 3), "body_mat": rows("xmat", self._bodies, 9)}
        if not (load_from_sensors and self.force_adr is not None):
            out["root_frc"] = fields["qfrc_constraint"][ids, self.root_dof:self.root_dof + 6]
        if self._sites.size:
            out["site_pos"] = rows("site_xpos", self._sites, 3)
        return out

    def sample(self, g: dict, contact_l: np.ndarray, contact_r: np.ndarray, sd: np.ndarray | None = None) -> dict:
        """One tick of na rollouts: g = gather(...); contact_*: (na,) contact found; sd: their
        sensordata rows (na, nsensordata), read when the model has the foot-force sensors.

        Returns clear (na, 2) [m], loop_violation (na,) [m], share_r (na,) (right foot's share of the
        normal force; NaN without load) and load_n (na,) total normal force [N].
        """
        if self._foot_kind is not None:
            low = lowest_point(self._foot_kind, self._foot_sizes, g["foot_pos"], g["foot_mat"])   # (na, 2, 3)
            cop = low
        else:
            lows, cops = [], []
            centre = self.force_adr is None or sd is None       # the load from the geometry
            for i, (k, s) in enumerate(zip(self.kinds, self.sizes)):
                if k == "mesh":
                    lo, c = mesh_support(self.verts[i], g["foot_pos"][:, i], g["foot_mat"][:, i], self.floor_z,
                                         centre)
                else:
                    lo = c = lowest_point(k, s, g["foot_pos"][:, i], g["foot_mat"][:, i])
                lows.append(lo)
                cops.append(c)
            low, cop = np.stack(lows, axis=1), np.stack(cops, axis=1)
        clear = low[:, :, 2] - self.floor_z
        na = clear.shape[0]
        viol = np.zeros(na)
        if self._anchors.size:
            pos = g["body_pos"][:, 1:].reshape(na, -1, 2, 3)
            mat = g["body_mat"][:, 1:].reshape(na, -1, 2, 3, 3)
            p = pos + (mat @ self._anchors[None, :, :, :, None])[..., 0]              # (na, loops, 2, 3)
            viol = np.sqrt(((p[:, :, 0] - p[:, :, 1]) ** 2).sum(axis=-1)).max(axis=1)
        if self._sites.size:
            sp = g["site_pos"].reshape(na, -1, 2, 3)
            viol = np.maximum(viol, np.sqrt(((sp[:, :, 0] - sp[:, :, 1]) ** 2).sum(axis=-1)).max(axis=1))
        if self.force_adr is not None and sd is not None:
            fz = np.maximum(sd[:, self.force_adr + 2], 0.0)                # (na, 2) normal force per foot
            load = fz.sum(axis=1)
            share = np.where(load > 1e-9, fz[:, 1] / np.where(load > 1e-9, load, 1.0), np.nan)
            return dict(clear=clear, loop_violation=viol, share_r=share, load_n=load)
        q = g["root_frc"]
        force = q[:, 0:3]                                                  # world frame
        rot = g["body_mat"][:, 0].reshape(na, 3, 3)
        moment = (rot @ q[:, 3:6, None])[..., 0]                           # about the root origin, world
        p_l, p_r = cop[:, 0], cop[:, 1]
        m_l = moment + _cross(g["body_pos"][:, 0] - p_l, force)
        d = p_r - p_l
        fr_z = _cross(m_l, d)[:, 2] / np.maximum((d * d).sum(axis=1), 1e-12)
        load = force[:, 2]
        share = np.clip(fr_z / np.where(load > 1e-9, load, 1.0), 0.0, 1.0)
        share = np.where(contact_l & ~contact_r, 0.0, np.where(contact_r & ~contact_l, 1.0, share))
        share = np.where((load > 1e-9) & (contact_l | contact_r), share, np.nan)
        return dict(clear=clear, loop_violation=viol, share_r=share, load_n=load)


def _stride_max_median(x, valid, k_m0, last, f, dtc):
    """Per row: median over whole strides (gait periods from k_m0) of the stride's max of x (n, T)."""
    n, t = x.shape
    period = 1.0 / (f * dtc)                                         # ticks per stride
    idx = np.arange(t)[None, :]
    stride = np.floor((idx - k_m0) / period[:, None]).astype(np.int64)
    n_whole = np.floor((last - k_m0) / period).astype(np.int64)      # strides that end inside the window
    ok = valid & (stride >= 0) & (stride < n_whole[:, None])
    jmax = int(max(1, n_whole.max(initial=0)))
    buf = np.full((n, jmax), -np.inf)
    rows = np.broadcast_to(np.arange(n)[:, None], x.shape)
    np.maximum.at(buf, (rows[ok], stride[ok]), x[ok])
    have = np.arange(jmax)[None, :] < n_whole[:, None]
    buf = np.where(have, buf, np.nan)
    out = np.full(n, np.nan)
    some = have.any(axis=1)
    out[some] = np.nanmedian(buf[some], axis=1)
    return out


def gait_check_metrics(*, clear, loop_violation, share_r, load_n, roll, pitch, contact, k_m0, k_end, sub,
                       f, dtc, weight_n, clip_ticks) -> dict:
    """The gait-check columns over the metric window (see the module doc).

    clear (n, T, 2), loop_violation, share_r, load_n, roll, pitch (n, T): control-rate samples,
    entry j = the state after tick j; k_m0: first window sample; k_end (n,): last valid one;
    contact (n, T·sub, 2) bool: the 1 ms contact trace; f (n,) stride frequency; dtc the control
    period; clip_ticks (n,): window ticks in which the goal limiter acted.
    """
    n, t = roll.shape
    idx = np.arange(t)[None, :]
    valid = (idx >= k_m0) & (idx <= k_end[:, None])
    has = k_end > k_m0
    cnt = np.maximum(valid.sum(axis=1), 1)
    last = np.clip(k_end, 0, t - 1)

    def wmax(x):
        return np.where(has, np.where(valid, x, -np.inf).max(axis=1), np.nan)

    def wmin(x):
        return np.where(has, np.where(valid, x, np.inf).min(axis=1), np.nan)

    cl, cr = clear[:, :, 0], clear[:, :, 1]
    med = np.minimum(_stride_max_median(cl, valid, k_m0, last, f, dtc),
                     _stride_max_median(cr, valid, k_m0, last, f, dtc))
    pen = np.maximum(0.0, -np.minimum(wmin(cl), wmin(cr)))

    # contact changes in the 1 ms trace of the window, per gait period
    s0, s_end = k_m0 * sub, k_end * sub
    ts = np.arange(contact.shape[1] - 1)[None, :]
    win = (ts >= s0) & (ts + 1 < s_end[:, None])
    changes = np.zeros((n, 2), dtype=np.int64)          # per foot, on its own contiguous (n, T) trace: fast
    for foot in range(2):
        c = np.ascontiguousarray(contact[:, :, foot])
        changes[:, foot] = np.count_nonzero((c[:, 1:] != c[:, :-1]) & win, axis=1)
    periods = np.maximum(s_end - s0, 1) * (dtc / sub) * f
    per_stride = np.where(has, changes.max(axis=1) / periods, np.nan)

    roll_rms = np.where(has, np.sqrt(np.where(valid, roll ** 2, 0.0).sum(axis=1) / cnt), np.nan)
    loaded = valid & (load_n >= MIN_LOAD_FRAC * weight_n) & np.isfinite(share_r)
    right = loaded & (share_r >= SINGLE_LOAD_SHARE)
    left = loaded & (share_r <= 1.0 - SINGLE_LOAD_SHARE)
    single = right | left
    n_single = single.sum(axis=1)
    toward = (right & (roll > 0)) | (left & (roll < 0))
    lean = np.where(n_single > 0, toward.sum(axis=1) / np.maximum(n_single, 1), np.nan)
    return dict(
        clear_l_max_m=wmax(cl), clear_r_max_m=wmax(cr), clear_med_m=med,
        contact_changes_per_stride=per_stride, torso_roll_rms_deg=np.degrees(roll_rms),
        single_load_frac=np.where(has, n_single / cnt, np.nan), lean_loaded_frac=lean,
        torso_pitch_range_deg=np.degrees(wmax(pitch) - wmin(pitch)),
        loop_violation_max_m=wmax(loop_violation), penetration_max_m=np.where(has, pen, np.nan),
        vel_clip_frac=np.where(has, np.clip(clip_ticks / np.maximum(k_end - k_m0, 1), 0.0, 1.0), np.nan),
    )


def add_foot_force_sensors(spec, foot_geoms=("foot_l", "foot_r"), floor_geom: str = "floor") -> None:
    """Add the FORCE_SENSORS to an MjSpec: per foot, the net world-frame force of its floor contacts and
    their force-weighted centre (the centre of pressure, at COP_OFFSET)."""
    import mujoco

    for name, foot in zip(FORCE_SENSORS, foot_geoms):
        spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=mujoco.mjtObj.mjOBJ_GEOM,
                        objname=floor_geom, reftype=mujoco.mjtObj.mjOBJ_GEOM, refname=foot,
                        intprm=[(1 << 1) | (1 << 4), 3, 1])   # data = force + pos, reduce = netforce, num = 1
