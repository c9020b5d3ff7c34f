"""`pengu sim replay LOG`: the log's host frames into the firmware core, in
the simulation, from the logged initial pose; the simulated telemetry against
the logged one.

How (:func:`replay`): the TX records of the log (every frame the host sent:
hello, telemetry rate, stand, set_gait, start, stop, heartbeats) are handed to
the firmware core (``pengu._shim.Robot``, the board's application code, via
SITL's loop: :func:`pengu_sim.sysid.session.run_session`) at the firmware tick
they reached the robot. That tick is the host send time minus the host–robot
clock offset, estimated as the smallest (host receive time − firmware time)
over the telemetry frames (the USB latency of the fastest frame, ~1 ms, is
folded into it), rounded to the first control tick at or after it, less a
2 ms allowance for that latency. The firmware boots at :func:`boot_time_s`,
a tick of the log's own clock at or before the first host frame, and counts
its time from there (the core's ``time_ms`` is time since its boot), so the
simulated frames are dated back onto the log's clock by that boot time and
compared frame by frame, whether the log was recorded from the robot's boot
or from a robot (or `pengu sim serve`) that had been running for a while.

A log recorded under another protocol schema (its header's ``schema_hash`` /
``protocol_version``) is refused in one line (:func:`check_protocol`): its host
frames are that schema's, which this firmware drops after their hello.

What is reported (per joint): RMS position and velocity error (velocity by
central differences on firmware time, for both: the telemetry frame has no
Present Velocity), and the tracking lag of log and simulation (the delay that
best aligns present position with the goal: the lag minimising
RMS(pos(t) − goal(t − lag)) over 0..100 ms in 1 ms steps, on linear
interpolation), and their difference; torso roll and pitch of the simulated
IMU against the logged IMU (both through the firmware's quat_to_roll_pitch).
"""
from __future__ import annotations

import math

import numpy as np

from pengu.constants import JOINTS
from pengu.errors import InvalidValue, LogFormatError
from pengu_sim.sysid.logdata import RobotLog

#: Allowance for the receive latency folded into the clock offset [s].
ARRIVAL_SLACK_S = 0.002
LAG_MAX_S = 0.100


def tx_schedule(log: RobotLog) -> list[tuple[float, bytes]]:
    """(firmware arrival time, body) of every host frame in the log."""
    out = []
    for host_t, body in log.tx:
        if len(body) < 3:
            continue
        out.append((host_t - log.host_offset_s - ARRIVAL_SLACK_S, body))
    return out


def simulate_log(log: RobotLog, params=None, *, config: str = "C6", mu: float = 0.1, fixed_base: bool = False,
                 seed: int = 0, record_poses: bool = False):
    """Run the log's host frames through firmware + model; the simulated telemetry columns."""
    from pengu.protocol import codec
    from pengu.protocol import generated as g
    from pengu_sim.sysid.session import ServoPlant, run_session

    if not log.tx:
        raise LogFormatError(f"{log.path}: no host frames (TX records) in the log: nothing to replay")
    check_protocol(log)
    if log.state[0] not in ("IDLE",):
        raise LogFormatError(f"{log.path}: the log starts in state {log.state[0]}; replay starts the firmware "
                             f"from boot (IDLE), so it needs a log recorded from IDLE")
    period = log.period_s
    sched = tx_schedule(log)
    t0 = boot_time_s(log, min(t for t, _ in sched))
    duration = log.fw_t_s[-1] - t0 + period
    plant = ServoPlant(params, config=config, mu=mu, fixed_base=fixed_base, seed=seed,
                       initial_pos_rad=log.pos_rad[0], record_poses=record_poses)
    plant.fw_t0_s = t0          # firmware time of plant time 0
    rx, _ = run_session(plant, sched, duration, t0_s=t0)
    boot_ms = int(round(t0 * 1000))
    frames = {}
    for _t, body in rx:
        if body[0] != g.Telemetry.ID:
            continue
        m = codec.decode(body[0], body[3:])
        frames[int(m.time_ms) + boot_ms] = m    # the replay's time since boot, on the log's clock
    return frames, plant


