"""Simulated sensors and the one-robot SimRobot API (used by SITL)."""
from __future__ import annotations

import numpy as np
import pytest

from pengu_sim.model import NEUTRAL_GOALS_RAD
from pengu_sim.seeded import hash_normal, stream_ids
from pengu_sim.sensors import RAD_PER_TICK, SensorNoise, SimRobot, quantize_rad


def test_simrobot_stands_and_reads():
    robot = SimRobot("C6", 0.1, control_rate_hz=100)
    r0 = robot.read_sensors()
    assert r0.quat_wxyz.shape == (4,) and abs(np.linalg.norm(r0.quat_wxyz) - 1) < 1e-6
    assert np.allclose(r0.pos_rad, NEUTRAL_GOALS_RAD, atol=RAD_PER_TICK)
    for _ in range(100):
        robot.step(NEUTRAL_GOALS_RAD)
    r1 = robot.read_sensors()
    assert abs(robot.time_s - 1.0) < 1e-9 and abs(r1.t_s - 1.0) < 1e-9
    assert robot.com_m()[2] > 0.18
    assert np.all(np.isfinite(r1.current_a))
    assert "torso" in robot.body_positions()


def test_torque_off_goes_limp():
    robot = SimRobot("C1", 0.5, control_rate_hz=100)
    robot.set_torque([False] * 5)
    goals = np.array(NEUTRAL_GOALS_RAD)
    goals[3] = 1.0
    for _ in range(20):
        robot.step(goals)
    assert abs(robot.read_sensors().pos_rad[3] - 1.0) > 0.5   # it did not follow
    robot.set_torque([True] * 5)
    for _ in range(50):
        robot.step(goals)
    assert abs(robot.read_sensors().pos_rad[3] - 1.0) < 0.1


def test_noise_is_counter_based():
    s = stream_ids(np.array([1.0, 2.0, 3.0]))
    a = hash_normal(7, s, 12, 4)
    b = hash_normal(7, s[1:2], 12, 4)
    np.testing.assert_array_equal(a[1], b[0])
    big = hash_normal(1, np.arange(20000, dtype=np.uint64), 0, 1)
    assert abs(big.mean()) < 0.03 and abs(big.std() - 1) < 0.03


def test_quantize_and_latency():
    assert quantize_rad(np.array([0.3 * RAD_PER_TICK]))[0] == 0.0
    robot = SimRobot("C2", 0.3, control_rate_hz=100, noise=SensorNoise(latency_ticks=2), seed=1)
    for _ in range(5):
        robot.step(NEUTRAL_GOALS_RAD)
        robot.read_sensors()


@pytest.mark.parametrize("imu", ["bno055", "ideal"])
def test_simrobot_matches_batched_runner(imu):
    """SimRobot + the firmware stepped one tick at a time gives the runner's trajectory bit for bit,
    with the BNO055 model (same seed and stream: same clock phase and noise) and with the ideal IMU."""
    from sim_helpers import WALKERS

    from pengu import _shim

    from pengu_sim.runner import RAMP_S, TORSO_AMP_DEG, TORSO_PHASE_DEG, Criteria, rollout_batch

    cfg, mu, f, ph, la, ha, ho = WALKERS["C6"]
    rows = rollout_batch(cfg, mu, f_hz=[f], hip_phase_deg=[ph], leg_amp_deg=[la], hip_amp_deg=[ha],
                         hip_offset_deg=[ho], rollout_s=1.0, record=True, criteria=Criteria(imu=imu, perturb="off"))
    stream = int(stream_ids(*[np.array([v]) for v in (f, ph, la, ha, ho, TORSO_AMP_DEG, TORSO_PHASE_DEG)])[0])
    robot = SimRobot(cfg, mu, control_rate_hz=_shim.CONTROL_RATE_HZ, imu=None if imu == "ideal" else "bno055",
                     stream=stream)
    ctl = _shim.ControllerBatch(1)
    f32 = np.float32
    ctl.set_gait(np.array([1], np.uint8), np.array([f], f32), np.radians([ph]).astype(f32),
                 np.radians([la]).astype(f32), np.radians([ha]).astype(f32), np.radians([ho]).astype(f32),
                 np.radians([TORSO_AMP_DEG]).astype(f32), np.radians([TORSO_PHASE_DEG]).astype(f32),
                 np.array([RAMP_S], f32))
    dtc = 1.0 / _shim.CONTROL_RATE_HZ
    k_settle = int(round(2.0 / dtc))
    k_start = k_settle - int(round(_shim.STAND_UP_S / dtc))
    goal = np.zeros((1, 5), f32)
    goals = np.array(NEUTRAL_GOALS_RAD)
    qpos = []
    for k in range(k_settle + 100):
        if k == k_settle:
            qpos.append(robot.data.qpos.copy())
        if k >= k_start:
            if k == k_start:
                ctl.start()
            r = robot.read_sensors()
            ctl.tick(k * dtc, r.quat_wxyz[None].astype(f32), r.gyro_rad_s[None].astype(f32),
                     r.pos_rad[None].astype(f32), goal)
            goals = goal[0].astype(np.float64)
        robot.step(goals)
        if k >= k_settle:
            qpos.append(robot.data.qpos.copy())
    np.testing.assert_array_equal(np.array(qpos), rows["trace"]["qpos"][0])


def test_simrobot_imu_lags_the_state():
    """With the BNO055 the reading is 8..17 ms old and quantised; the ideal IMU reads the last 1 ms step."""
    from pengu_sim.bno055 import Bno055

    robots = {k: SimRobot("C6", 0.5, control_rate_hz=100, imu=imu)
              for k, imu in (("ideal", None), ("bno", Bno055(phase_s=0.0)))}
    goals = np.array(NEUTRAL_GOALS_RAD)
    for k in range(30):
        goals[0] = 0.3 * np.sin(2 * np.pi * 2.0 * k / 100)   # swing the torso: its orientation changes fast
        for r in robots.values():
            r.step(goals)
    ideal = robots["ideal"].read_sensors().quat_wxyz
    lay = robots["ideal"].layout
    np.testing.assert_array_equal(ideal, robots["ideal"].data.sensordata[lay.quat:lay.quat + 4].astype(np.float32))
    bno = robots["bno"].read_sensors().quat_wxyz
    assert np.abs(bno - ideal).max() > 1e-3              # 8 ms behind a moving torso
    lsb = 2.0 ** -14
    np.testing.assert_allclose(bno / lsb, np.round(bno / lsb), atol=1e-6)
