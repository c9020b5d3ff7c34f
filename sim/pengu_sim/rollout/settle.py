"""Stage 2, settle and fork: simulate the part of the trial every rollout of a chunk shares once.

Settle once, fork many: every rollout of the chunk starts in the neutral pose
on one model, so their physics is the same bit for bit for as long as their
servo goals are. Rollout 0 alone is simulated: until the firmware starts
(tick k_start) all hold the neutral pose; then every firmware instance is
ticked on its own readings (its own IMU noise), and rollout 0's physics stands
for all while every goal and torque mask is bit-identical to rollout 0's (the
stand-up moves every rollout of a plane alike until the IMU's roll loop is
blended in). At the first tick that differs, or at the gait start (the pose
perturbation), rollout 0's state is copied into the others before that tick's
goals are applied. Not with a perturbation at the reset, which makes every
settle different.
"""
from __future__ import annotations

import numpy as np

#: the MjData fields of mjSTATE_INTEGRATION (the batch's state rows), for the shared settle's fork
STATE_FIELDS = ("time", "qpos", "qvel", "act", "history", "qacc_warmstart", "ctrl", "qfrc_applied",
                "xfrc_applied", "eq_active", "mocap_pos", "mocap_quat", "userdata", "plugin_state", "plastic")


def fork_state(bt, model, src: int, dst: np.ndarray) -> None:
    """Copy simulation src's whole integration state (mjSTATE_INTEGRATION) into dst."""
    import mujoco

    size = 0
    for name in STATE_FIELDS:
        a = bt.bind(name)
        a[dst] = a[src]
        size += a[src].size
    # every component of the state, or the fork would not be exact
    assert size == mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_INTEGRATION), size


class SharedSettle:
    """Whether rollout 0 still stands for the whole chunk, and the fork that ends it (module doc)."""

    def __init__(self, chunk, books, enabled: bool) -> None:
        n, sched, cr = chunk.n, chunk.sched, chunk.cr
        self.chunk = chunk
        self.books = books
        self.on = (enabled and n > 1 and sched.k_start > 0
                   and not (chunk.pert is not None and cr.perturb == "reset"))
        self.booked = False          # the others' readings, IMU history and books copied from rollout 0
        self.rest = np.arange(1, n)

    def before_tick(self, k: int) -> None:
        """At the firmware's start, copy rollout 0's books; at the gait start (or once rollout 0 has
        ended) fork its state into the others."""
        alive, sched = self.books.alive, self.chunk.sched
        if self.on and not self.booked and (k == sched.k_start or not alive[0]):
            self._copy_books()
            self.booked = True
        if self.on and (k == sched.k_settle or not alive[0]):
            self.fork()

    def live_ids(self) -> np.ndarray:
        """The rollouts the controllers are ticked for: rollout 0 alone before the books are copied."""
        alive = self.books.alive
        return np.flatnonzero(alive[:1] if self.on and not self.booked else alive)

    def check_goals(self, ids: np.ndarray) -> None:
        """After a controller tick: fork (the state before this tick's goals) as soon as any goal or
        torque mask differs from rollout 0's."""
        if not self.on:
            return
        c = self.chunk
        same = c.goal[ids].view(np.uint32) == c.goal[0].view(np.uint32)
        mask = np.asarray(c.ctl.torque_mask)[ids]
        if not (same.all() and (mask == mask[0]).all()):
            self.fork()

    def sim_ids(self, ids: np.ndarray) -> np.ndarray:
        """The rollouts the physics steps: rollout 0 stands for all while shared."""
        return ids[:1] if self.on else ids

    def fork(self) -> None:
        fork_state(self.chunk.bt, self.chunk.model, 0, self.rest)
        self.on = False

    def _copy_books(self) -> None:
        """Rollout 0's readings, IMU history and bookkeeping for the others (before any read)."""
        c, rest = self.chunk, self.rest
        c.sd[rest] = c.sd[0]
        c.sensors.fork(0, rest)
        for a in self.books.shared():
            a[rest] = a[0]
