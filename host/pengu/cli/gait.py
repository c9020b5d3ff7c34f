"""`pengu gait …`: set, start, stop and show the gait.

Angles on the command line are degrees (as in the study); they go on the
wire in SI. Every value is checked against the schema's range before
anything is sent (the error gives the allowed range in degrees); the
firmware checks again (and also keeps the peak goals inside each joint's
range) and nacks what it refuses.

About the link watchdog: while walking, the firmware ramps the gait down
when the host has been silent for ``watchdog_s`` (1 s by default,
`pengu gait limits --watchdog S`). A command that returns leaves the link
silent, so the robot stops about a second later unless a pengu command
keeps the link open: `pengu telemetry log` (which records meanwhile),
`pengu gait show --follow`, or ``--hold S`` here.
"""
from __future__ import annotations

import math

import click

from pengu.cli.checks import Number, duration_type
from pengu.cli.ports import port_option
from pengu import constants as C
from pengu.constants import JOINTS
from pengu.errors import InvalidValue
from pengu.link.fastestop import DONE as ESTOP_DONE
from pengu.protocol.generated import SetTelemetryRate

#: The schema's largest telemetry rate (set_telemetry_rate.rate_hz).
TELEMETRY_RATE_MAX_HZ = int(SetTelemetryRate.SPEC.field("rate_hz").max)


# CLI option -> (set_gait field, CLI unit, default in CLI units). Defaults are
# the firmware's: both come from protocol/robot.toml [default_gait].
GAIT_OPTIONS: dict[str, tuple[str, str, float]] = {
    "f": ("freq_hz", "Hz", C.DEFAULT_FREQ_HZ),
    "phase": ("hip_phase_rad", "deg", C.DEFAULT_HIP_PHASE_DEG),
    "leg_amp": ("leg_amp_rad", "deg", C.DEFAULT_LEG_AMP_DEG),
    "hip_amp": ("hip_amp_rad", "deg", C.DEFAULT_HIP_AMP_DEG),
    "hip_offset": ("hip_offset_rad", "deg", C.DEFAULT_HIP_OFFSET_DEG),
    "torso_amp": ("torso_amp_rad", "deg", C.DEFAULT_TORSO_AMP_DEG),
    "torso_phase": ("torso_phase_rad", "deg", C.DEFAULT_TORSO_PHASE_DEG),
    "ramp": ("ramp_s", "s", C.DEFAULT_RAMP_S),
}
_FIELD_TO_OPTION = {v[0]: k for k, v in GAIT_OPTIONS.items()}


def _to_si(unit: str, value: float) -> float:
    return math.radians(value) if unit in ("deg", "deg/s") else value


def _from_si(unit: str, value: float) -> float:
    return math.degrees(value) if unit in ("deg", "deg/s") else value


#: The schema gives rad limits to 4 decimals (354 deg/s = 6.17847 rad/s is
#: written 6.1784): a CLI value past a limit by less than this is the limit.
SNAP_SI = 1e-4


def snap_to_schema(msg_cls, fields: dict[str, float]) -> dict[str, float]:
    """Values a rounding error past their schema limit, set to the limit."""
    out = dict(fields)
    for fs in msg_cls.SPEC.fields:
        v = out.get(fs.name)
        if not isinstance(v, float):
            continue
        if fs.max is not None and fs.max < v <= fs.max + SNAP_SI:
            out[fs.name] = float(fs.max)
        if fs.min is not None and fs.min - SNAP_SI <= v < fs.min:
            out[fs.name] = float(fs.min)
    return out


def cli_range_error(exc, options: dict[str, tuple[str, str, float]] = GAIT_OPTIONS) -> InvalidValue:
    """A codec FieldOutOfRange as an error in the CLI's own units."""
    field_to_opt = {v[0]: k for k, v in options.items()}
    opt = field_to_opt.get(exc.field)
    if opt is None:
        return exc
    unit = options[opt][1]
    lo = "-inf" if exc.min is None else f"{_from_si(unit, exc.min):.4g}"
    hi = "inf" if exc.max is None else f"{_from_si(unit, exc.max):.4g}"
    try:
        val = f"{_from_si(unit, float(exc.value)):.6g}"
    except (TypeError, ValueError):
        val = repr(exc.value)
    return InvalidValue(f"--{opt.replace('_', '-')} {val} {unit} is outside the allowed "
                        f"[{lo}, {hi}] {unit} ({exc})")


