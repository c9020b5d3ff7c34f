"""`pengu sim bench`: the command, its options and its printed table."""
from __future__ import annotations

import json

import click

from pengu.cli.checks import Number


CONFIG_CHOICES = ["C1", "C2", "C3", "C4", "C5", "C6"]


@click.command()
@click.option("--config", default="C6", show_default=True, type=click.Choice(CONFIG_CHOICES, case_sensitive=False),
              help="Configuration of the model.")
@click.option("--mu", type=Number(0.01, 2.0), default=0.3, show_default=True, help="Floor friction.")
@click.option("--n", "n", type=click.IntRange(1, 100_000), default=128, show_default=True,
              help="Rollouts per runner measurement: a sample of the paper grid run as one runner call, "
                   "as a sweep's task runs a plane's kept rows.")
@click.option("--bare-steps", type=click.IntRange(1, 100_000_000), default=60000, show_default=True,
              help="Steps of the bare measurement.")
@click.option("--workers", type=click.IntRange(0, 4096), default=0, show_default=True,
              help="Cores for the scaling run (0 = all).")
@click.option("--seed", type=click.IntRange(0, 2**31 - 1), default=1, show_default=True,
              help="Seed of the controller sample.")
@click.option("--exit-sample", type=click.IntRange(0, 100_000), default=48, show_default=True,
              help="Rollouts drawn from the whole paper grid (all configs and μ) for the early-exit saving; "
                   "0 = use the rate sample.")
@click.option("--kept-sample", type=click.IntRange(0, 100_000), default=384, show_default=True,
              help="Rollouts drawn from the part of the paper grid the velocity shortcut keeps (all configs "
                   "and μ; run on every core), with the early-exit sample's kept rows, for the CPU-hours "
                   "with the shortcuts and their standard error; 0 = those rows alone.")
@click.option("--unit-sample", type=click.IntRange(0, 180), default=2, show_default=True,
              help="Whole paper-grid units per (A_leg, μ) run as the sweep runs them (shortcuts on, every "
                   "core busy) for the measured CPU-hours with the shortcuts (a standard error from 2 up); "
                   "0 = skip.")
@click.option("--repeat", type=click.IntRange(1, 100), default=5, show_default=True,
              help="Rounds of the rate measurements (bare, runner, same-motion replay on 1 core, then bare "
                   "and runner on all cores, interleaved); the best of each counts.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object on stdout.")
