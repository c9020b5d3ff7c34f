"""The firmware core and a MuJoCo plant in one process, with a scripted host:
the in-process equivalent of ``pengu sim serve`` + ``pengu telemetry log``.

:func:`run_session` runs SITL's own loop (:class:`pengu_sim.sitl.server.Server`,
one ``step_once`` per 10 ms control period, the firmware's ``pengu._shim.Robot``
behind it) without a pseudo-terminal and without sleeping: the host's frames
(a list of ``(t_s, body)``: msg_id, seq, payload, the form a ``.plog`` TX
record keeps) are handed to the firmware at the first tick at or after their
time, and every frame the firmware sends comes back with its tick time. So a
session here is byte for byte what SITL would have done with the same frames
arriving at the same ticks, minus the operating system's timing jitter.

:class:`ServoPlant` is SITL's MuJoCo plant (``pengu_sim.sensors.SimRobot``: the
BNO055 model, 4096-tick servo positions, currents through the XM430 torque
constant, reported in the servo's 2.69 mA units as the XM430 does) with the servo parameters of :class:`~pengu_sim.sysid.servo.ServoParams`
written into the model, the command delay applied to the goals
(:func:`~pengu_sim.sysid.servo.delayed_controls`) and optionally a fixed base.
"""
from __future__ import annotations

import json
import math
import time

import numpy as np

from pengu.constants import N_JOINTS
from pengu.servo.xm430.generated import CURRENT_UNIT_A
from pengu_sim.sysid.servo import ServoParams, build_servo_model, delayed_controls, servo_qpos_adr

#: Host receive latency written into synthetic logs [s]: USB full-speed CDC
#: delivers a frame within one 1 ms frame.
SYNTH_USB_LATENCY_S = 0.001
#: Settling of the initial pose before a session or rollout [s]: the passive
#: crank-slider joints close their loops (solref 0.002 s) and the servos take
#: up their gravity load (time constant armature/damping ~ 15 ms) well within it.
SETTLE_S = 0.3
#: XM430 Present Current resolution [A] (protocol/xm430.toml: Present Current(126), 1 unit = 2.69 mA).
CURRENT_LSB_A = CURRENT_UNIT_A