def build_set_gait(gait: str, values: dict[str, float]):
    """A validated SetGait from CLI values (degrees); InvalidValue in CLI units."""
    from pengu.protocol import codec
    from pengu.protocol import generated as g

    for k, v in values.items():
        if not math.isfinite(float(v)):
            raise InvalidValue(f"--{k.replace('_', '-')} must be a finite number, got {v}")
    fields = {GAIT_OPTIONS[k][0]: _to_si(GAIT_OPTIONS[k][1], float(v)) for k, v in values.items()}
    msg = g.SetGait(gait=g.Gait[gait.upper()], **snap_to_schema(g.SetGait, fields))
    try:
        codec.validate(msg)
    except codec.FieldOutOfRange as exc:
        raise cli_range_error(exc) from exc
    return msg


def _gait_options(func):
    for opt in reversed(list(GAIT_OPTIONS)):
        field, unit, default = GAIT_OPTIONS[opt]
        name = "--" + opt.replace("_", "-")
        helps = {
            "f": "Stride frequency f [Hz].",
            "phase": "Hip phase φ relative to the legs [deg].",
            "leg_amp": "Leg (crank) amplitude A_leg, peak-to-peak [deg] (the crank swings +-A_leg/2).",
            "hip_amp": "Hip amplitude A_hip, peak-to-peak [deg] (+-A_hip/2 about the offset).",
            "hip_offset": "Hip offset θ_hip [deg].",
            "torso_amp": "Gait R: roll-target amplitude [deg].",
            "torso_phase": "Gait R: roll-target lag behind the stance leg [deg] (negative: leads it).",
            "ramp": "Ramp time into/out of the gait, and blend time of a change [s].",
        }
        func = click.option(name, opt, type=float, default=default, show_default=True,
                            help=helps[opt])(func)
    return func


@click.group()
def gait() -> None:
    """Set, start, stop and show the gait (angles in degrees).

    While walking, the firmware stops the gait about 1 s after the host goes
    silent (link watchdog): keep a link open with `pengu telemetry log`,
    `pengu gait show --follow`, or --hold.
    """


def _hold(client, seconds: float) -> None:
    """Keep the link (and the robot's watchdog) alive; Ctrl-C sends stop."""
    import time

    from pengu.protocol import generated as g

    if seconds <= 0:
        return
    client.keepalive(True)
    try:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            client.check()
            time.sleep(0.05)
    except KeyboardInterrupt:
        client.command(g.Stop())
        click.echo("interrupted: stop sent", err=True)


def _watchdog_note() -> None:
    click.echo("walking; the robot ramps to a stop ~1 s after this link goes silent "
               "(link watchdog) unless `pengu telemetry log` or --hold keeps it open", err=True)


@gait.command("set")
@port_option
@click.option("--gait", "gait_name", type=click.Choice(list(C.GAIT_CODES), case_sensitive=False), default=C.DEFAULT_GAIT,
              show_default=True, help="U: torso held upright; R: torso rolls over the stance leg.")
@_gait_options
@click.option("--start", "start_after", is_flag=True, help="Start walking once the gait is accepted.")
@click.option("--hold", type=duration_type(allow_zero=True), default=0.0, metavar="S",
              help="Keep the link open (watchdog fed) for S seconds before returning.")
@click.option("--dry-run", is_flag=True, help="Validate and print the SI message; send nothing.")
def set_(port: str, gait_name: str, start_after: bool, hold: float, dry_run: bool, **values) -> None:
    """Send gait parameters (every parameter: unset ones take the defaults shown)."""
    msg = build_set_gait(gait_name, values)
    if dry_run:
        import json

        click.echo(json.dumps({"message": "set_gait", **msg.to_dict()}))
        return
    from pengu.link.session import connect
    from pengu.protocol import generated as g

    with connect(port) as client:
        client.command(msg)
        click.echo(f"gait {gait_name.upper()} set: f {values['f']:g} Hz, phase {values['phase']:g}°, "
                   f"leg {values['leg_amp']:g}°, hip {values['hip_amp']:g}° + {values['hip_offset']:g}°")
        if start_after:
            client.command(g.Start())
            if hold <= 0:
                _watchdog_note()
        _hold(client, hold)


