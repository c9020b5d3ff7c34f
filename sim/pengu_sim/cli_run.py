"""`pengu sim run` (one rollout: metrics, pictures) and `pengu sim configs`.

Angles on the command line are in degrees (as in the study); everything
inside is SI. Heavy imports (mujoco, numpy, matplotlib) happen inside the
commands.
"""
from __future__ import annotations

import json
import math

import click

from pengu import constants as C
from pengu.errors import InvalidValue

# (column, label, format) for the rich table
_TABLE = (
    ("success", "success", "{}"),
    ("fell", "fell", "{}"),
    ("fall_time_s", "fall time [s]", "{:.3f}"),
    ("fwd_speed_m_s", "forward speed [m/s]", "{:.3f}"),
    ("heading_err_max_deg", "max heading error [deg]", "{:.1f}"),
    ("vel_ok_frac", "velocity-limit fraction", "{:.3f}"),
    ("flight", "flight", "{}"),
    ("max_flight_s", "longest flight [s]", "{:.3f}"),
    ("duty_factor", "duty factor", "{:.3f}"),
    ("duty_factor_raw", "duty factor, chatter not debounced", "{:.3f}"),
    ("max_swing_s", "longest swing [s]", "{:.3f}"),
    ("double_support_frac", "double support", "{:.3f}"),
    ("single_support_frac", "single support", "{:.3f}"),
    ("com_lateral_amp_m", "COM lateral amplitude [m]", "{:.4f}"),
    ("torso_lateral_amp_m", "torso lateral amplitude [m]", "{:.4f}"),
    ("foot_sideways_speed_m_s", "foot sideways speed [m/s]", "{:.4f}"),
    ("torso_roll_amp_deg", "torso roll amplitude [deg]", "{:.1f}"),
    # gait check (pengu_sim.gait_check)
    ("clear_l_max_m", "left foot: max clearance [m]", "{:.4f}"),
    ("clear_r_max_m", "right foot: max clearance [m]", "{:.4f}"),
    ("clear_med_m", "per-stride clearance, median (smaller foot) [m]", "{:.4f}"),
    ("contact_changes_per_stride", "contact changes per stride (larger foot)", "{:.1f}"),
    ("torso_roll_rms_deg", "torso world roll RMS [deg]", "{:.1f}"),
    ("single_load_frac", "single-load fraction", "{:.3f}"),
    ("lean_loaded_frac", "lean toward the loaded foot (of single load)", "{:.3f}"),
    ("torso_pitch_range_deg", "torso pitch range [deg]", "{:.1f}"),
    ("loop_violation_max_m", "max loop-constraint violation [m]", "{:.5f}"),
    ("penetration_max_m", "max foot penetration [m]", "{:.4f}"),
    ("vel_clip_frac", "goal-limiter fraction", "{:.3f}"),
    # stance foot travel (pengu_sim.slip) and the electrical model (pengu_sim.electrical)
    ("stance_slide_m_per_stride", "stance travel at the friction limit, per foot per stride [m]", "{:.4f}"),
    ("stance_creep_m_per_stride", "stance travel inside the friction limit (creep) [m]", "{:.4f}"),
    ("stance_creep_frac", "creep share of the stance travel", "{:.3f}"),
    ("power_w", "electrical power [W]", "{:.2f}"),
    ("cot", "cost of transport", "{:.2f}"),
    ("sim_steps", "sim steps", "{}"),
)


def _jsonable(v):
    import numpy as np

    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _check_range(name, value, lo, hi):
    if not lo <= value <= hi:
        raise InvalidValue(f"--{name} {value:g} outside {lo:g}..{hi:g}")


def _check_finite(name, value):
    if not math.isfinite(value):
        raise InvalidValue(f"--{name} {value:g} must be a finite number")


def _check_outputs(render_png, video, support_png, export_mocap, export_power) -> None:
    """Every picture and export path writable, with a known type, before the 13 s rollout."""
    from pengu.files import PIL_SUFFIXES, image_suffixes, output_file

    if render_png is not None:
        output_file("--render", render_png, PIL_SUFFIXES, what="image")
    if video is not None:
        output_file("--video", video, (".mp4", ".gif"), what="video")
    if support_png is not None:
        output_file("--support-plot", support_png, image_suffixes(), what="image")
    if export_mocap is not None:
        output_file("--export-mocap", export_mocap, (".c3d",), what="motion-capture")
    if export_power is not None:
        output_file("--export-power", export_power)


