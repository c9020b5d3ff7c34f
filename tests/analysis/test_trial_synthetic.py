"""Trial analysis on synthetic walks with known answers (tests/doubles/synthetic_trials.py)."""
from __future__ import annotations

import numpy as np
import pytest

from pengu.analysis.io import MocapTrial, PowerTrace
from synthetic_trials import synthetic_trial
from pengu.analysis.trial import analyze_trial
from pengu.errors import AnalysisError


def test_straight_walk_known_speed_com_and_sideways(model):
    syn = synthetic_trial(model, speed_m_s=0.12, stride_hz=1.6)
    res = analyze_trial(syn.trial, model)
    assert res.fwd_speed_m_s == pytest.approx(0.12, rel=1e-3)
    assert res.stride_freq_hz == pytest.approx(1.6, rel=3e-3)
    assert res.n_strides >= 10
    assert np.nanmax(np.linalg.norm(res.com - syn.com, axis=1)) < 1e-9     # exact cluster fits
    assert res.com_sideways_speed_m_s < 1e-3 and res.foot_sideways_speed_m_s < 1e-3   # no drift
    t = syn.truth
    assert res.com_sideways_path_speed_m_s == pytest.approx(t["com_sideways_path_speed_m_s"], rel=0.03)
    assert res.foot_sideways_path_speed_m_s == pytest.approx(t["foot_sideways_path_speed_m_s"], rel=0.03)
    assert res.com_lateral_amp_m == pytest.approx(t["com_lateral_amp_m"], rel=0.03)
    assert res.heading_err_max_deg < 1.0


@pytest.mark.parametrize("direction", [30.0, -120.0, 180.0])
def test_heading_comes_from_the_torso_in_any_lab_direction(model, direction):
    syn = synthetic_trial(model, direction_deg=direction, side_drift_m_s=0.01, yaw_amp_deg=6.0)
    res = analyze_trial(syn.trial, model)
    dh = (res.per_stride["heading_deg"] - direction + 180) % 360 - 180
    assert np.all(np.abs(dh) < 0.5)
    assert res.fwd_speed_m_s == pytest.approx(0.12, rel=0.005)
    assert res.com_sideways_speed_m_s == pytest.approx(0.01, rel=0.05)
    assert res.com_sideways_drift_m_s == pytest.approx(0.01, rel=0.05)   # + = to the left of the heading
    assert res.foot_sideways_speed_m_s == pytest.approx(0.01, rel=0.05)


def test_turning_path_speed_along_the_path(model):
    syn = synthetic_trial(model, turn_radius_m=0.8, yaw_amp_deg=8.0, duration_s=10.0)
    res = analyze_trial(syn.trial, model)
    assert res.fwd_speed_m_s == pytest.approx(0.12, rel=0.005)
    turned = np.diff(np.unwrap(np.radians(res.per_stride["heading_deg"])))
    stride = 0.12 / 1.6
    assert np.allclose(turned, stride / 0.8, rtol=0.05)          # heading follows the turn
    assert res.com_sideways_speed_m_s < 2e-3


def test_marker_noise(model):
    syn = synthetic_trial(model, noise_m=0.0005, yaw_amp_deg=8.0, seed=3)
    res = analyze_trial(syn.trial, model)
    assert res.fwd_speed_m_s == pytest.approx(0.12, rel=0.01)
    err = np.linalg.norm(res.com - syn.com, axis=1)
    assert np.sqrt(np.mean(err**2)) < 0.5e-3
    assert res.foot_sideways_path_speed_m_s == pytest.approx(syn.truth["foot_sideways_path_speed_m_s"], rel=0.15)


def test_dropped_markers_short_gap_filled_long_gap_flagged(model):
    drop = {"TRS_FL": (2.0, 0.06), "TOE_L": (3.0, 1.5), "HIP_F": (5.0, 0.08)}
    syn = synthetic_trial(model, noise_m=0.0002, drop=drop)
    res = analyze_trial(syn.trial, model)
    out = res.to_dict()
    assert out["gaps_filled"] == 2
    assert [g["marker"] for g in out["gaps_flagged"]] == ["TOE_L"]
    assert out["gaps_flagged"][0]["duration_s"] == pytest.approx(1.5, abs=0.011)
    assert any("TOE_L" in w for w in res.warnings)
    # the lower leg keeps three markers: its COM, and the whole-body COM, stay defined
    assert np.all(np.isfinite(res.com))
    assert np.nanmax(np.linalg.norm(res.com - syn.com, axis=1)) < 1e-3
    assert res.fwd_speed_m_s == pytest.approx(0.12, rel=0.01)


def test_cluster_below_three_markers_drops_only_those_strides(model):
    drop = {m: (3.0, 0.8) for m in ("THL_F", "THL_B")}        # thigh_l: 1 of 3 markers left
    syn = synthetic_trial(model, drop=drop)
    res = analyze_trial(syn.trial, model)
    assert any("COM missing" in w for w in res.warnings)
    assert res.n_strides >= 7
    assert res.fwd_speed_m_s == pytest.approx(0.12, rel=1e-3)


def test_trial_too_short_for_a_stride_is_a_clear_error(model):
    syn = synthetic_trial(model, duration_s=0.5)
    with pytest.raises(AnalysisError, match="too short for one stride"):
        analyze_trial(syn.trial, model)


def test_mismatched_mass_model_names_the_missing_marker(model):
    syn = synthetic_trial(model)
    tr = syn.trial
    keep = [i for i, m in enumerate(tr.labels) if m != "SHR_FRT"]
    cut = MocapTrial(tr.t_s, [tr.labels[i] for i in keep], tr.xyz[:, keep], "cut.c3d")
    with pytest.raises(AnalysisError, match=r"'SHR_FRT' \(segment lower_leg_r\)"):
        analyze_trial(cut, model)


def test_power_and_cost_of_transport(model):
    syn = synthetic_trial(model)
    t = syn.trial.t_s
    power = PowerTrace(t, 3.0 + 0.5 * np.sin(2 * np.pi * 3.2 * t), "p")
    res = analyze_trial(syn.trial, model, power)
    assert res.mean_power_w == pytest.approx(3.0, rel=0.01)
    assert res.cot == pytest.approx(res.mean_power_w / (2.29 * 9.81 * res.fwd_speed_m_s))


def test_foot_strike_strides_agree_with_com_strides(model):
    syn = synthetic_trial(model, stride_hz=1.3, noise_m=0.0003, duration_s=10)
    a = analyze_trial(syn.trial, model, stride_method="com")
    b = analyze_trial(syn.trial, model, stride_method="foot")
    assert b.stride_method == "foot"
    assert b.stride_freq_hz == pytest.approx(1.3, rel=0.01)
    assert b.fwd_speed_m_s == pytest.approx(a.fwd_speed_m_s, rel=0.01)


def test_foot_method_needs_a_lifting_foot(model):
    syn = synthetic_trial(model, lift_m=0.0)
    with pytest.raises(AnalysisError, match="lifts only"):
        analyze_trial(syn.trial, model, stride_method="foot")


def test_swapped_markers_are_reported_by_the_cluster_fit(model):
    syn = synthetic_trial(model)
    tr = syn.trial
    labels = list(tr.labels)
    i, j = labels.index("TOE_R"), labels.index("HEEL_R")
    labels[i], labels[j] = labels[j], labels[i]
    res = analyze_trial(MocapTrial(tr.t_s, labels, tr.xyz, "swapped"), model)
    assert any("segment lower_leg_r" in w and "swapped" in w for w in res.warnings)