def _simple(name: str, message: str, done: str, doc: str, note: bool = False):
    @gait.command(name, help=doc)
    @port_option
    @click.option("--hold", type=duration_type(allow_zero=True), default=0.0, metavar="S",
                  help="Keep the link open (watchdog fed) for S seconds before returning.")
    def cmd(port: str, hold: float) -> None:
        from pengu.link.session import connect
        from pengu.protocol import generated as g

        cls = {m.NAME: m for m in (g.Start, g.Stop, g.Estop, g.Stand, g.Relax, g.ClearFault)}[message]
        with connect(port) as client:
            client.command(cls())
            click.echo(done)
            if note and hold <= 0:
                _watchdog_note()
            _hold(client, hold)

    return cmd


_simple("start", "start", "start accepted",
        "Start walking with the current gait (from IDLE the robot stands up first).", note=True)
_simple("stop", "stop", "stop accepted: ramping down to the standing pose",
        "Ramp the gait down to the standing pose.")
#: also `pengu estop` (pengu.cli.main); both are sent by pengu.link.fastestop before
#: this module is even imported, when the command line allows it
estop = _simple("estop", "estop", ESTOP_DONE,
                "Emergency stop: torque off on every servo now; latches FAULT. Works from a second "
                "terminal while another pengu (e.g. `telemetry log`) holds the port: it goes through "
                "that link. `pengu estop` is the same command. With only --port (or PENGU_PORT) it "
                "takes a fast path that sends the e-stop before the rest of pengu is loaded "
                "(docs/first-hour.md, \"E-stop\").")
_simple("stand", "stand", "standing", "Torque on and move to the standing pose (IDLE -> STANDING).")
_simple("relax", "relax", "relaxed: torque off", "Torque off from STANDING (-> IDLE).")
_simple("clear-fault", "clear_fault", "fault cleared (torque stays off)",
        "Clear a latched fault (FAULT -> IDLE).")


def _freq_list(ctx, param, value: str) -> tuple[float, ...]:
    what = f"--freqs {value!r}: comma-separated stride frequencies in Hz, each in [0.2, 2.5]"
    try:
        freqs = tuple(float(v) for v in value.split(",") if v.strip())
    except ValueError:
        raise InvalidValue(what) from None
    if not freqs or not all(0.2 <= f <= 2.5 for f in freqs):
        raise InvalidValue(what)
    return freqs


@gait.command()
@port_option
@click.option("--freqs", default="0.5,1.2,2.0", show_default=True, callback=_freq_list, metavar="F1,F2,..",
              help="Stride frequencies of the steps [Hz], each in [0.2, 2.5].")
@click.option("--step", "step_s", type=Number(0.5, 60.0), default=1.5, show_default=True, metavar="S",
              help="Seconds per frequency.")
@click.option("--leg-amp", type=Number(0.0, 286.0), default=120.0, show_default=True,
              help="Crank amplitude, peak to peak [deg] (inside the ±143° crank range).")
@click.option("--hip-amp", type=Number(0.0, 45.0), default=30.0, show_default=True,
              help="Hip amplitude, peak to peak about the 30° vertical [deg] (the gait's 45° at most).")
@click.option("--torso-amp", type=Number(0.0, 57.0), default=20.0, show_default=True,
              help="Torso roll target, peak to peak [deg] (gait R; inside the ±28.6° torso range).")
@click.option("--signal", type=click.Choice(["chirp", "multisine"]), default=None,
              help="Per-joint excitation run by the firmware instead of the gait's stepped sine: a chirp "
                   "(frequency linear from --f-start to --f-end) or a Schroeder multisine (harmonics of --f-start "
                   "up to --f-end).")
@click.option("--joint", default="all", show_default=True, metavar="NAME|all",
              help=f"--signal: the joint to excite ({', '.join(JOINTS)}) or all.")
@click.option("--amp", "amp_deg", type=Number(0.0, 143.0), default=10.0, show_default=True,
              help="--signal: peak amplitude about the centre [deg].")
@click.option("--offset", "offset_deg", type=Number(-143.0, 143.0), default=0.0, show_default=True,
              help="--signal: centre relative to the standing pose [deg].")
@click.option("--f-start", "f_start_hz", type=Number(0.05, 20.0), default=0.2, show_default=True,
              help="--signal: chirp start frequency, multisine base frequency [Hz].")
@click.option("--f-end", "f_end_hz", type=Number(0.05, 20.0), default=3.0, show_default=True,
              help="--signal: chirp end frequency, multisine highest harmonic at most [Hz].")
@click.option("--duration", "duration_s", type=Number(2.0, 300.0), default=20.0, show_default=True,
              help="--signal: length of the signal, its 1 s tapers included [s].")
