"""The BNO055 model: output rate, quantisation, latency, determinism, noise statistics."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pengu_sim.bno055 import Bno055, Bno055Batch
from pengu_sim.seeded import stream_ids

QUIET = dict(orientation_noise_deg=0.0, gyro_noise_density_deg_s_rthz=0.0)


def _roll_samples(angles_rad, gyro_x=None):
    """(n, m, 7) physical samples: rotations about x by angles (n, m), gyro x."""
    a = np.asarray(angles_rad, float)
    out = np.zeros(a.shape + (7,))
    out[..., 0] = np.cos(a / 2)
    out[..., 1] = np.sin(a / 2)
    out[..., 4] = a if gyro_x is None else gyro_x
    return out


def _roll_of(quat):
    return 2.0 * np.arctan2(quat[:, 1], quat[:, 0])


def _feed(imu, n, steps, angle_of_step, streams=None, read_every=1, seed=0):
    """Push one sample per physics step, read every read_every steps; returns (read steps, roll (k, n))."""
    b = Bno055Batch(imu, n, 0.001, seed, streams)
    reads, rolls = [], []
    for s in range(steps):
        if s % read_every == 0 and s > 0:
            q, _ = b.read(s)
            reads.append(s)
            rolls.append(_roll_of(q))
        b.push(_roll_samples(np.full((n, 1), angle_of_step(s))), s)
    return np.array(reads), np.array(rolls), b


def test_a_new_sample_every_10_ms():
    imu = Bno055(quat_lsb=0.0, **QUIET)
    reads, rolls, b = _feed(imu, 4, 400, lambda s: 1e-3 * s, streams=np.arange(4, dtype=np.uint64))
    assert b.period == 10
    for i in range(4):
        changes = np.flatnonzero(np.diff(rolls[:, i]) != 0) + 1
        assert np.all(np.diff(reads[changes]) == 10)               # read every 1 ms: a change every 10 ms
        assert np.all((reads[changes] - b.phase[i]) % 10 == 0)            # at the chip's own output instants
    # read at the firmware's 100 Hz: every read is a new sample
    reads, rolls, _ = _feed(imu, 4, 400, lambda s: 1e-3 * s, read_every=10)
    assert np.all(np.diff(rolls, axis=0) > 0)


def test_quantisation():
    imu = Bno055(**QUIET)
    b = Bno055Batch(imu, 3, 0.001)
    rng = np.random.default_rng(1)
    ang = rng.uniform(-0.5, 0.5, (3, 40))
    samples = _roll_samples(ang, gyro_x=rng.uniform(-3, 3, (3, 40)))
    b.push(samples, 0)
    q, g = b.read(39)
    lsb_q = 2.0 ** -14
    np.testing.assert_allclose(q / lsb_q, np.round(q / lsb_q), atol=1e-9)
    src = b.phase + 10 * ((39 - b.phase) // 10) - 8                 # the physical step it reports
    assert np.abs(q - samples[np.arange(3), src, 0:4]).max() <= lsb_q / 2 + 1e-15   # that sample, rounded
    lsb_g = math.radians(1.0 / 16.0)
    np.testing.assert_allclose(g / lsb_g, np.round(g / lsb_g), atol=1e-9)


def test_latency_is_a_lag_in_the_step_response():
    """A 10° roll step at t = 1 s, read every 1 ms: each robot sees it 8..17 ms late, by its clock phase."""
    n = 60
    imu = Bno055(**QUIET)
    reads, rolls, b = _feed(imu, n, 1100, lambda s: math.radians(10.0) * (s >= 1000), streams=stream_ids(np.arange(n)))
    seen = np.argmax(rolls > math.radians(5.0), axis=0)
    lag_ms = reads[seen] - 1000
    assert b.delay == 8                                             # 7.5 ms fusion + 0.5 ms I2C read
    assert lag_ms.min() >= 8 and lag_ms.max() <= 17
    np.testing.assert_array_equal(lag_ms, 8 + (b.phase - 8 - 1000) % 10)
    assert len(set(lag_ms.tolist())) >= 8                           # the seeded phases spread over the hold
    assert 11.0 < lag_ms.mean() < 14.0                              # 12.5 ms on average
    # a 1 kHz output without fusion delay is the ideal reading: the state of the last 1 ms step
    fast = Bno055(output_rate_hz=1000.0, fusion_delay_s=0.0, i2c_read_s=0.0, **QUIET)
    reads, rolls, b = _feed(fast, 1, 1100, lambda s: math.radians(10.0) * (s >= 1000))
    assert reads[np.argmax(rolls[:, 0] > 0.05)] - 1000 == 1


def test_deterministic_and_batch_independent():
    imu = Bno055()
    streams = stream_ids(np.array([1.35, 1.6, 2.0]), np.array([0.0, 40.0, 90.0]))
    ang = np.linspace(0, 0.3, 200)

    def run(st, seed=0):
        b = Bno055Batch(imu, len(st), 0.001, seed, st)
        b.push(_roll_samples(np.broadcast_to(ang, (len(st), 200))), 0)
        return b.read(199)

    q3, g3 = run(streams)
    q1, g1 = run(streams[1:2])
    np.testing.assert_array_equal(q3[1], q1[0])
    np.testing.assert_array_equal(g3[1], g1[0])
    np.testing.assert_array_equal(run(streams)[0], q3)
    assert not np.array_equal(run(streams, seed=1)[1], g3)


def test_noise_statistics():
    """Static IMU: gyro noise 0.014 deg/s/√Hz · √32 Hz = 0.079 deg/s RMS, orientation 0.07°, zero mean,
    white between output samples and constant within one."""
    n, steps = 40, 3000
    imu = Bno055(quat_lsb=0.0, gyro_lsb_deg_s=0.0)
    b = Bno055Batch(imu, n, 0.001, 5, np.arange(n, dtype=np.uint64))
    b.push(_roll_samples(np.zeros((n, 1)), gyro_x=np.zeros((n, 1))), 0)
    gs, angs = [], []
    for s in range(10, steps, 10):
        b.push(_roll_samples(np.zeros((n, 10)), gyro_x=np.zeros((n, 10))), s - 10)
        q, g = b.read(s)
        same = (s + 1 - b.phase) % 10 != 0                             # no new output sample at s + 1
        np.testing.assert_array_equal(g[same], b.read(s + 1)[1][same])
        gs.append(g)
        angs.append(2.0 * q[:, 1:4] / q[:, 0:1])                     # small-angle rotation vector
    g3 = np.degrees(np.array(gs))                                    # (reads, n, 3)
    a3 = np.degrees(np.array(angs))
    assert imu.gyro_noise_deg_s == pytest.approx(0.014 * math.sqrt(32.0))
    np.testing.assert_allclose(g3.reshape(-1, 3).std(axis=0), imu.gyro_noise_deg_s, rtol=0.05)
    np.testing.assert_allclose(a3.reshape(-1, 3).std(axis=0), 0.07, rtol=0.05)
    assert np.abs(g3.mean(axis=(0, 1))).max() < 0.01 and np.abs(a3.mean(axis=(0, 1))).max() < 0.01
    lag1 = np.corrcoef(g3[:-1, :, 0].ravel(), g3[1:, :, 0].ravel())[0, 1]
    assert abs(lag1) < 0.05                                          # white from one output sample to the next


def test_bad_parameters():
    with pytest.raises(ValueError, match="output_rate_hz"):
        Bno055(output_rate_hz=0.0)
    with pytest.raises(ValueError, match="phase_s"):
        Bno055(phase_s=0.02)


def test_the_noise_drawn_in_blocks_is_the_noise_of_one_draw_per_read():
    """Bno055Batch draws NOISE_BLOCK output samples of noise at once per robot: the same
    numbers, bit for bit, as one hash_normal draw per read, whichever robots are read."""
    from pengu_sim.bno055 import _NOISE_SALT, NOISE_BLOCK, Bno055, Bno055Batch
    from pengu_sim.seeded import hash_normal

    b = Bno055Batch(Bno055(), 7, 0.001, seed=3, streams=np.arange(7, dtype=np.uint64) * 977)
    for step in range(0, 30 * NOISE_BLOCK, 10):
        ids = np.arange(7) if step % 30 else np.array([1, 4, 6])
        j = np.maximum(np.floor_divide(step - b.phase[ids], b.period), 0)
        assert np.array_equal(b._noise_of(ids, j), hash_normal(b.seed ^ _NOISE_SALT, b.streams[ids], j, 6)), step


@pytest.mark.parametrize("imu", [Bno055(), Bno055(**QUIET), Bno055(quat_lsb=0.0, gyro_lsb_deg_s=0.0),
                                 Bno055(gyro_noise_density_deg_s_rthz=0.0), Bno055(orientation_noise_deg=0.0)],
                         ids=["default", "quiet", "unquantised", "orientation-noise-only", "gyro-noise-only"])
def test_read_into_is_read_bit_for_bit(imu):
    """Bno055Batch.read_into (one native call) writes exactly what read gives, cast to float32 as
    numpy casts it, with the servo positions of the same rows (rounded or not), for any subset of
    robots, across the noise blocks' refills and the ring's wrap; other rows are left as they were."""
    n, ns = 9, 12
    rng = np.random.default_rng(5)
    b = Bno055Batch(imu, n, 0.001, seed=11, streams=np.arange(n, dtype=np.uint64) * 31 + 7)
    pos_cols = np.array([3, 9, 4, 11, 7], dtype=np.int64)
    out = (np.zeros((n, 4), np.float32), np.zeros((n, 3), np.float32), np.zeros((n, 5), np.float32))
    for tick in range(400):
        ids = np.flatnonzero(rng.random(n) < (0.3 if tick % 7 else 1.0))
        q = rng.standard_normal((ids.size, 10, 4))
        q /= np.linalg.norm(q, axis=2, keepdims=True)
        samples = np.concatenate([q, 3.0 * rng.standard_normal((ids.size, 10, 3))], axis=2)
        b.push(samples, tick * 10, ids)
        if tick < 2 or ids.size == 0:
            continue
        sd = rng.standard_normal((n, ns))
        lsb = 2 * math.pi / 4096 if tick % 2 else 0.0
        before = [o.copy() for o in out]
        b.read_into(tick * 10 + 3, ids, sd, pos_cols, lsb, out)
        quat, gyro = b.read(tick * 10 + 3, ids)
        pos = sd[ids][:, pos_cols]
        if lsb:
            pos = np.rint(pos / lsb) * lsb
        for o, want in zip(out, (quat, gyro, pos)):
            assert o[ids].view(np.uint32).tolist() == want.astype(np.float32).view(np.uint32).tolist(), tick
        rest = np.setdiff1d(np.arange(n), ids)
        for o, old in zip(out, before):
            assert np.array_equal(o[rest], old[rest])


def test_push_columns_is_push():
    """Bno055Batch.push_columns (one native call on a batch's record) fills the ring as push does,
    first samples, the ring's wrap and records longer than the ring included."""
    n, ns, col0 = 6, 15, 4
    rng = np.random.default_rng(2)
    a, b = (Bno055Batch(Bno055(), n, 0.001, seed=1) for _ in range(2))
    step = 0
    for tick in range(60):
        ids = np.flatnonzero(rng.random(n) < 0.6)
        m = 40 if tick == 30 else 10                 # once longer than the ring
        rec = rng.standard_normal((ids.size, m, ns))
        a.push(rec[:, :, col0:col0 + 7], step, ids)
        b.push_columns(rec, col0, step, ids)
        step += m
        assert np.array_equal(a.first, b.first) and a.buf.tobytes() == b.buf.tobytes(), tick