def boot_time_s(log: RobotLog, first_arrival_s: float) -> float:
    """Firmware time of the log's clock at which the replay boots the firmware.

    The core counts ``time_ms`` from its boot (0 at its first tick) and sends
    telemetry after the ticks that bring its tick count to a multiple of the
    telemetry divider, so a replay booted at t0 sends frames at t0 + (m·div − 1)
    control periods. It boots on the log's own grid: one control period after the
    log's first frame less whole telemetry periods (whole milliseconds, as the log
    dates frames), at or before the first host frame's arrival, and never before
    time 0 (a log from the robot's boot boots at 0).
    """
    from pengu.constants import CONTROL_RATE_HZ

    ctrl_ms = int(round(1000 / CONTROL_RATE_HZ))
    period_ms = max(ctrl_ms, int(round(log.period_s * 1000)))
    first_ms = int(round(log.fw_t_s[0] * 1000))
    grid_ms = first_ms + ctrl_ms
    back = max(0, math.ceil((grid_ms - first_arrival_s * 1000) / period_ms - 1e-6))
    t0_ms = grid_ms - back * period_ms
    if t0_ms < 0:
        t0_ms = grid_ms % period_ms
    return t0_ms / 1000.0


def check_protocol(log: RobotLog) -> None:
    """One line unless the log was recorded under this checkout's protocol schema."""
    from pengu.protocol import codec
    from pengu.protocol import generated as g

    header = log.meta.get("header", {}) if isinstance(log.meta, dict) else {}
    raw_hash, version = header.get("schema_hash"), header.get("protocol_version")
    if raw_hash is None and version is None:
        # a header that does not say: the host's hello in the log does (its frozen prefix)
        hello = next((b for _, b in log.tx if len(b) >= 9 and b[0] == g.Hello.ID), None)
        if hello is None:
            return
        version, log_hash = codec.read_handshake_prefix(hello[3:])
    else:
        try:
            log_hash = int(str(raw_hash), 16) if raw_hash is not None else None
        except ValueError:
            raise LogFormatError(f"{log.path}: header schema_hash {raw_hash!r} is not a hexadecimal "
                                 f"schema hash") from None
    if log_hash in (None, codec.SCHEMA_HASH) and version in (None, codec.PROTOCOL_VERSION):
        return
    theirs = f"protocol v{version if version is not None else '?'} (schema hash " \
             f"{'?' if log_hash is None else f'0x{log_hash:08X}'})"
    raise LogFormatError(
        f"{log.path}: recorded under {theirs}; this firmware speaks protocol v{codec.PROTOCOL_VERSION} (schema hash "
        f"0x{codec.SCHEMA_HASH:08X}) and would drop the log's host frames: replay it with the pengu version it was "
        f"recorded with, or record it again with this one")


def _lag_s(t, goal, pos) -> float:
    """The lag minimising RMS(pos(t) − goal(t − lag)), 0..LAG_MAX_S in 1 ms steps."""
    lags = np.arange(0.0, LAG_MAX_S + 1e-9, 0.001)
    inside = t >= t[0] + LAG_MAX_S
    if inside.sum() < 10 or np.ptp(goal) < 1e-6:
        return float("nan")
    errs = [np.sqrt(np.mean((pos[inside] - np.interp(t[inside] - L, t, goal)) ** 2)) for L in lags]
    return float(lags[int(np.argmin(errs))])


