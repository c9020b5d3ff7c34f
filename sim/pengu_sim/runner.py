"""Batched rollouts of Pengu with the firmware core in the loop (docs/DESIGN.md §3).

    from pengu_sim.runner import rollout_batch, Criteria
    rows = rollout_batch("C6", 0.1, f_hz=[1.6], hip_phase_deg=[40], leg_amp_deg=[100],
                         hip_amp_deg=[20], hip_offset_deg=[30], criteria=Criteria())

One call runs N rollouts of one configuration and friction. Trial (docs/DESIGN.md §3):
``SETTLE_S`` = 2 s with the servos holding the neutral pose, then the firmware
is started (``ControllerBatch.start``) and ticked at ``CONTROL_RATE_HZ`` for the
13 s rollout; physics runs at 1 kHz in between. Loop per control tick:

    sensors (IMU quaternion + gyro, servo positions) -> ControllerBatch.tick
    (every instance in one call) -> goals become the position servos' ctrl ->
    mujoco.batch.Batch.rollout(substeps) steps the live rollouts in C,
    recording sensordata after every 1 ms substep (foot contacts, COM, ...)

Each chunk of rollouts goes through the stages of pengu_sim.rollout (build,
settle/fork, tick, measure, decide, assemble columns; ``_run_chunk`` strings
them together); ``Criteria`` and every success rule live in
pengu_sim.rollout.criteria, the one place a criterion is evaluated.

Trial conditions (``Criteria.imu``, ``Criteria.perturb``; on by default): the
firmware reads the IMU as the BNO055 delivers it (pengu_sim.bno055, fed with
every 1 ms physics step), and each rollout gets a seeded initial-pose
perturbation at the gait start (pengu_sim.perturb).

Exact shortcuts (pengu_sim.sweep.shortcuts; both on by default, both off with
the sweep's --simulate-all): ``share_settle`` simulates the settle once per
chunk (rollout 0) for as long as every rollout's servo goals are bit-identical
— the neutral pose until the firmware starts (pengu_sim.schedule:
``shared_ticks``), then the firmware's stand-up until its IMU roll loop is
blended in, when a chunk's rollouts share the amplitudes and hip offset (as a
sweep's plane does) — and forks its state into the others (every column
identical);
``early_stop`` ends a rollout as soon as its success is decided false — a
flight longer than ``DECIDED_FLIGHT_S`` (the longest flight rule a report
uses, so the flight-rule table stays exact) or a heading that has turned
through more than half a circle (+0.01 rad) inside the metric window (the
heading error then reaches 90 deg whatever the direction of travel turns out
to be); ``decided_at_s`` records when (a fall's time for falls).

A rollout that falls leaves the batch at once. Metrics are accumulated with
numpy over the batch (online for contacts, from control-rate traces for the
rest; the gait check of pengu_sim.gait_check from MuJoCo's kinematics and
constraint forces at every control tick). Every row is a pure function of its
own inputs: MuJoCo simulations are independent, controller instances are
independent, the IMU's noise and clock phase, the pose perturbation and the
extra sensor noise (off by default) are keyed by the row's inputs — so a row
does not depend on which other rollouts share its batch or chunk (tests/sim
check this bit for bit).

MuJoCo's profiler timers (``mjData.timer``) are switched off for the process
(pengu_sim.mujoco_timers): no row reads them and their clock costs ~4 %.

Throughput: ``pengu sim bench`` measures it against bare ``mj_step`` on the
same motion (docs/sweep.md, "Speed"). On the bench's sample (one call of 128
rollouts, C6, mu = 0.3) about 90 % of the time is inside ``mujoco.batch``;
the rest is per-tick Python (the books, the early stop, the trace samples'
and meters' bookkeeping; the BNO055 model's read and push are native calls,
pengu._shim.bno055_read / bno055_push, and the shim ticks the live rollouts'
controllers only) and the per-substep meters and trace samples, which are
computed for blocks of ticks at once (pengu_sim.rollout.measure): a tick's
numpy calls cost the same for 3 live rollouts as for 128, and most of a
call's ticks have few.

Metric definitions (window = gait start + ``Criteria.warmup_s`` .. end of the
rollout or the fall; ``d`` = direction of travel = net COM displacement over the
window, heading = torso x axis projected on the floor):

- fell / fall_time_s: torso tilt (z axis from vertical) > ``fall_tilt_deg`` (45°,
  the firmware's fall angle) or hip axis below ``fall_height_m``, or a MuJoCo
  warning (``sim_warning``), or the firmware turning the torque off
  (``fault_flags``); checked every 1 ms substep; time since the start of the
  trial (settle included, so 2.0 = at gait start); NaN when it did not fall.
- nack: the firmware's reason for refusing the gait (0 = accepted); a refused
  gait is never successful.
- fwd_speed_m_s: v = Σ_k Δx_fwd,k / Σ_k Δt_k over the whole strides k (gait
  periods from the window start) of the window, Δx_fwd,k = the stride's COM
  displacement along the stride's heading (circular mean of the torso heading
  over the stride) — docs/DESIGN.md §3, the definition pengu.analysis uses; with no
  whole stride (an early fall), the COM steps along the present heading.
- heading_err_max_deg: max over the window of |heading − d| (deg).
- vel_ok_frac: fraction of the gait cycle during which every commanded servo
  velocity is below 354 deg/s, in the reading ``Criteria.velocity_reading``.
- flight: both feet out of contact for longer than ``min_flight_s``;
  max_flight_s and flight_frac are extra columns for the sensitivity of it.
- duty_factor: fraction of the window a foot is on the ground (mean of both
  feet), where off-spells up to ``min_swing_s`` (contact chatter) count as
  ground; double/single_support_frac measured directly from the same
  debounced contact (= 2D−1 and 2(1−D) when there is no flight);
  max_swing_s = longest off-spell of either foot; *_raw columns without the
  debounce.
- com_lateral_amp_m / torso_lateral_amp_m: sqrt(2)·RMS of the COM's (torso
  COM's) position perpendicular to d, after removing a moving average over one
  gait period (drift and curving), i.e. the amplitude of the sway.
- foot_sideways_speed_m_s (and com_sideways_speed_m_s): per stride (one gait
  period), |displacement perpendicular to the stride's (mean) heading| / period,
  averaged over strides (and both feet).
- sim_steps: physics steps actually simulated for the row (settle included).
- the gait check (clearance, contact changes, torso roll/pitch, load and lean,
  loop violation, penetration, vel_clip_frac): pengu_sim.gait_check's module
  doc; perturb_*: the row's drawn perturbation (pengu_sim.perturb).
"""
from __future__ import annotations