def _refuse_like_the_firmware(cfg, f_hz, phase_deg, leg_amp_deg, hip_amp_deg, hip_offset_deg, kw) -> None:
    """Ask the firmware core (the shim) whether it takes this gait, before simulating:
    a refused gait is exit 5 with the robot's reason, never a result of the default gait."""
    import numpy as np

    from pengu import _shim
    from pengu.errors import Nacked
    from pengu.protocol import generated as g
    from pengu_sim import runner

    torso_amp = kw.get("torso_amp_deg", runner.TORSO_AMP_DEG)
    torso_phase = kw.get("torso_phase_deg", runner.TORSO_PHASE_DEG)
    ramp = kw.get("ramp_s", runner.RAMP_S)
    one = lambda v: np.full(1, np.clip(v, -1e30, 1e30), dtype=np.float32)  # noqa: E731 (huge: refused, no overflow)
    nack = int(np.asarray(_shim.ControllerBatch(1).set_gait(
        np.full(1, cfg.gait_code, dtype=np.uint8), one(f_hz), one(math.radians(phase_deg)),
        one(math.radians(leg_amp_deg)), one(math.radians(hip_amp_deg)), one(math.radians(hip_offset_deg)),
        one(math.radians(torso_amp)), one(math.radians(torso_phase)), one(ramp))).reshape(-1)[0])
    if nack == 0:
        return
    reason = g.NackReason(nack).name if nack in g.NackReason._value2member_map_ else str(nack)
    detail = "its peak goals leave a joint's range"
    from pengu.cli.gait import build_set_gait

    try:
        build_set_gait(cfg.gait, {"f": f_hz, "phase": phase_deg, "leg_amp": leg_amp_deg, "hip_amp": hip_amp_deg,
                                  "hip_offset": hip_offset_deg, "torso_amp": torso_amp,
                                  "torso_phase": torso_phase, "ramp": ramp})
    except InvalidValue as exc:
        detail = str(exc)
    raise Nacked(f"the firmware refused the gait (set_gait nack {reason}): {detail}; nothing was simulated")


@click.command()
@click.option("--config", "config", default="C6", show_default=True, help="Configuration C1..C6 (docs/DESIGN.md §3).")
@click.option("--mu", type=float, default=0.1, show_default=True, help="Foot-floor friction coefficient.")
@click.option("--f", "f_hz", type=float, default=C.DEFAULT_FREQ_HZ, show_default=True, help="Stride frequency [Hz].")
@click.option("--phase", "phase_deg", type=float, default=C.DEFAULT_HIP_PHASE_DEG, show_default=True, help="Hip phase [deg].")
@click.option("--leg-amp", "leg_amp_deg", type=float, default=C.DEFAULT_LEG_AMP_DEG, show_default=True,
              help="Leg (crank) amplitude [deg].")
@click.option("--hip-amp", "hip_amp_deg", type=float, default=C.DEFAULT_HIP_AMP_DEG, show_default=True,
              help="Hip amplitude [deg].")
@click.option("--hip-offset", "hip_offset_deg", type=float, default=C.DEFAULT_HIP_OFFSET_DEG, show_default=True,
              help="Hip offset [deg].")
@click.option("--torso-amp", "torso_amp_deg", type=float, default=None, help="Gait R roll-target amplitude [deg].")
@click.option("--torso-phase", "torso_phase_deg", type=float, default=None, help="Gait R roll-target lag [deg].")
@click.option("--ramp", "ramp_s", type=float, default=None, help="Amplitude ramp into the gait [s].")
@click.option("--velocity-reading", type=click.Choice(["peak_to_peak", "literal", "hips_only", "simulated", "firmware"]),
              default=None, help="Reading of the velocity criterion (default peak_to_peak; see Criteria).")
@click.option("--min-flight", "min_flight_s", type=float, default=None, help="Minimum flight duration [s] (default 0.03).")
@click.option("--noise/--no-noise", default=False, show_default=True,
              help="Extra seeded IMU/servo noise and 1-tick latency, on top of the IMU model.")
@click.option("--ideal-imu", is_flag=True,
              help="Ideal IMU (the exact state of the last 1 ms step) instead of the BNO055 model "
                   "(100 Hz, 8 ms latency + hold, quantisation, noise).")
@click.option("--no-perturb", is_flag=True, help="No seeded initial-pose perturbation.")
@click.option("--perturb-at", type=click.Choice(["gait_start", "reset"]), default=None,
              help="When the seeded pose perturbation is applied (default gait_start; reset = before the settle).")
