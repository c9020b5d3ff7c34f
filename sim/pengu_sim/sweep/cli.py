"""`pengu sim sweep` and `pengu sim merge` (heavy imports inside the commands)."""
from __future__ import annotations

import json
import sys

import click

PRESET_NAMES = ["smoke", "quick", "slice", "paper", "hardware"]


def _build_grid(preset, grid_file, configs, mu, f, phase, leg_amp, hip_amp, hip_offset):
    from pengu.errors import InvalidValue

    from .grid import PAPER, PRESETS, load_grid_toml, parse_configs, parse_values

    if preset is None and grid_file is None:
        raise InvalidValue("choose a grid: --preset smoke|quick|slice|paper and/or --grid FILE.toml")
    base = PRESETS[preset] if preset else PAPER
    if grid_file is not None:
        from pengu.files import input_file

        input_file("--grid", grid_file, "grid TOML", max_bytes=MAX_GRID_FILE_BYTES)
    grid = load_grid_toml(grid_file, base) if grid_file else base
    # an option given empty is a mistake, never "the preset's values": only a left-out option is
    return grid.replace(
        configs=parse_configs(configs) if configs is not None else None,
        mu=parse_values(mu, "mu") if mu is not None else None,
        f_hz=parse_values(f, "f") if f is not None else None,
        hip_phase_deg=parse_values(phase, "phase") if phase is not None else None,
        leg_amp_deg=parse_values(leg_amp, "leg-amp") if leg_amp is not None else None,
        hip_amp_deg=parse_values(hip_amp, "hip-amp") if hip_amp is not None else None,
        hip_offset_deg=parse_values(hip_offset, "hip-offset") if hip_offset is not None else None,
    )


#: A grid file is a few lines of TOML; a larger file is not one.
MAX_GRID_FILE_BYTES = 1024 * 1024

#: Allowed values of the runner's numeric success criteria (--criteria NAME=VALUE),
#: beyond finiteness: a negative duration or a fraction above 1 is a typo. The
#: Criteria itself checks warmup_s against the rollout's length.
CRITERIA_RANGES: dict[str, tuple[float, float, str]] = {
    "min_vel_ok_frac": (0.0, 1.0, ""),
    "min_fwd_speed_m_s": (-5.0, 5.0, "m/s"),
    "max_heading_err_deg": (0.0, 180.0, "deg"),
    "min_flight_s": (0.0, 1.0, "s"),
    "min_swing_s": (0.0, 1.0, "s"),
    "fall_tilt_deg": (0.0, 90.0, "deg"),
    "fall_height_m": (0.0, 1.0, "m"),
    "vel_limit_deg_s": (0.0, 10_000.0, "deg/s"),
}


def _parse_criteria(items: tuple[str, ...]) -> dict[str, str]:
    from pengu.errors import InvalidValue

    out = {}
    for item in items:
        if "=" not in item:
            raise InvalidValue(f"--criteria {item!r}: expected NAME=VALUE")
        k, v = item.split("=", 1)
        if not k.strip() or not v.strip():
            raise InvalidValue(f"--criteria {item!r}: expected NAME=VALUE, both non-empty")
        if k.strip() in out:
            raise InvalidValue(f"--criteria {k.strip()} is given twice")
        out[k.strip()] = v.strip()
    return out


def _check_criteria(evaluator: str, overrides: dict[str, str]) -> None:
    """Build the Criteria the workers will build, so that a bad override is one line now."""
    import math

    from pengu.errors import InvalidValue

    from . import evaluator as ev

    if not overrides:
        return
    crit = ev.make_criteria(evaluator, overrides)  # InvalidValue names the override
    for name, value in ev.criteria_to_dict(crit).items():
        if name in overrides and isinstance(value, float) and not math.isfinite(value):
            raise InvalidValue(f"--criteria {name}={overrides[name]}: must be a finite number")
        if name in overrides and name in CRITERIA_RANGES and isinstance(value, (int, float)):
            lo, hi, unit = CRITERIA_RANGES[name]
            if not lo <= value <= hi:
                u = f" {unit}" if unit else ""
                raise InvalidValue(f"--criteria {name}={overrides[name]} is outside the allowed "
                                   f"[{lo:g}, {hi:g}]{u}")


