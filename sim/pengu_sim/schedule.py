"""The trial's clock: physics steps, control ticks and the phases of a rollout (docs/DESIGN.md §3).

    settle (servos hold the neutral pose)          gait (firmware WALKING)
    |-- shared --|-- stand-up (firmware started) --|-------- rollout_s --------|
    k = 0        k_start                           k_settle                    k_settle + n_w

One control tick is ``sub`` physics steps of ``dt_s``. Before ``k_start`` every
rollout of a configuration and friction holds the same pose on the same model,
so its physics is the same bit for bit (``shared_ticks``; the runner simulates
it once and forks it, and goes on sharing into the stand-up for as long as the
firmware's goals stay the same). The runner, the bench's open-loop replay and the tests
all take their tick numbers from here.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class TickSchedule:
    dt_s: float        # physics step
    sub: int           # physics steps per control tick
    k_start: int       # tick at which the firmware is started (it stands up from the neutral pose)
    k_settle: int      # tick of the gait start (the firmware enters WALKING; metrics' t = settle_s)
    n_w: int           # control ticks of the rollout after the gait start
    control_rate_hz: float

    @classmethod
    def of(cls, dt_s: float, control_rate_hz: float, settle_s: float, rollout_s: float,
           stand_up_s: float) -> "TickSchedule":
        sub = max(1, int(round(1.0 / (control_rate_hz * dt_s))))
        dtc = sub * dt_s
        k_settle = int(round(settle_s / dtc))
        return cls(dt_s=float(dt_s), sub=sub, k_start=max(0, k_settle - int(round(stand_up_s / dtc))),
                   k_settle=k_settle, n_w=int(round(rollout_s / dtc)), control_rate_hz=float(control_rate_hz))

    @property
    def dtc_s(self) -> float:
        """The control period."""
        return self.sub * self.dt_s

    @property
    def n_ticks(self) -> int:
        """Control ticks of a whole trial (settle + rollout)."""
        return self.k_settle + self.n_w

    @property
    def full_steps(self) -> int:
        """Physics steps of a whole trial that does not end early."""
        return self.n_ticks * self.sub

    @property
    def shared_ticks(self) -> int:
        """Ticks before the firmware starts: the same for every rollout of a model."""
        return self.k_start


def trial_schedule(model=None, control_rate_hz: float | None = None) -> TickSchedule:
    """The schedule of the sweep's trial: the configs' durations, the firmware's
    control rate and stand-up time (from the shim), the model's timestep."""
    from pengu import _shim
    from pengu_sim.configs import ROLLOUT_S, SETTLE_S, TIMESTEP_S

    dt = float(model.opt.timestep) if model is not None else TIMESTEP_S
    rate = float(control_rate_hz) if control_rate_hz is not None else float(_shim.CONTROL_RATE_HZ)
    return TickSchedule.of(dt, rate, SETTLE_S, ROLLOUT_S, float(_shim.STAND_UP_S))
