"""Stage 5, decide: which rollouts are still live, how and when each ended, and its success.

``Books`` holds the per-rollout end records. A rollout ends:

- fallen (``end_fallen``): a fall rule of pengu_sim.rollout.criteria during a
  tick's substeps, or a MuJoCo warning;
- fallen (``end_torque_off``): the firmware turned the torque off (a fault);
- decided (``end_decided``): early stop, its success already decided false
  (``HeadingTurn`` follows the heading for the turn rule).

``decide`` turns the measured columns into the velocity reading, flight and
success, by the rules of pengu_sim.rollout.criteria.
"""
from __future__ import annotations

import numpy as np

from pengu_sim.metrics import wrap_pi
from pengu_sim.rollout import criteria as rules
from pengu_sim.rollout.criteria import Criteria


class Books:
    """Per-rollout end records of one chunk of n rollouts over n_w window ticks."""

    def __init__(self, n: int, n_w: int) -> None:
        self.alive = np.ones(n, dtype=bool)
        self.fell = np.zeros(n, dtype=bool)
        self.sim_warning = np.zeros(n, dtype=bool)
        self.fault = np.zeros(n, dtype=np.uint16)
        self.fall_time = np.full(n, np.nan)
        self.steps = np.zeros(n, dtype=np.int64)            # physics steps simulated for the row
        self.k_end = np.full(n, n_w, dtype=np.int64)        # window ticks with valid data
        self.clip_end = np.full(n, np.nan)   # the limiter's count when a rollout ended (its controller ticks on)
        self.decided_at = np.full(n, np.nan)

    def shared(self) -> tuple:
        """The records a shared settle copies from rollout 0 into the others (the rest start equal)."""
        return (self.alive, self.fell, self.sim_warning, self.fall_time, self.k_end, self.steps)

    def end_fallen(self, cr: Criteria, rec: np.ndarray, lay, ids: np.ndarray, warned: np.ndarray, t_s: float,
                   dt_s: float, end_index: int, ctl) -> None:
        """End the rollouts of ids that fell (criteria.fallen_substeps) or warned during the substeps in
        rec (len(ids), sub, nsensordata) that followed time t_s; end_index = their last valid sample."""
        bad = rules.fallen_substeps(cr, rec[:, :, lay.torso_zaxis + 2], rec[:, :, lay.hip_axis_pos + 2])
        down = bad.any(axis=1) | warned
        if down.any():
            di = ids[down]
            first = np.argmax(bad[down], axis=1)
            self.fell[di] = True
            self.clip_end[di] = np.asarray(ctl.vel_clip_count, dtype=np.float64)[di]
            self.sim_warning[di] |= warned[down]
            self.fall_time[di] = t_s + (first + 1) * dt_s
            self.alive[di] = False
            self.k_end[di] = end_index

    def end_torque_off(self, ids: np.ndarray, ctl, t_s: float, j: int) -> np.ndarray:
        """End, as fallen, the rollouts of ids whose firmware turned the torque off (a fault: fall, IMU,
        ...) at tick time t_s (window index j); returns the ids still live."""
        off = np.asarray(ctl.torque_mask)[ids] == 0
        if not off.any():
            return ids
        di = ids[off]
        self.fell[di] = True
        self.clip_end[di] = np.asarray(ctl.vel_clip_count, dtype=np.float64)[di]
        self.fault[di] = np.asarray(ctl.fault_flags)[di]
        self.fall_time[di] = t_s
        self.alive[di] = False
        self.k_end[di] = max(j, 0)
        return ids[~off]

    def end_decided(self, di: np.ndarray, j: int, t_end_s: float, ctl) -> None:
        """End rollouts di, whose success is decided false (not a fall), after window sample j."""
        self.clip_end[di] = np.asarray(ctl.vel_clip_count, dtype=np.float64)[di]
        self.decided_at[di] = t_end_s
        self.alive[di] = False
        self.k_end[di] = j

    def decided_at_s(self) -> np.ndarray:
        """When each rollout's success was decided: its fall's time, an early stop's, else NaN."""
        return np.where(self.fell, self.fall_time, self.decided_at)


class HeadingTurn:
    """The unwrapped torso heading's range over the window, per rollout (the early stop's turn rule)."""

    def __init__(self, n: int) -> None:
        self.psi_un = np.zeros(n)
        self.psi_lo = np.zeros(n)
        self.psi_hi = np.zeros(n)

    def start(self, ids: np.ndarray, psi: np.ndarray) -> None:
        """The window's first heading sample (rad) of ids."""
        self.psi_un[ids] = self.psi_lo[ids] = self.psi_hi[ids] = psi

    def add(self, ids: np.ndarray, psi: np.ndarray) -> np.ndarray:
        """Add a heading sample (rad) of ids; returns their turn so far (max - min of the unwrapped heading)."""
        self.psi_un[ids] += wrap_pi(psi - wrap_pi(self.psi_un[ids]))
        self.psi_lo[ids] = np.minimum(self.psi_lo[ids], self.psi_un[ids])
        self.psi_hi[ids] = np.maximum(self.psi_hi[ids], self.psi_un[ids])
        return self.psi_hi[ids] - self.psi_lo[ids]


def early_stop(cr: Criteria, books: Books, turn: HeadingTurn, meters, ids: np.ndarray, j: int, k_m0: int,
               t_end_s: float, ctl) -> None:
    """After window sample j (j >= k_m0): end the live rollouts of ids whose success is already
    decided false (criteria.decided_unsuccessful); the turn is followed from sample k_m0 on."""
    ids = ids[books.alive[ids]]
    psi = meters.heading_rad(ids, j)
    if j == k_m0:
        turn.start(ids, psi)
        return
    done = rules.decided_unsuccessful(cr, turn.add(ids, psi), meters.max_flight_s(ids))
    if done.any():
        books.end_decided(ids[done], j, t_end_s, ctl)


def decide(cr: Criteria, *, fell, nack, fwd_speed_m_s, heading_err_max_deg, vel_readings: dict, max_flight_s,
           measured, f_hz, leg_amp_deg, hip_amp_deg, hip_phase_deg) -> dict[str, np.ndarray]:
    """{vel_ok_frac, flight, success} of each rollout from its measured columns (criteria's rules)."""
    vel_ok = rules.velocity_ok_frac(cr, vel_readings, f_hz, leg_amp_deg, hip_amp_deg, hip_phase_deg)
    fl = rules.flight(cr, max_flight_s)
    ok = rules.success(cr, fell=fell, nack=nack, fwd_speed_m_s=fwd_speed_m_s,
                       heading_err_max_deg=heading_err_max_deg, vel_ok_frac=vel_ok, flight=fl, measured=measured)
    return {"vel_ok_frac": vel_ok, "flight": fl, "success": ok}