def _progress(console, enabled: bool, header: str | None = None, quiet: bool = False):
    """(progress context, on_start, on_progress) — a rich bar with rollouts/s and ETA;
    ``header`` and, on a resume, what is already done are printed on stdout when
    the sweep starts (on_start), unless ``quiet`` (--json: stdout is the JSON)."""
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, ProgressColumn,
                               TextColumn, TimeElapsedColumn, TimeRemainingColumn)
    from rich.text import Text

    class RateColumn(ProgressColumn):
        def render(self, task):
            speed = task.finished_speed or task.speed
            return Text("  – rollouts/s" if not speed else f"{speed:7.1f} rollouts/s", style="cyan")

    class StepsColumn(ProgressColumn):
        def render(self, task):
            el = task.elapsed or 0
            steps = task.fields.get("steps", 0)
            return Text(f"{steps / el / 1e3:7.1f} k steps/s" if el > 0 and steps else "", style="magenta")

    progress = Progress(TextColumn("[bold]sweep[/bold]"), BarColumn(), MofNCompleteColumn(),
                        RateColumn(), StepsColumn(), TimeElapsedColumn(), TextColumn("ETA"),
                        TimeRemainingColumn(), console=console, disable=not enabled,
                        refresh_per_second=4, speed_estimate_period=60)
    state = {"task": None, "steps": 0}

    from rich.console import Console

    stdout = Console()  # what the sweep is: stdout; stderr is the bar and, on failure, the one error line

    def on_start(total, already):
        if not quiet:
            if header:
                stdout.print(header)
            if already:
                stdout.print(f"resuming: {already:,} rollouts already on disk, {total:,} to run")
        state["task"] = progress.add_task("sweep", total=total, steps=0)

    def on_progress(n, steps):
        state["steps"] += steps
        progress.update(state["task"], advance=n, steps=state["steps"])

    return progress, on_start, on_progress


@click.command()
@click.option("--preset", type=click.Choice(PRESET_NAMES), help="Grid preset (see docs/sweep.md).")
@click.option("--out", "out", required=True, type=click.Path(file_okay=False), help="Results folder.")
@click.option("--grid", "grid_file", type=click.Path(dir_okay=False),
              help="Grid TOML file (axes as lists or {start, stop, step}); overrides the preset.")
@click.option("--configs", help="Configurations, e.g. C1,C6.")
@click.option("--mu", help="Frictions, e.g. 0.1,0.3 or 0.1:0.7:0.2.")
@click.option("--f", "f", help="Stride frequencies [Hz], list or start:stop:step.")
@click.option("--phase", help="Hip phases [deg], list or start:stop:step.")
@click.option("--leg-amp", help="Leg (crank) amplitudes [deg].")
@click.option("--hip-amp", help="Hip amplitudes [deg].")
@click.option("--hip-offset", help="Hip offsets [deg].")
@click.option("--criteria", "criteria", multiple=True, metavar="NAME=VALUE",
              help="Override one success criterion of the runner (repeatable).")
@click.option("--ideal-imu", is_flag=True, help="Ideal IMU instead of the BNO055 model (= --criteria imu=ideal).")
@click.option("--no-perturb", is_flag=True, help="No seeded pose perturbation (= --criteria perturb=off).")
@click.option("--variant", default="default", show_default=True, metavar="NAME",
              help="Model variant (sim/pengu_sim/model/README.md, 'Model variants'), e.g. cone-elliptic, "
                   "supply-12.8v, BASE+NAME (NAME's change moved onto the model BASE, e.g. "
                   "feet-under-hips-patch-deep+impratio-10), or a servo or contact parameter file of `pengu sim "
                   "fit` (FILE.json, named PATH@SHA by its content); recorded in the manifest and every row, "
                   "fixed per folder.")
