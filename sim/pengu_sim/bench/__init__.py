"""`pengu sim bench`: the sweep runner's throughput against bare MuJoCo stepping.

In one run, on the same model (one configuration and μ; the runner's own,
``pengu_sim.runner.build_rollout_model``, with the foot-force and slip sensors
its metrics read):

- **bare**: ``mujoco.mj_step(model, data, nstep=N)`` — the C stepping loop, no
  controller, no Python per step; constant servo goals at the neutral pose
  (so the robot stands on its feet and the contacts are those of a gait);
- **bare, same motion**: the runner's own servo goals recorded tick by tick and
  replayed open-loop with ``mj_step(nstep=10)`` per control tick — the same
  physics work as the runner (each replay ends in the runner's final pose, bit
  for bit), so runner / this is the cost of the firmware in the loop and the
  metrics alone; a gait's contacts make every step dearer than standing still;
  replayed again on the configuration's model without the runner's added
  sensors (``*_plain_model``), so that what MuJoCo spends on them for the
  metrics is a figure of its own (``runner_sensors_cost_frac``) rather than
  hidden in either rate;
- **runner**: `pengu_sim.runner.rollout_batch` on a deterministic sample of
  the paper grid, counted in *simulated* steps (its ``sim_steps`` column, so
  early exit of fallen rollouts is counted as the steps actually taken);
- both on 1 process and on W processes at once (scaling 1 → W cores);
- every rate measured in ``--repeat`` rounds, interleaved (1-core bare,
  runner, replay, then the W-core ones, round after round), each timed in
  pieces (the runner's one call of ``--n`` rollouts by the runner's own time
  marks, every 1 s of trial; the replay by ``PIECE`` = 16 rollouts; bare runs
  by tenths of ``--bare-steps``): piece by piece the fastest
  round counts (`_best`). This machine's speed jumps between levels ±20 %
  apart every second or two, independently on each core; a best taken piece
  by piece over interleaved rounds gives every kind of measurement the same
  chance of its fast spells;
- every rate both per wall-clock second and per CPU-second of the process
  (``time.process_time``): on a shared machine the wall rates and their
  scaling include the other users' load, the CPU-second rates do not (they
  still include cache and memory-bandwidth contention between our own
  processes); CPU-hours are estimated from the CPU-second rate;
- the early-exit saving measured on ``--exit-sample`` rollouts drawn uniformly
  from the whole paper grid (every configuration and μ too), and the
  CPU-hours of the `paper` preset it implies: rollouts × full steps ×
  (1 − saving) / runner rate per core. The rate sample is ``--n`` rollouts of
  the paper grid's controllers on the bench's model (``--seed``).
  The scaling runs give every process the same sample (identical work);
- the paper-grid CPU-hours with the sweep's exact shortcut (rows that fail
  the velocity criterion from their parameters alone are not simulated,
  pengu_sim.sweep.shortcuts) and without it: the fraction it removes is
  exact (``analytic_skip_frac``, the criterion evaluated on every controller
  of the paper grid), the steps of a kept rollout are the mean over the
  early-exit sample's kept rows and ``--kept-sample`` more rollouts drawn
  from the kept part of the paper grid (those with the decided stop on, the
  early-exit sample's as --simulate-all runs them); minus the steps the
  shared settle does not simulate, counted exactly from the sweep's cut of
  the paper grid into runner calls (``shared_settle_saving``). The stepping
  rates and the same-motion ratio are measured without the shared settle, so
  that every step counted was simulated.

Modules, one job each: ``rates`` (bare, runner, same-motion replay), ``shortcuts``
(what the exact shortcuts save), ``units`` (whole units as the sweep runs them),
``run`` (the interleaved rounds and the figures), ``cli`` (the command).
"""
from __future__ import annotations

from pengu_sim.bench.rates import (BARE_PIECES, PIECE, bare_rate, replay_rate, runner_rate,  # noqa: F401
                                   sample_controllers, _full_steps)
from pengu_sim.bench.run import run_bench  # noqa: F401
from pengu_sim.bench.shortcuts import (analytic_skip_frac, early_exit_sample, kept_sample,  # noqa: F401
                                       shared_settle_saving)
from pengu_sim.bench.units import pick_units, run_units, unit_sample  # noqa: F401
from pengu_sim.bench.cli import bench  # noqa: F401,E402  (last: the command calls run_bench through here)