@click.option("--dry-run", is_flag=True, help="Print the commands and their times as JSON; send nothing.")
def excite(port: str, freqs: tuple, step_s: float, leg_amp: float, hip_amp: float, torso_amp: float,
           signal: str | None, joint: str, amp_deg: float, offset_deg: float, f_start_hz: float, f_end_hz: float,
           duration_s: float, dry_run: bool) -> None:
    """Stand excitation for `pengu sim fit` (robot on a stand, docs/sim-to-real.md).

    Without --signal: stand, then gait R stepping through the stride
    frequencies with cranks, hips and torso roll target swinging, then stop.
    With --signal: stand, then the firmware's own per-joint chirp or multisine
    (the excite message), then stop. Either way the firmware's joint clamps,
    velocity limit, e-stop and watchdog stay in force. Record it with
    `pengu telemetry log --rate 100 --profile sysid` on the same --port meanwhile.
    """
    import json
    import time

    from pengu.excite import stand_program
    from pengu.protocol import generated as g

    if signal is not None:
        from pengu.joint_excite import joint_program

        program, duration = joint_program(signal, joint, amp_deg, offset_deg, f_start_hz, f_end_hz, duration_s)
    else:
        program, duration = stand_program(freqs, step_s, leg_amp, hip_amp, torso_amp)
    if dry_run:
        click.echo(json.dumps({"duration_s": duration, "commands": [
            {"t_s": round(t, 3), "message": type(m).NAME, **m.to_dict()} for t, m in program]}))
        return
    from pengu.link.session import connect

    with connect(port) as client:
        client.keepalive(True)
        t0 = time.monotonic()
        try:
            for t, msg in program:
                while time.monotonic() - t0 < t:
                    client.check()
                    time.sleep(0.005)
                client.command(msg)
            while time.monotonic() - t0 < duration:
                client.check()
                time.sleep(0.05)
        except KeyboardInterrupt:
            client.command(g.Stop())
            click.echo("interrupted: stop sent", err=True)
            return
    click.echo(f"excitation done: {len(program)} commands over {duration:.1f} s")


# CLI option -> (set_limits field, CLI unit, default in CLI units): protocol/robot.toml [default_limits].
LIMIT_OPTIONS: dict[str, tuple[str, str, float]] = {
    "vel_limit": ("vel_limit_rad_s", "deg/s", C.DEFAULT_VEL_LIMIT_DEG_S),
    "watchdog": ("watchdog_s", "s", C.DEFAULT_WATCHDOG_S),
    "fall_angle": ("fall_angle_rad", "deg", C.DEFAULT_FALL_ANGLE_DEG),
}


@gait.command()
@port_option
@click.option("--vel-limit", type=float, default=LIMIT_OPTIONS["vel_limit"][2], show_default=True,
              help="Commanded-goal velocity limit [deg/s].")
@click.option("--watchdog", type=float, default=LIMIT_OPTIONS["watchdog"][2], show_default=True,
              help="Host silence before the gait ramps down [s].")
@click.option("--fall-angle", type=float, default=LIMIT_OPTIONS["fall_angle"][2], show_default=True,
              help="Roll or pitch beyond this is a fall [deg].")
def limits(port: str, vel_limit: float, watchdog: float, fall_angle: float) -> None:
    """Set the safety limits (robot IDLE or STANDING)."""
    from pengu.link.session import connect
    from pengu.protocol import codec
    from pengu.protocol import generated as g

    values = {"vel_limit": vel_limit, "watchdog": watchdog, "fall_angle": fall_angle}
    for k, v in values.items():
        if not math.isfinite(v):
            raise InvalidValue(f"--{k.replace('_', '-')} must be a finite number, got {v}")
    msg = g.SetLimits(**snap_to_schema(g.SetLimits, {LIMIT_OPTIONS[k][0]: _to_si(LIMIT_OPTIONS[k][1], v)
                                                     for k, v in values.items()}))
    try:
        codec.validate(msg)
    except codec.FieldOutOfRange as exc:
        raise cli_range_error(exc, LIMIT_OPTIONS) from exc
    with connect(port) as client:
        client.command(msg)
    click.echo(f"limits set: {vel_limit:g} deg/s, watchdog {watchdog:g} s, fall {fall_angle:g} deg")