def replay(log: RobotLog, params=None, *, config: str = "C6", mu: float = 0.1, fixed_base: bool = False,
           seed: int = 0, mocap=None, mocap_t0_s: float | None = None) -> dict:
    """Replay and compare; a JSON-ready report (degrees for people, SI in the names).

    mocap: a motion-capture trial of the same walk (path or pengu.analysis.io.MocapTrial);
    mocap_t0_s: the firmware time of its first frame (default: its PENGU parameter FW_T0_S).
    Adds "mocap" (:func:`compare_mocap`)."""
    from pengu import _shim

    if mocap is not None and fixed_base:
        raise InvalidValue("--mocap compares a walk on the floor: not with --fixed-base")
    frames, plant = simulate_log(log, params, config=config, mu=mu, fixed_base=fixed_base, seed=seed,
                                 record_poses=mocap is not None)
    ms = np.round(log.fw_t_s * 1000).astype(int)
    have = np.array([k in frames for k in ms])
    if have.sum() < 10:
        raise LogFormatError(f"{log.path}: the replay produced {int(have.sum())} telemetry frames at the "
                             f"log's times (the host frames did not set telemetry up as in the log)")
    idx = np.flatnonzero(have)
    t = log.fw_t_s[idx]
    sim_pos = np.array([frames[k].pos_rad for k in ms[idx]], float)
    sim_goal = np.array([frames[k].goal_rad for k in ms[idx]], float)
    rp = np.array([_shim.quat_to_roll_pitch(list(frames[k].quat)) for k in ms[idx]], float)
    pos, goal = log.pos_rad[idx], log.goal_rad[idx]
    vel = np.gradient(pos, t, axis=0)
    sim_vel = np.gradient(sim_pos, t, axis=0)
    joints = {}
    for i, j in enumerate(JOINTS):
        lag_log = _lag_s(t, goal[:, i], pos[:, i])
        lag_sim = _lag_s(t, sim_goal[:, i], sim_pos[:, i])
        joints[j] = {
            "pos_rms_err_deg": float(np.degrees(np.sqrt(np.mean((sim_pos[:, i] - pos[:, i]) ** 2)))),
            "vel_rms_err_deg_s": float(np.degrees(np.sqrt(np.mean((sim_vel[:, i] - vel[:, i]) ** 2)))),
            "goal_rms_diff_deg": float(np.degrees(np.sqrt(np.mean((sim_goal[:, i] - goal[:, i]) ** 2)))),
            "pos_range_deg": float(np.degrees(np.ptp(pos[:, i]))),
            "lag_log_ms": lag_log * 1000, "lag_sim_ms": lag_sim * 1000,
            "lag_diff_ms": (lag_sim - lag_log) * 1000,
        }
    roll_err = np.degrees(np.sqrt(np.mean((rp[:, 0] - log.imu_roll_rad[idx]) ** 2)))
    pitch_err = np.degrees(np.sqrt(np.mean((rp[:, 1] - log.imu_pitch_rad[idx]) ** 2)))
    mocap_report = None if mocap is None else compare_mocap(plant, config, mocap, mocap_t0_s)
    return {
        "mocap": mocap_report,
        "log": str(log.path), "frames_compared": int(idx.size), "frames_in_log": int(log.n),
        "duration_s": float(t[-1] - t[0]), "fixed_base": fixed_base, "config": config, "mu": mu,
        "params": "model" if params is None else params.to_dict(),
        "joints": joints,
        "pos_rms_err_deg_max": max(v["pos_rms_err_deg"] for v in joints.values()),
        "torso_roll_rms_err_deg": float(roll_err), "torso_pitch_rms_err_deg": float(pitch_err),
        "_traces": {"t_s": t, "pos": pos, "sim_pos": sim_pos, "goal": goal, "sim_goal": sim_goal,
                    "roll": log.imu_roll_rad[idx], "sim_roll": rp[:, 0], "pitch": log.imu_pitch_rad[idx],
                    "sim_pitch": rp[:, 1]},
    }


#: statistics of the trial's analysis (pengu analyze trial) compared with the replay's
MOCAP_STATS = ("fwd_speed_m_s", "foot_sideways_speed_m_s", "com_lateral_amp_m", "com_sideways_speed_m_s")


def compare_mocap(plant, config: str, mocap, mocap_t0_s: float | None) -> dict:
    """The replay's body path against a motion-capture trial of the same walk.

    The replay's poses over the trial's time span (firmware time mocap_t0_s + the trial's
    times) become virtual markers (pengu_sim.mocap_export.markers_from_qpos) analysed exactly
    like the trial (pengu.analysis.trial.analyze_trial): forward speed, sideways foot speed,
    lateral COM sway and sideways COM speed from both. The COM paths are compared on the
    floor after aligning their first points and headings (the replay starts from a settled
    neutral pose, not from the trial's place): RMS and final distance."""
    from pengu.analysis.io import MocapTrial, read_mocap
    from pengu.analysis.trial import analyze_trial
    from pengu_sim.mocap_export import markers_from_qpos

    trial = mocap if isinstance(mocap, MocapTrial) else read_mocap(mocap)
    name = trial.source or "trial"
    if mocap_t0_s is None:
        if "fw_t0_s" not in trial.meta:
            raise InvalidValue(f"--mocap {name}: the firmware time of its first frame is unknown: give "
                               "--mocap-t0 (the two clocks synchronised by the lab) or a PENGU:FW_T0_S parameter")
        mocap_t0_s = float(trial.meta["fw_t0_s"])
    t_fw = plant.fw_t0_s + np.asarray(plant.poses_t)
    want = mocap_t0_s + trial.t_s
    if want[0] < t_fw[0] - 1e-9 or want[-1] > t_fw[-1] + 1e-9:
        raise InvalidValue(f"--mocap {name}: its frames span firmware time {want[0]:.2f}-{want[-1]:.2f} s, the log "
                           f"{t_fw[0]:.2f}-{t_fw[-1]:.2f} s: the trial must lie inside the log")
    k = np.clip(np.round((want - t_fw[0]) / (t_fw[1] - t_fw[0])).astype(int), 0, len(t_fw) - 1)
    qpos = np.asarray(plant.poses)[k]
    labels, xyz, com, _ = markers_from_qpos(plant.model, config, qpos)
    sim_trial = MocapTrial(trial.t_s.copy(), labels, xyz, "replay", {"config": config})
    res_t = analyze_trial(trial, None, None, config=config)
    res_s = analyze_trial(sim_trial, None, None, config=config)

    def aligned(c, h):
        c = c[:, :2] - c[0, :2]
        a = -math.atan2(h[0, 1], h[0, 0])
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        return c @ rot.T
    path_s, path_t = aligned(res_s.com, res_s.heading_xy), aligned(res_t.com, res_t.heading_xy)
    err = np.linalg.norm(path_s - path_t, axis=1)
    out = {"trial": name, "t0_s": float(mocap_t0_s), "frames": int(len(trial.t_s)),
           "duration_s": float(trial.t_s[-1] - trial.t_s[0]),
           "com_path_rms_err_m": float(np.sqrt(np.mean(err ** 2))), "com_path_final_err_m": float(err[-1]),
           # for the plot only (not in the JSON): both floor paths in the trial's first-frame heading
           "_paths": {"trial_xy_m": path_t, "replay_xy_m": path_s}}
    for key in MOCAP_STATS:
        a, b = float(getattr(res_t, key)), float(getattr(res_s, key))
        out[key] = {"trial": a, "replay": b, "ratio": b / a if a else float("nan")}
    return out


