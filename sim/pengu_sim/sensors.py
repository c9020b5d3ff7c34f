"""Simulated sensors of Pengu (IMU + servo readings) and a one-robot stepper for SITL.

Public API::

    from pengu_sim.sensors import SimRobot, SensorNoise, Readings

    robot = SimRobot("C6", mu=0.1, noise=SensorNoise(), seed=0)   # neutral pose, t = 0
    r = robot.read_sensors()        # Readings: t_s, quat_wxyz[4], gyro_rad_s[3], pos_rad[5],
                                    #   vel_rad_s[5], torque_nm[5], current_a[5], voltage_v, temperature_c
    robot.step(goals_rad)           # hold these 5 goals (JOINTS order) for one control period
    robot.set_torque(mask)          # per-servo torque enable (False = limp, as Torque Enable = 0)
    robot.time_s, robot.model, robot.data, robot.body_positions()

``SimRobot`` is what SITL drives with the firmware's ``pengu._shim.Robot``: read
the sensors, tick the firmware with them, ``step`` with its goals. The batched
runner (``pengu_sim.runner``) uses the same conversions (``imu_from_sensordata``,
``servo_from_sensordata``) on many robots at once; SimRobot stepped with
``ControllerBatch(1)`` the way the runner does reproduces the runner's
trajectory bit for bit (tests/sim/test_sensors.py).

What is simulated (README.md in model/ has the numbers):
- IMU (BNO055, torso front): fused world-from-torso quaternion (w, x, y, z) and
  body-frame gyro (rad/s), read at the control rate, as the chip delivers them
  (``pengu_sim.bno055``: 100 Hz output, latency, quantisation, noise) or ideal
  (the exact state of the last 1 ms physics step).
- Servos (XM430 Present Position/Velocity/Current): joint angle quantised to the
  servo's 4096 ticks/rev; current from the actuator torque through the XM430
  torque constant (4.1 N·m stall at 2.3 A stall current -> 1.78 N·m/A).
- Optional extra noise and latency (``SensorNoise``), drawn from a counter-based hash
  of (seed, stream, tick), so a run is reproducible and a rollout's noise does
  not depend on which other rollouts share its batch.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pengu import supply
from pengu.constants import JOINTS
from pengu.errors import SimError
from pengu.servo.xm430.control_table import PULSES_PER_REV
from pengu_sim.seeded import hash_normal

TICKS_PER_REV = PULSES_PER_REV             # XM430 position resolution (its control table's)
RAD_PER_TICK = 2.0 * math.pi / TICKS_PER_REV
TORQUE_CONSTANT_NM_A = 4.1 / 2.3           # XM430-W350: 4.1 N·m stall / 2.3 A stall (12 V)
BATTERY_V = supply.NOMINAL_V               # two 2S LiPo packs in series, nominal (pengu.supply)
SERVO_TEMPERATURE_C = 35.0

# sensordata names (model/pengu.xml); the runner looks their addresses up.
IMU_QUAT = "imu_quat"
IMU_GYRO = "imu_gyro"
# Each servo joint's sensors are named after it (model/__init__.py: names derive from each other).
POS_SENSORS = tuple(f"{j}_pos" for j in JOINTS)
VEL_SENSORS = tuple(f"{j}_vel" for j in JOINTS)
FRC_SENSORS = tuple(f"{j}_frc" for j in JOINTS)


@dataclass(frozen=True)
class SensorNoise:
    """Extra sensor imperfections, on top of the IMU model (``pengu_sim.bno055``); all zero = none.

    The defaults are a rough, pessimistic guess kept for sensitivity runs
    (``pengu sim run --noise``); the BNO055's own datasheet noise, rate and
    latency are in its model.

    quat_noise_rad: std of a small random rotation applied to the IMU quaternion.
    gyro_noise_rad_s: std of white gyro noise.
    pos_noise_rad: std of servo position noise on top of the tick quantisation.
    latency_ticks: control ticks between the physical state and the reading.
    quantize: round servo positions to 4096 ticks/rev.
    """

    quat_noise_rad: float = 0.003
    gyro_noise_rad_s: float = 0.014
    pos_noise_rad: float = 0.0
    latency_ticks: int = 1
    quantize: bool = True

    @staticmethod
    def ideal() -> "SensorNoise":
        return SensorNoise(0.0, 0.0, 0.0, 0, False)


# -- deterministic counter-based noise ---------------------------------------------------------



# -- conversions from MuJoCo sensordata ----------------------------------------------------------

class SensorLayout:
    """Addresses of the sensors in a model's sensordata."""

    def __init__(self, model) -> None:
        def adr(name: str) -> int:
            return int(model.sensor(name).adr[0])

        self.quat = adr(IMU_QUAT)
        self.gyro = adr(IMU_GYRO)
        self.pos = np.array([adr(n) for n in POS_SENSORS])
        self.vel = np.array([adr(n) for n in VEL_SENSORS])
        self.frc = np.array([adr(n) for n in FRC_SENSORS])
        self.com = adr("com")
        self.torso_com = adr("torso_com")
        self.torso_xaxis = adr("torso_xaxis")
        self.torso_zaxis = adr("torso_zaxis")
        self.hip_axis_pos = adr("hip_axis_pos")
        self.foot_l_pos = adr("foot_l_pos")
        self.foot_r_pos = adr("foot_r_pos")
        self.contact_l = adr("foot_l_contact")
        self.contact_r = adr("foot_r_contact")


