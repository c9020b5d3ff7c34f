"""One bench run: the rounds of interleaved rate measurements on 1 and W cores, the
best piece by piece, and every figure `pengu sim bench` prints."""
from __future__ import annotations

import os

from pengu_sim.bench.parallel import in_processes as _parallel
from pengu_sim.bench.rates import _full_steps, _totals, bare_rate, replay_rate, runner_rate
from pengu_sim.bench.shortcuts import analytic_skip_frac, early_exit_sample, kept_sample, shared_settle_saving
from pengu_sim.bench.units import unit_sample


def _best(results: list[dict]) -> dict:
    """Several tries of one measurement (the same work each time) made one: piece by piece the
    fastest try's time counts (wall and CPU apart), so a slow spell of the machine in one try
    costs that try only the pieces it fell on."""
    pieces = []
    for p in zip(*[r["pieces"] for r in results]):
        assert len({q[0] for q in p}) == 1, "tries of one measurement must do the same work"
        pieces.append((p[0][0], min(q[1] for q in p), min(q[2] for q in p)))
    return {**results[0], **_totals(pieces), "tries_steps_per_s": [round(r["steps_per_s"], 1) for r in results]}


def _best_parallel(tries: list[list[dict]]) -> list[dict]:
    """`_best` for each process slot of several k-process tries."""
    return [_best([t[j] for t in tries]) for j in range(len(tries[0]))]