import time
from typing import Callable, Sequence

import numpy as np

from pengu import constants
from pengu.errors import InvalidValue
from pengu_sim.bno055 import Bno055
from pengu_sim.configs import ROLLOUT_S, SETTLE_S, get_config
from pengu_sim.model.variants import DEFAULT_SUPPLY_V
from pengu_sim.perturb import PosePerturbation
from pengu_sim.rollout import assemble, tick
from pengu_sim.rollout.build import ChunkInputs, build_chunk
from pengu_sim.rollout.criteria import DECIDED_FLIGHT_S, IMU_MODELS, VELOCITY_READINGS, Criteria
from pengu_sim.rollout.decide import Books, HeadingTurn, decide, early_stop as stop_decided
from pengu_sim.rollout.measure import Meters
from pengu_sim.rollout.settle import STATE_FIELDS, SharedSettle
from pengu_sim.schedule import TickSchedule
from pengu_sim.columns import EXTRA_COLUMNS as REGISTERED_EXTRA, RUNNER_COLUMNS

__all__ = ["COLUMNS", "CHUNK", "Criteria", "DECIDED_FLIGHT_S", "EXTRA_COLUMNS", "IMU_MODELS", "STATE_FIELDS",
           "VELOCITY_READINGS", "build_rollout_model", "rollout_batch", "rollout_conditions"]

