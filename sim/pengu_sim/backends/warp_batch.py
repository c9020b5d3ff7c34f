"""N simulations of one model on MuJoCo Warp, behind the part of ``mujoco.batch.Batch`` the runner uses.

    from pengu_sim.backends.warp_batch import WarpBatch
    bt = WarpBatch(model, nsim=4096, device="cuda:0")       # or device="cpu"
    sd, ctrl = bt.bind("sensordata"), bt.bind("ctrl")       # (nsim, ...) float64 host mirrors
    bt.reset(keyframe=np.full(4096, model.key("neutral").id))
    ctrl[:] = goals                                         # host writes ...
    rec = bt.rollout(10, record=("sensordata",))["sensordata"]   # ... cross over once per call

The runner (pengu_sim.runner) drives this exactly as it drives the C batch,
so the firmware controller (the shim's ControllerBatch), the sensor models
and every metric run unchanged on the host; only the physics moves to the
Warp device (float32, mujoco_warp's own algorithms: docs/gpu.md).

Per ``rollout(nstep)`` call: the host mirrors of the state fields the caller
changed (ctrl every tick; qpos after a pose perturbation; the whole state
when the shared settle is forked) are uploaded, one captured graph runs
``nstep`` ``mujoco_warp.step`` calls for all worlds and copies sensordata
after every step into a device record buffer, and the record, the outputs
and the state the step changes come back, one transfer each.

Differences from ``mujoco.batch.Batch`` (none of which the runner relies on):

- every world steps in every call (a GPU steps a batch at once). A world
  left out of ``ids`` does not pause: it is *parked*, reset to
  ``park_keyframe`` and stepped on from there, so that a fallen robot costs
  no extra solver iterations and never blows up. One brought back into
  ``ids`` goes on from the state its host mirror holds: write the state it
  should have first (as the runner's shared-settle fork does).
- ``warning``: (nsim, mjNWARNING, 2) counters like MjData.warning, raised
  (index mjWARN_BADQACC) when a world's state goes non-finite or its
  contact/constraint buffers overflow (mujoco_warp's ``Data.overflow``).
- ``bind`` knows the fields in ``FIELDS``, as float64 host mirrors; the
  outputs are refreshed after every call, as the C batch's are.
"""
from __future__ import annotations

import time

import numpy as np

from pengu.errors import InvalidValue

#: the integration state (mjSTATE_INTEGRATION), host-writable; stepping changes EVOLVING, not the inputs
EVOLVING = ("time", "qpos", "qvel", "act", "history", "qacc_warmstart", "plastic")
INPUTS = ("ctrl", "qfrc_applied", "xfrc_applied", "eq_active", "mocap_pos", "mocap_quat", "userdata",
          "plugin_state")
STATE_FIELDS = EVOLVING + INPUTS
OUTPUT_FIELDS = ("sensordata", "geom_xpos", "geom_xmat", "xpos", "xmat", "xquat", "site_xpos",
                 "qfrc_constraint", "qacc")
FIELDS = STATE_FIELDS + OUTPUT_FIELDS
_NOT_IN_WARP = ("plugin_state",)     # MuJoCo Warp has no plugins: an empty field only
#: rotation matrices that mujoco-warp 4.2 no longer keeps in Data: made on the host from
#: the quaternion field it does keep (MuJoCo's mju_quat2Mat, row-major)
DERIVED = {"geom_xmat": "geom_xquat", "xmat": "xquat", "site_xmat": "site_xquat"}


