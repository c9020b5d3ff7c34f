"""The runner's stages (pengu_sim.rollout), each on its own: small inputs, known answers.

The whole pipeline is checked by tests/sim/test_runner.py and test_runner_shortcuts.py
(every column, shared and unshared settle, batch independence)."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from pengu_sim.rollout import assemble, criteria, decide, settle, tick
from pengu_sim.rollout.criteria import Criteria
from pengu_sim.schedule import TickSchedule

SCHED = TickSchedule.of(0.001, 100.0, 2.0, 13.0, 1.0)


# -- criteria: the one place a rule is evaluated ---------------------------------------------------

def test_fall_rules_read_tilt_and_hip_height():
    cr = Criteria()
    cos45 = math.cos(math.radians(cr.fall_tilt_deg))
    z = np.array([[1.0, cos45 + 1e-9], [cos45 - 1e-9, 1.0], [1.0, 1.0]])
    h = np.array([[0.15, 0.15], [0.15, 0.15], [0.15, cr.fall_height_m - 1e-9]])
    assert criteria.fallen_substeps(cr, z, h).tolist() == [[False, False], [True, False], [False, True]]


def test_flight_rule_is_strictly_longer_than_min_flight():
    cr = Criteria(min_flight_s=0.03)
    assert criteria.flight(cr, np.array([0.029, 0.03, 0.031])).tolist() == [False, False, True]


def test_early_stop_rule_turn_and_longest_reported_flight():
    cr = Criteria(min_flight_s=0.03)
    turn = np.array([math.pi, math.pi + 0.011, 0.0, 0.0])
    flight = np.array([0.0, 0.0, criteria.DECIDED_FLIGHT_S, criteria.DECIDED_FLIGHT_S + 0.001])
    assert criteria.decided_unsuccessful(cr, turn, flight).tolist() == [False, True, False, True]
    # a flight rule longer than the reports' longest decides at its own length
    long = Criteria(min_flight_s=0.2)
    assert not criteria.decided_unsuccessful(long, np.zeros(1), np.array([0.15]))[0]


@pytest.mark.parametrize("reading", ["peak_to_peak", "literal", "simulated", "firmware"])
def test_velocity_reading_picks_its_measurement(reading):
    readings = {k: np.full(1, i, dtype=float) for i, k in enumerate(("peak_to_peak", "literal", "simulated",
                                                                       "firmware"))}
    got = criteria.velocity_ok_frac(Criteria(velocity_reading=reading), readings, [1.0], [70.0], [12.0], [0.0])
    assert got is readings[reading]


def test_hips_only_reading_exempts_the_legs():
    # legs far over the limit, hips under it: hips_only passes the whole cycle, literal none of it
    f, la, ha, ph = np.array([1.0]), np.array([1000.0]), np.array([10.0]), np.array([0.0])
    got = criteria.velocity_ok_frac(Criteria(velocity_reading="hips_only"), {}, f, la, ha, ph)
    assert got[0] == 1.0


def test_success_needs_every_rule():
    cr = Criteria()
    ok = dict(fell=np.array([False]), nack=np.array([0]), fwd_speed_m_s=np.array([0.1]),
              heading_err_max_deg=np.array([10.0]), vel_ok_frac=np.array([1.0]), flight=np.array([False]),
              measured=np.array([True]))
    assert criteria.success(cr, **ok)[0]
    for name, bad in (("fell", True), ("nack", 3), ("fwd_speed_m_s", cr.min_fwd_speed_m_s),
                      ("heading_err_max_deg", cr.max_heading_err_deg), ("vel_ok_frac", 0.74),
                      ("flight", True), ("measured", False)):
        assert not criteria.success(cr, **{**ok, name: np.array([bad])})[0], name


# -- decide: the books of how each rollout ended ---------------------------------------------------

class FakeController:
    def __init__(self, n):
        self.torque_mask = np.full(n, 0x1F, dtype=np.uint8)
        self.vel_clip_count = np.arange(n, dtype=np.uint32) * 10
        self.fault_flags = np.zeros(n, dtype=np.uint16)


def test_torque_off_ends_a_rollout_as_fallen():
    books, ctl = decide.Books(3, 1300), FakeController(3)
    ctl.torque_mask[1] = 0
    ctl.fault_flags[1] = 4
    live = books.end_torque_off(np.arange(3), ctl, 3.5, 150)
    assert live.tolist() == [0, 2]
    assert books.fell.tolist() == [False, True, False] and books.alive.tolist() == [True, False, True]
    assert books.fault[1] == 4 and books.fall_time[1] == 3.5 and books.k_end[1] == 150 and books.clip_end[1] == 10
    assert books.end_torque_off(live, ctl, 3.6, 151) is live      # nothing more to end


def test_a_fall_is_timed_at_its_first_bad_substep():
    lay = SimpleNamespace(torso_zaxis=0, hip_axis_pos=3)   # z of the torso axis at 2, hip height at 5
    rec = np.zeros((2, 10, 6))
    rec[:, :, 2] = 1.0
    rec[:, :, 5] = 0.15
    rec[1, 6:, 2] = 0.0                                     # rollout 1 tips over in substep 6
    books = decide.Books(2, 1300)
    books.end_fallen(Criteria(), rec, lay, np.arange(2), np.array([False, False]), 2.5, 0.001, 51,
                     FakeController(2))
    assert books.fell.tolist() == [False, True]
    assert books.fall_time[1] == pytest.approx(2.507) and books.k_end[1] == 51
    warned = decide.Books(1, 1300)
    warned.end_fallen(Criteria(), rec[:1], lay, np.arange(1), np.array([True]), 2.5, 0.001, 51, FakeController(1))
    assert warned.fell[0] and warned.sim_warning[0]


def test_heading_turn_is_unwrapped_across_pi():
    turn = decide.HeadingTurn(1)
    ids = np.arange(1)
    turn.start(ids, np.array([3.0]))
    assert turn.add(ids, np.array([-3.0]))[0] == pytest.approx(2 * math.pi - 6.0)   # 0.28 rad, not 6
    total = 0.0
    for psi in np.linspace(-3.0, 3.0, 30):      # on round the circle
        total = turn.add(ids, np.array([psi]))[0]
    assert total > math.pi


def test_early_stop_ends_a_decided_rollout_only():
    books, ctl = decide.Books(2, 1300), FakeController(2)
    turn = decide.HeadingTurn(2)
    meters = SimpleNamespace(heading_rad=lambda ids, j: np.zeros(ids.size),
                             max_flight_s=lambda ids: np.array([0.0, 0.5])[ids])
    decide.early_stop(Criteria(), books, turn, meters, np.arange(2), 100, 100, 3.0, ctl)    # window start
    assert books.alive.all()
    decide.early_stop(Criteria(), books, turn, meters, np.arange(2), 101, 100, 3.01, ctl)
    assert books.alive.tolist() == [True, False] and books.decided_at[1] == 3.01 and books.k_end[1] == 101
    assert books.decided_at_s()[1] == 3.01 and np.isnan(books.decided_at_s()[0])


def test_decide_applies_the_criteria():
    out = decide.decide(Criteria(), fell=np.array([False, False]), nack=np.zeros(2), fwd_speed_m_s=np.full(2, 0.1),
                        heading_err_max_deg=np.zeros(2), vel_readings={"peak_to_peak": np.ones(2)},
                        max_flight_s=np.array([0.0, 0.05]), measured=np.ones(2, dtype=bool),
                        f_hz=np.ones(2), leg_amp_deg=np.ones(2), hip_amp_deg=np.ones(2), hip_phase_deg=np.zeros(2))
    assert out["flight"].tolist() == [False, True] and out["success"].tolist() == [True, False]


# -- settle and fork -------------------------------------------------------------------------------

def _settle_chunk(n=3, perturb="gait_start", pert=None):
    return SimpleNamespace(n=n, sched=SCHED, cr=Criteria(perturb=perturb), pert=pert, bt=None, model=None,
                           sd=np.arange(n * 2, dtype=float).reshape(n, 2),
                           sensors=SimpleNamespace(fork=lambda src, dst: None),
                           goal=np.zeros((n, 5), dtype=np.float32),
                           ctl=SimpleNamespace(torque_mask=np.full(n, 0x1F, dtype=np.uint8)))


def test_shared_settle_is_off_when_it_cannot_be_exact():
    books = decide.Books(3, SCHED.n_w)
    assert settle.SharedSettle(_settle_chunk(), books, True).on
    assert not settle.SharedSettle(_settle_chunk(), books, False).on
    assert not settle.SharedSettle(_settle_chunk(n=1), decide.Books(1, SCHED.n_w), True).on
    assert not settle.SharedSettle(_settle_chunk(perturb="reset", pert={}), books, True).on


def test_shared_settle_books_then_forks(monkeypatch):
    forks = []
    monkeypatch.setattr(settle, "fork_state", lambda bt, model, src, dst: forks.append((src, dst.tolist())))
    chunk, books = _settle_chunk(), decide.Books(3, SCHED.n_w)
    books.steps[0] = 7
    sh = settle.SharedSettle(chunk, books, True)
    assert sh.live_ids().tolist() == [0] and sh.sim_ids(np.arange(3)).tolist() == [0]
    sh.before_tick(SCHED.k_start)                 # the firmware starts: rollout 0's books for all
    assert sh.booked and books.steps.tolist() == [7, 7, 7] and chunk.sd[1].tolist() == chunk.sd[0].tolist()
    assert sh.live_ids().tolist() == [0, 1, 2] and not forks
    sh.check_goals(np.arange(3))                  # goals still the same: shared on
    assert sh.on and not forks
    chunk.goal[2, 1] = 0.1
    sh.check_goals(np.arange(3))                  # one differs: fork the state before this tick's goals
    assert not sh.on and forks == [(0, [1, 2])]
    assert sh.sim_ids(np.arange(3)).tolist() == [0, 1, 2]


def test_shared_settle_forks_at_the_gait_start(monkeypatch):
    forks = []
    monkeypatch.setattr(settle, "fork_state", lambda bt, model, src, dst: forks.append(src))
    sh = settle.SharedSettle(_settle_chunk(), decide.Books(3, SCHED.n_w), True)
    sh.before_tick(SCHED.k_start)
    sh.before_tick(SCHED.k_settle)
    assert forks == [0] and not sh.on


# -- tick -------------------------------------------------------------------------------------------

class FakeBatch:
    """Records every rollout call; sensordata = the call's step number."""

    def __init__(self, n, ns=4):
        self.warning = np.zeros((n, 8, 2), dtype=np.int32)
        self.calls = []
        self.ns = ns

    def rollout(self, nstep, record, ids):
        self.calls.append(ids.tolist())
        return {"sensordata": np.full((ids.size, nstep, self.ns), float(len(self.calls)))}


