"""Stage 1, build: one chunk's batch of simulations, its controllers and sensor models, reset to the neutral pose.

``build_chunk`` returns a ``Chunk``: everything the later stages read or step, and
nothing that they decide.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from pengu_sim.gait_check import GaitProbe
from pengu_sim.rollout.criteria import Criteria
from pengu_sim.schedule import TickSchedule


@dataclass
class ChunkInputs:
    """One chunk's rollout parameters (degrees, Hz; one entry per rollout) and its trial set-up."""

    f: np.ndarray
    ph: np.ndarray
    la: np.ndarray
    ha: np.ndarray
    ho: np.ndarray
    torso_amp: np.ndarray
    torso_phase: np.ndarray
    ramp_s: float
    seed: int = 0
    noise: Any = None

    @property
    def n(self) -> int:
        return int(self.f.shape[0])


@dataclass
class Chunk:
    """A built chunk: the batch (bt) and its bound fields, the controllers (ctl), the sensors."""

    model: Any
    inputs: ChunkInputs
    sched: TickSchedule
    cr: Criteria
    k_m0: int                    # first metric sample (window index)
    lay: Any                     # pengu_sim.sensors.SensorLayout
    bt: Any                      # mujoco.batch.Batch or a backend's equivalent
    sd_bound: np.ndarray         # the batch's sensordata
    sd: np.ndarray               # latest sensordata per rollout (a copy the stages write)
    ctrl: np.ndarray
    qpos_bound: np.ndarray
    probe: GaitProbe
    probe_bound: dict
    lo: np.ndarray               # the actuators' control ranges
    hi: np.ndarray
    ctl: Any                     # the firmware controllers (a ControllerBatch)
    nack: np.ndarray             # the firmware's reason for refusing each gait (0 = accepted)
    sensors: Any                 # pengu_sim.sensors.BatchSensors
    goal: np.ndarray             # the controllers' goals, written by every tick
    pert: dict | None            # the drawn pose perturbations (None: off)
    com_lat: np.ndarray = field(default=None)   # the perturbation's lateral COM shift per rollout
    readings: tuple = None       # the firmware's inputs, float32 (quat, gyro, pos), written by every tick

    @property
    def n(self) -> int:
        return self.inputs.n

    def perturb_pose(self, ids: np.ndarray) -> None:
        """Apply the rollouts' pose perturbations to the live state of ids (re-seated)."""
        from pengu_sim import perturb

        sub_off = {k: (v[ids] if isinstance(v, np.ndarray) else v) for k, v in self.pert.items()}
        q, self.com_lat[ids] = perturb.apply(self.model, np.asarray(self.qpos_bound)[ids], sub_off)
        self.qpos_bound[ids] = q
        self.bt.forward(ids=ids)

    def gait_start(self, ids: np.ndarray) -> None:
        """At the gait start: the pose perturbation (when drawn for it), its sensordata re-read."""
        if self.pert is not None and self.cr.perturb == "gait_start":
            self.perturb_pose(ids)
            self.sd[ids] = np.asarray(self.sd_bound)[ids]


def build_chunk(model, cfg, inputs: ChunkInputs, cr: Criteria, sched: TickSchedule, *, nthread: int,
                factory: Callable, imu_model, perturbation, backend="mujoco") -> Chunk:
    """The chunk's batch reset to the neutral keyframe (perturbed there with perturb="reset"), the
    servos holding the neutral pose, one controller per rollout given its gait, the sensor models."""
    from pengu_sim import perturb
    from pengu_sim.backends import make_batch
    from pengu_sim.model import NEUTRAL_GOALS_RAD
    from pengu_sim.seeded import stream_ids
    from pengu_sim.sensors import BatchSensors, SensorLayout

    f, ph, la, ha, ho = inputs.f, inputs.ph, inputs.la, inputs.ha, inputs.ho
    n = inputs.n
    lay = SensorLayout(model)
    bt = make_batch(backend, model, n, nthread)
    sd_bound = bt.bind("sensordata")
    probe = GaitProbe(model)
    probe_bound = {name: bt.bind(name) for name in probe.FIELDS if name != "site_xpos" or probe.needs_sites}
    qpos_bound = bt.bind("qpos")
    bt.reset(keyframe=np.full(n, model.key("neutral").id, dtype=np.int32))
    streams = stream_ids(f, ph, la, ha, ho, inputs.torso_amp, inputs.torso_phase)
    pert = perturb.draw(perturbation, inputs.seed, streams) if cr.perturb != "off" else None
    chunk = Chunk(model=model, inputs=inputs, sched=sched, cr=cr, k_m0=int(round(cr.warmup_s / sched.dtc_s)),
                  lay=lay, bt=bt, sd_bound=sd_bound, sd=None, ctrl=None, qpos_bound=qpos_bound, probe=probe,
                  probe_bound=probe_bound, lo=None, hi=None, ctl=None, nack=None, sensors=None, goal=None,
                  pert=pert, com_lat=np.zeros(n))
    if pert is not None and cr.perturb == "reset":
        chunk.perturb_pose(np.arange(n))
    chunk.sd = np.array(sd_bound, dtype=np.float64)
    chunk.ctrl = bt.bind("ctrl")
    chunk.lo, chunk.hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    chunk.ctrl[:] = np.asarray(NEUTRAL_GOALS_RAD)

    chunk.ctl = factory(n)
    f32 = np.float32
    chunk.nack = np.asarray(chunk.ctl.set_gait(
        np.full(n, cfg.gait_code, dtype=np.uint8), f.astype(f32), np.radians(ph).astype(f32),
        np.radians(la).astype(f32), np.radians(ha).astype(f32), np.radians(ho).astype(f32),
        np.radians(inputs.torso_amp).astype(f32), np.radians(inputs.torso_phase).astype(f32),
        np.full(n, inputs.ramp_s, dtype=f32)), dtype=np.uint8).reshape(n)
    chunk.sensors = BatchSensors(lay, n, inputs.noise, inputs.seed, streams,
                                 imu=imu_model if cr.imu == "bno055" else None, dt_s=sched.dt_s)
    chunk.goal = np.zeros((n, 5), dtype=f32)
    chunk.readings = (np.zeros((n, 4), dtype=f32), np.zeros((n, 3), dtype=f32), np.zeros((n, 5), dtype=f32))
    return chunk