class ServoPlant:
    """The MuJoCo plant of SITL with identified (or perturbed) servo numbers."""

    name = "mujoco-servo"

    def __init__(self, params: ServoParams | None = None, *, config: str = "C6", mu: float = 0.1,
                 fixed_base: bool = True, seed: int = 0, ideal_imu: bool = False,
                 initial_pos_rad=None, control_rate_hz: float = 100.0, record_poses: bool = False):
        from pengu_sim.sensors import SensorNoise, SimRobot

        model = build_servo_model(config, mu, fixed_base=fixed_base)
        self.params = ServoParams.from_model(model) if params is None else params
        self.params.apply(model)
        ticks = SensorNoise(quat_noise_rad=0.0, gyro_noise_rad_s=0.0, pos_noise_rad=0.0, latency_ticks=0,
                            quantize=True)
        self.sim = SimRobot(config, mu, model=model, noise=ticks, seed=seed,
                            imu=None if ideal_imu else "bno055", control_rate_hz=control_rate_hz)
        self.model, self.data = self.sim.model, self.sim.data
        self.dt_s = float(model.opt.timestep)
        self._torque = np.ones(N_JOINTS, bool)
        if initial_pos_rad is not None:
            settle_pose(self.model, self.data, initial_pos_rad)
            self.sim._sensors = self.sim._new_sensors()
            self.sim._sensors.push(self.data.sensordata[None, None, :], 0)
        self._t = 0.0
        hold = np.asarray(self.data.qpos[servo_qpos_adr(self.model)], float)
        self._goal_t = [-1.0]
        self._goals = [hold]
        self._readings = self.sim.read_sensors()
        #: with record_poses: (plant time [s] after each tick, qpos) — the body's path, for the
        #: virtual markers a replay compares with a motion-capture trial (pengu_sim.mocap_export)
        self.record_poses = record_poses
        self.poses_t: list[float] = []
        self.poses: list[np.ndarray] = []

    def step(self, goal_rad, torque_on, dt_s: float) -> None:
        from pengu_sim.sitl.mujoco_plant import apply_commands

        goals = apply_commands(self, goal_rad, torque_on)
        self._goal_t.append(self._t)
        self._goals.append(goals)
        keep = int(math.ceil((self.params.delay_s + 2 * dt_s) / dt_s)) + 2
        del self._goal_t[:-keep], self._goals[:-keep]
        n = self.sim.substeps
        steps = self._t + self.dt_s * np.arange(n)
        ctrl = delayed_controls(np.array(self._goal_t), np.array(self._goals), steps,
                                self.params.delay_s, self.dt_s)
        lo, hi = self.model.actuator_ctrlrange[:, 0], self.model.actuator_ctrlrange[:, 1]
        sim = self.sim
        if sim.imu is None:
            for i in range(n):
                self.data.ctrl[:] = np.clip(ctrl[i], lo, hi)
                sim._mujoco.mj_step(self.model, self.data)
        else:
            rec = np.empty((1, n, self.data.sensordata.size))
            for i in range(n):
                self.data.ctrl[:] = np.clip(ctrl[i], lo, hi)
                sim._mujoco.mj_step(self.model, self.data)
                rec[0, i] = self.data.sensordata
            sim._sensors.push(rec, sim._tick * n)
        sim._tick += 1
        self._t += dt_s
        self._readings = sim.read_sensors()
        if self.record_poses:
            self.poses_t.append(self._t)
            self.poses.append(self.data.qpos.copy())

    def sensors(self) -> dict:
        r = self._readings
        # Present Current as the XM430 reports it: whole units of 2.69 mA
        current = np.round(r.current_a / CURRENT_LSB_A) * CURRENT_LSB_A
        return {"quat": r.quat_wxyz, "gyro_rad_s": r.gyro_rad_s, "pos_rad": r.pos_rad,
                "vel_rad_s": r.vel_rad_s, "current_a": current, "bus_voltage_v": float(r.voltage_v),
                "temperature_c": r.temperature_c}


def settle_pose(model, data, pos_rad, settle_s: float = SETTLE_S) -> None:
    """Put the servo joints at pos_rad (from the neutral pose) and let the passive
    joints close their loops while the servos hold that pose; velocities zeroed."""
    import mujoco

    from pengu_sim.model import reset_neutral

    reset_neutral(model, data)
    adr = servo_qpos_adr(model)
    data.qpos[adr] = np.asarray(pos_rad, float)
    data.ctrl[:] = np.asarray(pos_rad, float)
    mujoco.mj_forward(model, data)
    mujoco.mj_step(model, data, nstep=int(round(settle_s / model.opt.timestep)))
    data.qvel[:] = 0.0
    data.time = 0.0
    mujoco.mj_forward(model, data)


class _NoPty:
    """What Server needs of a pty: bytes in (scheduled by run_session), bytes out (kept)."""

    slave_path = "(in-process)"
    connected = True

    def __init__(self):
        self.inbox = bytearray()
        self.outbox = bytearray()

    def read(self, n: int, timeout: float = 0.0) -> bytes:
        out = bytes(self.inbox[:n])
        del self.inbox[:n]
        return out

    def write(self, data: bytes) -> None:
        self.outbox += data

    def poll_connected(self) -> None:
        pass

    def close(self) -> None:
        pass


