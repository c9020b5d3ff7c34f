"""Exact shortcuts: work whose result is known without doing it.

Three, all on by default for the real runner and all off with
``pengu sim sweep --simulate-all`` (recorded in the manifest):

- ``shared_settle`` — the settle is the same physics for every rollout of a
  runner call for as long as their servo goals are bit-identical (same model,
  same neutral pose; then the firmware's stand-up, alike for the rows of one
  plane until its IMU roll loop is blended in); it is simulated once per call
  and forked at the first tick that differs (pengu_sim.rollout.settle). Every
  column of every row is bit-identical.
- ``decided_stop`` — a rollout ends as soon as its success is decided false:
  a flight longer than ``pengu_sim.rollout.criteria.DECIDED_FLIGHT_S`` or a
  turn of the heading through more than half a circle inside the metric window (then the
  heading error reaches 90 deg whatever the direction of travel); the time is
  the row's ``decided_at_s`` (a fall's time for falls, which always end a
  rollout). ``success`` and ``robust`` are exact; the other metrics of such a
  row cover the window up to that time, as a fall's do.
- ``velocity_criterion`` — rows that fail the velocity criterion from their
  parameters alone are recorded without simulating (below).

The velocity criterion ("commanded servo velocities below the limit for at
least ``min_vel_ok_frac`` of the cycle") is, in the analytic readings, a
function of the controller's parameters alone.  A controller that fails it
cannot succeed, so it cannot be robust nor make a neighbour robust: its row
is recorded without simulating it.

A skipped row has ``simulated = False`` and a ``skip_reason``; its analytic
columns (config, gait, com_ratio, mu, the gait parameters, ``vel_ok_frac``
and the analytic ``vel_ok_frac_*`` readings) are filled in, ``success`` and
``robust`` are False, ``sim_steps`` is 0, every simulated float is NaN, the
simulated bools (``fell``, ``flight``, ``sim_warning``) are False and the
simulated integers (``nack``, ``fault_flags``) are 0.  Those False / 0 values
mean "not simulated", never "did not fall": read ``simulated`` first.
Simulated rows have ``simulated = True`` and ``skip_reason = ""``.

The readings "simulated" and "firmware" are only known after simulating:
with them nothing is skipped.
"""
from __future__ import annotations

import numpy as np

from . import evaluator as ev
from pengu_sim.columns import COLUMNS, EXTRA_COLUMNS

VELOCITY = "velocity_criterion"
SHARED_SETTLE = "shared_settle"
DECIDED_STOP = "decided_stop"

#: analytic velocity readings: keyword arguments of pengu_sim.metrics.analytic_vel_ok_frac
ANALYTIC_READINGS = {
    "peak_to_peak": {"scale": 0.5},
    "literal": {"scale": 1.0},
    "hips_only": {"scale": 1.0, "legs": False},
}

def active(evaluator: str, criteria: dict, simulate_all: bool) -> list[str]:
    """The shortcuts a sweep uses (recorded in its manifest); [] = every row simulated in full."""
    if simulate_all or evaluator != ev.REAL:
        return []
    on = [SHARED_SETTLE, DECIDED_STOP]
    if criteria.get("velocity_reading", "peak_to_peak") in ANALYTIC_READINGS:
        on.append(VELOCITY)
    return on


def runner_options(shortcuts) -> dict:
    """The real runner's keyword arguments for the shortcuts that are on."""
    return {"share_settle": SHARED_SETTLE in shortcuts, "early_stop": DECIDED_STOP in shortcuts}


def grid_skip_frac(grid, criteria) -> float:
    """Exact fraction of a grid's rows the velocity shortcut skips.

    The criterion reads f, hip phase, A_leg and A_hip only, so their product
    stands for the whole grid (every configuration, μ and hip offset alike).
    """
    axes = ("f_hz", "hip_phase_deg", "leg_amp_deg", "hip_amp_deg")
    mesh = np.meshgrid(*[np.asarray(getattr(grid, a), float) for a in axes], indexing="ij")
    return float(skip_mask(criteria, {a: m.ravel() for a, m in zip(axes, mesh)})[0].mean())