def run_bench(config: str, mu: float, n: int, bare_steps: int, workers: int, evaluator: str,
              seed: int = 1, repeat: int = 5, exit_sample: int = 48, kept: int = 384, units: int = 2) -> dict:
    import numpy as np

    from pengu_sim.sweep import evaluator as ev
    from pengu_sim.sweep.engine import DEFAULT_BATCH, n_workers
    from pengu_sim.sweep.grid import PAPER

    w = n_workers(workers)
    full = _full_steps()
    # One core (a fresh process, like a sweep worker), then 2, 4, … and all
    # cores at once, every process running the same sample (identical work, so
    # the speed-up is the machine's and the runner's alone). The measurements
    # are interleaved, one round after the other, `repeat` rounds, and the best
    # of each counts: a shared machine only ever makes a run slower, and its
    # slow spells then fall on every kind of measurement alike.
    real = evaluator == ev.REAL
    counts = [k for k in sorted({k for k in (2, 4, 8, 16, 32, 64, 128) if k < w} | {w}) if k > 1] if w > 1 else []
    b1, r1, p1 = [], [], []
    tries: dict = {k: ([], []) for k in counts}
    for _ in range(max(1, repeat)):
        b1.append(_parallel(bare_rate, [(config, mu, bare_steps)])[0])
        r1.append(_parallel(runner_rate, [(config, mu, n, seed, evaluator)])[0])
        if real:  # the replay needs the real runner's goals
            p1.append(_parallel(replay_rate, [(config, mu, n, seed)])[0])
        for k in counts:
            tries[k][0].append(_parallel(bare_rate, [(config, mu, bare_steps)] * k))
            tries[k][1].append(_parallel(runner_rate, [(config, mu, n, seed, evaluator)] * k))
    bare1, run1 = _best(b1), _best(r1)
    replay1 = _best(p1) if p1 else None
    plain1 = _best([r["plain"] for r in p1]) if p1 else None    # the same motion without the runner's sensors
    curve = [{"cores": 1, "bare_steps_per_s": bare1["steps_per_s"], "runner_steps_per_s": run1["steps_per_s"],
              "bare_steps_per_cpu_s": bare1["steps_per_cpu_s"], "runner_steps_per_cpu_s": run1["steps_per_cpu_s"]}]
    runW, bareW = [run1], [bare1]

    def total(rs: list[dict]) -> float:
        return sum(r["steps_per_s"] for r in rs)

    for k in counts:
        bare_tries, run_tries = tries[k]
        bareW, runW = _best_parallel(bare_tries), _best_parallel(run_tries)
        curve.append({"cores": k, "bare_steps_per_s": total(bareW), "runner_steps_per_s": total(runW),
                      "bare_steps_per_cpu_s": sum(r["steps_per_cpu_s"] for r in bareW),
                      "runner_steps_per_cpu_s": sum(r["steps_per_cpu_s"] for r in runW),
                      "bare_steps_per_s_all_tries": [round(total(rs), 1) for rs in bare_tries],
                      "runner_steps_per_s_all_tries": [round(total(rs), 1) for rs in run_tries]})
    for c in curve:
        c["bare_speedup"] = round(c["bare_steps_per_s"] / bare1["steps_per_s"], 3)
        c["runner_speedup"] = round(c["runner_steps_per_s"] / run1["steps_per_s"], 3)
        c["bare_speedup_cpu"] = round(c["bare_steps_per_cpu_s"] / bare1["steps_per_cpu_s"], 3)
        c["runner_speedup_cpu"] = round(c["runner_steps_per_cpu_s"] / run1["steps_per_cpu_s"], 3)
        for key in ("bare_steps_per_s", "runner_steps_per_s", "bare_steps_per_cpu_s", "runner_steps_per_cpu_s"):
            c[key] = round(c[key], 1)
    bare_w_total = sum(r["steps_per_s"] for r in bareW)
    run_w_total = sum(r["steps_per_s"] for r in runW)
    sampled = [run1]
    if exit_sample > 0:  # the whole paper grid, all configurations and frictions
        ex = _parallel(early_exit_sample, [(exit_sample, seed, evaluator)])[0]
        sampled = [ex]
    else:
        ex = run1
    steps = ex["steps"]
    rollouts = ex["rollouts"]
    saving = 1.0 - steps / (rollouts * full)
    per_core = run1["steps_per_s"]
    per_cpu = run1["steps_per_cpu_s"]
    paper_steps = PAPER.n_rollouts * full * (1.0 - saving)
    # with the shortcut: the exact kept fraction × the steps of a kept rollout
    # (from the sample's kept rows; all rows when the sample kept none)
    skip_frac = analytic_skip_frac(evaluator)
    each = list(ex.get("kept_steps_each", []))
    kept_fell = None
    if kept > 0 and skip_frac > 0:  # more rollouts from the kept part alone, on every core
        shares = [kept // w + (i < kept % w) for i in range(w)]
        parts = _parallel(kept_sample, [(m, seed + 7 * i, evaluator) for i, m in enumerate(shares) if m > 0])
        each += [v for p in parts for v in p["steps_each"]]
        kept_fell = sum(p["fell"] for p in parts)
    kept_n, kept_steps = len(each), sum(each)
    kept_mean = kept_steps / kept_n if kept_n else steps / rollouts
    # the standard error of that mean (the rollouts are drawn independently)
    kept_se = float(np.std(each, ddof=1) / np.sqrt(kept_n)) if kept_n > 1 else float("nan")
    paper_steps_velocity = PAPER.n_rollouts * (1.0 - skip_frac) * kept_mean
    shared = shared_settle_saving(evaluator, DEFAULT_BATCH)
    paper_steps_short = paper_steps_velocity - shared["saved_steps"]
    measured = unit_sample(units, seed, evaluator, workers=w) if units > 0 else None
    return {
        "config": config, "mu": mu, "evaluator": evaluator, "cores": w,
        "full_steps_per_rollout": full,
        "bare_steps_per_s_per_core": round(bare1["steps_per_s"], 1),
        "runner_steps_per_s_per_core": round(per_core, 1),
        "runner_over_bare": round(per_core / bare1["steps_per_s"], 4),
        # the same motion as the runner, replayed open-loop (see replay_rate)
        "bare_same_motion_steps_per_s_per_core": round(replay1["steps_per_s"], 1) if replay1 else None,
        "runner_over_bare_same_motion": round(per_core / replay1["steps_per_s"], 4) if replay1 else None,
        "runner_over_bare_same_motion_cpu": (round(per_cpu / replay1["steps_per_cpu_s"], 4) if replay1 else None),
        "same_motion_max_final_qpos_dev": replay1["max_final_qpos_dev"] if replay1 else None,
        # the same motion on the configuration's model without the sensors the runner adds for its
        # metrics (foot force, slip): their cost, which the runner pays and a bare loop need not
        "bare_same_motion_plain_model_steps_per_s_per_core": round(plain1["steps_per_s"], 1) if plain1 else None,
        "runner_over_bare_same_motion_plain_model": (round(per_core / plain1["steps_per_s"], 4) if plain1
                                                     else None),
        "runner_over_bare_same_motion_plain_model_cpu": (round(per_cpu / plain1["steps_per_cpu_s"], 4) if plain1
                                                         else None),
        "runner_sensors_cost_frac": (round(1.0 - replay1["steps_per_cpu_s"] / plain1["steps_per_cpu_s"], 4)
                                     if plain1 else None),
        "runner_rollouts_per_s_per_core": round(run1["rollouts"] / run1["seconds"], 3),
        "bare_steps_per_s_all_cores": round(bare_w_total, 1),
        "runner_steps_per_s_all_cores": round(run_w_total, 1),
        "bare_scaling": round(bare_w_total / bare1["steps_per_s"], 3),
        "runner_scaling": round(run_w_total / per_core, 3),
        "runner_over_bare_all_cores": round(run_w_total / bare_w_total, 4),
        "sample_rollouts": rollouts, "sample_fell": sum(r["fell"] for r in sampled),
        "early_exit_sample": "paper grid, all configs and mu" if exit_sample > 0 else f"{config} mu={mu:g}",
        "early_exit_saving": round(saving, 4),
        "paper_rollouts": PAPER.n_rollouts,
        "bare_steps_per_cpu_s_per_core": round(bare1["steps_per_cpu_s"], 1),
        "runner_steps_per_cpu_s_per_core": round(per_cpu, 1),
        "runner_over_bare_cpu": round(per_cpu / bare1["steps_per_cpu_s"], 4),
        "bare_scaling_cpu": curve[-1]["bare_speedup_cpu"],
        "runner_scaling_cpu": curve[-1]["runner_speedup_cpu"],
        "paper_cpu_hours": round(paper_steps / per_cpu / 3600, 1),
        "paper_cpu_hours_from_wall_rate": round(paper_steps / per_core / 3600, 1),
        "paper_cpu_hours_without_early_exit": round(PAPER.n_rollouts * full / per_cpu / 3600, 1),
        "analytic_skip_frac": round(skip_frac, 6),
        "sample_kept_rollouts": kept_n,
        "kept_sample_fell": kept_fell,
        "kept_steps_per_rollout": round(kept_mean, 1),
        "paper_cpu_hours_full": round(paper_steps / per_cpu / 3600, 1),
        "paper_cpu_hours_shortcuts": round(paper_steps_short / per_cpu / 3600, 1),
        "paper_cpu_hours_shortcuts_se": (round(PAPER.n_rollouts * (1.0 - skip_frac) * kept_se / per_cpu / 3600, 1)
                                         if kept_n > 1 else None),
        "kept_steps_per_rollout_se": round(kept_se, 1) if kept_n > 1 else None,
        "paper_cpu_hours_velocity_shortcut_only": round(paper_steps_velocity / per_cpu / 3600, 1),
        # whole units run as the sweep runs them (unit_sample)
        "paper_cpu_hours_shortcuts_from_units": round(measured["paper_cpu_hours"], 1) if measured else None,
        "paper_cpu_hours_shortcuts_from_units_se": (round(measured["paper_cpu_hours_se"], 1)
                                                    if measured and measured["paper_cpu_hours_se"] is not None
                                                    else None),
        "unit_sample": measured,
        "shared_settle_saved_steps": shared["saved_steps"],
        "shared_settle_steps_per_call": shared["shared_steps_per_call"],
        "shared_settle_saving_frac": round(shared["saved_steps"] / paper_steps_velocity, 4) if paper_steps_velocity else 0.0,
        "paper_wall_hours_on_this_machine_shortcuts": round(paper_steps_short / run_w_total / 3600, 1),
        "paper_wall_hours_on_this_machine": round(paper_steps / run_w_total / 3600, 1),
        "scaling_curve": curve,
        "repeat": repeat,
        "bare_steps_per_s_per_core_all_repeats": [round(r["steps_per_s"], 1) for r in b1],
        "runner_steps_per_s_per_core_all_repeats": [round(r["steps_per_s"], 1) for r in r1],
        "bare_same_motion_steps_per_s_per_core_all_repeats": [round(r["steps_per_s"], 1) for r in p1],
        "bare_same_motion_plain_model_steps_per_s_per_core_all_repeats": [round(r["plain"]["steps_per_s"], 1)
                                                                          for r in p1],
        "load_average_1min": round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None,
    }
