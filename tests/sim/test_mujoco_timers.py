"""MuJoCo's profiler timers off (pengu_sim.mujoco_timers): the clock changes no physics."""
import mujoco
import numpy as np
import pytest

from pengu_sim import mujoco_timers
from pengu_sim.configs import get_config
from pengu_sim.model import NEUTRAL_GOALS_RAD
from pengu_sim.runner import build_rollout_model


@pytest.fixture
def default_clock():
    mujoco_timers.restore()
    yield
    mujoco_timers.restore()


def _walk(model, steps: int) -> tuple[np.ndarray, float]:
    """Steps a stepping motion (sinusoidal goals); the final state and the step timer's total."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("neutral").id)
    goals = np.asarray(NEUTRAL_GOALS_RAD, float)
    for k in range(steps // 10):
        data.ctrl[:] = goals + 0.4 * np.sin(2 * np.pi * 1.6 * k * 0.01 + np.arange(5))
        mujoco.mj_step(model, data, nstep=10)
    state = np.empty(mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_PHYSICS))
    mujoco.mj_getState(model, data, state, mujoco.mjtState.mjSTATE_PHYSICS)
    return state, float(data.timer[mujoco.mjtTimer.mjTIMER_STEP].duration)


def test_no_clock_changes_no_physics_and_zeroes_the_timers(default_clock):
    model = build_rollout_model(get_config("C4"), 0.3)
    timed, timed_s = _walk(model, 600)
    mujoco_timers.disable()
    assert mujoco_timers.disabled()
    untimed, untimed_s = _walk(model, 600)
    assert timed_s > 0.0          # the default clock counts ...
    assert untimed_s == 0.0       # ... the no-op one does not
    np.testing.assert_array_equal(untimed, timed)   # and the physics is bit-identical


def test_restore_brings_the_timers_back(default_clock):
    mujoco_timers.disable()
    mujoco_timers.restore()
    assert not mujoco_timers.disabled()
    model = build_rollout_model(get_config("C1"), 0.5)
    assert _walk(model, 20)[1] > 0.0


def test_the_runner_switches_them_off(default_clock):
    from pengu_sim.runner import rollout_batch

    rollout_batch("C1", 0.5, f_hz=[1.6], hip_phase_deg=[0], leg_amp_deg=[70], hip_amp_deg=[12],
                  hip_offset_deg=[30], rollout_s=0.05, settle_s=0.3)
    assert mujoco_timers.disabled()