def test_physics_steps_rollout_zero_for_all_while_shared():
    n = 3
    pushed = []
    chunk = SimpleNamespace(bt=FakeBatch(n), sched=SCHED, sd=np.zeros((n, 4)),
                            sensors=SimpleNamespace(push=lambda rec, step0, ids: pushed.append((rec.shape, step0))))
    books = decide.Books(n, SCHED.n_w)
    shared = SimpleNamespace(on=True, sim_ids=lambda ids: ids[:1])
    counts = {"simulated": 0, "shared": 0}
    rec, warned = tick.physics(chunk, shared, books, np.arange(n), 5, counts)
    assert chunk.bt.calls == [[0]] and rec.shape == (n, SCHED.sub, 4) and not warned.any()
    assert counts == {"simulated": SCHED.sub, "shared": SCHED.sub} and books.steps.tolist() == [SCHED.sub] * n
    assert pushed == [((n, SCHED.sub, 4), 5 * SCHED.sub)] and (chunk.sd == 1.0).all()
    alone = SimpleNamespace(on=False, sim_ids=lambda ids: ids)
    tick.physics(chunk, alone, books, np.array([1, 2]), 6, counts)
    assert chunk.bt.calls[-1] == [1, 2] and counts == {"simulated": 3 * SCHED.sub, "shared": SCHED.sub}