def quat_to_mat(quat: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions (w, x, y, z) -> (..., 9) row-major rotation matrices, as mju_quat2Mat."""
    q = np.asarray(quat, dtype=np.float64)
    w, x, y, z = (q[..., i] for i in range(4))
    ww, xx, yy, zz = w * w, x * x, y * y, z * z
    return np.stack([
        ww + xx - yy - zz, 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), ww - xx + yy - zz, 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), ww - xx - yy + zz,
    ], axis=-1)


def contact_capacity(model) -> tuple[int, int]:
    """(contacts, constraint rows) per world: the bound for this model's contacts.

    Only explicit <pair>s collide in Pengu's scene (every geom has contype 0),
    and mujoco_warp's plane-convex collision returns at most 4 points per pair;
    each contact takes 2 (condim - 1) pyramidal rows (condim elliptic), a
    connect equality 3 rows, a weld 6. The overflow check catches anything beyond.
    """
    import mujoco

    if np.any((model.geom_contype != 0) | (model.geom_conaffinity != 0)):
        ncon = 64                                    # a model with filtered collisions: generous
    else:
        ncon = 4 * max(int(model.npair), 1)
    dim = int(np.max(model.pair_dim)) if model.npair else 6
    rows_per_con = dim if model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC else 2 * (dim - 1)
    eq_rows = {int(mujoco.mjtEq.mjEQ_CONNECT): 3, int(mujoco.mjtEq.mjEQ_WELD): 6}
    neq = sum(eq_rows.get(int(t), 1) for t in model.eq_type)
    nlim = int(np.sum(model.jnt_limited)) + int(np.sum(model.dof_frictionloss > 0))
    return ncon, ncon * max(rows_per_con, 1) + neq + nlim + 8


def warp_module():
    """warp, initialised without its start-up banner (stdout stays the caller's, e.g. for --json)."""
    import warp as wp

    from pengu_sim.backends import quiet_warp

    quiet_warp(wp)
    wp.init()
    return wp


def default_device() -> str:
    """The Warp device a plain ``warp`` backend uses: the first CUDA device, else the CPU."""
    return "cuda:0" if warp_module().is_cuda_available() else "cpu"


class WarpBatch:
    """nsim worlds of one MjModel on a Warp device (module doc)."""

    def __init__(self, model, nsim: int, nthread: int = 1, device: str | None = None,
                 park_keyframe: int | None = None, use_graph: bool = True, deterministic: bool = True,
                 nconmax: int | None = None, njmax: int | None = None) -> None:
        import mujoco

        wp = warp_module()
        import mujoco_warp as mjw

        if nsim < 1:
            raise InvalidValue(f"nsim {nsim}: at least 1")
        self._wp, self._mjw, self._mujoco = wp, mjw, mujoco
        self.model = model
        self.nsim = int(nsim)
        self.nthread = nthread                        # kept for the C batch's signature; unused
        self.device = device or default_device()
        self._dev = wp.get_device(self.device)
        # the solver's convergence loop is a conditional graph node on CUDA (driver >= 12.4);
        # without one the steps run uncaptured (the loop then tests convergence on the host)
        self.use_graph = use_graph and (not self._dev.is_cuda or wp.is_conditional_graph_supported())
        ncon, nj = contact_capacity(model)
        self.nconmax, self.njmax = nconmax or ncon, njmax or nj
        self._mjd = mujoco.MjData(model)              # the C batch's per-world field shapes
        mujoco.mj_forward(model, self._mjd)
        with wp.ScopedDevice(self._dev):
            self.m = mjw.put_model(model)
            if deterministic:   # stable contact and constraint order: a row does not depend on the run
                self.m.opt.deterministic = int(mjw.DeterminismType.ALL)
            self.d = mjw.put_data(model, self._mjd, nworld=self.nsim, nconmax=self.nconmax, njmax=self.njmax)
        self.park_keyframe = (park_keyframe if park_keyframe is not None else (0 if model.nkey else -1))
        self.warning = np.zeros((self.nsim, int(mujoco.mjtWarning.mjNWARNING), 2), dtype=np.int32)
        self._bad = int(mujoco.mjtWarning.mjWARN_BADQACC)
        self._host: dict[str, np.ndarray] = {}
        self._sent: dict[str, np.ndarray] = {}        # state fields as last exchanged with the device
        self._parked = np.zeros(self.nsim, dtype=bool)
        self._overflow = np.zeros(self.nsim, dtype=np.int64)
        self._graphs: dict[int, tuple] = {}
        #: wall-clock seconds spent: stepping on the device, moving fields across; the start of every rollout call
        self.timing = {"device_s": 0.0, "transfer_s": 0.0, "setup_s": 0.0}
        self.call_starts: list[float] = []

    # -- fields ---------------------------------------------------------------------------------

    def _shape(self, name: str) -> tuple:
        return (self.nsim,) + np.shape(getattr(self._mjd, name))

    def _fetch(self, name: str) -> np.ndarray:
        if name in _NOT_IN_WARP:
            return np.zeros(self._shape(name))
        if name in DERIVED and not hasattr(self.d, name):
            quat = getattr(self.d, DERIVED[name]).numpy()
            return quat_to_mat(quat).reshape(self._shape(name))
        return getattr(self.d, name).numpy().reshape(self._shape(name))

    def _upload(self, name: str, host: np.ndarray) -> None:
        if name in _NOT_IN_WARP:
            return
        arr = getattr(self.d, name)
        dtype = bool if arr.dtype is self._wp.bool else np.float32
        arr.assign(host.reshape(arr.shape + getattr(arr.dtype, "_shape_", ())).astype(dtype))

    def bind(self, name: str) -> np.ndarray:
        """A (nsim, ...) float64 host array over an MjData field (state fields writable)."""
        if name not in FIELDS:
            raise InvalidValue(f"WarpBatch.bind: field {name!r} not mirrored; one of {', '.join(FIELDS)}")
        if name in _NOT_IN_WARP and np.size(getattr(self._mjd, name)):
            raise InvalidValue(f"WarpBatch.bind: {name} is not empty in this model, and MuJoCo Warp has none")
        if name not in self._host:
            arr = np.array(self._fetch(name), dtype=np.float64)
            if name in STATE_FIELDS:
                self._sent[name] = arr.copy()
            else:
                arr.flags.writeable = False
            self._host[name] = arr
        return self._host[name]

    def _push(self) -> None:
        """Upload the state fields the host changed since the last exchange."""
        for name, host in self._host.items():
            if name in STATE_FIELDS and not np.array_equal(host, self._sent[name]):
                self._upload(name, host)
                self._sent[name][...] = host

    def _pull(self, inputs: bool = False) -> None:
        """Refresh the host mirrors: outputs and the evolving state; the inputs too after a reset."""
        for name, host in self._host.items():
            if name in INPUTS and not inputs:
                continue
            new = self._fetch(name)
            if name in STATE_FIELDS:
                host[...] = new
                self._sent[name][...] = host
            else:
                host.flags.writeable = True
                host[...] = new
                host.flags.writeable = False

    # -- the C batch's calls ----------------------------------------------------------------------

    def reset(self, ids=None, keyframe=None, stage=None) -> None:
        """Reset the worlds ids (all by default) to keyframe (one, or one each; -1 = model defaults), then forward."""
        sel = np.arange(self.nsim) if ids is None else np.asarray(ids, dtype=np.int64).reshape(-1)
        key = np.full(self.nsim, -2, dtype=np.int32)                  # -2: not reset
        key[sel] = -1 if keyframe is None else np.broadcast_to(np.asarray(keyframe, dtype=np.int32), sel.shape)
        self._push()                                                  # the others' writes are kept
        with self._wp.ScopedDevice(self._dev):
            self._reset_rows(key)
            self._mjw.forward(self.m, self.d)
        self._parked[sel] = False
        self._pull(inputs=True)

    def _reset_rows(self, key: np.ndarray) -> None:
        """key (nsim,): keyframe per world, -1 = the model's defaults, -2 = leave as it is."""
        wp, mjw = self._wp, self._mjw
        if np.any(key == -1):
            mjw.reset_data(self.m, self.d, reset=wp.array(key == -1, dtype=bool))
        if np.any(key >= 0):
            mjw.reset_data_keyframe(self.m, self.d, wp.array(np.where(key >= 0, key, -1).astype(np.int32),
                                                             dtype=int))
        # a reset clears the overflow flags of its worlds too
        self._overflow[key != -2] = 0
        ov = self.d.overflow.numpy().astype(np.int64)
        ov[key != -2] = 0
        self.d.overflow.assign(ov.astype(np.int32))

    def forward(self, ids=None, stage=None) -> None:
        """mj_forward of every world (the state is unchanged; ids accepted for the C batch's signature)."""
        self._push()
        with self._wp.ScopedDevice(self._dev):
            self._mjw.forward(self.m, self.d)
        self._pull()

    def rollout(self, nstep: int, record=("sensordata",), ids=None, out: dict | None = None) -> dict:
        """Step every world nstep times; returns {"sensordata": (len(ids), nstep, nsensordata)} of ids
        (written into out["sensordata"] when given, as mujoco.batch's)."""
        if tuple(record) != ("sensordata",):
            raise InvalidValue(f"WarpBatch.rollout records sensordata only, not {record!r}")
        given = (out or {}).get("sensordata")
        ids = np.arange(self.nsim) if ids is None else np.asarray(ids, dtype=np.int64).reshape(-1)
        t0 = time.perf_counter()
        self.call_starts.append(t0)
        graph, rec = self._graph(int(nstep))
        t1 = time.perf_counter()
        self._push()
        self._park(ids)
        t2 = time.perf_counter()
        with self._wp.ScopedDevice(self._dev):
            if graph is None:
                self._steps(int(nstep), rec)
            else:
                self._wp.capture_launch(graph)
            self._wp.synchronize_device(self._dev)
        t3 = time.perf_counter()
        out = rec.numpy()
        whole = ids.size == self.nsim and np.array_equal(ids, np.arange(self.nsim))
        out = (out if whole else out[ids]).astype(np.float64)
        self._pull()
        self._flag_warnings(ids, out)
        t4 = time.perf_counter()
        self.timing["setup_s"] += t1 - t0
        self.timing["device_s"] += t3 - t2
        self.timing["transfer_s"] += (t2 - t1) + (t4 - t3)
        if given is not None:
            given[...] = out
            out = given
        return {"sensordata": out}

    def _park(self, ids: np.ndarray) -> None:
        """Park the worlds that left ids since the last call; those back in ids go on."""
        active = np.zeros(self.nsim, dtype=bool)
        active[ids] = True
        leave = ~active & ~self._parked
        self._parked &= ~active
        if leave.any():
            with self._wp.ScopedDevice(self._dev):
                self._reset_rows(np.where(leave, self.park_keyframe, -2).astype(np.int32))
            self._parked |= leave
            self._pull(inputs=True)      # the parked rows' inputs changed on the device (pushed just before)

    def _flag_warnings(self, ids: np.ndarray, rec: np.ndarray) -> None:
        """Count a warning for worlds whose state went non-finite or whose buffers overflowed."""
        ov = self.d.overflow.numpy().astype(np.int64)
        new_ov = (ov[ids] != 0) & (self._overflow[ids] == 0)
        self._overflow[:] = ov
        bad = ~np.isfinite(rec).all(axis=(1, 2)) | new_ov
        if "qpos" in self._host:
            bad |= ~np.isfinite(self._host["qpos"][ids]).all(axis=1)
        self.warning[ids[bad], self._bad, 0] += 1

    # -- stepping -----------------------------------------------------------------------------------

    def _steps(self, nstep: int, rec) -> None:
        wp, mjw = self._wp, self._mjw
        for s in range(nstep):
            mjw.step(self.m, self.d)
            wp.launch(_record_kernel(), dim=(self.nsim, self.model.nsensordata),
                      inputs=[self.d.sensordata, s], outputs=[rec])

    def _graph(self, nstep: int):
        """(captured graph or None, record buffer) for rollouts of nstep steps."""
        if nstep in self._graphs:
            return self._graphs[nstep]
        wp = self._wp
        with wp.ScopedDevice(self._dev):
            rec = wp.zeros((self.nsim, nstep, max(self.model.nsensordata, 1)), dtype=float)
            graph = None
            if self.use_graph:
                self._warm_up()
                with wp.ScopedCapture() as cap:
                    self._steps(nstep, rec)
                graph = cap.graph
        self._graphs[nstep] = (graph, rec)
        return self._graphs[nstep]

    def _warm_up(self) -> None:
        """Compile every kernel of a step on a one-world scratch copy (none may compile while capturing)."""
        mujoco, mjw, wp = self._mujoco, self._mjw, self._wp
        d0 = mujoco.MjData(self.model)
        if self.model.nkey:
            mujoco.mj_resetDataKeyframe(self.model, d0, 0)
        scratch = mjw.put_data(self.model, d0, nworld=1, nconmax=self.nconmax, njmax=self.njmax)
        rec = wp.zeros((1, 1, max(self.model.nsensordata, 1)), dtype=float)
        mjw.step(self.m, scratch)
        wp.launch(_record_kernel(), dim=(1, self.model.nsensordata), inputs=[scratch.sensordata, 0], outputs=[rec])
        wp.synchronize_device(self._dev)


_KERNEL = None


def _record_kernel():
    """rec[w, s, i] = sensordata[w, i]: the record of step s (built on first use: warp imports lazily)."""
    global _KERNEL
    if _KERNEL is None:
        import warp as wp

        @wp.kernel(enable_backward=False)
        def record_step(sensordata: wp.array2d(dtype=float), s: int, rec: wp.array3d(dtype=float)):
            w, i = wp.tid()
            rec[w, s, i] = sensordata[w, i]

        _KERNEL = record_step
    return _KERNEL
