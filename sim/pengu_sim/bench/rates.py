"""The three stepping rates, each timed in pieces: bare C stepping, the runner, and
bare stepping of the runner's own motion replayed open-loop (the package doc says how)."""
from __future__ import annotations

import os
import time


def _full_steps() -> int:
    """Physics steps of a whole trial (pengu_sim.schedule)."""
    from pengu_sim.schedule import trial_schedule

    return trial_schedule().full_steps


#: each rate is timed in pieces (the runner: 1 s of trial of its one call, from the runner's
#: time marks; the replay: PIECE rollouts; bare: BARE_PIECES runs): this machine's speed
#: changes from one second to the next, and the pieces let the best of several tries be
#: taken piece by piece (`_best`)
PIECE = 16
BARE_PIECES = 10


def _split(n: int, k: int) -> list[int]:
    return [m for m in (n // k + (i < n % k) for i in range(k)) if m > 0]


def _totals(pieces: list[tuple]) -> dict:
    """A measurement from its timed pieces (steps, wall s, CPU s)."""
    steps = sum(p[0] for p in pieces)
    wall, cpu = sum(p[1] for p in pieces), sum(p[2] for p in pieces)
    return {"steps": steps, "seconds": wall, "steps_per_s": steps / max(wall, 1e-9),
            "steps_per_cpu_s": steps / max(cpu, 1e-9), "pieces": pieces}


def _sweep_model(config: str, mu: float):
    """The model the runner steps (pengu_sim.runner.build_rollout_model: the configuration's model
    with the foot-force and slip sensors its metrics read), so that bare and runner step one model."""
    from pengu_sim.runner import build_rollout_model

    return build_rollout_model(config, mu)


def bare_rate(config: str, mu: float, nstep: int) -> dict:
    """Bare C stepping of the sweep's model: steps/s on this process (one core)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import mujoco
    import numpy as np

    from pengu_sim import mujoco_timers
    from pengu_sim.model import NEUTRAL_GOALS_RAD, reset_neutral

    mujoco_timers.disable()     # as the runner does: the baseline steps the same C code
    model = _sweep_model(config, mu)
    data = mujoco.MjData(model)
    reset_neutral(model, data)
    goals = np.zeros(model.nu)
    goals[: len(NEUTRAL_GOALS_RAD)] = NEUTRAL_GOALS_RAD[: model.nu]
    data.ctrl[:] = goals
    mujoco.mj_step(model, data, nstep=200)  # warm-up
    pieces = []
    for m in _split(nstep, BARE_PIECES):
        t0, c0 = time.perf_counter(), time.process_time()
        mujoco.mj_step(model, data, nstep=m)
        pieces.append((m, time.perf_counter() - t0, time.process_time() - c0))
    return _totals(pieces)


class _RecordingBatch:
    """The shim's ControllerBatch, recording the goals of every tick (for the replay)."""

    def __init__(self, n: int):
        from pengu import _shim

        self._batch = _shim.ControllerBatch(n)
        self.goals: list = []

    def __getattr__(self, name):
        return getattr(self._batch, name)

    def tick(self, t_s, quat, gyro, pos_rad, goal_out, ids=None) -> None:
        self._batch.tick(t_s, quat, gyro, pos_rad, goal_out, ids)
        self.goals.append(goal_out.copy())


def replay_rate(config: str, mu: float, n: int, seed: int) -> dict:
    """Bare C stepping of the *same motion* as the runner: the runner's own servo
    goals, recorded tick by tick, replayed open-loop with ``mj_step(nstep=10)``
    per control tick and no controller, for exactly the steps each rollout took.

    The standing-still baseline of `bare_rate` has fewer, quieter contacts than
    a gait and so steps faster; this one does the same physics work as the
    runner, so runner / replay is the cost of the firmware in the loop and the
    bookkeeping alone. Each replayed rollout must end in the runner's own final
    pose (checked), which proves it is the same workload.

    Replayed on the runner's own model (``_sweep_model``), and again, piece by
    piece, on the configuration's model without the sensors the runner adds
    for its metrics (``"plain"``: pengu_sim.model.build_model): the two rates
    differ by what MuJoCo spends on those sensors, which the runner's metrics
    need and a bare loop does not.
    """
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import mujoco
    import numpy as np

    from pengu_sim.model import NEUTRAL_GOALS_RAD, build_model
    from pengu_sim.runner import rollout_batch
    from pengu_sim.schedule import trial_schedule

    model = _sweep_model(config, mu)    # (rollout_batch below switches MuJoCo's timers off, as for the runner)
    plain = build_model(config, mu)
    inputs = {k: np.asarray(v) for k, v in sample_controllers(n, seed).items()}
    sched = trial_schedule(model)
    sub, k_settle, k_start = sched.sub, sched.k_settle, sched.k_start
    lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    key = model.key("neutral").id
    pieces, plain_pieces, max_dev, checked = [], [], 0.0, 0
    for a in range(0, n, PIECE):     # PIECE rollouts at a time, recorded then replayed (a row does not depend on its call)
        recorders: list[_RecordingBatch] = []

        def factory(m: int) -> _RecordingBatch:
            recorders.append(_RecordingBatch(m))
            return recorders[-1]

        rows = rollout_batch(config, mu, **{k: v[a:a + PIECE] for k, v in inputs.items()},
                             controller_factory=factory, control_rate_hz=sched.control_rate_hz,
                             chunk=PIECE, model=model, record=True, share_settle=False)
        goals = np.stack(recorders[0].goals)                      # (ticks, m, 5)
        steps = np.asarray(rows["sim_steps"], dtype=np.int64)
        m = steps.size
        k_end = rows["trace"]["k_end"]
        for mdl, into in ((model, pieces), (plain, plain_pieces)):
            data = mujoco.MjData(mdl)
            finals = np.zeros((m, mdl.nq))
            t0, c0 = time.perf_counter(), time.process_time()
            for i in range(m):
                mujoco.mj_resetDataKeyframe(mdl, data, key)
                data.ctrl[:] = NEUTRAL_GOALS_RAD
                for k in range(int(steps[i]) // sub):
                    if k == k_settle and k_end[i] > 0:
                        data.qpos[:] = rows["trace"]["qpos"][i, 0]   # the runner's pose perturbation at the gait start
                    if k >= k_start:
                        data.ctrl[:] = np.clip(goals[k - k_start, i], lo, hi)
                    mujoco.mj_step(mdl, data, nstep=sub)
                finals[i] = data.qpos
            into.append((int(steps.sum()), time.perf_counter() - t0, time.process_time() - c0))
            # same workload: each replay ends where the runner's rollout ended
            # (trace index k_end = the last pose the runner recorded; a fall inside the
            # settle records none)
            for i in range(m):
                if k_end[i] > 0:
                    checked += 1
                    max_dev = max(max_dev, float(np.abs(finals[i] - rows["trace"]["qpos"][i, k_end[i]]).max()))
    return {**_totals(pieces), "checked": checked, "max_final_qpos_dev": max_dev, "plain": _totals(plain_pieces)}


def sample_controllers(n: int, seed: int) -> dict:
    """n controllers drawn (deterministically) from the paper grid's axes."""
    import numpy as np

    from pengu_sim.sweep.grid import PAPER

    rng = np.random.default_rng(seed)
    return {axis: rng.choice(np.array(getattr(PAPER, axis)), size=n).tolist()
            for axis in ("f_hz", "hip_phase_deg", "leg_amp_deg", "hip_amp_deg", "hip_offset_deg")}


def _runner_kwargs(evaluator: str, crit, **options) -> dict:
    """Keyword arguments for the evaluator: its criteria, and the real runner's options."""
    from pengu_sim.sweep import evaluator as ev

    kw = {"criteria": crit} if crit is not None else {}
    if evaluator == ev.REAL:
        kw.update(options)
    return kw


def runner_rate(config: str, mu: float, n: int, seed: int, evaluator: str) -> dict:
    """The sweep runner on n sampled controllers: simulated steps/s on one process.

    Without the shared settle, so that every step counted was simulated (the
    replay does the same physics work); its saving is counted exactly apart.
    """
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import numpy as np

    from pengu_sim.sweep import evaluator as ev

    fn = ev.resolve(evaluator)
    crit = ev.make_criteria(evaluator)
    kw = _runner_kwargs(evaluator, crit, share_settle=False)
    warm = sample_controllers(1, seed + 1000)
    fn(config, mu, **{k: np.asarray(v) for k, v in warm.items()}, **kw)  # warm-up (model build, caches)
    inputs = {k: np.asarray(v) for k, v in sample_controllers(n, seed).items()}
    stats: dict = {}
    if evaluator == ev.REAL:
        kw["stats"] = stats     # time marks every 1 s of trial: the pieces
    t0, c0 = time.perf_counter(), time.process_time()
    rows = fn(config, mu, **inputs, **kw)
    t1, c1 = time.perf_counter(), time.process_time()
    steps = int(np.asarray(rows["sim_steps"]).sum())
    marks = [(0, t0, c0)] + list(stats.get("marks", [])) + [(steps, t1, c1)]
    # one call, as a sweep's task; pieces between its marks (the setup in the first, the
    # metrics in the last; marks of one chunk only: bench calls are one chunk)
    pieces = [(b[0] - a[0], b[1] - a[1], b[2] - a[2]) for a, b in zip(marks, marks[1:])]
    return {"rollouts": n, **_totals(pieces), "fell": int(np.asarray(rows["fell"]).sum()),
            "success": int(np.asarray(rows["success"]).sum())}