def plot(report: dict, out) -> None:
    """Measured against simulated traces: one panel per joint, plus torso roll and pitch."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pengu.files import save_figure

    tr = report["_traces"]
    t = tr["t_s"]
    paths = (report.get("mocap") or {}).get("_paths")
    n_time = len(JOINTS) + 2
    fig, all_axes = plt.subplots(n_time + (1 if paths else 0), 1,
                                 figsize=(10, 2.0 * n_time + (3.2 if paths else 0.0)),
                                 gridspec_kw={"height_ratios": [1.0] * n_time + ([1.6] if paths else [])})
    axes = all_axes[:n_time]
    for ax in axes[1:]:
        ax.sharex(axes[0])
    for i, j in enumerate(JOINTS):
        ax = axes[i]
        ax.plot(t, np.degrees(tr["goal"][:, i]), color="0.7", lw=0.8, label="goal (log)")
        ax.plot(t, np.degrees(tr["pos"][:, i]), color="C0", lw=1.0, label="present (log)")
        ax.plot(t, np.degrees(tr["sim_pos"][:, i]), color="C3", lw=1.0, ls="--", label="present (sim)")
        ax.set_ylabel(f"{j} [°]")
        ax.set_title(f"{j}: RMS error {report['joints'][j]['pos_rms_err_deg']:.2f}°", fontsize=8, loc="left")
    for ax, key, name in ((axes[-2], "roll", "torso roll"), (axes[-1], "pitch", "torso pitch")):
        ax.plot(t, np.degrees(tr[key]), color="C0", lw=1.0, label="IMU (log)")
        ax.plot(t, np.degrees(tr["sim_" + key]), color="C3", lw=1.0, ls="--", label="IMU (sim)")
        ax.set_ylabel(f"{name} [°]")
    axes[0].legend(fontsize=7, loc="upper right", ncol=3)
    axes[-1].set_xlabel("firmware time [s]")
    if paths:
        ax = all_axes[-1]
        m = report["mocap"]
        ax.plot(1e3 * paths["trial_xy_m"][:, 0], 1e3 * paths["trial_xy_m"][:, 1], color="C0", lw=1.0,
                label="COM (trial)")
        ax.plot(1e3 * paths["replay_xy_m"][:, 0], 1e3 * paths["replay_xy_m"][:, 1], color="C3", lw=1.0, ls="--",
                label="COM (replay)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("forward [mm] (trial's first heading)")
        ax.set_ylabel("left [mm]")
        ax.set_title(f"COM on the floor, from the same first point: RMS {1e3 * m['com_path_rms_err_m']:.1f} mm, "
                     f"final {1e3 * m['com_path_final_err_m']:.1f} mm", fontsize=8, loc="left")
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle(f"replay of {report['log']}", fontsize=9)
    fig.tight_layout()
    try:
        save_figure(fig, out, dpi=90)
    finally:
        plt.close(fig)


def public(report: dict) -> dict:
    """The report without its plot-only parts (keys starting with "_", at the top and under "mocap")."""
    out = {k: v for k, v in report.items() if not k.startswith("_")}
    if isinstance(out.get("mocap"), dict):
        out["mocap"] = {k: v for k, v in out["mocap"].items() if not k.startswith("_")}
    return out