def test_control_clips_goals_to_the_servo_range_and_ends_torque_off():
    n = 2
    ctl = FakeController(n)

    def ctl_tick(t, quat, gyro, pos, goal, ids=None):
        goal[:] = 9.0                               # beyond every range
        ctl.torque_mask[1] = 0
    ctl.tick = ctl_tick
    seen = []
    chunk = SimpleNamespace(sched=SCHED, sensors=SimpleNamespace(read_into=lambda sd, k, step, ids, out: None),
        readings=(np.zeros((n, 4), np.float32), np.zeros((n, 3), np.float32), np.zeros((n, 5), np.float32)),
        sd=np.zeros((n, 4)), ctl=ctl,
        goal=np.zeros((n, 5), dtype=np.float32), ctrl=np.zeros((n, 5)), lo=np.full(5, -1.0), hi=np.full(5, 1.0))
    sh = SimpleNamespace(check_goals=lambda ids: seen.append(ids.tolist()))
    meters = SimpleNamespace(goals=lambda j, ids: seen.append(j))
    live = tick.control(chunk, sh, decide.Books(n, SCHED.n_w), meters, np.arange(n), SCHED.k_settle + 3, 2.03)
    assert live.tolist() == [0] and (chunk.ctrl == 1.0).all() and seen == [[0, 1], 3]