# Gait R roll target defaults (the firmware's, protocol/robot.toml [default_gait]):
# 4 deg toward the stance leg, leading its extension by 50 deg so the torso is
# over the stance foot as it takes the weight (model/README.md "Gait R"); the
# trial's amplitude ramp (protocol/robot.toml [sim_trial]).
TORSO_AMP_DEG = constants.DEFAULT_TORSO_AMP_DEG
TORSO_PHASE_DEG = constants.DEFAULT_TORSO_PHASE_DEG
RAMP_S = constants.SIM_TRIAL_RAMP_S
CHUNK = 640     # rollouts stepped together at most (memory: ~0.2 MB of traces each)
#: ticks between the time marks of ``stats`` (1 s of trial)
MARK_TICKS = 100
#: the trial conditions' parameters (recorded with every sweep: ``rollout_conditions``)
BNO055 = Bno055()
POSE_PERTURBATION = PosePerturbation()


#: the columns rollout_batch returns, in order (pengu_sim.columns is their registry)
COLUMNS = tuple(RUNNER_COLUMNS)
EXTRA_COLUMNS = tuple(REGISTERED_EXTRA)


def build_rollout_model(config, mu: float, **kwargs):
    """The configuration's model (pengu_sim.model.build_spec; kwargs such as variant= go there) with
    the gait check's foot-force sensors (pengu_sim.gait_check.add_foot_force_sensors: the exact load
    on each foot) and the slip sensors (pengu_sim.slip.add_slip_sensors) added.
    Sensors do not change the dynamics: rows equal those of build_model's model but for the load."""
    from pengu_sim.gait_check import FORCE_SENSORS, add_foot_force_sensors
    from pengu_sim.model import build_spec
    from pengu_sim.slip import SLIP_SENSORS, add_slip_sensors

    spec = build_spec(config, mu, **kwargs)
    if not all(spec.sensor(n) for n in FORCE_SENSORS):
        add_foot_force_sensors(spec)
    if not all(spec.sensor(n) for n in SLIP_SENSORS):
        add_slip_sensors(spec)
    return spec.compile()


def rollout_conditions(criteria: Criteria | None = None, imu: Bno055 | None = None,
                       perturbation: PosePerturbation | None = None) -> dict:
    """The trial conditions of a run, every parameter named (the sweep manifest records them)."""
    cr = criteria or Criteria()
    return {
        "imu": cr.imu, "imu_model": (imu or BNO055).to_dict() if cr.imu == "bno055" else None,
        "perturb": cr.perturb,
        "perturbation": (perturbation or POSE_PERTURBATION).to_dict() if cr.perturb != "off" else None,
    }


def _shim_factory(n: int):
    from pengu import _shim

    return _shim.ControllerBatch(n)


def _control_rate_hz() -> float:
    """The firmware's control rate (protocol/robot.toml [control])."""
    return float(constants.CONTROL_RATE_HZ)


def _stand_up_s() -> float:
    """The firmware's stand-up time (protocol/robot.toml [control])."""
    return float(constants.STAND_UP_S)