@click.option("--evaluator", hidden=True, default=None)
def bench(config, mu, n, bare_steps, workers, seed, exit_sample, kept_sample, unit_sample, repeat, as_json, evaluator):
    """Runner throughput against bare MuJoCo stepping (mj_step in C), 1 → all cores, and the
    paper grid's CPU-hours in full and with the sweep's shortcuts (about 11 minutes on 2 cores
    with the defaults)."""
    import pengu_sim.bench as pkg       # through the package: the command-tree fuzz test stubs it there
    from pengu.errors import PenguError, SimError
    from pengu_sim.sweep import evaluator as ev

    ev.check_option("--evaluator", evaluator)
    try:
        r = pkg.run_bench(config.upper(), mu, n, bare_steps, workers, ev.REAL if evaluator is None else evaluator,
                          seed, repeat, exit_sample, kept_sample, unit_sample)
    except PenguError:
        raise
    except Exception as exc:  # noqa: BLE001 - an evaluator that fails: one line, never a traceback
        raise SimError(f"the bench failed in evaluator {evaluator or ev.REAL}: "
                       f"{type(exc).__name__}: {exc}") from exc
    if as_json:
        click.echo(json.dumps(r))
        return
    from rich.console import Console
    from rich.table import Table

    t = Table(title=f"pengu sim bench — {r['config']}, μ = {r['mu']:g}, {r['cores']} core(s)")
    t.add_column("")
    t.add_column("1 core", justify="right")
    t.add_column(f"{r['cores']} cores", justify="right")
    t.add_column("scaling", justify="right")
    t.add_row("bare mj_step (steps/s)", f"{r['bare_steps_per_s_per_core']:,.0f}",
              f"{r['bare_steps_per_s_all_cores']:,.0f}", f"{r['bare_scaling']:.2f}×")
    t.add_row("sweep runner (sim steps/s)", f"{r['runner_steps_per_s_per_core']:,.0f}",
              f"{r['runner_steps_per_s_all_cores']:,.0f}", f"{r['runner_scaling']:.2f}×")
    t.add_row("runner / bare", f"{r['runner_over_bare']:.3f}", f"{r['runner_over_bare_all_cores']:.3f}", "")
    if r["bare_same_motion_steps_per_s_per_core"]:
        t.add_row("bare mj_step, same motion (steps/s)", f"{r['bare_same_motion_steps_per_s_per_core']:,.0f}", "", "")
        t.add_row("runner / bare same motion", f"{r['runner_over_bare_same_motion']:.3f}", "", "")
        t.add_row("  the same without the runner's sensors", f"{r['runner_over_bare_same_motion_plain_model']:.3f}",
                  "", "")
    last = r["scaling_curve"][-1]
    t.add_row("per CPU-second: bare", f"{r['bare_steps_per_cpu_s_per_core']:,.0f}",
              f"{last['bare_steps_per_cpu_s']:,.0f}", f"{r['bare_scaling_cpu']:.2f}×")
    t.add_row("per CPU-second: runner", f"{r['runner_steps_per_cpu_s_per_core']:,.0f}",
              f"{last['runner_steps_per_cpu_s']:,.0f}", f"{r['runner_scaling_cpu']:.2f}×")
    t.add_row("per CPU-second: runner / bare", f"{r['runner_over_bare_cpu']:.3f}",
              f"{last['runner_steps_per_cpu_s'] / last['bare_steps_per_cpu_s']:.3f}", "")
    c = Console()
    c.print(t)
    if len(r["scaling_curve"]) > 2:
        c.print("scaling: " + ", ".join(f"{p['cores']} cores {p['runner_speedup']:.2f}× (bare {p['bare_speedup']:.2f}×)"
                                        for p in r["scaling_curve"]))
    c.print(f"early exit saves {100 * r['early_exit_saving']:.1f} % of the steps "
            f"({r['sample_fell']} of {r['sample_rollouts']} rollouts sampled from the {r['early_exit_sample']} fell); "
            f"paper preset ({r['paper_rollouts']:,} rollouts): ≈ {r['paper_cpu_hours']:,.0f} CPU-hours "
            f"({r['paper_cpu_hours_without_early_exit']:,.0f} without early exit), "
            f"≈ {r['paper_wall_hours_on_this_machine']:,.0f} h on this machine")
    c.print(f"with the sweep's shortcut ({100 * r['analytic_skip_frac']:.1f} % of the paper grid fails the velocity "
            f"criterion from its parameters alone, exact; the shared settle removes "
            f"{100 * r['shared_settle_saving_frac']:.1f} % of the rest, its steps per call measured): "
            f"≈ {r['paper_cpu_hours_shortcuts']:,.1f} CPU-hours"
            + (f" (standard error {r['paper_cpu_hours_shortcuts_se']:.1f}) " if r["paper_cpu_hours_shortcuts_se"]
               is not None else " ") +
            f"({r['paper_cpu_hours_full']:,.1f} with --simulate-all), "
            f"≈ {r['paper_wall_hours_on_this_machine_shortcuts']:,.1f} h on this machine; kept rollouts "
            f"{r['kept_steps_per_rollout']:,.0f} steps each ({r['sample_kept_rollouts']} kept in the sample)")
    if r["unit_sample"]:
        u = r["unit_sample"]
        c.print(f"measured on {u['units']} whole paper-grid units run as the sweep runs them "
                f"({u['simulated_rollouts']} rollouts simulated, {u['cpu_s']:.0f} CPU-s): "
                f"≈ {r['paper_cpu_hours_shortcuts_from_units']:,.1f} CPU-hours with the shortcuts"
                + (f" (standard error {r['paper_cpu_hours_shortcuts_from_units_se']:.1f})"
                   if r["paper_cpu_hours_shortcuts_from_units_se"] is not None else ""))
    click.echo(f"ratio runner/bare per core: {r['runner_over_bare']:.3f} (bare standing still)")
    if r["runner_over_bare_same_motion"]:
        click.echo(f"ratio runner/bare per core, same motion: {r['runner_over_bare_same_motion']:.3f} "
                   f"(the runner's goals replayed open-loop; final poses differ by at most "
                   f"{r['same_motion_max_final_qpos_dev']:.1e}); against the model without the runner's "
                   f"foot-force and slip sensors {r['runner_over_bare_same_motion_plain_model']:.3f} "
                   f"(the sensors cost {100 * r['runner_sensors_cost_frac']:.1f} % of a step)")