def imu_from_sensordata(sd: np.ndarray, lay: SensorLayout) -> tuple[np.ndarray, np.ndarray]:
    """(quat_wxyz[..., 4], gyro[..., 3]) from sensordata rows [..., nsensordata]."""
    return sd[..., lay.quat:lay.quat + 4], sd[..., lay.gyro:lay.gyro + 3]


def servo_from_sensordata(sd: np.ndarray, lay: SensorLayout) -> np.ndarray:
    """Servo positions [..., 5] (rad, JOINTS order) from sensordata rows."""
    return sd[..., lay.pos]


def quantize_rad(pos: np.ndarray) -> np.ndarray:
    """Round angles to the XM430's 4096 ticks per revolution."""
    return np.rint(pos / RAD_PER_TICK) * RAD_PER_TICK     # rint: np.round's 0 decimals, without its wrapper


def perturb_quat(quat: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """quat ⊗ exp(rotvec/2), batched (w, x, y, z); small-angle rotation noise."""
    ang = np.linalg.norm(rotvec, axis=-1, keepdims=True)
    half = 0.5 * ang
    with np.errstate(invalid="ignore", divide="ignore"):
        axis = np.where(ang > 0, rotvec / np.where(ang > 0, ang, 1.0), 0.0)
    dq = np.concatenate([np.cos(half), axis * np.sin(half)], axis=-1)
    w1, x1, y1, z1 = np.moveaxis(quat, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(dq, -1, 0)
    out = np.stack([
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ], axis=-1)
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


class BatchSensors:
    """IMU + servo readings for n robots: the BNO055 model, optional extra noise and latency.

    ``push(rec, step0, ids)`` gives it the physical sensordata of every physics
    step (the BNO055 model needs their history: its output rate and latency);
    ``read(sd, tick, step)`` takes the (n, nsensordata) physical sensordata of
    control tick ``tick`` (physics step ``step``) and returns float32 (quat[n,4],
    gyro[n,3], pos[n,5]) as the firmware receives them. imu: a
    ``pengu_sim.bno055.Bno055`` (None: the ideal IMU, the exact state of the
    last physics step). ``SensorNoise`` applies on top, as extra imperfections
    (its latency is a ring buffer of past readings).
    """

    def __init__(self, layout: SensorLayout, n: int, noise: SensorNoise | None = None,
                 seed: int = 0, streams: np.ndarray | None = None, imu=None, dt_s: float = 0.001) -> None:
        self.lay = layout
        self.n = n
        self.noise = noise or SensorNoise.ideal()
        self.seed = seed
        self.streams = streams if streams is not None else np.arange(n, dtype=np.uint64)
        self._hist: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._imu_cols = np.r_[layout.quat:layout.quat + 4, layout.gyro:layout.gyro + 3]
        if layout.gyro == layout.quat + 4:   # adjacent in sensordata: a slice, no gather
            self._imu_cols = slice(layout.quat, layout.quat + 7)
        self._pos_cols = np.ascontiguousarray(layout.pos, dtype=np.int64)
        self.bno = None
        if imu is not None:
            from pengu_sim.bno055 import Bno055Batch

            self.bno = Bno055Batch(imu, n, dt_s, seed, self.streams)

    def push(self, rec: np.ndarray, step0: int, ids: np.ndarray | None = None) -> None:
        """rec (len(ids), m, nsensordata): the sensordata of physics steps step0 .. step0 + m - 1."""
        if self.bno is None:
            return
        if (ids is not None and isinstance(self._imu_cols, slice) and rec.dtype == np.float64
                and rec.flags.c_contiguous):       # a batch's record: one native call
            self.bno.push_columns(rec, self._imu_cols.start, step0, ids)
        else:
            self.bno.push(rec[:, :, self._imu_cols], step0, ids)

    def fork(self, src: int, dst: np.ndarray) -> None:
        """Give robots dst robot src's history (the runner's shared settle; before any read)."""
        if self._hist:
            raise SimError("BatchSensors.fork after a read: the readings' latency history would differ")
        if self.bno is not None:
            self.bno.fork(src, dst)

    def read_into(self, sd: np.ndarray, tick: int, step: int, ids: np.ndarray, out: tuple) -> None:
        """``read`` for the robots ids alone, written into their rows of out = float32 (quat (n, 4),
        gyro (n, 3), pos (n, 5)); the other rows keep what they held (the batched runner's ended
        rollouts, whose controllers' goals nobody reads). Every reading is a function of its own
        robot's data alone, so the rows of ids are those ``read`` gives, bit for bit; extra noise
        or latency read every robot (``read``)."""
        nz = self.noise
        quat_out, gyro_out, pos_out = out
        if nz.latency_ticks > 0 or nz.quat_noise_rad or nz.gyro_noise_rad_s or nz.pos_noise_rad:
            quat, gyro, pos = self.read(sd, tick, step)
            quat_out[ids], gyro_out[ids], pos_out[ids] = quat[ids], gyro[ids], pos[ids]
            return
        if self.bno is not None:    # one native call (Bno055Batch.read_into), the same values
            self.bno.read_into(step, ids, sd, self._pos_cols, RAD_PER_TICK if nz.quantize else 0.0, out)
            return
        rows = sd[ids]
        quat, gyro = imu_from_sensordata(rows, self.lay)
        pos = servo_from_sensordata(rows, self.lay)
        if nz.quantize:
            pos = quantize_rad(pos)
        quat_out[ids], gyro_out[ids], pos_out[ids] = quat, gyro, pos    # float64 -> float32 as read's astype

    def read(self, sd: np.ndarray, tick: int, step: int | None = None):
        nz = self.noise
        if self.bno is not None:
            if step is None:
                raise SimError("BatchSensors.read: the BNO055 model needs the physics step (step=None)")
            quat, gyro = self.bno.read(step)
        else:
            quat, gyro = imu_from_sensordata(sd, self.lay)
            quat, gyro = quat.copy(), gyro.copy()
        pos = servo_from_sensordata(sd, self.lay).copy()
        if nz.quat_noise_rad or nz.gyro_noise_rad_s or nz.pos_noise_rad:
            g = hash_normal(self.seed, self.streams, tick, 11)
            if nz.quat_noise_rad:
                quat = perturb_quat(quat, nz.quat_noise_rad * g[:, 0:3])
            if nz.gyro_noise_rad_s:
                gyro = gyro + nz.gyro_noise_rad_s * g[:, 3:6]
            if nz.pos_noise_rad:
                pos = pos + nz.pos_noise_rad * g[:, 6:11]
        if nz.quantize:
            pos = quantize_rad(pos)
        cur = (quat.astype(np.float32), gyro.astype(np.float32), pos.astype(np.float32))
        if nz.latency_ticks <= 0:
            return cur
        self._hist.append(cur)
        if len(self._hist) > nz.latency_ticks + 1:
            self._hist.pop(0)
        return self._hist[0]


# -- one robot, stepped at the control rate (SITL) ----------------------------------------------

@dataclass
class Readings:
    """One sample of everything the firmware can read from the robot (SI units)."""

    t_s: float
    quat_wxyz: np.ndarray       # world-from-torso, (4,)
    gyro_rad_s: np.ndarray      # torso frame, (3,)
    pos_rad: np.ndarray         # servo Present Position, JOINTS order, (5,)
    vel_rad_s: np.ndarray       # servo Present Velocity, (5,)
    torque_nm: np.ndarray       # servo output torque, (5,)
    current_a: np.ndarray       # servo Present Current, (5,)
    voltage_v: float            # Present Input Voltage (battery)
    temperature_c: np.ndarray   # Present Temperature, (5,)


class SimRobot:
    """One simulated Pengu in its scene, stepped one control period at a time.

    config: "C1".."C6" or a Config; mu: floor friction. control_rate_hz: the
    firmware's rate (``pengu._shim.CONTROL_RATE_HZ`` when None and the shim
    is built, else 100). imu: the IMU model (default the BNO055 of
    ``pengu_sim.bno055``; None = the ideal IMU). noise: extra SensorNoise (None =
    none). stream: the noise stream (the runner uses a hash of the row's inputs;
    the same stream and seed give the same IMU as the runner's row).
    """

    def __init__(self, config="C6", mu: float = 0.5, *, control_rate_hz: float | None = None,
                 noise: SensorNoise | None = None, seed: int = 0, model=None, imu="bno055",
                 stream: int = 0) -> None:
        import mujoco

        from pengu_sim.model import build_model, reset_neutral

        if control_rate_hz is None:
            control_rate_hz = default_control_rate_hz()
        self.model = model if model is not None else build_model(config, mu)
        self.data = mujoco.MjData(self.model)
        self.control_rate_hz = float(control_rate_hz)
        self.substeps = max(1, int(round(1.0 / (self.control_rate_hz * self.model.opt.timestep))))
        self.layout = SensorLayout(self.model)
        if isinstance(imu, str) and imu == "bno055":
            from pengu_sim.bno055 import Bno055

            imu = Bno055()
        self.imu = imu
        self._noise, self._seed, self._stream = noise, seed, stream
        self._sensors = self._new_sensors()
        self._gain = self.model.actuator_gainprm[:, 0].copy()
        self._bias = self.model.actuator_biasprm[:, :3].copy()
        self._tick = 0
        self._mujoco = mujoco
        reset_neutral(self.model, self.data)
        self._sensors.push(self.data.sensordata[None, None, :], 0)
        self.torque = np.ones(5, dtype=bool)

    def _new_sensors(self) -> BatchSensors:
        return BatchSensors(self.layout, 1, self._noise, self._seed, np.array([self._stream], dtype=np.uint64),
                            imu=self.imu, dt_s=float(self.model.opt.timestep))

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def reset(self) -> None:
        from pengu_sim.model import reset_neutral

        reset_neutral(self.model, self.data)
        self._tick = 0
        self._sensors = self._new_sensors()
        self._sensors.push(self.data.sensordata[None, None, :], 0)
        self.set_torque(np.ones(5, dtype=bool))

    def set_torque(self, mask) -> None:
        """Torque enable per servo (JOINTS order); a disabled servo is limp (damping only)."""
        mask = np.asarray(mask, dtype=bool).reshape(5)
        self.torque = mask
        self.model.actuator_gainprm[:, 0] = np.where(mask, self._gain, 0.0)
        self.model.actuator_biasprm[:, :3] = np.where(mask[:, None], self._bias, 0.0)

    def step(self, goals_rad) -> None:
        """Apply the 5 goals (rad, JOINTS order) and advance one control period."""
        goals = np.asarray(goals_rad, dtype=np.float64).reshape(5)
        lo, hi = self.model.actuator_ctrlrange[:, 0], self.model.actuator_ctrlrange[:, 1]
        self.data.ctrl[:] = np.clip(goals, lo, hi)
        if self.imu is None:
            self._mujoco.mj_step(self.model, self.data, nstep=self.substeps)
        else:   # the IMU model needs every physics step's state (as the runner records them)
            rec = np.empty((1, self.substeps, self.data.sensordata.size))
            for i in range(self.substeps):
                self._mujoco.mj_step(self.model, self.data)
                rec[0, i] = self.data.sensordata
            self._sensors.push(rec, self._tick * self.substeps)
        self._tick += 1

    def read_sensors(self) -> Readings:
        """The readings after the last step: as with mj_step (and the batched runner),
        sensordata were computed at the start of the last 1 ms substep."""
        sd = self.data.sensordata[None, :]
        quat, gyro, pos = self._sensors.read(sd, self._tick, self._tick * self.substeps)
        lay = self.layout
        torque = self.data.sensordata[lay.frc].copy()
        return Readings(
            t_s=self.time_s,
            quat_wxyz=quat[0].astype(np.float64),
            gyro_rad_s=gyro[0].astype(np.float64),
            pos_rad=pos[0].astype(np.float64),
            vel_rad_s=self.data.sensordata[lay.vel].copy(),
            torque_nm=torque,
            current_a=torque / TORQUE_CONSTANT_NM_A,
            voltage_v=BATTERY_V,
            temperature_c=np.full(5, SERVO_TEMPERATURE_C),
        )

    def body_positions(self) -> dict[str, tuple]:
        """{body: (xpos, xipos, mass)} in the world frame (virtual markers)."""
        from pengu_sim.model import segment_positions

        return segment_positions(self.model, self.data)

    def com_m(self) -> np.ndarray:
        """Whole-robot COM (world, m)."""
        return self.data.subtree_com[self.model.body("hip_axis").id].copy()


def default_control_rate_hz() -> float:
    """The firmware's control rate (protocol/robot.toml [control])."""
    from pengu.constants import CONTROL_RATE_HZ

    return float(CONTROL_RATE_HZ)
