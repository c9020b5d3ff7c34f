"""The MuJoCo plant of SITL: ``pengu_sim.sensors.SimRobot`` (the model of
``pengu_sim.model`` with simulated IMU and servo readings) behind the
plant interface of :mod:`pengu_sim.sitl.plant`."""
from __future__ import annotations

import numpy as np


def apply_commands(plant, goal_rad, torque_on) -> np.ndarray:
    """The goals a plant steps with: torque switched where ``torque_on`` changed, and a
    NaN goal (no command for that joint) held at the joint's last reading. ``plant``
    has ``sim`` (a SimRobot), ``_torque`` and ``_readings``."""
    torque = np.asarray(torque_on, bool)
    if not np.array_equal(torque, plant._torque):
        plant.sim.set_torque(torque)
        plant._torque = torque
    goals = np.asarray(goal_rad, float)
    return np.where(np.isfinite(goals), goals, plant._readings.pos_rad)


class MujocoPlant:
    name = "mujoco"

    def __init__(self, config: str = "C6", mu: float = 0.1, seed: int = 0, ideal_imu: bool = False):
        from pengu_sim.sensors import SensorNoise, SimRobot

        # the IMU as the BNO055 delivers it (pengu_sim.bno055) unless ideal; servo positions in 4096 ticks
        ticks = SensorNoise(quat_noise_rad=0.0, gyro_noise_rad_s=0.0, pos_noise_rad=0.0, latency_ticks=0,
                            quantize=True)
        self.sim = SimRobot(config, mu, noise=ticks, seed=seed, imu=None if ideal_imu else "bno055")
        self.config, self.mu = config, mu
        self._torque = np.ones(5, bool)
        self._readings = self.sim.read_sensors()
        self._held_base: np.ndarray | None = None  # the free joint's pose while a hand holds the robot

    @property
    def model(self):
        return self.sim.model

    @property
    def data(self):
        return self.sim.data

    def hold(self, on: bool) -> None:
        """A hand holds the whole robot where it is (the SITL server's hold while
        every servo is off: IDLE, FAULT), as a person holds a robot after an
        e-stop, or lets it go. Without this the robot, its joints held mid-stride,
        would topple over while nobody drives it, and the stand-up after
        `clear-fault` would start lying on its side (a FALL 20 ms after STANDING)."""
        if on and self._held_base is None:
            self._held_base = self.sim.data.qpos[:7].copy()
        elif not on:
            self._held_base = None

    def step(self, goal_rad, torque_on, dt_s: float) -> None:
        goals = apply_commands(self, goal_rad, torque_on)
        self.sim.step(goals)  # one control period (the SimRobot's substeps of 1 ms)
        if self._held_base is not None:  # held: where it was, at rest
            self.sim.data.qpos[:7] = self._held_base
            self.sim.data.qvel[:6] = 0.0
        self._readings = self.sim.read_sensors()

    def sensors(self) -> dict:
        r = self._readings
        return {"quat": r.quat_wxyz, "gyro_rad_s": r.gyro_rad_s, "pos_rad": r.pos_rad, "vel_rad_s": r.vel_rad_s,
                "current_a": r.current_a, "bus_voltage_v": float(r.voltage_v),
                "temperature_c": r.temperature_c}
