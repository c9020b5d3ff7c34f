"""Known answers for the runner's metrics (pengu_sim.metrics), on hand-built traces.

Every trace is a closed-form motion whose metrics follow by hand from the
definitions in pengu_sim.runner's module doc: a straight walk, a walk with
the torso turned off the line of travel, a crab walk, a pure sideways sway,
a rocking roll, falls early in the window; and hand-made foot contacts with
chatter and flight. Timing: control period 10 ms, stride 1.25 Hz, so a
stride is exactly 80 samples and the window (samples 100 .. 1300) exactly 15
strides.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from pengu_sim.metrics import off_spell_lengths, support_fractions, trace_metrics

DTC = 0.01
F_HZ = 1.25
W = 80                 # samples per stride: 1 / (F_HZ · DTC)
K_M0, N_W = 100, 1300
K = np.arange(N_W + 1)
T = K * DTC            # time of each sample
V = 0.12               # forward speed (m/s)


def trace(com, torso=None, heading=None, foot_l=None, foot_r=None):
    """(N_W + 1, 10) trace from (N_W + 1, 2) arrays; unset parts follow the COM, heading +x."""
    torso = com if torso is None else torso
    heading = np.tile([1.0, 0.0], (N_W + 1, 1)) if heading is None else heading
    foot_l = com + [0.0, 0.05] if foot_l is None else foot_l
    foot_r = com - [0.0, 0.05] if foot_r is None else foot_r
    return np.concatenate([com, torso, heading, foot_l, foot_r], axis=1)


def metrics(traces, k_end=None, roll=None):
    tr = np.stack(traces)
    n = tr.shape[0]
    roll = np.zeros((n, N_W + 1)) if roll is None else np.stack(roll)
    k_end = np.full(n, N_W) if k_end is None else np.asarray(k_end)
    out = trace_metrics(tr, roll, K_M0, k_end, np.full(n, F_HZ), DTC, N_W)
    return out


def along(direction_rad, dist):
    return np.stack([np.cos(direction_rad) * dist, np.sin(direction_rad) * dist], axis=1)


def test_straight_walk_at_constant_speed():
    """COM at V along 30°, torso heading the same way (its x axis not normalised): speed V exactly,
    no heading error, no sway, no sideways speed; net displacement V × 12 s."""
    d = math.radians(30.0)
    com = along(d, V * T) + [0.3, -0.2]
    m = metrics([trace(com, heading=0.5 * along(d, np.ones_like(T)))])
    assert m["fwd_speed_m_s"][0] == pytest.approx(V, rel=1e-12)
    assert m["heading_err_max_deg"][0] == pytest.approx(0.0, abs=1e-9)
    assert m["com_lateral_amp_m"][0] == pytest.approx(0.0, abs=1e-12)
    assert m["torso_lateral_amp_m"][0] == pytest.approx(0.0, abs=1e-12)
    assert m["com_sideways_speed_m_s"][0] == pytest.approx(0.0, abs=1e-12)
    assert m["foot_sideways_speed_m_s"][0] == pytest.approx(0.0, abs=1e-12)
    assert m["net_displacement_m"][0] == pytest.approx(V * (N_W - K_M0) * DTC, rel=1e-12)
    assert m["torso_roll_amp_deg"][0] == 0.0


@pytest.mark.parametrize("offset_deg", [-25.0, 10.0])
def test_walk_at_a_constant_heading_offset(offset_deg):
    """COM straight along +x, torso turned by a constant offset: the heading error is the offset;
    forward speed is the COM's progress along the torso heading (V cos a) and the sideways
    speed its progress across it (V |sin a|)."""
    a = math.radians(offset_deg)
    com = along(0.0, V * T)
    m = metrics([trace(com, heading=along(a, np.ones_like(T)))])
    assert m["heading_err_max_deg"][0] == pytest.approx(abs(offset_deg), abs=1e-9)
    assert m["fwd_speed_m_s"][0] == pytest.approx(V * math.cos(a), rel=1e-12)
    assert m["com_sideways_speed_m_s"][0] == pytest.approx(V * abs(math.sin(a)), rel=1e-12)
    assert m["foot_sideways_speed_m_s"][0] == pytest.approx(V * abs(math.sin(a)), rel=1e-12)
    assert m["com_lateral_amp_m"][0] == pytest.approx(0.0, abs=1e-12)   # the path itself is straight


def test_crab_walk_sideways_speed_per_stride():
    """Torso facing +x, everything drifting sideways at S: sideways speeds S per stride, forward
    speed V, and the heading error the angle between heading and travel, atan(S / V)."""
    s = 0.03
    com = np.stack([V * T, s * T], axis=1)
    m = metrics([trace(com)])
    assert m["fwd_speed_m_s"][0] == pytest.approx(V, rel=1e-12)
    assert m["com_sideways_speed_m_s"][0] == pytest.approx(s, rel=1e-12)
    assert m["foot_sideways_speed_m_s"][0] == pytest.approx(s, rel=1e-12)
    assert m["heading_err_max_deg"][0] == pytest.approx(math.degrees(math.atan2(s, V)), abs=1e-9)
    assert m["com_lateral_amp_m"][0] == pytest.approx(0.0, abs=1e-12)


def test_feet_sliding_sideways_and_back_in_each_stride_have_no_net_sideways_speed():
    """A foot that swings sideways by 20 mm and back within every stride ends each stride where it
    began: the per-stride sideways speed is zero (it is net displacement per stride, not path)."""
    com = along(0.0, V * T)
    swing = 0.02 * np.sin(2 * np.pi * F_HZ * (T - K_M0 * DTC))[:, None] * [0.0, 1.0]
    m = metrics([trace(com, foot_l=com + [0, 0.05] + swing, foot_r=com - [0, 0.05] - swing)])
    assert m["foot_sideways_speed_m_s"][0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("phase_deg", [0.0, 37.0])
def test_pure_sideways_sway_of_known_amplitude(phase_deg):
    """COM swaying sideways A sin(2π f t + φ) at the stride frequency while walking straight: the
    one-period moving average of a sinusoid at that period is zero, so the lateral amplitude is
    sqrt(2)·RMS of the sinusoid itself over the samples where the average is defined (A, to the
    discretisation of its samples); the torso's sway (2.5 A) likewise."""
    amp = 0.012
    ph = math.radians(phase_deg)
    theta = 2 * np.pi * F_HZ * (T - K_M0 * DTC) + ph
    com = np.stack([V * T, amp * np.sin(theta)], axis=1)
    torso = np.stack([V * T, 2.5 * amp * np.sin(theta)], axis=1)
    m = metrics([trace(com, torso=torso)])
    # the moving average is centred on each sample over one stride (W samples), so it exists for
    # samples whose whole stride lies in the window: K_M0 + W/2 - 1 .. N_W - W/2
    ok = (K >= K_M0 + W // 2 - 1) & (K <= N_W - W // 2)
    rms_unit = math.sqrt(2.0 * float(np.mean(np.sin(theta[ok]) ** 2)))
    assert rms_unit == pytest.approx(1.0, abs=3e-3)            # the discretisation: under 0.3 %
    assert m["com_lateral_amp_m"][0] == pytest.approx(amp * rms_unit, rel=1e-9)
    assert m["torso_lateral_amp_m"][0] == pytest.approx(2.5 * amp * rms_unit, rel=1e-9)
    # the sway neither moves the robot forward nor sideways over a whole stride
    assert m["fwd_speed_m_s"][0] == pytest.approx(V, rel=1e-9)
    assert m["com_sideways_speed_m_s"][0] == pytest.approx(0.0, abs=1e-12)


def test_sway_on_a_drifting_path_is_still_the_sway():
    """The moving average removes a slow sideways drift: a sway on a crab path reads the same."""
    amp, s = 0.012, 0.01
    theta = 2 * np.pi * F_HZ * (T - K_M0 * DTC)
    straight = metrics([trace(np.stack([V * T, amp * np.sin(theta)], axis=1))])
    # the sway is perpendicular to the travel direction atan(s / V) of the drifting path
    d = math.atan2(s, V)
    n = np.array([-math.sin(d), math.cos(d)])
    drifting = along(d, math.hypot(V, s) * T) + amp * np.sin(theta)[:, None] * n
    m = metrics([trace(drifting)])
    assert m["com_lateral_amp_m"][0] == pytest.approx(straight["com_lateral_amp_m"][0], rel=1e-9)


def test_torso_roll_amplitude():
    """Roll 0.02 + R sin(2π f t): half its peak-to-peak, R in degrees (W is a multiple of 4, so the
    samples hit both peaks); roll after a fall (k_end) does not count."""
    r = math.radians(5.0)
    roll = 0.02 + r * np.sin(2 * np.pi * F_HZ * T)
    after_fall = roll.copy()
    after_fall[701:] = 1.2                       # lying on its side
    com = along(0.0, V * T)
    m = metrics([trace(com), trace(com)], k_end=[N_W, 700], roll=[roll, after_fall])
    assert m["torso_roll_amp_deg"][0] == pytest.approx(5.0, rel=1e-12)
    assert m["torso_roll_amp_deg"][1] == pytest.approx(5.0, rel=1e-12)


def test_an_early_fall_ends_the_window_at_k_end():
    """A straight walk that falls at sample 500 (then slides off sideways and spins): only whole
    strides before the fall count (5 of them), so the speed is still V; the heading error, the
    displacement and the sideways speed ignore what came after."""
    k_end = 500
    com = along(0.0, V * T)
    heading = np.tile([1.0, 0.0], (N_W + 1, 1))
    com[k_end + 1:] += np.stack([np.zeros(N_W - k_end), 0.5 * (T[k_end + 1:] - T[k_end])], axis=1)
    heading[k_end + 1:] = [0.0, -1.0]
    m = metrics([trace(com, heading=heading), trace(along(0.0, V * T))], k_end=[k_end, N_W])
    assert m["fwd_speed_m_s"][0] == pytest.approx(V, rel=1e-12)
    assert m["heading_err_max_deg"][0] == pytest.approx(0.0, abs=1e-9)
    assert m["net_displacement_m"][0] == pytest.approx(V * (k_end - K_M0) * DTC, rel=1e-12)
    assert m["com_sideways_speed_m_s"][0] == pytest.approx(0.0, abs=1e-12)
    assert m["net_displacement_m"][1] == pytest.approx(V * (N_W - K_M0) * DTC, rel=1e-12)  # its neighbour


def test_a_fall_before_the_first_whole_stride():
    """Falling 50 samples into the window: no whole stride, so the speed falls back to the COM
    steps along the heading (still V); per-stride and sway metrics have nothing to work on (NaN).
    Falling before the window starts: every metric is NaN."""
    com = along(0.0, V * T)
    com[K_M0 + 51:] += [0.0, 1.0]
    m = metrics([trace(com), trace(com)], k_end=[K_M0 + 50, K_M0])
    assert m["fwd_speed_m_s"][0] == pytest.approx(V, rel=1e-12)
    assert m["heading_err_max_deg"][0] == pytest.approx(0.0, abs=1e-9)
    assert np.isnan(m["com_sideways_speed_m_s"][0]) and np.isnan(m["com_lateral_amp_m"][0])
    for k, v in m.items():
        assert np.isnan(v[1]), k


# ---------------------------------------------------------------- foot contacts
def test_off_spell_lengths_by_hand():
    off = np.array([[0, 1, 1, 0, 1, 0, 0, 1, 1, 1],
                    [1, 1, 0, 0, 0, 0, 0, 0, 0, 1],     # begins off right after the row above ends off
                    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]], bool)
    np.testing.assert_array_equal(off_spell_lengths(off), [[0, 2, 2, 0, 1, 0, 0, 3, 3, 3],
                                                           [2, 2, 0, 0, 0, 0, 0, 0, 0, 1],
                                                           [0] * 10])