@click.option("--replicas", type=click.IntRange(1, 1000), default=1, show_default=True,
              help="Seed replicas: every grid point run K times with the IMU-noise and pose-perturbation seed "
                   "redrawn (replica r = seed r; 1 = a single run); part of the grid, fixed per folder.")
@click.option("--simulate-all", is_flag=True,
              help="Simulate every row, also those that fail the velocity criterion from their parameters "
                   "alone (by default they are recorded unsimulated, simulated=false; fixed per folder).")
@click.option("--allow-mixed-versions", is_flag=True,
              help="Resume a folder whose rows other software versions (pengu, Python, MuJoCo, numpy) "
                   "computed; the manifest then lists every set of versions (refused by default).")
@click.option("--workers", type=click.IntRange(0, 4096), default=0, show_default=True,
              help="Processes (0 = every core).")
@click.option("--batch", type=click.IntRange(1, 100_000), default=None,
              help="Rollouts per runner call (default 128; fixed per folder once started).")
@click.option("--shard", help="Run only shard K of N (1-based), e.g. 3/8, into the same folder layout.")
@click.option("--backend", type=click.Choice(["local", "ray"]), default="local", show_default=True)
@click.option("--address", help="Ray address (e.g. auto, ray://head:10001); default starts a local Ray.")
@click.option("--dry-run", is_flag=True, help="Print the grid and the work, run nothing.")
@click.option("--status", is_flag=True, help="Say how far the sweep in --out is (from its manifest), run nothing.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (the summary) on stdout.")
@click.option("--no-progress", is_flag=True, help="No progress bar.")
@click.option("--evaluator", hidden=True, default=None,
              help="module:function computing the rows (tests use the fake).")
def sweep(preset, out, grid_file, configs, mu, f, phase, leg_amp, hip_amp, hip_offset, criteria, ideal_imu,
          no_perturb, variant, replicas, simulate_all, allow_mixed_versions, workers, batch, shard, backend, address,
          dry_run, status, as_json, no_progress, evaluator):
    """The gait–friction sweep (docs/DESIGN.md §3): parallel, resumable, shardable.

    One Parquet chunk per f × hip-phase plane in OUT/chunks, each with its
    checksum record, and OUT/_manifest.json; `pandas.read_parquet(OUT)` reads
    every row. Kill it at any time and run the same command again to resume
    (a bad chunk is recomputed); a finished sweep is left alone. A second
    sweep of the same shard into a busy folder is refused.
    """
    from pathlib import Path

    from rich.console import Console

    from . import evaluator as ev
    from .engine import SweepSpec, run_sweep
    from .grid import parse_shard

    if shard is not None and not shard.strip():
        from pengu.errors import InvalidValue

        raise InvalidValue("--shard '': expected K/N (e.g. 3/8); leave it out for the whole grid")
    if status:
        _status(Path(out), parse_shard(shard) if shard else None, as_json)
        return
    ev.check_option("--evaluator", evaluator)
    if evaluator is None:
        evaluator = ev.REAL
    if address is not None and not address.strip():
        from pengu.errors import InvalidValue

        raise InvalidValue("--address '': give a Ray address (auto, ray://head:10001) or leave it out")
    if address and backend != "ray":
        from pengu.errors import InvalidValue

        raise InvalidValue("--address is for --backend ray")
    grid = _build_grid(preset, grid_file, configs, mu, f, phase, leg_amp, hip_amp, hip_offset)
    from pengu_sim.model.variants import get_variant

    variant = get_variant(variant).name   # an unknown name: one line with the known ones
    if replicas != 1:
        import dataclasses

        grid = dataclasses.replace(grid, replicas=replicas)
    overrides = {**_parse_criteria(criteria), **({"imu": "ideal"} if ideal_imu else {}),
                 **({"perturb": "off"} if no_perturb else {})}
    _check_criteria(evaluator, overrides)
    if not dry_run:
        from pengu.files import output_dir

        output_dir("--out", out)
    spec = SweepSpec(grid=grid, out=Path(out), evaluator=evaluator,
                     criteria_overrides=overrides, preset=preset,
                     shard=parse_shard(shard), workers=workers, batch=batch,
                     backend=backend, address=address, simulate_all=simulate_all, variant=variant,
                     allow_mixed_versions=allow_mixed_versions)
    console = Console(stderr=True)
    if dry_run:
        units = grid.shard_units(spec.shard)
        info = {"grid": grid.to_dict(), "units": len(units), "rollouts": len(units) * grid.plane_size,
                "units_total": grid.n_units, "rollouts_total": grid.n_rollouts,
                "shard": f"{spec.shard[0]}/{spec.shard[1]}", "variant": variant}
        info["skip_frac"] = _skip_frac(spec, grid)
        if as_json:
            click.echo(json.dumps(info))
        else:
            click.echo(grid.describe())
            click.echo(f"shard {info['shard']}: {info['units']:,} units, {info['rollouts']:,} rollouts"
                       + (f", {100 * info['skip_frac']:.1f} % of them decided without simulating "
                          "(velocity criterion; --simulate-all runs them)" if info["skip_frac"] else ""))
        return
    # the grid is described on stdout once the sweep has started: on stderr a
    # sweep that fails (an evaluator, Ray, a busy folder) prints its one error line only
    header = None if as_json else f"[bold]{out}[/bold]: {grid.describe()}"
    progress, on_start, on_progress = _progress(console, not no_progress, header, quiet=as_json)
    try:
        with progress:
            summary = run_sweep(spec, on_start=on_start, on_progress=on_progress)
    except KeyboardInterrupt:
        from pengu.errors import INTERRUPTED_EXIT

        from . import store

        console.print(f"interrupted: {len(store.done_unit_ids(spec.out))} units are safely in {out}; "
                      "run the same command again to resume")
        sys.exit(INTERRUPTED_EXIT)
    for note in summary.get("notes", []):
        if note != summary.get("batch_note"):
            click.echo(f"note: {note}", err=True)
    if as_json:
        click.echo(json.dumps(summary))
        return
    _print_summary(console, summary)


