"""ControllerBatch: the simulation's entry point (docs/ARCHITECTURE.md, "Shim API used by the simulation")."""
import time

import numpy as np
import pytest

from fw_helpers import DEG, DT, F_FALL, FAULT, IDLE, OUT_OF_RANGE, STANDING, WALKING, quat_roll_pitch, shim


def gait_arrays(n, **over):
    base = dict(gait=np.zeros(n, np.uint8), freq_hz=np.full(n, 1.6, np.float32),
                hip_phase_rad=np.full(n, 40 * DEG, np.float32), leg_amp_rad=np.full(n, 100 * DEG, np.float32),
                hip_amp_rad=np.full(n, 20 * DEG, np.float32), hip_offset_rad=np.full(n, 30 * DEG, np.float32),
                torso_amp_rad=np.full(n, 10 * DEG, np.float32), torso_phase_rad=np.full(n, 45 * DEG, np.float32),
                ramp_s=np.full(n, 1.0, np.float32))
    base.update(over)
    return base


def sensors(n):
    q = np.zeros((n, 4), np.float32)
    q[:, 0] = 1
    return q, np.zeros((n, 3), np.float32), np.zeros((n, 5), np.float32), np.zeros((n, 5), np.float32)


def test_api_shapes_and_dtypes():
    n = 7
    b = shim.ControllerBatch(n)
    assert len(b) == n
    assert isinstance(shim.CONTROL_RATE_HZ, int) and shim.CONTROL_RATE_HZ == 100
    r = b.set_gait(**gait_arrays(n))
    assert r.dtype == np.uint8 and r.shape == (n,) and not r.any()
    assert b.state.dtype == np.uint8 and (b.state == IDLE).all()
    assert b.vel_clip_count.dtype == np.uint32 and b.fault_flags.dtype == np.uint16
    b.start()
    q, w, p, g = sensors(n)
    b.tick(0.0, q, w, p, g)
    assert (b.state == STANDING).all()


def test_set_gait_reports_nack_per_instance():
    n = 4
    a = gait_arrays(n)
    a["freq_hz"][1] = 3.0      # schema range
    a["torso_amp_rad"][2] = 0.51  # firmware's own range (torso +-0.5 rad; schema allows 0.5236)
    a["gait"][3] = 1
    r = shim.ControllerBatch(n).set_gait(**a)
    assert list(r) == [0, OUT_OF_RANGE, OUT_OF_RANGE, 0]


def test_goal_out_must_be_writable_float32():
    n = 3
    b = shim.ControllerBatch(n)
    q, w, p, g = sensors(n)
    with pytest.raises(TypeError):
        b.tick(0.0, q, w, p, np.zeros((n, 5), np.float64))
    with pytest.raises((TypeError, ValueError)):
        b.tick(0.0, q, w, p, np.zeros((n + 1, 5), np.float32))


def run_batch(b, n, seconds, roll=None):
    """Perfect servos on level hips: the IMU sees the torso joint's roll (plus roll(t) when given)."""
    q, w, p, g = sensors(n)
    hist = []
    for k in range(int(seconds / DT)):
        extra = np.zeros(n) if roll is None else roll(k * DT)
        q[:] = np.array([quat_roll_pitch(float(p[i, 0]) + float(extra[i])) for i in range(n)], np.float32)
        b.tick(k * DT, q, w, p, g)
        p[:] = g  # perfect servos
        hist.append(g.copy())
    return np.array(hist)


def test_batch_matches_single_controllers_and_rows_are_independent():
    n = 5
    a = gait_arrays(n, freq_hz=np.linspace(1.2, 2.0, n).astype(np.float32),
                    hip_phase_rad=np.linspace(0, 6, n).astype(np.float32), gait=np.array([0, 1, 0, 1, 0], np.uint8))
    b = shim.ControllerBatch(n)
    b.set_gait(**a)
    b.start()
    hist = run_batch(b, n, 3.0)
    for i in (0, 3):
        c = shim.Controller()
        c.set_gait(**{k: (int(v[i]) if k == "gait" else float(v[i])) for k, v in a.items()})
        c.command(5)
        pos = [0.0] * 5
        for k in range(hist.shape[0]):
            out = c.tick(k * DT, quat_roll_pitch(pos[0]), [0, 0, 0], pos)
            pos = out["goal_rad"]
            np.testing.assert_allclose(pos, hist[k, i], atol=1e-6)
    # the same gait alone in a batch of one gives the same row
    one = shim.ControllerBatch(1)
    one.set_gait(**{k: v[2:3] for k, v in a.items()})
    one.start()
    np.testing.assert_array_equal(run_batch(one, 1, 3.0)[:, 0], hist[:, 2])
    assert (b.state == WALKING).all()


def test_fall_in_one_instance_only():
    n = 3
    b = shim.ControllerBatch(n)
    b.set_gait(**gait_arrays(n))
    b.start()
    run_batch(b, n, 2.0, roll=lambda t: [0.0, 60 * DEG if t > 1.5 else 0.0, 0.0])
    assert list(b.state) == [WALKING, FAULT, WALKING]
    assert b.fault_flags[1] & F_FALL and not b.fault_flags[0]
    assert list(b.torque_mask) == [0x1F, 0, 0x1F]


def test_velocity_clips_counted_per_instance():
    n = 2
    b = shim.ControllerBatch(n)
    b.set_gait(**gait_arrays(n, leg_amp_rad=np.array([20 * DEG, 130 * DEG], np.float32),
                             hip_amp_rad=np.array([12 * DEG, 12 * DEG], np.float32)))
    b.start()
    hist = run_batch(b, n, 4.0)
    clips = b.vel_clip_count
    assert clips[0] == 0 and clips[1] > 50
    assert np.max(np.abs(np.diff(hist[:, 1], axis=0))) <= shim.DEFAULT_VEL_LIMIT_RAD_S * DT * (1 + 1e-5)


def test_batch_tick_is_cheap():
    n = 20000
    b = shim.ControllerBatch(n)
    b.set_gait(**gait_arrays(n))
    b.start()
    q, w, p, g = sensors(n)
    ticks = 50
    t0 = time.perf_counter()
    for k in range(ticks):
        b.tick(k * DT, q, w, p, g)
    ns = (time.perf_counter() - t0) / (ticks * n) * 1e9
    print(f"ControllerBatch.tick: {ns:.0f} ns per instance-tick")
    assert ns < 2000  # the sweep's MuJoCo step is ~10 us per controller tick
