"""SITL: the firmware's application core (``pengu._shim.Robot``, the same code
as the board's main loop) stepped in lock-step with a plant, its byte link on
a pseudo-terminal.

One loop, one thread, at the firmware's control rate (``CONTROL_RATE_HZ``):

    bytes from the pty -> robot.receive
    plant sensors      -> robot.tick(t)   -> servo goals, torque mask, bytes out
    bytes out          -> the pty
    goals, torque      -> plant.step(1 control period)

Simulated time advances exactly one control period per iteration; the loop
sleeps so that simulated time runs at ``speed`` × real time (it never runs
ahead; when the machine is too slow it runs behind and counts the overruns,
like the firmware's loop_overruns).

Clients: each `pengu` command opens the pty, does its handshake and closes
it; SITL keeps serving across clients (as the board keeps running across
USB sessions) until SIGINT/SIGTERM, or, with ``exit_on_disconnect``, until
the first client that connected goes away. While no client has the pty
open, bytes for the host are dropped (as the MKR's USB CDC port drops output
while no host has it open), so a new client never reads stale frames. SITL
is one process with no children: stopping it leaves nothing behind.
"""
from __future__ import annotations

import signal
import time
from dataclasses import dataclass, field

import numpy as np

from pengu.constants import N_JOINTS
from pengu.errors import InvalidValue
from pengu.link.transport import PtyMaster, open_pty
from pengu.servo.xm430.generated import VELOCITY_UNIT_RPM

#: What SITL reports at boot in info: every servo found, IMU ok and calibrated.
BOOT_SERVOS_FOUND = (1 << N_JOINTS) - 1
BOOT_IMU_CALIBRATION = (3, 3, 3, 3)
#: How long the SITL's "hand" takes to straighten a held robot's joints back to the pose
#: it was set down in (MuJoCo plant; see Server.step_once).
HAND_SETTLE_S = 0.5


@dataclass
class Stats:
    ticks: int = 0
    overruns: int = 0
    bytes_in: int = 0
    bytes_out: int = 0
    connections: int = 0
    started_wall: float = field(default_factory=time.monotonic)


#: Present Velocity's unit (0.229 rev/min, protocol/xm430.toml), in rad/s: SITL reports velocities as the XM430 does.
VELOCITY_UNIT_RAD_S = VELOCITY_UNIT_RPM * 2 * np.pi / 60


class ShimRobot:
    """A thin adapter over ``pengu._shim.Robot`` (the only place that knows its binding).

    No servo bus here: a host's servo register access (servo_read / servo_write, which the
    firmware core accepts only with torque off, for the items and values it allows) is answered
    from one emulated XM430-W350 control table per joint (``pengu.servo.xm430.XM430``, at the
    firmware's id and 1 Mbps, Return Delay Time as the firmware configures it). Those tables
    are registers only: what they hold does not change the plant."""

    def __init__(self):
        from pengu import _shim
        from pengu.constants import DEFAULT_SERVO_IDS
        from pengu.servo.xm430 import XM430

        self._shim = _shim
        self.robot = _shim.Robot(2)  # Board.HOST_SITL
        self.control_rate_hz = float(_shim.CONTROL_RATE_HZ)
        self.robot.set_boot_info(BOOT_SERVOS_FOUND, True, list(BOOT_IMU_CALIBRATION))
        self.servo_tables = {i: XM430(i, 1_000_000, return_delay=10) for i in DEFAULT_SERVO_IDS}

    def receive(self, data: bytes) -> None:
        self.robot.receive(data)

    def tick(self, t_s: float, s: dict) -> None:
        temp = [35.0] * N_JOINTS if s.get("temperature_c") is None else [float(v) for v in s["temperature_c"]]
        volts = float(s["bus_voltage_v"])
        # No servo bus here: info reports the plant's voltage and temperatures,
        # model 0 (no bus servo), no hardware error, Bus Watchdog UNKNOWN.
        self.robot.set_servo_report(BOOT_SERVOS_FOUND, [0] * N_JOINTS, [volts] * N_JOINTS, temp,
                                    [0] * N_JOINTS, [0] * N_JOINTS)
        vel = s.get("vel_rad_s")
        vel = [0.0] * N_JOINTS if vel is None else \
            [float(v) for v in np.round(np.asarray(vel, float) / VELOCITY_UNIT_RAD_S) * VELOCITY_UNIT_RAD_S]
        self.robot.tick(t_s, [float(v) for v in s["quat"]], [float(v) for v in s["gyro_rad_s"]],
                        [float(v) for v in s["pos_rad"]], [float(v) for v in s["current_a"]],
                        temp, volts, 0x1F, 0, True, velocity_rad_s=vel, servo_voltage_v=[volts] * N_JOINTS)
        req = self.robot.servo_request
        if req is not None:
            self._servo_access(req)

    def _servo_access(self, req: dict) -> None:
        """Run the servo request the tick accepted on the joint's control table (enum
        ServoResult: TIMEOUT for an id no table answers, TORQUE_ON while torque is on)."""
        from pengu.protocol import generated as g

        table = self.servo_tables.get(req["servo_id"])
        size, addr = req["size"], req["addr"]
        if table is None:
            return self.robot.servo_request_done(int(g.ServoResult.TIMEOUT))
        if self.robot.torque_mask:
            return self.robot.servo_request_done(int(g.ServoResult.TORQUE_ON))
        if req["write"]:
            err = table.write(addr, int(req["value"]).to_bytes(size, "little"))
            if err:
                return self.robot.servo_request_done(int(g.ServoResult.REFUSED), table.error_byte(err))
        err, data = table.read(addr, size)
        if err:
            return self.robot.servo_request_done(int(g.ServoResult.REFUSED), table.error_byte(err))
        self.robot.servo_request_done(int(g.ServoResult.OK), table.error_byte(0), int.from_bytes(data, "little"))

    def goals(self) -> np.ndarray:
        return np.asarray(self.robot.goals, float)

    def note_overrun(self) -> None:
        """A control tick that ran past its period: counted in telemetry's
        loop_overruns, as the board's main loop counts its own."""
        self.robot.note_overrun()

    def torque_mask(self) -> int:
        return int(self.robot.torque_mask)

    def take_tx(self) -> bytes:
        return bytes(self.robot.take_tx())

    def state(self) -> int:
        return int(self.robot.state)


