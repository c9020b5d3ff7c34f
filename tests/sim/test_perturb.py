"""Seeded initial-pose perturbations: values, re-seating, where they act (gait start vs reset)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pengu_sim.perturb import PosePerturbation, apply, draw
from pengu_sim.seeded import stream_ids


def test_draw_is_seeded_bounded_and_per_row():
    p = PosePerturbation()
    st = stream_ids(np.array([1.2, 1.4, 1.6, 1.8]), np.array([0.0, 20.0, 40.0, 60.0]))
    a = draw(p, 0, st)
    b = draw(p, 0, st[2:3])
    assert a["roll"][2] == b["roll"][0] and np.array_equal(a["joints"][2], b["joints"][0])
    assert not np.array_equal(draw(p, 1, st)["yaw"], a["yaw"])
    big = draw(p, 0, np.arange(5000, dtype=np.uint64))
    for key, mag in (("roll", p.root_roll_deg), ("pitch", p.root_pitch_deg), ("yaw", p.root_yaw_deg)):
        v = np.degrees(big[key])
        assert np.abs(v).max() <= mag and np.abs(v).max() > 0.99 * mag, key
        assert abs(v.mean()) < 0.05 * mag and v.std() == pytest.approx(mag / math.sqrt(3), rel=0.05)
    assert np.abs(np.degrees(big["joints"])).max() <= p.joint_deg


def test_apply_rotates_and_reseats():
    import mujoco

    from pengu_sim.gait_check import GaitProbe
    from pengu_sim.model import build_model

    m = build_model("C6", 0.1)
    q0 = np.tile(m.key("neutral").qpos, (6, 1))
    off = draw(PosePerturbation(), 0, np.arange(6, dtype=np.uint64))
    q, com_lat = apply(m, q0, off)
    d = mujoco.MjData(m)
    probe = GaitProbe(m)

    def low_and_rpy(qrow):
        d.qpos[:] = qrow
        mujoco.mj_kinematics(m, d)
        f = {k: getattr(d, k)[None].copy() for k in probe.FIELDS}
        f["geom_xmat"] = f["geom_xmat"].reshape(1, m.ngeom, 9)
        f["xmat"] = f["xmat"].reshape(1, m.nbody, 9)
        low = probe.sample(probe.gather(f), np.array([True]), np.array([True]))["clear"][0].min()
        w, x, y, z = qrow[3:7]
        return low, math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)), math.asin(2 * (w * y - z * x)), \
            math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))

    for i in range(6):
        low0, *_ = low_and_rpy(q0[i])
        low1, r, p, y = low_and_rpy(q[i])
        assert low1 == pytest.approx(low0, abs=1e-9)               # re-seated: no impulse
        np.testing.assert_allclose([r, p, y], [off["roll"][i], off["pitch"][i], off["yaw"][i]], atol=1e-9)
        for k, j in enumerate(off["joint_names"]):
            a = m.jnt_qposadr[m.joint(j).id]
            assert q[i, a] - q0[i, a] == pytest.approx(off["joints"][i, k])
    assert np.all(np.abs(com_lat) < 0.01) and np.abs(com_lat).max() > 1e-4


def test_the_gait_meets_the_drawn_perturbation_at_the_gait_start_and_a_filtered_one_after_a_reset():
    """Why the default is the gait start: perturbed there, the robot's tilt is the drawn one; perturbed at
    the reset, the settle has mostly levelled the roll by the gait start (and turned the rest into motion).
    Not entirely: standing on the soles' two inner edges 6 mm apart, the robot has a near-neutral band of
    a few tenths of a degree (measured here 0.23-0.47 deg left of 0.5-1.5 deg drawn; model/README.md,
    "Lateral rocking")."""
    from pengu_sim.runner import Criteria, rollout_batch

    inp = dict(f_hz=[1.3, 1.5, 1.7, 1.9], hip_phase_deg=[0, 90, 180, 270], leg_amp_deg=[80] * 4,
               hip_amp_deg=[16] * 4, hip_offset_deg=[25] * 4)
    rows = {p: rollout_batch("C6", 0.1, **inp, criteria=Criteria(perturb=p), rollout_s=0.02, record=True)
            for p in ("off", "reset", "gait_start")}
    def tilt(p):   # whole-robot roll and pitch at the gait start, from the root quaternion
        w, x, y, z = rows[p]["trace"]["qpos"][:, 0, 3:7].T
        return np.stack([np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                         np.arcsin(2 * (w * y - z * x))], axis=1)

    drawn = np.radians(np.stack([rows["gait_start"]["perturb_roll_deg"], rows["gait_start"]["perturb_pitch_deg"]], 1))
    assert np.abs(drawn).max() > math.radians(0.5)
    np.testing.assert_allclose(tilt("gait_start") - tilt("off"), drawn, atol=5e-4)   # composed with the stance
    roll_left = np.abs(tilt("reset") - tilt("off"))[:, 0]
    assert roll_left.max() < math.radians(0.6)                       # the stance's neutral band
    big = int(np.argmax(np.abs(drawn[:, 0])))
    assert roll_left[big] < 0.5 * abs(drawn[big, 0])                  # the largest tilt more than halved
    np.testing.assert_array_equal(rows["reset"]["perturb_yaw_deg"], rows["gait_start"]["perturb_yaw_deg"])
    assert np.all(rows["off"]["perturb_roll_deg"] == 0)