def test_support_fractions_with_chatter_and_flight():
    """200 samples, counted from sample 10: left foot off 50..89 (a 40-sample swing) and for 3 samples
    of chatter at 20..22; right foot off 80..119. With max_gap 5 the chatter is contact. Both feet
    on: 10..49, 120..199 (120 of 190); one foot: 50..79, 90..119 (60); flight (neither): 80..89 (10)."""
    c = np.ones((2, 200, 2), bool)
    c[:, 20:23, 0] = False
    c[:, 50:90, 0] = False
    c[:, 80:120, 1] = False
    # row 1: the window ends at 85, inside the flight
    s = support_fractions(c, 10, np.array([200, 85]), max_gap=5)
    n = 190
    assert s["double_support_frac"][0] == pytest.approx(120 / n, rel=1e-15)
    assert s["single_support_frac"][0] == pytest.approx(60 / n, rel=1e-15)
    assert s["duty_factor"][0] == pytest.approx((150 + 150) / (2 * n), rel=1e-15)
    assert 1 - s["double_support_frac"][0] - s["single_support_frac"][0] == pytest.approx(10 / n)
    assert s["max_swing_samples"][0] == 40
    # row 1, samples 10..84 (75): left off 50..84 (35, a swing), right off 80..84 (5 <= max_gap: chatter)
    n1 = 75
    assert s["double_support_frac"][1] == pytest.approx(40 / n1, rel=1e-15)
    assert s["single_support_frac"][1] == pytest.approx(35 / n1, rel=1e-15)
    assert s["duty_factor"][1] == pytest.approx((40 + 75) / (2 * n1), rel=1e-15)
    assert s["max_swing_samples"][1] == 35
    raw = support_fractions(c, 10, np.array([200, 85]), max_gap=0)    # no debounce: chatter is swing
    assert raw["duty_factor"][0] == pytest.approx((147 + 150) / (2 * n), rel=1e-15)
    # row 1 raw: left off 20..22 and 50..84 (38), right off 80..84 (inside the left's): both on 37, one 33
    assert raw["double_support_frac"][1] == pytest.approx(37 / n1, rel=1e-15)
    assert raw["single_support_frac"][1] == pytest.approx(33 / n1, rel=1e-15)
    assert raw["duty_factor"][1] == pytest.approx((37 + 70) / (2 * n1), rel=1e-15)
