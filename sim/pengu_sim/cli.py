"""`pengu sim …`: one module per subcommand, imported on first use."""
from __future__ import annotations

import click

from pengu.cli.main import LazyGroup

# subcommand -> ("module:attribute", short help)
SIM_COMMANDS: dict[str, tuple[str, str]] = {
    "run": ("pengu_sim.cli_run:run", "One rollout with the firmware core in the loop: metrics, pictures."),
    "configs": ("pengu_sim.cli_run:configs", "Picture of the six configurations side by side."),
    "sweep": ("pengu_sim.sweep.cli:sweep", "The gait-friction sweep: parallel, resumable, shardable."),
    "merge": ("pengu_sim.sweep.cli:merge", "Merge shards of a sweep into one results folder."),
    "report": ("pengu_sim.report.cli:report", "Figures and tables of a sweep."),
    "sensitivity": ("pengu_sim.report.sensitivity:sensitivity",
                    "The documented walkers across the model variants: falls, speed, support, slip."),
    "compare-hardware": ("pengu_sim.report.cli:compare_hardware",
                         "The study's hardware table (mu 0.12) beside the sweep's top 5 %, with ratios."),
    "bench": ("pengu_sim.bench:bench", "Runner throughput against bare MuJoCo stepping."),
    "bench-warp": ("pengu_sim.bench.warp:bench_warp", "Warp backend (GPU) rollouts/s and paper-grid GPU-hours."),
    "serve": ("pengu_sim.sitl.cli:serve", "SITL: the firmware core + MuJoCo behind a pseudo-terminal."),
    "replay": ("pengu_sim.sysid.cli:replay", "Replay a telemetry log through the firmware core: sim against robot."),
    "fit": ("pengu_sim.sysid.cli:fit", "Identify the servo model from telemetry logs (mujoco.sysid)."),
    "synth-log": ("pengu_sim.sysid.cli:synth_log", "A synthetic stand log from a perturbed model, as SITL logs."),
}


class SimGroup(LazyGroup):
    commands_table = SIM_COMMANDS
    sort_commands = False  # in the order of the table: run first


@click.group(cls=SimGroup)
def sim() -> None:
    """MuJoCo simulation of Pengu, driven by the real firmware core (shim).

    Configurations C1–C6 (docs/DESIGN.md §3): gait U or R × COM ratio 1.05/1.20/1.31.
    """