# -- assemble ---------------------------------------------------------------------------------------

def test_chunks_join_in_order_with_traces():
    parts = [{"a": np.array([1, 2]), "trace": {"x": np.zeros((2, 3))}}, {"a": np.array([3]),
                                                                        "trace": {"x": np.ones((1, 3))}}]
    out = assemble.join_chunks(parts)
    assert out["a"].tolist() == [1, 2, 3] and out["trace"]["x"].shape == (3, 3)


def test_ordered_refuses_a_registered_column_nobody_computed():
    from pengu.errors import SimError

    assert list(assemble.ordered({"b": 1, "a": 2, "x": 3}, ("a",), ("b",), False)) == ["a", "b"]
    with pytest.raises(SimError, match="no column c"):
        assemble.ordered({"a": 1}, ("a",), ("c",), False)


# -- build and measure, on the real model ------------------------------------------------------------

def test_build_then_measure_a_chunk_that_stands():
    from pengu import _shim
    from pengu_sim.configs import get_config
    from pengu_sim.model import NEUTRAL_GOALS_RAD
    from pengu_sim.rollout.build import ChunkInputs, build_chunk
    from pengu_sim.rollout.measure import Meters
    from pengu_sim.runner import BNO055, POSE_PERTURBATION, build_rollout_model

    cfg = get_config("C1")
    model = build_rollout_model(cfg, 0.5)
    one = np.ones(2)
    inputs = ChunkInputs(1.4 * one, 30 * one, 70 * one, 12 * one, 30 * one, 4 * one, 50 * one, ramp_s=1.0)
    sched = TickSchedule.of(float(model.opt.timestep), 100.0, 2.0, 13.0, 1.0)
    chunk = build_chunk(model, cfg, inputs, Criteria(), sched, nthread=1, factory=_shim.ControllerBatch,
                        imu_model=BNO055, perturbation=POSE_PERTURBATION)
    assert chunk.n == 2 and chunk.k_m0 == 100 and chunk.nack.tolist() == [0, 0]
    assert np.allclose(chunk.ctrl, np.asarray(NEUTRAL_GOALS_RAD)) and chunk.pert is not None
    meters = Meters(chunk, 0.5, 12.0, record=False)
    ids = np.arange(2)
    meters.snapshot(0, ids)
    meters.flush()      # the trace samples and substep meters are computed in blocks of ticks
    assert np.isfinite(meters.tr[:, 0]).all() and abs(meters.roll_tr[0, 0]) < 0.1
    # feet on the ground every substep of one window tick: duty 1, no flight
    lay = chunk.lay
    rec = np.repeat(chunk.sd[:, None, :], sched.sub, axis=1)
    rec[:, :, lay.contact_l] = rec[:, :, lay.contact_r] = 1.0
    meters.substeps(chunk.k_m0, ids, rec)
    meters.flush()
    assert meters.c_tot.tolist() == [sched.sub] * 2 and meters.c_ds.tolist() == [sched.sub] * 2
    assert meters.max_flight_s().tolist() == [0.0, 0.0]
    rec[:, :, lay.contact_l] = rec[:, :, lay.contact_r] = 0.0
    meters.substeps(chunk.k_m0 + 1, ids, rec)
    assert meters.max_flight_s().tolist() == pytest.approx([sched.sub * sched.dt_s] * 2)
