"""Stage 3, tick: one control tick of a chunk — the controllers on the sensors' readings, then the physics.

    sensors (IMU quaternion + gyro, servo positions) -> ControllerBatch.tick
    (every instance in one call) -> goals become the position servos' ctrl ->
    the batch steps the live rollouts ``sub`` physics steps, recording
    sensordata after every substep

``control`` and ``physics`` are the two halves; the pipeline
(pengu_sim.runner._run_chunk) measures and decides between them.
"""
from __future__ import annotations

import numpy as np


def control(chunk, settle, books, meters, ids: np.ndarray, k: int, t_s: float) -> np.ndarray:
    """The controllers' tick k (time t_s); the goals of the live rollouts ids become the servos' ctrl.
    Returns the ids still live (a torque-off ends a rollout as fallen)."""
    j = k - chunk.sched.k_settle
    quat, gyro, pos = chunk.readings
    chunk.sensors.read_into(chunk.sd, k, k * chunk.sched.sub, ids, chunk.readings)
    # the live ones only: an ended rollout's controller is read again only for the limiter count at the
    # window start, whose use for an ended row clips to the same value either way (Meters.measured_columns)
    chunk.ctl.tick(float(t_s), quat, gyro, pos, chunk.goal, ids)
    settle.check_goals(ids)
    chunk.ctrl[ids] = np.clip(chunk.goal[ids], chunk.lo, chunk.hi)
    meters.goals(j, ids)
    return books.end_torque_off(ids, chunk.ctl, t_s, j)


def physics(chunk, settle, books, ids: np.ndarray, k: int, stats: dict,
            out: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Step the rollouts ids one control tick (rollout 0 alone while the settle is shared, its record
    standing for all); the latest sensordata and the IMU model get the substeps.

    Returns (rec (len(ids), sub, nsensordata), warned (len(ids),): a MuJoCo warning in the substeps).
    stats: "simulated" and "shared" steps counted up. out: where to record the substeps (a
    C-contiguous (len(ids), sub, nsensordata) array: pengu_sim.rollout.measure.Meters.record_buffer),
    None for a new array."""
    bt, sub = chunk.bt, chunk.sched.sub
    sim_ids = settle.sim_ids(ids)
    shared = settle.on
    warn_before = np.asarray(bt.warning)[sim_ids, :, 0].sum(axis=1)
    if out is not None and out.shape[0] == sim_ids.size:
        rec = bt.rollout(sub, record=("sensordata",), ids=sim_ids, out={"sensordata": out})["sensordata"]
    else:
        rec = bt.rollout(sub, record=("sensordata",), ids=sim_ids)["sensordata"]   # (na, sub, ns)
    warn_after = np.asarray(bt.warning)[sim_ids, :, 0].sum(axis=1)
    stats["simulated"] += sub * sim_ids.size
    stats["shared"] += sub if shared else 0
    if sim_ids.size < ids.size:
        rec = np.broadcast_to(rec, (ids.size,) + rec.shape[1:])
        warn_before = np.broadcast_to(warn_before, ids.shape)
        warn_after = np.broadcast_to(warn_after, ids.shape)
    chunk.sd[ids] = rec[:, -1]
    chunk.sensors.push(rec, k * sub, ids)
    books.steps[ids] += sub
    return rec, warn_after > warn_before
