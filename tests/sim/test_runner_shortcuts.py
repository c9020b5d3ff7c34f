"""The runner's exact shortcuts: the shared settle (bit-identical rows) and the decided stop.

The shared settle simulates the settle once per chunk for as long as every
rollout's servo goals are the same (the neutral pose, then the firmware's
stand-up until its roll loop is blended in) and forks its state; every column
and every recorded trace must be the same as when each rollout simulates its own. The decided stop ends a
rollout whose success is decided false (here: a turn of the heading through
more than half a circle) and must not change success.
"""
from __future__ import annotations

import numpy as np
import pytest

from pengu_sim.runner import DECIDED_FLIGHT_S, STATE_FIELDS, rollout_batch
from pengu_sim.schedule import trial_schedule

# C6 at mu 0.1: two documented-walker-like gaits, two that fall, and one that
# turns round on the spot for 13 s without falling (heading error ~180 deg)
GAITS = dict(f_hz=[1.6, 1.65, 1.9, 1.25], hip_phase_deg=[240, 260, 90, 350],
             leg_amp_deg=[70, 70, 130, 130], hip_amp_deg=[12, 12, 28, 28],
             hip_offset_deg=[30, 30, 40, 25],
             torso_amp_deg=4.0, torso_phase_deg=-60.0)   # pinned: the noise streams are keyed by them
SPIN = 3


def _equal(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind == "f":
        return np.array_equal(a.view(np.uint8), b.view(np.uint8))
    return np.array_equal(a, b)


# one plane's worth of controllers (same amplitudes and hip offset, as in a
# sweep's runner call): their stand-ups are alike, so the sharing goes on past
# the firmware's start
PLANE = dict(f_hz=[1.6, 1.65, 1.9, 1.25, 1.4], hip_phase_deg=[240, 260, 90, 350, 0],
             leg_amp_deg=[70] * 5, hip_amp_deg=[12] * 5, hip_offset_deg=[30] * 5,
             torso_amp_deg=4.0, torso_phase_deg=-60.0)


@pytest.fixture(scope="module")
def runs():
    out, stats = {}, {}
    for share in (False, True):
        stats[share] = {}
        out[share] = rollout_batch("C6", 0.1, **GAITS, share_settle=share, early_stop=False, record=True,
                                   stats=stats[share])
    out["stop"] = rollout_batch("C6", 0.1, **GAITS, early_stop=True)
    out["stats"] = stats
    return out


@pytest.fixture(scope="module")
def plane_runs():
    out = {}
    for share in (False, True):
        st = {}
        out[share] = (rollout_batch("C6", 0.1, **PLANE, share_settle=share, early_stop=False, record=True,
                                    stats=st), st)
    return out


def _assert_identical(a, b):
    assert list(a) == list(b)
    for name in a:
        if name == "trace":
            for k in a["trace"]:
                assert _equal(a["trace"][k], b["trace"][k]), f"trace {k}"
        else:
            assert _equal(a[name], b[name]), name


def test_shared_settle_changes_no_bit_of_any_row_or_trace(runs):
    a, b = runs[False], runs[True]
    _assert_identical(a, b)
    assert a["fell"].any() and a["success"].any()   # the sample holds both outcomes
    # the hip offsets differ, so the stand-ups part within the firmware's first ticks:
    # about the part before the firmware starts was shared
    s = trial_schedule()
    assert s.k_start * s.sub <= runs["stats"][True]["shared_steps"] <= (s.k_start + 2) * s.sub
    assert runs["stats"][False]["shared_steps"] == 0


def test_a_plane_shares_the_stand_up_too_and_changes_no_bit(plane_runs):
    (a, st_a), (b, st_b) = plane_runs[False], plane_runs[True]
    _assert_identical(a, b)
    assert a["success"].any() and not a["success"].all()
    s = trial_schedule()
    shared = st_b["shared_steps"]
    # past the firmware's start (the stand-up's open-loop part), never past the gait start
    assert s.k_start * s.sub < shared < s.k_settle * s.sub
    n = len(PLANE["f_hz"])
    assert st_a["simulated_steps"] == int(a["sim_steps"].sum())
    assert st_a["simulated_steps"] - st_b["simulated_steps"] == (n - 1) * shared


def test_the_fork_copies_the_whole_integration_state():
    import mujoco

    from pengu_sim.runner import build_rollout_model

    m = build_rollout_model("C6", 0.1)
    d = mujoco.MjData(m)
    size = sum(np.asarray(getattr(d, f)).size for f in STATE_FIELDS)
    assert size == mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_INTEGRATION)


def test_the_part_shared_by_every_rollout_ends_before_the_firmware_starts():
    s = trial_schedule()
    assert 0 < s.shared_ticks == s.k_start < s.k_settle
    assert s.full_steps == (s.k_settle + s.n_w) * s.sub


def test_decided_stop_ends_a_turning_rollout_and_changes_no_success(runs):
    full, stop = runs[False], runs["stop"]
    assert np.array_equal(full["success"], stop["success"])
    assert not full["fell"][SPIN] and full["heading_err_max_deg"][SPIN] >= 90
    assert full["sim_steps"][SPIN] == trial_schedule().full_steps
    t = stop["decided_at_s"][SPIN]
    assert 2.0 < t < 15.0 and stop["sim_steps"][SPIN] == round(t * 1000)
    assert stop["heading_err_max_deg"][SPIN] >= 90      # already failed when it stopped
    # falls carry their fall time; rows not decided early carry NaN
    assert np.array_equal(stop["decided_at_s"][stop["fell"]], stop["fall_time_s"][stop["fell"]])
    other = ~stop["fell"] & (np.arange(len(stop["fell"])) != SPIN)
    assert np.isnan(stop["decided_at_s"][other]).all()
    for name in stop:   # every other row identical
        assert _equal(np.asarray(stop[name])[other | stop["fell"]], np.asarray(full[name])[other | full["fell"]]), name


def test_the_flight_stop_waits_for_the_longest_flight_rule_a_report_uses():
    from pengu_sim.report.analysis import FLIGHT_THRESHOLDS_S

    assert max(FLIGHT_THRESHOLDS_S) <= DECIDED_FLIGHT_S