def _skip_frac(spec, grid) -> float:
    """The exact share of the grid the velocity shortcut records without simulating (0: none)."""
    from . import evaluator as ev
    from . import shortcuts

    crit = ev.make_criteria(spec.evaluator, spec.criteria_overrides)
    if not shortcuts.active(spec.evaluator, ev.criteria_to_dict(crit), spec.simulate_all):
        return 0.0
    return shortcuts.grid_skip_frac(grid, crit)


def _status(out, shard, as_json: bool) -> None:
    from pengu.errors import InvalidValue

    from . import store
    from .engine import folder_status
    from .grid import Grid

    manifest = store.read_manifest(out)
    if manifest is None:
        raise InvalidValue(f"{out}: no sweep here (no {store.MANIFEST})")
    grid = Grid.from_dict(manifest["grid"])
    st = folder_status(out, grid)
    done = store.done_unit_ids(out)
    st.update(out=str(out), preset=manifest.get("preset"), code_version=manifest.get("code_version"),
              rollouts_total=grid.n_rollouts, shortcuts=manifest.get("shortcuts"))
    if shard:
        units = grid.shard_units(shard)
        st["shard"] = f"{shard[0]}/{shard[1]}"
        st["shard_units_present"] = sum(u.id in done for u in units)
        st["shard_units_total"] = len(units)
    if as_json:
        click.echo(json.dumps(st))
        return
    click.echo(f"{out}: {st['units_present']:,}/{st['units_total']:,} units, {st['rollouts_present']:,}/"
               f"{grid.n_rollouts:,} rollouts" + (" (complete)" if st["complete"] else "")
               + f"; {st['success']:,} successful, {st['robust']:,} robust; code {st['code_version']}; "
               + f"shortcuts: {', '.join(st['shortcuts'] or []) or 'none'}")
    if shard:
        click.echo(f"shard {st['shard']}: {st['shard_units_present']}/{st['shard_units_total']} units")
    if st["bad_chunks"]:
        uid = sorted(st["bad_chunks"])[0]
        click.echo(f"{len(st['bad_chunks'])} bad chunk(s), e.g. {store.chunk_path(out, uid)}: "
                   f"{st['bad_chunks'][uid]}; the next run of the sweep recomputes them", err=True)