def rollout_batch(config, mu: float, *, f_hz, hip_phase_deg, leg_amp_deg, hip_amp_deg, hip_offset_deg,
                  criteria: Criteria | None = None, torso_amp_deg: float | Sequence[float] = TORSO_AMP_DEG,
                  torso_phase_deg: float | Sequence[float] = TORSO_PHASE_DEG, ramp_s: float = RAMP_S,
                  nthread: int = 1, chunk: int = CHUNK, noise=None, seed: int = 0,
                  rollout_s: float = ROLLOUT_S, settle_s: float = SETTLE_S, record: bool = False,
                  controller_factory: Callable | None = None, control_rate_hz: float | None = None,
                  model=None, imu_model: Bno055 | None = None,
                  perturbation: PosePerturbation | None = None, share_settle: bool = True,
                  early_stop: bool = True, backend="mujoco", stats: dict | None = None,
                  variant=None) -> dict[str, np.ndarray]:
    """Run one rollout per entry of the 1-D parameter arrays (degrees, Hz); see module doc.

    Returns the docs/DESIGN.md §4 columns (all but ``robust``) plus EXTRA_COLUMNS, row i
    for input i. nthread: MuJoCo threads stepping the batch (1 for sweeps, which
    parallelise by process). chunk: rollouts stepped together (memory bound;
    rows do not depend on it). noise: extra pengu_sim.sensors.SensorNoise or None.
    The IMU model and the pose perturbation are chosen by criteria.imu and
    criteria.perturb; imu_model / perturbation override their parameters
    (default BNO055 / POSE_PERTURBATION).
    record=True adds "trace" (a dict of per-tick arrays, for plots and videos).
    controller_factory(n) -> a ControllerBatch-like object (default: the shim).
    share_settle: simulate the part of the settle before the firmware starts
      once per chunk and fork it (every column identical to share_settle=False).
    early_stop: end a rollout as soon as its success is decided false (a fall
      always ends it; with early_stop also a flight or a turn, see the module
      doc); success and robust are the same either way.
    backend: who steps the physics, "mujoco" (C, default) or "warp[:device]" (MuJoCo
    Warp, pengu_sim.backends; chunk is then the number of worlds per device call).
    variant: the model variant (pengu_sim.model.variants; None = default): the model is built
      with it when model is None (a model passed in must have been built with it), and its
      supply voltage feeds the electrical model (power_w, cot: pengu_sim.electrical).
    stats: a dict to which "simulated_steps" (physics steps actually stepped, a shared
    settle's once) and "shared_steps" (steps one rollout stepped for a whole chunk) are added,
    and "marks": (simulated steps so far, perf_counter, process_time) every ``MARK_TICKS``
    ticks of each chunk (the bench times the runner piece by piece with them).
    """
    from pengu_sim import mujoco_timers
    from pengu_sim.backends import parse_backend

    if not callable(backend):
        parse_backend(backend)
    mujoco_timers.disable()     # nothing reads mjData.timer; ~4 % of the CPU (pengu_sim.mujoco_timers)
    cfg = get_config(config)
    criteria = criteria or Criteria()
    arrays = [np.atleast_1d(np.asarray(a, dtype=np.float64)) for a in
              (f_hz, hip_phase_deg, leg_amp_deg, hip_amp_deg, hip_offset_deg)]
    n = arrays[0].shape[0]
    if any(a.shape != (n,) for a in arrays):
        raise InvalidValue("f_hz, hip_phase_deg, leg_amp_deg, hip_amp_deg, hip_offset_deg must be 1-D of one length, "
                           f"got shapes {[a.shape for a in arrays]}")
    torso_amp = np.broadcast_to(np.asarray(torso_amp_deg, float), (n,))
    torso_phase = np.broadcast_to(np.asarray(torso_phase_deg, float), (n,))
    from pengu_sim.model.variants import get_variant

    var = get_variant(variant)
    if model is None:
        model = build_rollout_model(cfg, mu, variant=var)
    factory = controller_factory or _shim_factory
    rate = control_rate_hz or _control_rate_hz()

    parts = []
    sched = TickSchedule.of(float(model.opt.timestep), rate, settle_s, rollout_s, _stand_up_s())
    for s in range(0, n, max(1, chunk)):
        sl = slice(s, min(n, s + chunk))
        inputs = ChunkInputs(*(a[sl] for a in arrays), torso_amp=torso_amp[sl], torso_phase=torso_phase[sl],
                             ramp_s=ramp_s, seed=seed, noise=noise)
        parts.append(_run_chunk(model, cfg, inputs, criteria, sched, nthread=nthread, record=record,
                                factory=factory, imu_model=imu_model or BNO055,
                                perturbation=perturbation or POSE_PERTURBATION, share_settle=share_settle,
                                early_stop=early_stop, backend=backend, stats=stats, mu=mu, supply_v=var.supply_v))
    out = assemble.join_chunks(parts)
    out.update(assemble.input_columns(cfg, mu, *arrays))
    return assemble.ordered(out, COLUMNS, EXTRA_COLUMNS, record)


