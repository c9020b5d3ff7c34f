"""`pengu telemetry …`: record, export and plot telemetry."""
from __future__ import annotations

import click

from pengu.cli.checks import MAX_DURATION_S, distinct_paths, duration_type, input_file, output_file
from pengu.cli.gait import TELEMETRY_RATE_MAX_HZ
from pengu.cli.ports import port_option

#: Telemetry profiles (enum TelemetryProfile), lower case on the command line.
PROFILES = ("default", "sysid")
DEFAULT_RATE_HZ = 50

#: Longest figure title `telemetry plot` takes (a longer one is a paste
#: accident, and laying it out took matplotlib 26 s at 100,000 characters).
MAX_TITLE_CHARS = 300


@click.group()
def telemetry() -> None:
    """Record telemetry (crash-safe log of every frame), export it to
    CSV/Parquet, plot it."""


@telemetry.command()
@port_option
@click.option("--output", "-o", "output", type=click.Path(dir_okay=False), required=True,
              help="Log file to write (.plog).")
@click.option("--duration", type=duration_type(), default=None, metavar="S",
              help=f"Seconds to record, at most {MAX_DURATION_S:.0f} (default: until Ctrl-C).")
@click.option("--rate", type=click.IntRange(0, TELEMETRY_RATE_MAX_HZ), default=None,
              help="Telemetry frames per second to ask the robot for (default: 50; with --profile sysid the "
                   f"control rate, {TELEMETRY_RATE_MAX_HZ}).")
@click.option("--profile", type=click.Choice(PROFILES), default="default", show_default=True,
              help="default: the telemetry frame. sysid: also, after each, a telemetry_sysid frame of the same "
                   "tick (goals as written to the servos, Present Velocity, per-servo voltage and temperature, "
                   "the tick count and clock) for system identification (docs/sim-to-real.md); the robot goes "
                   "back to the default profile at the end.")
@click.option("--start", "start_gait", is_flag=True,
              help="Start the gait once recording (and stop it at the end).")
@click.option("--no-panel", is_flag=True, help="No live panel (it is off anyway when stderr is not a terminal).")
def log(port: str, output: str, duration: float | None, rate: int | None, profile: str, start_gait: bool,
        no_panel: bool) -> None:
    """Record every frame with its host receive time to a crash-safe log.

    The link watchdog is fed while recording, so a running gait keeps
    running. A kill or an unplug loses only frames not yet received: the file
    stays readable (`pengu telemetry export`). Meanwhile other pengu commands
    given the same --port share this link (`pengu gait estop` from another
    terminal, see `pengu link --help`); their commands are recorded too.

    The summary (printed, and the log's end note) counts the control ticks
    that ran past their period during the recording (loop_overruns of
    loop_ticks); any at all is also a warning line.

    --profile sysid records what identification needs besides the default
    frame, at the control rate unless --rate says otherwise: 235 bytes a tick
    on USB at 100 Hz, within the board's link (docs/sim-to-real.md).
    """
    import json

    from pengu.link.ports import resolve_port
    from pengu.telemetry.live import sigterm_as_interrupt
    from pengu.telemetry.logfile import LogWriter

    if rate is None:
        rate = TELEMETRY_RATE_MAX_HZ if profile == "sysid" else DEFAULT_RATE_HZ
    output_file("--output", output, devices=True)  # written in place, record by record
    sigterm_as_interrupt()
    # the output is probed (written and synced) before the robot is contacted: a full
    # disk or /dev/full fails here in one line, whatever the timing of frames
    writer = LogWriter(output)
    try:
        path = resolve_port(port)
        summary, client = _record(writer, path, duration, rate, start_gait, no_panel, output, profile)
    except BaseException:
        if not writer.started:      # the robot never answered: no log, not an empty one
            writer.discard()
        raise
    from pengu.telemetry.live import overrun_warning

    c = client.counters
    warn = overrun_warning(summary, "during the recording")
    if warn:
        click.secho(f"warning: {warn}", fg="yellow", err=True)
    click.echo(json.dumps({"output": output, "profile": profile,
                           "telemetry_frames": summary.get("telemetry_frames", 0),
                           "frames": c.frames, "lost_frames": c.lost_frames, "bad_frames": c.rx_errors,
                           "seconds": summary.get("seconds"), "last_state": summary.get("last_state"),
                           "loop_overruns": summary.get("loop_overruns"), "loop_ticks": summary.get("loop_ticks"),
                           "loop_overrun_frac": summary.get("loop_overrun_frac")}))