def _print_summary(console, s: dict) -> None:
    if s.get("batch_note"):
        console.print(f"note: {s['batch_note']}")
    if s["nothing_to_do"]:
        console.print(f"nothing to do: all {s['units_in_shard']:,} units "
                      f"({s['rollouts_in_shard']:,} rollouts) of shard {s['shard']} are already in {s['out']}")
    else:
        console.print(f"ran {s['rollouts_run']:,} rollouts ({s['units_run']:,} units) in {s['wall_s']:.1f} s: "
                      f"{s['rollouts_per_s']:.1f} rollouts/s, {s['sim_steps_per_s'] / 1e3:.1f} k sim steps/s "
                      f"on {s['workers']} worker(s); {s['rollouts_already_done']:,} were already done")
        if s.get("shortcuts"):
            console.print(f"{s['rollouts_skipped']:,} of them recorded without simulating "
                          f"(shortcut: {', '.join(s['shortcuts'])}; --simulate-all runs them)")
    state = "complete" if s["complete"] else f"{s['units_present']}/{s['units_total']} units present"
    console.print(f"folder {s['out']}: {state}; {s['rollouts_present']:,} rollouts, "
                  f"{s['success']:,} successful, {s['robust']:,} robust")
    click.echo(f"results in {s['out']}" + ("" if s["complete"] else " (incomplete: run the other shards)"))


@click.command()
@click.argument("dirs", nargs=-1, required=True, type=click.Path(exists=True, file_okay=False))
@click.option("--out", "out", type=click.Path(file_okay=False),
              help="Merged folder (default: the first DIR).")
@click.option("--single-file", type=click.Path(dir_okay=False),
              help="Also write every row into this one .parquet file (outside the sweep folders).")
@click.option("--allow-mixed-versions", is_flag=True,
              help="Merge folders whose rows other software versions computed (refused by default); "
                   "the merged manifest lists every set of versions.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object on stdout.")
def merge(dirs, out, single_file, allow_mixed_versions, as_json):
    """Merge shard folders of one sweep into OUT (default: the first DIR).

    Every chunk is checked against its checksum record (a bad one is named
    and refused) and copied into OUT/chunks; OUT then reads as one table:
    `pandas.read_parquet(OUT)`, `pyarrow.dataset.dataset(OUT)`, DuckDB
    `read_parquet('OUT/**/*.parquet')`. Exit 1 when units are missing; then
    --single-file is not written (it holds every row or none).
    """
    from pathlib import Path

    from pengu.files import input_dir, output_dir

    from .engine import merge as do_merge

    for d in dirs:
        input_dir("DIRS", d, "sweep")
    if out is not None:
        output_dir("--out", out)
    if single_file is not None:
        from pengu.files import output_file

        output_file("--single-file", single_file, (".parquet",), what="Parquet")
    result = do_merge([Path(d) for d in dirs], Path(out or dirs[0]),
                      Path(single_file) if single_file else None, allow_mixed_versions=allow_mixed_versions)
    if as_json:
        click.echo(json.dumps(result))
        return
    click.echo(f"{result['out']}: {result['units_present']}/{result['units_total']} units, "
               f"{result.get('rows', 0):,} rows ({result['chunks_copied']} chunks copied)"
               + (f"; every row in {result['single_file']}" if result.get("single_file") else ""))
    if result["units_missing"]:
        not_written = f"; --single-file {single_file} not written (it holds every row or none)" if single_file else ""
        click.secho(f"error: missing {result['units_missing']} units, e.g. "
                    f"{', '.join(result['missing_examples'][:3])}{not_written}", fg="red", err=True)
        sys.exit(1)