def _run_chunk(model, cfg, inputs: ChunkInputs, cr: Criteria, sched: TickSchedule, *, nthread: int,
               record: bool, factory: Callable, imu_model, perturbation, share_settle: bool, early_stop: bool,
               backend="mujoco", stats: dict | None = None, mu: float = float("nan"),
               supply_v: float = DEFAULT_SUPPLY_V) -> dict[str, np.ndarray]:
    """One chunk through the pipeline (pengu_sim.rollout): build, settle/fork, tick, measure, decide,
    assemble columns."""
    chunk = build_chunk(model, cfg, inputs, cr, sched, nthread=nthread, factory=factory, imu_model=imu_model,
                        perturbation=perturbation, backend=backend)
    books = Books(chunk.n, sched.n_w)
    settle = SharedSettle(chunk, books, share_settle)
    meters = Meters(chunk, mu, supply_v, record)
    counts = {"simulated": 0, "shared": 0}      # physics steps stepped; of them, for the whole chunk
    marks = stats.setdefault("marks", []) if stats is not None else None
    _tick_trial(chunk, settle, books, meters, early_stop, counts, marks)
    if stats is not None:
        stats["simulated_steps"] = stats.get("simulated_steps", 0) + counts["simulated"]
        stats["shared_steps"] = stats.get("shared_steps", 0) + counts["shared"]
    rows = meters.trace_rows(books.k_end)
    if marks is not None:   # (the rows' metrics below are timed with the last piece by the caller)
        marks.append((counts["simulated"], time.perf_counter(), time.process_time()))
    measured, readings = meters.measured_columns(books, rows)
    decision = decide(cr, fell=books.fell, nack=chunk.nack, fwd_speed_m_s=measured["fwd_speed_m_s"],
                      heading_err_max_deg=measured["heading_err_max_deg"], vel_readings=readings,
                      max_flight_s=measured["max_flight_s"], measured=meters.c_tot > 0, f_hz=inputs.f,
                      leg_amp_deg=inputs.la, hip_amp_deg=inputs.ha, hip_phase_deg=inputs.ph)
    out = assemble.chunk_columns(books, measured, decision, chunk.nack)
    if record:
        out["trace"] = meters.trace(books)
    return out


def _tick_trial(chunk, settle: SharedSettle, books: Books, meters: Meters, early_stop: bool, counts: dict,
                marks: list | None) -> None:
    """Every control tick of the trial: the settle (shared while it can be), the firmware's start
    stand_up_s before the gait start (it stands up from the neutral pose and enters WALKING exactly
    at t = settle_s), the gait; a rollout leaves the batch as soon as it has ended."""
    sched, cr, lay = chunk.sched, chunk.cr, chunk.lay
    dt, dtc, k_settle = sched.dt_s, sched.dtc_s, sched.k_settle
    turn = HeadingTurn(chunk.n)
    started = False
    for k in range(sched.n_ticks):
        t = k * dtc
        if marks is not None and k % MARK_TICKS == 0:
            marks.append((counts["simulated"], time.perf_counter(), time.process_time()))
        settle.before_tick(k)
        ids = settle.live_ids()
        if ids.size == 0:
            break
        if k == k_settle:
            chunk.gait_start(ids)
            meters.snapshot(0, ids)
        if k >= sched.k_start:
            if not started:
                chunk.ctl.start()
                started = True
            ids = tick.control(chunk, settle, books, meters, ids, k, t)
            if ids.size == 0:
                break
        rec, warned = tick.physics(chunk, settle, books, ids, k, counts,
                                   meters.record_buffer(ids.size) if k >= k_settle else None)
        if k < k_settle:
            books.end_fallen(cr, rec, lay, ids, warned, t, dt, 0, chunk.ctl)   # a model that cannot stand
            continue
        j = k - k_settle
        meters.substeps(j, ids, rec)
        meters.snapshot(j + 1, ids)
        books.end_fallen(cr, rec, lay, ids, warned, t, dt, j + 1, chunk.ctl)
        if early_stop and j + 1 >= chunk.k_m0:
            stop_decided(cr, books, turn, meters, ids, j + 1, chunk.k_m0, (k + 1) * dtc, chunk.ctl)
