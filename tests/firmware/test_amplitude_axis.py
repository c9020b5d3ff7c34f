"""The A_leg axis of the sweep means what it says: the executed crank motion changes with it.

The gait generator executes +-A_leg/2 (peak-to-peak amplitudes, gait.h) and the
firmware's 354 deg/s goal limiter clips what is faster. Before this reading, the
generator executed +-A_leg and the limiter turned every A_leg from 70 to 130 deg
at 1.6 Hz into the same 54.9 deg triangle. Here, at every stride frequency of the
paper grid, every pair of neighbouring A_leg values must give executed crank goals
that differ by more than 4 servo position ticks (0.35 deg, the XM430 resolves
0.088 deg); the smallest difference measured is 0.42 deg (2.0 Hz, 125 vs 130 deg,
where the limiter acts through most of the cycle and the velocity criterion
already rejects both).
"""
import math

import numpy as np

from fw_helpers import DT, LEG_L, shim

TICK_DEG = 360.0 / shim.units.TICKS_PER_REV  # the firmware's (generated from protocol/xm430.toml)
GRID_F_HZ = np.round(np.arange(1.20, 2.0001, 0.05), 2)
GRID_A_LEG_DEG = range(70, 131, 5)


def executed_crank_deg(f_hz: float, leg_amp_deg: float, cycles: int = 2) -> np.ndarray:
    """Crank goal after the firmware's limiter, the last `cycles` whole cycles of a steady gait."""
    g = shim.GaitGenerator()
    g.reset(0, f_hz, 0.0, math.radians(leg_amp_deg), 0.0, math.radians(30), 0.0, 0.0, 0.5)
    g.set_running(True)
    prev, out = None, []
    for _ in range(int((0.5 + (cycles + 1) / f_hz) / DT) + 1):
        g.step(DT)
        raw = g.joint_goals()
        prev = raw if prev is None else prev
        prev, _ = shim.limit_goals(raw, prev, shim.DEFAULT_VEL_LIMIT_RAD_S, DT)
        out.append(prev[LEG_L])
    return np.degrees(np.array(out[-int(round(cycles / f_hz / DT)):]))


def test_neighbouring_leg_amplitudes_give_different_crank_motion_at_every_f():
    worst = (math.inf, None)
    for f in GRID_F_HZ:
        waves = [executed_crank_deg(f, a) for a in GRID_A_LEG_DEG]
        for a, w0, w1 in zip(GRID_A_LEG_DEG, waves, waves[1:]):
            diff = float(np.abs(w1 - w0).max())
            worst = min(worst, (diff, (float(f), a, a + 5)))
    print(f"smallest neighbour difference {worst[0]:.2f} deg at f, A_leg pair = {worst[1]}")
    assert worst[0] > 4 * TICK_DEG, worst


def test_unclipped_amplitude_is_executed_peak_to_peak():
    # 1.2 Hz, 70 deg: peak speed (A/2)·omega = 264 deg/s < 354, so no limiting at all
    w = executed_crank_deg(1.2, 70.0)
    assert abs(np.ptp(w) - 70.0) < 0.2


def test_executed_amplitude_is_the_commanded_one_where_the_limiter_does_not_act():
    """Commanded peak speed (A/2)·2·pi·f <= 354 deg/s: executed peak-to-peak = A_leg;
    faster: the limiter acts and the executed motion is never larger (a clipped sinusoid that
    may still reach its peaks, tending to the triangle of peak-to-peak 2·354/(4 f))."""
    vmax_deg_s = math.degrees(shim.DEFAULT_VEL_LIMIT_RAD_S)
    for f in GRID_F_HZ:
        for a in GRID_A_LEG_DEG:
            p2p = float(np.ptp(executed_crank_deg(f, a)))
            if a / 2 * 2 * math.pi * f <= vmax_deg_s:
                assert abs(p2p - a) < 0.3, (f, a, p2p)
            else:
                # measured over the grid: >= 95.6 % of the smaller of the two
                assert a + 1e-3 >= p2p > 0.95 * min(a, 2 * vmax_deg_s / (4 * f)), (f, a, p2p)