def _readings(criteria, inputs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    from pengu_sim.metrics import analytic_vel_ok_frac

    args = (inputs["f_hz"], inputs["leg_amp_deg"], inputs["hip_amp_deg"], inputs["hip_phase_deg"])
    lim = criteria.vel_limit_deg_s
    out = {name: analytic_vel_ok_frac(*args, limit_deg_s=lim, **kw) for name, kw in ANALYTIC_READINGS.items()}
    out["vel_ok_frac"] = out[criteria.velocity_reading]
    return out


def skip_mask(criteria, inputs: dict[str, np.ndarray]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(True where the row fails the velocity criterion analytically, the analytic readings)."""
    r = _readings(criteria, inputs)
    return r["vel_ok_frac"] < criteria.min_vel_ok_frac, r


def skipped_rows(config: str, mu: float, criteria, inputs: dict[str, np.ndarray],
                 readings: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The rows of `inputs` recorded without simulating (every runner column, typed as columns.py fixes)."""
    from pengu_sim.configs import get_config
    from pengu_sim.runner import COLUMNS as RUNNER_COLS, EXTRA_COLUMNS as RUNNER_EXTRA

    cfg = get_config(config)
    n = len(inputs["f_hz"])
    known = {"config": np.full(n, cfg.name, dtype=object), "gait": np.full(n, cfg.gait, dtype=object),
             "com_ratio": np.full(n, cfg.com_ratio), "mu": np.full(n, float(mu)),
             "vel_ok_frac": readings["vel_ok_frac"],
             "vel_ok_frac_peak_to_peak": readings["peak_to_peak"],
             "vel_ok_frac_literal": readings["literal"],
             "success": np.zeros(n, dtype=bool), "sim_steps": np.zeros(n, dtype=np.int64),
             **{k: np.asarray(v, dtype=np.float64) for k, v in inputs.items()}}
    rows: dict[str, np.ndarray] = {}
    for name in (*RUNNER_COLS, *RUNNER_EXTRA):
        if name in known:
            rows[name] = known[name]
            continue
        kind = np.dtype(COLUMNS.get(name) or EXTRA_COLUMNS[name])
        rows[name] = np.full(n, np.nan, dtype=kind) if kind.kind == "f" else np.zeros(n, dtype=kind)
    crit = criteria.min_vel_ok_frac
    reason = [f"velocity criterion: vel_ok_frac {v:.2f} < {crit:g} ({criteria.velocity_reading})"
              for v in readings["vel_ok_frac"]]
    rows["simulated"] = np.zeros(n, dtype=bool)
    rows["skip_reason"] = np.array(reason, dtype=object)
    return rows


def combine(simulated: dict[str, np.ndarray] | None, skipped: dict[str, np.ndarray],
            skip: np.ndarray) -> dict[str, np.ndarray]:
    """Rows in input order: simulated rows where ~skip, skipped rows where skip.

    skipped holds a row for every input (only those where skip are used) and
    the same columns in the same order as simulated.
    """
    if simulated is None:
        return skipped
    out = {}
    for name, a in simulated.items():
        full = np.empty(skip.shape[0], dtype=a.dtype)
        full[~skip] = a
        full[skip] = skipped[name][skip]
        out[name] = full
    return out


def mark(cols: dict[str, np.ndarray], simulated: np.ndarray, reason: np.ndarray) -> dict[str, np.ndarray]:
    """cols with the sweep's `simulated` and `skip_reason` as the last two columns."""
    out = {k: v for k, v in cols.items() if k not in ("simulated", "skip_reason")}
    out["simulated"] = np.asarray(simulated, dtype=bool)
    out["skip_reason"] = np.asarray(reason, dtype=object)
    return out