@click.option("--variant", default="default", show_default=True, metavar="NAME",
              help="Model variant (sim/pengu_sim/model/README.md, 'Model variants'), e.g. cone-elliptic, "
                   "BASE+NAME (NAME's change moved onto the model BASE), or a servo or contact parameter file "
                   "of `pengu sim fit` (FILE.json; docs/sim-to-real.md).")
@click.option("--seed", type=click.IntRange(0, 2**32 - 1), default=0, show_default=True,
              help="Seed of the IMU noise, its clock phase and the perturbation.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object (sweep column names).")
@click.option("--render", "render_png", type=click.Path(dir_okay=False), default=None, help="Strip of frames (PNG).")
@click.option("--video", "video", type=click.Path(dir_okay=False), default=None, help="Video (.mp4 or .gif).")
@click.option("--support-plot", "support_png", type=click.Path(dir_okay=False), default=None,
              help="Support diagram + lateral COM shift over one cycle (PNG).")
@click.option("--export-mocap", "export_mocap", type=click.Path(dir_okay=False), default=None,
              help="Virtual markers of the metric window as C3D, for `pengu analyze trial` (docs/analysis.md).")
@click.option("--export-power", "export_power", type=click.Path(dir_okay=False), default=None,
              help="Electrical power from the servo model as CSV (docs/analysis.md).")
