"""The torso IMU as the firmware reads it: a Bosch BNO055 in IMU fusion mode over I2C.

    from pengu_sim.bno055 import Bno055, Bno055Batch
    imu = Bno055Batch(Bno055(), n, dt_s=0.001, seed=0, streams=streams)
    imu.push(samples, step0, ids)       # physical (quat wxyz, gyro) at physics steps step0..
    quat, gyro = imu.read(step_now)     # the registers the firmware reads at that step

The firmware (firmware/src/arduino/bno055_imu.cpp) runs the chip in
OPERATION_MODE_IMUPLUS (accelerometer + gyro fusion) and reads the quaternion
and the gyro registers once per 10 ms control tick over 400 kHz I2C. What the
chip delivers, from the Bosch BNO055 data sheet (BST-BNO055-DS000-14):

- Output rate: in IMU mode the fusion algorithm is called, and its data output,
  at 100 Hz (Table 3-14). The output registers change at instants
  u_j = φ + j·10 ms of the chip's own clock; the firmware's tick reads the
  latest one. The two 100 Hz clocks are not synchronised, so the phase φ is
  arbitrary: drawn per rollout (whole physics steps, 0..9 ms, from the
  rollout's seed and stream), constant over it — two crystals drift by
  ~1e-4, about 1 ms in a 13 s rollout. The age of what the tick reads thus
  grows by the hold time, 0..9 ms, depending on the rollout.
- Latency before an output instant (``fusion_delay_s`` + ``i2c_read_s`` = 8 ms):
  the data sheet gives no latency figure, so it is built from its parts:
  the gyro's digital low-pass filter, 32 Hz bandwidth in the fusion modes
  (Table 3-4), has a group delay of about 1/(2π·32 Hz) = 5 ms; the fusion
  computation on the chip's Cortex-M0+ is taken as a quarter of its 10 ms
  frame, 2.5 ms (no published figure); reading 8 quaternion + 6 gyro bytes at
  400 kHz takes ~0.5 ms (firmware/README.md). Total 8 ms, so the firmware
  sees the state of 8..17 ms ago (12.5 ms on average) instead of the ideal
  reading's 1 ms. An estimate with stated parts: sweep ``fusion_delay_s`` to
  see how much a result depends on it.
- Quantisation: the quaternion registers are signed 16-bit with
  1 = 2^14 LSB (Table 3-31); the Adafruit library divides by 2^14 and does
  not renormalise, so neither does this model. The gyro registers hold
  1 deg/s = 16 LSB (Table 3-22).
- Gyro noise: 0.014 deg/s/√Hz noise density (data sheet, gyroscope
  characteristics; the BMI055-class gyro inside), over the 32 Hz filter
  bandwidth: 0.014·√32 = 0.079 deg/s RMS per output sample, white.
- Orientation noise: the data sheet gives no figure for the fused output. In
  IMU mode roll and pitch are held by the accelerometer (150 µg/√Hz over its
  62.5 Hz bandwidth, Table 3-4: 1.2 mg, 0.068° of tilt) and smoothed by the
  gyro; the fusion filters this further, so 0.07° per axis, white per output
  sample, is an upper bound. Not modelled: the fusion's dynamic tilt error
  under linear acceleration, gyro bias (the fusion compensates it), heading
  drift (the controller does not use the heading).

Noise is drawn from the counter-based hash of ``pengu_sim.sensors`` keyed by
(seed, stream, output sample j): reading the same sample twice gives the
same value, and a rollout's IMU never depends on the other rollouts of its
batch.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from pengu.errors import InvalidValue

_NOISE_SALT = 0xB0055            # separates the IMU's noise from SensorNoise's
_PHASE_SALT = 0xB0055C10C
NOISE_BLOCK = 128                 # output samples of noise drawn at once per robot (Bno055Batch)
#: the product quat ⊗ (1, h)'s terms (Bno055Batch.read): term i of component k is column
#: _QUAT_TERMS[i, k] = 6 a + b of quat_a * (h, -h)_b
_QUAT_TERMS = np.array([[9, 0, 1, 2],        # -x hx, +w hx, +w hy, +w hz
                        [16, 14, 11, 7],     # -y hy, +y hz, -x hz, +x hy
                        [23, 22, 18, 15]])   # -z hz, -z hy, +z hx, -y hx


@dataclass(frozen=True)
class Bno055:
    """BNO055 parameters (module doc for every number's basis)."""

    output_rate_hz: float = 100.0
    fusion_delay_s: float = 0.0075
    i2c_read_s: float = 0.0005
    quat_lsb: float = 2.0 ** -14
    gyro_lsb_deg_s: float = 1.0 / 16.0
    gyro_noise_density_deg_s_rthz: float = 0.014
    gyro_bandwidth_hz: float = 32.0
    orientation_noise_deg: float = 0.07
    #: None: the phase of the chip's output clock is drawn per rollout; else this (s, < the period)
    phase_s: float | None = None

    def __post_init__(self) -> None:
        if not 1.0 <= self.output_rate_hz <= 1000.0:
            raise InvalidValue(f"output_rate_hz {self.output_rate_hz} outside 1..1000")
        if self.fusion_delay_s < 0 or self.i2c_read_s < 0:
            raise InvalidValue(f"fusion_delay_s {self.fusion_delay_s} and i2c_read_s {self.i2c_read_s} must be >= 0")
        if self.phase_s is not None and not 0.0 <= self.phase_s < 1.0 / self.output_rate_hz:
            raise InvalidValue(f"phase_s {self.phase_s} outside 0..{1.0 / self.output_rate_hz}")

    @property
    def gyro_noise_deg_s(self) -> float:
        """RMS gyro noise per output sample (deg/s)."""
        return self.gyro_noise_density_deg_s_rthz * math.sqrt(self.gyro_bandwidth_hz)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["gyro_noise_deg_s"] = self.gyro_noise_deg_s
        return d


class Bno055Batch:
    """The BNO055 output registers of n robots, fed with their physical IMU every physics step.

    ``push`` stores the physical samples (quat wxyz + body gyro, 7 values) of
    physics steps step0, step0+1, ...; ``read(step_now)`` returns what a read
    at that step gets (float64; the caller converts to the firmware's float32).
    A ring of the last delay + period + 2 steps is kept.
    """

    def __init__(self, imu: Bno055, n: int, dt_s: float, seed: int = 0, streams: np.ndarray | None = None):
        from pengu_sim.seeded import splitmix64

        self.imu = imu
        self.n = n
        self.seed = int(seed)
        self.streams = (np.arange(n, dtype=np.uint64) if streams is None
                        else np.asarray(streams, dtype=np.uint64))
        self.period = max(1, int(round(1.0 / (imu.output_rate_hz * dt_s))))
        self.delay = max(1, int(round((imu.fusion_delay_s + imu.i2c_read_s) / dt_s)))
        if imu.phase_s is None:
            with np.errstate(over="ignore"):
                h = splitmix64(self.streams ^ splitmix64(np.uint64(self.seed & 0xFFFFFFFFFFFFFFFF)
                                                           + np.uint64(_PHASE_SALT)))
            self.phase = (h % np.uint64(self.period)).astype(np.int64)
        else:
            self.phase = np.full(n, int(round(imu.phase_s / dt_s)) % self.period, dtype=np.int64)
        self.size = self.delay + self.period + 2
        self.buf = np.zeros((n, self.size, 7))
        self.first = np.full(n, -1, dtype=np.int64)      # first pushed step per robot (-1: none yet)
        self._rows = np.arange(n)
        # the noise of NOISE_BLOCK output samples, drawn at once per robot (the
        # same numbers as one draw per read: hash_normal is elementwise)
        self._noise = np.zeros((n, NOISE_BLOCK, 6))
        self._noise_j0 = np.full(n, -1, dtype=np.int64)
        self._gyro_sigma = math.radians(imu.gyro_noise_deg_s)
        self._quat_sigma = math.radians(imu.orientation_noise_deg)

    def push(self, samples: np.ndarray, step0: int, ids: np.ndarray | None = None) -> None:
        """samples (len(ids), m, 7): physical quat + gyro of physics steps step0 .. step0 + m - 1."""
        ids = self._rows if ids is None else np.asarray(ids)
        m = samples.shape[1]
        if m > self.size:
            samples, step0, m = samples[:, -self.size:], step0 + m - self.size, self.size
        new = self.first[ids] < 0
        if new.any():                     # a robot's first sample also stands for its past
            self.buf[ids[new]] = samples[new, :1]
            self.first[ids[new]] = step0
        a = step0 % self.size                # the ring's slots a .. a + m - 1, in at most two runs
        k = min(m, self.size - a)
        self.buf[ids, a:a + k] = samples[:, :k]
        if k < m:
            self.buf[ids, :m - k] = samples[:, k:]

    def push_columns(self, rec: np.ndarray, col0: int, step0: int, ids: np.ndarray) -> None:
        """``push`` of the samples rec[:, :, col0:col0 + 7] (rec (len(ids), m, k) float64, C-contiguous:
        a batch's record) in one native call (pengu._shim.bno055_push: the same copies)."""
        from pengu import _shim

        _shim.bno055_push(rec, int(step0), np.ascontiguousarray(ids, dtype=np.int64), int(col0), self.buf, self.first)

    def fork(self, src: int, dst: np.ndarray) -> None:
        """Copy robot src's pushed samples into robots dst (their physics was the same)."""
        self.buf[dst] = self.buf[src]
        self.first[dst] = self.first[src]

    def _noise_of(self, ids: np.ndarray, j: np.ndarray) -> np.ndarray:
        """(len(ids), 6) standard normals of output sample j of each robot (quat 3, gyro 3)."""
        j0 = self._noise_j0[ids]
        off = j - j0
        miss = (j0 < 0) | (off < 0) | (off >= NOISE_BLOCK)
        if miss.any():
            from pengu_sim.seeded import hash_normal

            r, start = ids[miss], j[miss]
            jj = (start[:, None] + np.arange(NOISE_BLOCK)[None, :]).ravel()
            g = hash_normal(self.seed ^ _NOISE_SALT, np.repeat(self.streams[r], NOISE_BLOCK), jj, 6)
            self._noise[r] = g.reshape(r.size, NOISE_BLOCK, 6)
            self._noise_j0[r] = start
            off = j - self._noise_j0[ids]
        return self._noise[ids, off]

    def read_into(self, step_now: int, ids: np.ndarray, sd: np.ndarray, pos_cols: np.ndarray, pos_lsb_rad: float,
                  out: tuple) -> None:
        """``read`` for the robots ids with their servo positions sd[ids][:, pos_cols] (rounded to
        multiples of pos_lsb_rad unless 0), written into their rows of out = float32 (quat (n, 4),
        gyro (n, 3), pos (n, 5)): the values ``read`` gives, cast as numpy casts them, bit for bit
        (pengu._shim.bno055_read does the arithmetic in one call: a tick's dozens of small numpy
        calls were most of its Python)."""
        from pengu import _shim

        ids = np.ascontiguousarray(ids, dtype=np.int64)
        imu = self.imu
        gyro_lsb = math.radians(imu.gyro_lsb_deg_s) if imu.gyro_lsb_deg_s else 0.0

        def call() -> int:
            return _shim.bno055_read(step_now, ids, self.phase, self.first, self.buf, self.period, self.delay,
                                     self._noise, self._noise_j0, self._quat_sigma, self._gyro_sigma,
                                     float(imu.quat_lsb), gyro_lsb, sd, pos_cols, pos_lsb_rad, *out)

        if call():      # some noise blocks do not hold their sample yet: draw them (as read does), then read
            j = np.floor_divide(step_now - self.phase[ids], self.period)
            self._noise_of(ids, np.maximum(j, 0))
            if call():
                raise AssertionError("bno055_read: noise blocks still missing after the draw")

    def read(self, step_now: int, ids: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(quat (k, 4), gyro (k, 3)) the firmware reads at physics step step_now (k = len(ids))."""
        ids = self._rows if ids is None else np.asarray(ids)
        phase = self.phase[ids]
        j = np.floor_divide(step_now - phase, self.period)         # latest output sample
        src = np.maximum(phase + j * self.period - self.delay, self.first[ids])
        raw = self.buf[ids, src % self.size]
        quat, gyro = raw[:, 0:4], raw[:, 4:7]
        imu = self.imu
        if self._quat_sigma or self._gyro_sigma:
            g = self._noise_of(ids, np.maximum(j, 0))
            if self._quat_sigma:   # quat ⊗ a small rotation (half-angle vector h), exact to O(angle³)
                h = (0.5 * self._quat_sigma) * g[:, 0:3]
                c = 1.0 / np.sqrt(1.0 + (h * h).sum(axis=1))
                # (w - x hx - y hy - z hz, x + w hx + y hz - z hy, y + w hy - x hz + z hx,
                #  z + w hz + x hy - y hx), each left to right: every product quat_a * (±h_b) at once,
                # then the three terms of all four components a column each (a - p is a + (-p), exactly)
                prod = (quat[:, :, None] * np.concatenate([h, -h], axis=1)[:, None, :]).reshape(-1, 24)
                t = prod[:, _QUAT_TERMS]
                quat = c[:, None] * (((quat + t[:, 0]) + t[:, 1]) + t[:, 2])
            if self._gyro_sigma:
                gyro = gyro + self._gyro_sigma * g[:, 3:6]
        if imu.quat_lsb:
            quat = np.rint(quat / imu.quat_lsb) * imu.quat_lsb     # rint: np.round's 0 decimals, no wrapper
        if imu.gyro_lsb_deg_s:
            lsb = math.radians(imu.gyro_lsb_deg_s)
            gyro = np.rint(gyro / lsb) * lsb
        return quat, gyro