def summarize(records: list) -> dict:
    """What a stretch of telemetry says about the running gait (SI and degrees)."""
    import numpy as np

    from pengu.protocol import generated as g

    tel = [r.msg for r in records if isinstance(r.msg, g.Telemetry)]
    if not tel:
        return {}
    last = tel[-1]
    t = np.array([m.time_ms for m in tel], float) / 1000.0
    phase = np.unwrap(np.array([m.phase_rad for m in tel], float))
    goals = np.array([m.goal_rad for m in tel], float)
    f_est = None
    if len(tel) >= 3 and t[-1] > t[0]:
        f_est = float((phase[-1] - phase[0]) / (t[-1] - t[0]) / (2 * math.pi))
    if f_est and f_est > 0 and (t[-1] - t[0]) * f_est >= 1.0:
        # amplitude and mean over whole gait cycles only (a partial cycle biases the mean)
        cycles = math.floor((t[-1] - t[0]) * f_est + 1e-9)
        keep = t >= t[-1] - cycles / f_est - 1e-9
        goals = goals[keep]
    out = {
        "state": g.State(last.state).name,
        "gait": g.Gait(last.gait).name,
        "stance": g.Stance(last.stance).name,
        "amp_scale": round(float(last.amp_scale), 4),
        "freq_hz_measured": None if f_est is None else round(f_est, 4),
        "fault_flags": [f.name for f in g.Fault if last.fault_flags & f] if last.fault_flags else [],
        "bus_voltage_v": round(float(last.bus_voltage_v), 3),
        "roll_est_deg": round(math.degrees(last.roll_est_rad), 3),
        "roll_target_deg": round(math.degrees(last.roll_target_rad), 3),
        "samples": len(tel),
        "window_s": round(float(t[-1] - t[0]), 3),
        "joints": {
            j: {"goal_deg": round(math.degrees(last.goal_rad[i]), 3),
                "pos_deg": round(math.degrees(last.pos_rad[i]), 3),
                "amp_deg": round(math.degrees((goals[:, i].max() - goals[:, i].min()) / 2), 3),
                "mean_deg": round(math.degrees(goals[:, i].mean()), 3)}
            for i, j in enumerate(JOINTS)},
    }
    return out


#: Longest window `gait show` measures over (a longer look: `telemetry log`).
SHOW_MAX_S = 600.0


@gait.command()
@port_option
@click.option("--duration", type=duration_type(SHOW_MAX_S), default=1.5, show_default=True,
              help=f"Seconds of telemetry to measure the gait from, at most {SHOW_MAX_S:g} "
                   "(amplitudes and means use whole cycles).")
@click.option("--follow", is_flag=True, help="Live panel until Ctrl-C (keeps the watchdog fed).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.option("--rate", type=click.IntRange(1, TELEMETRY_RATE_MAX_HZ), default=50, show_default=True,
              help="Telemetry rate to ask for [Hz].")
def show(port: str, duration: float, follow: bool, as_json: bool, rate: int) -> None:
    """Show the running gait as the robot reports it: state, gait, stance,
    ramp, frequency measured from the phase, per-joint goal amplitude and
    mean over the window (degrees)."""
    import time

    from pengu.link.session import connect
    from pengu.protocol import generated as g

    with connect(port) as client:
        client.command(g.SetTelemetryRate(rate_hz=rate))
        client.keepalive(True)
        if follow:
            from pengu.telemetry.live import run_panel

            run_panel(client, duration_s=None, writer=None)
            return
        records = []
        end = time.monotonic() + duration
        for rec in client.records(0.2):
            if rec is not None:
                records.append(rec)
            if time.monotonic() >= end:
                break
    s = summarize(records)
    if not s:
        from pengu.errors import LinkTimeout

        raise LinkTimeout(f"no telemetry within {duration:g} s")
    if as_json:
        import json

        click.echo(json.dumps(s))
        return
    from rich.console import Console
    from rich.table import Table

    c = Console()
    f = "?" if s["freq_hz_measured"] is None else f"{s['freq_hz_measured']:.3f} Hz"
    c.print(f"[bold]{s['state']}[/]  gait {s['gait']}  stance {s['stance']}  ramp {s['amp_scale']:.2f}  "
            f"f {f}  battery {s['bus_voltage_v']:.2f} V  faults {','.join(s['fault_flags']) or 'none'}")
    t = Table(title=f"joints over the last {s['window_s']:.2f} s")
    for col in ("joint", "goal °", "present °", "goal amplitude °", "goal mean °"):
        t.add_column(col, justify="right")
    for j, v in s["joints"].items():
        t.add_row(j, f"{v['goal_deg']:.1f}", f"{v['pos_deg']:.1f}", f"{v['amp_deg']:.1f}", f"{v['mean_deg']:.1f}")
    c.print(t)
