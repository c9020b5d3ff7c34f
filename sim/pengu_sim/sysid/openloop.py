"""Open-loop servo rollouts: the model driven by a log's goals (what the
firmware sent), read out as telemetry reads it. This is what the fit
evaluates; the firmware is not re-run (its goals are in the log), so a
candidate's rollout costs one MuJoCo rollout of the log's length.

Timing, the same as SITL's (pengu_sim.sitl.server + sysid.session.ServoPlant):
the goal of the tick at firmware time t_k is held from t_k, seen by the servo
``delay_s`` later (:func:`~pengu_sim.sysid.servo.delayed_controls`); the reading
in the frame of tick t_k is the state the last 1 ms physics step before t_k
started from, as ``mj_step`` computes sensors (``SimRobot.read_sensors``).

Inputs: the telemetry frames' goals on their firmware time (``time_ms``), or,
for a log with the SYSID profile, the goals as written to the servos on the
tick clock (:class:`~pengu_sim.sysid.sysid_input.SysidInput`).
"""
from __future__ import annotations

import numpy as np

from pengu_sim.sensors import TORQUE_CONSTANT_NM_A, SensorLayout
from pengu_sim.sysid.servo import ServoParams, delayed_controls


class OpenLoop:
    """Rollouts of one log window for many candidate servo parameter sets."""

    def __init__(self, base_model, log, window: slice, inputs=None):
        import mujoco

        self.mujoco = mujoco
        self.base = base_model
        self.lay = SensorLayout(base_model)
        self.t = log.fw_t_s[window] if inputs is None else inputs.t_s
        self.goals = log.goal_rad[window] if inputs is None else inputs.goal_rad
        self.pos0 = log.pos_rad[window][0]
        self.dt = float(base_model.opt.timestep)
        self.t_start = float(self.t[0])
        nstep = int(round((self.t[-1] - self.t_start) / self.dt))
        self.step_t = self.t_start + self.dt * np.arange(nstep)
        # frame k reads the sensordata of the physics step that ended at t_k
        self.read_idx = np.round((self.t[1:] - self.t_start) / self.dt).astype(int) - 1
        # before the window, the servos held the first reading (the pose SITL / the stand held)
        self.goal_t = np.r_[self.t_start - 1.0, self.t]
        self.goal_v = np.vstack([self.pos0, self.goals])

    def controls(self, delay_s: float) -> np.ndarray:
        return delayed_controls(self.goal_t, self.goal_v, self.step_t, delay_s, self.dt)

    def simulate(self, params_list: list[ServoParams], nthread: int = 1):
        """(pos, current, velocity), each (m, n-1, 5), at frames 1.. of the window, one per candidate."""
        from mujoco import rollout

        from pengu_sim.sysid.session import settle_pose

        mj = self.mujoco
        models, states, ctrls = [], [], []
        spec = mj.mjtState.mjSTATE_FULLPHYSICS
        for p in params_list:
            m = _copy_model(self.base)
            p.apply(m)
            d = mj.MjData(m)
            settle_pose(m, d, self.pos0)
            s = np.empty(mj.mj_stateSize(m, spec))
            mj.mj_getState(m, d, s, spec)
            models.append(m)
            states.append(s)
            lo, hi = m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]
            ctrls.append(np.clip(self.controls(p.delay_s), lo, hi))
        datas = [mj.MjData(models[0]) for _ in range(max(1, nthread))]
        _, sd = rollout.rollout(models, datas, np.array(states), np.array(ctrls))
        sd = sd[:, self.read_idx, :]
        pos = sd[:, :, self.lay.pos]
        cur = sd[:, :, self.lay.frc] / TORQUE_CONSTANT_NM_A
        return pos, cur, sd[:, :, self.lay.vel]


def _copy_model(model):
    import copy

    return copy.copy(model)