def run_session(plant, host_frames, duration_s: float, t0_s: float = 0.0, hold_idle: bool = True):
    """Run the firmware core + plant for duration_s with the host's frames.

    host_frames: iterable of (t_s, body) in time order, body = msg_id, seq (u16le),
    payload. Returns (rx, tx): lists of (tick time [s], body) of the frames the
    firmware sent and of the host frames as delivered.
    """
    from pengu.protocol import framing
    from pengu_sim.sitl.server import Server

    pty = _NoPty()
    server = Server(plant, pty=pty, hold_idle=hold_idle)
    server.sim_time_s = t0_s
    parser = framing.StreamParser()
    pending = sorted(host_frames, key=lambda f: f[0])
    i = 0
    rx, tx = [], []
    n_ticks = int(round(duration_s * server.robot.control_rate_hz))
    for _ in range(n_ticks):
        t = server.sim_time_s
        while i < len(pending) and pending[i][0] <= t + 1e-9:
            body = pending[i][1]
            seq = body[1] | (body[2] << 8)
            pty.inbox += framing.encode_frame(body[0], seq, body[3:])
            tx.append((pending[i][0], body))
            i += 1
        server.step_once()
        if pty.outbox:
            for fr in parser.feed(bytes(pty.outbox)):
                rx.append((t, bytes([fr.msg_id]) + fr.seq.to_bytes(2, "little") + fr.payload))
            pty.outbox.clear()
    return rx, tx


# -- a scripted host and the log it would have written --------------------------------------------

def host_script(commands, heartbeat_s: float = 0.25, end_s: float | None = None, rate_hz: int = 100,
                profile: str = "default"):
    """(t_s, body) frames of a host that sends hello, telemetry at rate_hz, the given
    (t_s, message) commands and a heartbeat every heartbeat_s (the link watchdog's
    default is 1 s), as `pengu telemetry log` with `pengu gait ...` would. With
    ``profile="sysid"`` it asks for the SYSID telemetry profile first (`telemetry log
    --profile sysid`); the default profile's frames are those of a log recorded
    before there were profiles."""
    from pengu.protocol import codec
    from pengu.protocol import generated as g

    msgs = [(0.0, g.Hello(protocol_version=codec.PROTOCOL_VERSION, schema_hash=codec.SCHEMA_HASH)),
            (0.02, g.SetTelemetryRate(rate_hz=rate_hz))]
    if profile != "default":
        msgs.append((0.01, g.SetTelemetryProfile(profile=g.TelemetryProfile[profile.upper()])))
    msgs += list(commands)
    last = max(t for t, _ in msgs) if end_s is None else end_s
    msgs += [(t, g.Heartbeat()) for t in np.arange(heartbeat_s, last + 1e-9, heartbeat_s)]
    msgs.sort(key=lambda m: m[0])
    out = []
    for seq, (t, m) in enumerate(msgs):
        out.append((float(t), bytes([type(m).ID]) + (seq & 0xFFFF).to_bytes(2, "little") + codec.encode(m)))
    return out


def write_log(path, rx, tx, *, started_unix_s: float | None = None, note: dict | None = None,
              usb_latency_s: float = SYNTH_USB_LATENCY_S, profile: str | None = None) -> None:
    """Write a session as a .plog, the way `pengu telemetry log` records one:
    host times = start + tick time (+ the USB latency for frames received)."""
    import pengu
    from pengu.protocol import codec
    from pengu.telemetry.logfile import Kind, LogWriter

    t0 = time.time() if started_unix_s is None else started_unix_s
    header = {"pengu_version": pengu.__version__ if hasattr(pengu, "__version__") else "0",
              "schema_hash": f"{codec.SCHEMA_HASH:08x}", "protocol_version": codec.PROTOCOL_VERSION,
              "port": "(in-process SITL)", "started_unix_s": t0}
    if profile is not None:
        header["telemetry_profile"] = profile
    records = [(t0 + t, Kind.TX, b) for t, b in tx] + [(t0 + t + usb_latency_s, Kind.RX, b) for t, b in rx]
    records.sort(key=lambda r: r[0])
    from pengu.files import atomic_output

    # the whole log is known: written all or nothing, not record by record as a live one
    with atomic_output(path, "log") as tmp, LogWriter(tmp) as w:
        w.start(header)
        if note is not None:
            w.write(Kind.NOTE, json.dumps(note).encode(), t0)
        for t, kind, body in records:
            w.write(kind, body, t)