def _record(writer, path: str, duration: float | None, rate: int, start_gait: bool, no_panel: bool,
            output: str, profile: str = "default"):
    """Connect, write the log's header, record until the end; (summary, client)."""
    from pengu import __version__
    from pengu.cli.info import info_dict
    from pengu.errors import LinkError, PenguError
    from pengu.link.session import connect
    from pengu.protocol import codec
    from pengu.protocol import generated as g
    from pengu.telemetry.live import Recorder, counters_note, run_panel

    with connect(path) as client:
        header = {"pengu_version": __version__, "schema_hash": f"0x{codec.SCHEMA_HASH:08X}",
                  "protocol_version": codec.PROTOCOL_VERSION, "port": path,
                  "info": info_dict(path, client.info), "telemetry_rate_hz": rate,
                  "telemetry_profile": profile}
        writer.start(header)
        rec = Recorder(client, writer)
        summary: dict = {}
        try:
            client.keepalive(True)
            client.command(g.SetTelemetryProfile(profile=g.TelemetryProfile[profile.upper()]))
            client.command(g.SetTelemetryRate(rate_hz=rate))
            if start_gait:
                client.command(g.Start())
            summary = run_panel(client, duration, output, show=not no_panel, on_tick=rec.check)
            if start_gait:
                from pengu.errors import Nacked

                try:
                    client.command(g.Stop())
                except Nacked:
                    pass  # not walking any more (estop, fault): nothing to stop
        except LinkError as exc:
            rec.note(event="link_error", error=str(exc), **counters_note(client))
            rec.close()
            click.echo(f"log {output} closed after the link failed; it is readable up to the failure",
                       err=True)
            raise
        except PenguError:  # the log could not be written any more (full disk, …)
            rec.close()
            if start_gait:
                try:
                    client.command(g.Stop())
                except LinkError:
                    pass  # the link is the next thing to go; the watchdog stops it then
            raise
        if profile != "default":
            try:
                client.command(g.SetTelemetryProfile(profile=g.TelemetryProfile.DEFAULT))
            except LinkError:
                pass  # the link is going; the robot boots with the default profile
        rec.note(event="end", **counters_note(client), **summary)
        rec.close()
    return summary, client


@telemetry.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--csv", "csv_out", type=click.Path(dir_okay=False), default=None, help="Write CSV here.")
@click.option("--parquet", "parquet_out", type=click.Path(dir_okay=False), default=None, help="Write Parquet here.")
def export(file: str, csv_out: str | None, parquet_out: str | None) -> None:
    """Export a log's telemetry frames as a table (docs/DESIGN.md §4 columns: t_s,
    state, goal_<joint>_rad, pos_<joint>_rad, imu_roll_rad, imu_pitch_rad, …).

    FILE must be a regular file (a FIFO or a device is refused), and no output
    may be FILE or the other output. Each output is written to a temporary
    file and renamed when complete: a failure leaves no partial file."""
    from pengu.telemetry.export import export as do_export

    input_file("FILE", file, "telemetry log")
    if csv_out is not None:
        output_file("--csv", csv_out)
    if parquet_out is not None:
        output_file("--parquet", parquet_out)
    distinct_paths({"FILE": file}, {"--csv": csv_out, "--parquet": parquet_out})
    meta = do_export(file, csv=csv_out, parquet=parquet_out)
    if meta.get("bad_notes"):
        click.secho(f"warning: {meta['bad_notes']} note record(s) of {file} are not JSON (skipped)",
                    fg="yellow", err=True)
    msg = f"{meta['telemetry_frames']} telemetry frames, {meta['lost_frames']} lost"
    if meta["truncated"]:
        msg += f"; the log ends in a cut-off record ({meta['trailing_bytes']} bytes ignored)"
    click.echo(msg + " -> " + ", ".join(p for p in (csv_out, parquet_out) if p))


@telemetry.command()
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--output", "-o", "output", type=click.Path(dir_okay=False), required=True, help="PNG to write.")
@click.option("--title", default=None,
              help=f"Figure title, at most {MAX_TITLE_CHARS} characters; $...$ is matplotlib mathtext "
                   "(write \\$ for a literal dollar sign).")
def plot(file: str, output: str, title: str | None) -> None:
    """Plot joint goals vs present positions, torso roll, currents and the
    battery voltage over time."""
    from pengu.files import image_suffixes
    from pengu.telemetry.plot import check_title
    from pengu.telemetry.plot import plot as do_plot

    input_file("FILE", file, "telemetry log")
    output_file("--output", output, image_suffixes(), what="image")
    distinct_paths({"FILE": file}, {"--output": output})
    if title is not None:
        check_title("--title", title, MAX_TITLE_CHARS)
    meta = do_plot(file, output, title)
    click.echo(f"{meta['telemetry_frames']} frames -> {output}")