class Server:
    def __init__(self, plant, robot=None, pty: PtyMaster | None = None, speed: float = 1.0,
                 exit_on_disconnect: bool = False, viewer=None, hold_idle: bool = True):
        if not speed > 0:
            raise InvalidValue(f"speed {speed!r} must be > 0 (times real time)")
        self.plant = plant
        self.robot = robot if robot is not None else ShimRobot()
        self.pty = pty if pty is not None else open_pty()
        self.speed = speed
        self.exit_on_disconnect = exit_on_disconnect
        self.viewer = viewer
        self.hold_idle = hold_idle
        self.period_s = 1.0 / self.robot.control_rate_hz
        self.stats = Stats()
        self.sim_time_s = 0.0
        self._stop = False
        self._was_connected = False
        self._held_pose: np.ndarray | None = None
        self._held_from: np.ndarray | None = None
        self._held_since = 0.0
        self._rest_pose: np.ndarray | None = None

    @property
    def port(self) -> str:
        return self.pty.slave_path

    def stop(self, *_args) -> None:
        self._stop = True

    def install_signal_handlers(self) -> None:
        signal.signal(signal.SIGINT, self.stop)
        signal.signal(signal.SIGTERM, self.stop)
        if hasattr(signal, "SIGHUP"):
            signal.signal(signal.SIGHUP, self.stop)

    def step_once(self) -> None:
        """One control period: link in, firmware tick, link out, plant step."""
        data = self.pty.read(4096, 0.0)
        while data:
            self.stats.bytes_in += len(data)
            self.robot.receive(data)
            if len(data) < 4096:
                break
            data = self.pty.read(4096, 0.0)
        if not self.pty.connected:
            self.pty.poll_connected()
        sensors = self.plant.sensors()
        if self._held_pose is not None:
            # held by "a hand", the servos themselves are off: they draw no current
            sensors = {**sensors, "current_a": np.zeros(N_JOINTS)}
        self.robot.tick(self.sim_time_s, sensors)
        out = self.robot.take_tx()
        if out:
            self.stats.bytes_out += len(out)
            self.pty.write(out)  # dropped while no client has the port open
        mask = self.robot.torque_mask()
        torque = np.array([(mask >> j) & 1 for j in range(N_JOINTS)], bool)
        goals = self.robot.goals()
        body = hasattr(self.plant, "hold")
        if self._rest_pose is None:  # the pose the robot was set down in, before any command
            self._rest_pose = np.asarray(sensors["pos_rad"], float).copy()
        if self.hold_idle and not torque.any():
            # Every servo off (IDLE, FAULT): a hand holds the robot in the pose
            # it had when the torque went off, instead of letting it drop. With
            # a plant that has a body (MuJoCo) the hand holds the robot itself
            # where it is and, as a person does after an e-stop, straightens its
            # joints back to the pose it was set down in over HAND_SETTLE_S: so
            # `clear-fault` then `start` stands up and walks as after boot,
            # instead of standing up from a stride that tips it over.
            if self._held_pose is None:
                self._held_from = np.asarray(sensors["pos_rad"], float).copy()
                self._held_since = self.sim_time_s
                if body:
                    self.plant.hold(True)
            frac = min(1.0, (self.sim_time_s - self._held_since) / HAND_SETTLE_S) if body else 0.0
            self._held_pose = self._held_from + (self._rest_pose - self._held_from) * frac
            goals, torque = self._held_pose, np.ones(N_JOINTS, bool)
        elif self._held_pose is not None:
            self._held_pose = None
            if body:
                self.plant.hold(False)
        self.plant.step(goals, torque, self.period_s)
        self.sim_time_s += self.period_s
        self.stats.ticks += 1

    def serve(self, max_sim_s: float | None = None) -> Stats:
        """Run until stopped (signal, disconnect rule, or ``max_sim_s``)."""
        wall0 = time.monotonic()
        sim0 = self.sim_time_s
        try:
            while not self._stop:
                self.step_once()
                if self.pty.connected and not self._was_connected:
                    self.stats.connections += 1
                if self._was_connected and not self.pty.connected and self.exit_on_disconnect:
                    break
                self._was_connected = self.pty.connected
                if self.viewer is not None:
                    if not self.viewer.is_running():
                        break
                    self.viewer.sync()
                if max_sim_s is not None and self.sim_time_s - sim0 >= max_sim_s:
                    break
                target = wall0 + (self.sim_time_s - sim0) / self.speed
                delay = target - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                elif delay < -self.period_s:
                    self.stats.overruns += 1
                    if hasattr(self.robot, "note_overrun"):
                        self.robot.note_overrun()  # reported to the host, as the board does
                    if delay < -0.5:  # far behind: do not try to catch up in a burst
                        wall0 -= delay
        finally:
            self.close()
        return self.stats

    def close(self) -> None:
        self.pty.close()
        if self.viewer is not None:
            try:
                self.viewer.close()
            except Exception:
                pass
