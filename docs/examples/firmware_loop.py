"""One rollout in its own mj_step loop with the firmware's controller, for the examples that
look inside MuJoCo at every physics step (creep_diagnosis.py, foot_footprint.py).

    from firmware_loop import firmware_steps
    model = build_model("C6", 0.1, variant="default")
    for t_s, data in firmware_steps(model, "C6", gait_deg):
        ...            # after every mj_step; t_s is the control tick's time

The controller is the shim's (pengu._shim, the firmware core), started at the stand-up
and ticked at the control rate on the ideal IMU (the model's quaternion and gyro sensors,
no noise) and the joints' positions; no pose perturbation, so no random stream is involved.
"""
from __future__ import annotations

from collections.abc import Iterator, Sequence

import mujoco
import numpy as np

from pengu import _shim
from pengu import constants as C
from pengu.constants import JOINTS
from pengu_sim.configs import SETTLE_S, get_config
from pengu_sim.model import NEUTRAL_GOALS_RAD

#: the default gait, in set_gait's order: f Hz, then hip phase, A_leg, A_hip, hip offset, torso amplitude
#: and torso phase in degrees
DEFAULT_GAIT_DEG = (C.DEFAULT_FREQ_HZ, C.DEFAULT_HIP_PHASE_DEG, C.DEFAULT_LEG_AMP_DEG, C.DEFAULT_HIP_AMP_DEG,
                    C.DEFAULT_HIP_OFFSET_DEG, C.DEFAULT_TORSO_AMP_DEG, C.DEFAULT_TORSO_PHASE_DEG)


def firmware_steps(model: mujoco.MjModel, config: str, gait_deg: Sequence[float] = DEFAULT_GAIT_DEG,
                   end_s: float = 15.0) -> Iterator[tuple[float, mujoco.MjData]]:
    """(tick time s, data) after every physics step of a rollout of config on model (built for it,
    pengu_sim.model.build_model) up to end_s; the caller may stop early."""
    cfg = get_config(config)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("neutral").id)
    data.ctrl[:] = NEUTRAL_GOALS_RAD
    mujoco.mj_forward(model, data)
    f32 = np.float32
    ctl = _shim.ControllerBatch(1)
    ctl.set_gait(np.array([cfg.gait_code], np.uint8), np.array([gait_deg[0]], f32),
                 *(np.radians([v]).astype(f32) for v in gait_deg[1:]), np.array([C.SIM_TRIAL_RAMP_S], f32))
    qadr = [model.jnt_qposadr[model.joint(j).id] for j in JOINTS]
    quat_s, gyro_s = model.sensor("imu_quat"), model.sensor("imu_gyro")
    goal = np.zeros((1, 5), f32)
    sub = int(round(1.0 / (C.CONTROL_RATE_HZ * model.opt.timestep)))   # physics steps per control tick
    tick_s = sub * model.opt.timestep
    started = False
    for k in range(int(round(end_s / tick_s))):
        t = k * tick_s
        if t >= SETTLE_S - C.STAND_UP_S:
            if not started:
                ctl.start()
                started = True
            quat = data.sensordata[quat_s.adr[0]:quat_s.adr[0] + 4].astype(f32)[None]
            gyro = data.sensordata[gyro_s.adr[0]:gyro_s.adr[0] + 3].astype(f32)[None]
            ctl.tick(float(t), quat, gyro, np.array([[data.qpos[a] for a in qadr]], f32), goal)
            data.ctrl[:] = np.clip(goal[0], model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1])
        for _ in range(sub):
            mujoco.mj_step(model, data)
            yield t, data