def run(config, mu, f_hz, phase_deg, leg_amp_deg, hip_amp_deg, hip_offset_deg, torso_amp_deg, torso_phase_deg,
        ramp_s, velocity_reading, min_flight_s, noise, ideal_imu, no_perturb, perturb_at, variant, seed, as_json, render_png, video, support_png,
        export_mocap, export_power):
    """One rollout (2 s settle + 13 s) of CONFIG at friction MU with the firmware core in the loop.

    Prints the sweep row's metrics; a fall ends the rollout at once.
    """
    import dataclasses
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    from pengu_sim import runner
    from pengu_sim.configs import get_config

    from pengu_sim.model.variants import get_variant

    cfg = get_config(config)  # InvalidValue: the allowed names
    var = get_variant(variant)  # InvalidValue: the known variants
    _check_range("mu", mu, 0.01, 2.0)
    _check_range("f", f_hz, 0.2, 4.0)
    _check_range("leg-amp", leg_amp_deg, 0.0, 143.0)
    _check_range("hip-amp", hip_amp_deg, 0.0, 60.0)
    _check_range("hip-offset", hip_offset_deg, -30.0, 80.0)
    # the firmware's own ranges for these are checked below, by the firmware core
    for name, v in (("phase", phase_deg), ("torso-amp", torso_amp_deg), ("torso-phase", torso_phase_deg),
                    ("ramp", ramp_s)):
        if v is not None:
            _check_finite(name, v)
    if min_flight_s is not None:
        _check_range("min-flight", min_flight_s, 0.0, 1.0)
    _check_outputs(render_png, video, support_png, export_mocap, export_power)
    crit = runner.Criteria()
    if velocity_reading:
        crit = dataclasses.replace(crit, velocity_reading=velocity_reading)
    if min_flight_s is not None:
        crit = dataclasses.replace(crit, min_flight_s=min_flight_s)
    if no_perturb and perturb_at:
        raise InvalidValue("--no-perturb and --perturb-at: choose one")
    if ideal_imu:
        crit = dataclasses.replace(crit, imu="ideal")
    if no_perturb or perturb_at:
        crit = dataclasses.replace(crit, perturb="off" if no_perturb else perturb_at)
    kw = {}
    if torso_amp_deg is not None:
        kw["torso_amp_deg"] = torso_amp_deg
    if torso_phase_deg is not None:
        kw["torso_phase_deg"] = torso_phase_deg
    if ramp_s is not None:
        kw["ramp_s"] = ramp_s
    if noise:
        from pengu_sim.sensors import SensorNoise

        kw["noise"] = SensorNoise()
    want_trace = bool(render_png or video or support_png or export_mocap or export_power)
    _refuse_like_the_firmware(cfg, f_hz, phase_deg, leg_amp_deg, hip_amp_deg, hip_offset_deg, kw)
    model = runner.build_rollout_model(cfg, mu, variant=var)
    rows = runner.rollout_batch(cfg, mu, f_hz=[f_hz], hip_phase_deg=[phase_deg], leg_amp_deg=[leg_amp_deg],
                                hip_amp_deg=[hip_amp_deg], hip_offset_deg=[hip_offset_deg], criteria=crit,
                                record=want_trace, seed=seed, model=model, variant=var, **kw)
    row = {k: _jsonable(v[0]) for k, v in rows.items() if k != "trace"}
    if row.get("nack"):  # the check above and the firmware in the loop disagree: never print a result
        from pengu.errors import Nacked

        raise Nacked(f"the firmware refused the gait in the rollout (nack {row['nack']}); no result")
    files = {}
    if want_trace:
        import contextlib

        from pengu.files import atomic_output
        from pengu_sim import render

        tr = rows["trace"]
        k_end = int(tr["k_end"][0])
        qpos = tr["qpos"][0][: k_end + 1]
        # every output is written aside and renamed when complete: a failure leaves none half-written
        if render_png:
            with atomic_output(render_png, "render") as tmp:
                render.render_strip(model, qpos, tmp)
            files["render"] = str(render_png)
        if video:
            with atomic_output(video, "video") as tmp:
                render.render_video(model, qpos, tmp)
            files["video"] = str(video)
        if support_png:
            with atomic_output(support_png, "support plot") as tmp:
                render.support_plot(
                    tr, 0, f_hz, tmp,
                    title=f"{cfg.name} mu={mu:g} f={f_hz:g} Hz phase={phase_deg:g}: support over one cycle")
            files["support_plot"] = str(support_png)
        if export_mocap or export_power:
            from pengu.errors import SimError
            from pengu_sim.mocap_export import export_trial

            with contextlib.ExitStack() as stack:
                tmp_mocap = stack.enter_context(atomic_output(export_mocap, "mocap")) if export_mocap else None
                tmp_power = stack.enter_context(atomic_output(export_power, "power")) if export_power else None
                try:
                    export_trial(cfg, mu, tmp_mocap, tmp_power, f_hz=f_hz, hip_phase_deg=phase_deg,
                                 leg_amp_deg=leg_amp_deg, hip_amp_deg=hip_amp_deg, hip_offset_deg=hip_offset_deg,
                                 criteria=crit, rows=rows, model=model)
                except (SimError, ValueError) as exc:  # a fallen rollout, data a writer refuses
                    raise SimError(f"--export-mocap/--export-power: {exc}") from exc
                missing = [v for v, t in ((export_mocap, tmp_mocap), (export_power, tmp_power))
                           if v and not (t.is_file() and t.stat().st_size)]
                if missing:
                    raise SimError(f"the export wrote no {missing[0]}")
            files.update({k: str(v) for k, v in (("mocap", export_mocap), ("power", export_power)) if v})
    if as_json:
        out = dict(row)
        out["variant"] = var.name
        out["criteria"] = crit.to_dict()
        out["conditions"] = runner.rollout_conditions(crit)
        if files:
            out["files"] = files
        click.echo(json.dumps(out))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"pengu sim run — {cfg.name} (gait {cfg.gait}, COM ratio {cfg.com_ratio:.2f}), mu = {mu:g}"
                        + ("" if var.is_default else f", variant {var.name}"))
    table.add_column("metric")
    table.add_column("value", justify="right")
    table.add_row("controller", f"f {f_hz:g} Hz, phase {phase_deg:g}°, leg {leg_amp_deg:g}°, "
                                f"hip {hip_amp_deg:g}° @ {hip_offset_deg:g}°")
    from rich.markup import escape

    for key, label, fmt in _TABLE:
        label = escape(label)  # "[m/s]" is a unit, not rich markup
        v = row.get(key)
        if v is None:
            text = "—"
        elif isinstance(v, bool):
            text = ("[green]yes[/]" if v else "[red]no[/]") if key == "success" else ("yes" if v else "no")
        else:
            text = fmt.format(v)
        table.add_row(label, text)
    console = Console()
    console.print(table)
    for kind, path in files.items():
        console.print(f"{kind}: {path}")


@click.command()
@click.option("-o", "--out", "out", type=click.Path(dir_okay=False), default="configs.png", show_default=True,
              help="Output PNG.")
@click.option("--mu", type=float, default=0.5, show_default=True, help="Friction (does not change the picture).")
def configs(out, mu):
    """Picture of the six configurations side by side (gait, COM marker, hip axis)."""
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    from pengu.files import image_suffixes, output_file
    from pengu_sim import render

    _check_range("mu", mu, 0.01, 2.0)
    output_file("-o/--out", out, image_suffixes(), what="image")
    from pengu.files import atomic_output

    with atomic_output(out, "figure") as tmp:
        render.configs_figure(tmp, mu=mu)
    click.echo(str(out))
