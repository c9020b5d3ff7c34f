"""The gait check: foot geometry, the load split against MuJoCo's contact forces, the window metrics."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sim_helpers import WALKERS
from pengu_sim.gait_check import GAIT_CHECK_COLUMNS, GaitProbe, gait_check_metrics, lowest_point


def _rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


@pytest.mark.parametrize("kind,size", [("ellipsoid", (0.10, 0.04, 0.006)), ("sphere", (0.03, 0, 0)),
                                       ("box", (0.05, 0.02, 0.01)), ("capsule", (0.01, 0.04, 0))])
def test_lowest_point_matches_a_dense_surface_sample(kind, size):
    rng = np.random.default_rng(3)
    size = np.array(size, float)
    for _ in range(5):
        r = _rot_x(rng.uniform(-1, 1)) @ _rot_y(rng.uniform(-1, 1))
        c = rng.uniform(-0.1, 0.1, 3)
        low = lowest_point(kind, size, c[None], r.reshape(1, 9))[0]
        u = rng.normal(size=(200000, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        if kind == "ellipsoid":
            pts = u * size
        elif kind == "sphere":
            pts = u * size[0]
        elif kind == "box":
            corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
            pts = np.vstack([np.clip(u / np.abs(u).max(axis=1, keepdims=True), -1, 1), corners]) * size
        else:
            pts = u * size[0] + np.array([0, 0, 1.0]) * np.sign(u[:, 2:3]) * size[1]
        world = c + pts @ r.T
        assert low[2] <= world[:, 2].min() + 1e-12              # nothing lower than the formula's point
        assert low[2] == pytest.approx(world[:, 2].min(), abs=2e-4 * max(size))


def _rocking_load_samples(model):
    """(share_r from the probe, exact share_r, total force) on a robot rocking from foot to foot."""
    import mujoco

    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key("neutral").id)
    probe = GaitProbe(model)
    feet = probe.feet
    out = []
    for k in range(2500):
        t = k * 1e-3
        s = math.sin(2 * math.pi * 1.3 * t)
        d.ctrl[:] = [0.3 * s, 0.52 + 0.2 * s, 0.52 - 0.2 * s, s, -s]
        mujoco.mj_step(model, d)
        if k % 10:
            continue
        mujoco.mj_forward(model, d)             # sensors and constraint forces of this state
        fz = [0.0, 0.0]
        for i in range(d.ncon):
            c = d.contact[i]
            for side, g in enumerate(feet):
                if g in (c.geom1, c.geom2):
                    f6 = np.zeros(6)
                    mujoco.mj_contactForce(model, d, i, f6)
                    fz[side] += (c.frame.reshape(3, 3).T @ f6[:3])[2]
        fields = {name: getattr(d, name)[None].copy() for name in probe.FIELDS}
        res = probe.sample(probe.gather(fields), np.array([fz[0] > 0]), np.array([fz[1] > 0]), d.sensordata[None])
        total = fz[0] + fz[1]
        assert res["load_n"][0] == pytest.approx(total, abs=1e-6)
        if total > 1.0:
            out.append((res["share_r"][0], fz[1] / total))
    return np.array(out)


def test_load_split_from_the_foot_force_sensors_is_exact():
    from pengu_sim.gait_check import add_foot_force_sensors
    from pengu_sim.model import build_spec

    spec = build_spec("C6", 0.5)
    add_foot_force_sensors(spec)
    s = _rocking_load_samples(spec.compile())
    np.testing.assert_allclose(s[:, 0], s[:, 1], atol=1e-9)
    assert s[:, 1].min() < 0.3 and s[:, 1].max() > 0.7          # the test case did shift the load


def test_load_split_from_the_root_wrench_without_sensors():
    """Without the sensors: the contacts' resultant wrench split between the feet (exact for one contact
    point per foot; the mesh soles touch at several, so it is an approximation, pinned here)."""
    from pengu_sim.model import build_model

    s = _rocking_load_samples(build_model("C6", 0.5))
    err = np.abs(s[:, 0] - s[:, 1])
    assert np.percentile(err, 90) < 0.2                      # documented in pengu_sim.gait_check: 0.18

    def single(x):
        return np.where(x >= 0.8, 1, np.where(x <= 0.2, -1, 0))

    assert (single(s[:, 0]) == single(s[:, 1])).mean() >= 0.85   # documented: 90 %
    assert s[:, 1].min() < 0.3 and s[:, 1].max() > 0.7


def test_the_runners_model_measures_the_load_with_sensors_and_the_same_physics():
    from pengu_sim.model import build_model
    from pengu_sim.runner import build_rollout_model, rollout_batch

    cfg, mu, *p = WALKERS["C6"]
    kw = dict(f_hz=[p[0]], hip_phase_deg=[p[1]], leg_amp_deg=[p[2]], hip_amp_deg=[p[3]], hip_offset_deg=[p[4]],
              rollout_s=2.0)
    model = build_rollout_model(cfg, mu)
    assert GaitProbe(model).force_adr is not None and GaitProbe(build_model(cfg, mu)).force_adr is None
    a = rollout_batch(cfg, mu, model=model, **kw)
    b = rollout_batch(cfg, mu, model=build_model(cfg, mu), **kw)
    for c in ("fwd_speed_m_s", "clear_med_m", "torso_roll_rms_deg", "penetration_max_m", "sim_steps"):
        np.testing.assert_array_equal(a[c], b[c], err_msg=c)   # sensors do not change the dynamics


def test_loop_violation_and_clearance_on_a_known_pose():
    import mujoco

    from pengu_sim.model import build_model, reset_neutral

    m = build_model("C1", 0.5)
    d = mujoco.MjData(m)
    reset_neutral(m, d)
    probe = GaitProbe(m)

    def sample():
        mujoco.mj_kinematics(m, d)
        f = {name: getattr(d, name)[None].copy() for name in probe.FIELDS}
        f["geom_xmat"] = f["geom_xmat"].reshape(1, m.ngeom, 9)
        f["xmat"] = f["xmat"].reshape(1, m.nbody, 9)
        return probe.sample(probe.gather(f), np.array([True]), np.array([True]))

    base = sample()
    assert base["loop_violation"][0] < 1e-9
    d.qpos[m.jnt_qposadr[m.joint("leg_l_shin").id]] += 0.005        # open the left loop by 5 mm
    d.qpos[2] += 0.02                                                # and lift the robot 20 mm
    out = sample()
    assert out["loop_violation"][0] == pytest.approx(0.005, rel=1e-6)
    np.testing.assert_allclose(out["clear"][0] - base["clear"][0], [0.02 - 0.005, 0.02], atol=1e-9)


def _synthetic(n_strides=6, f=1.25, dtc=0.01, sub=10):
    """Two feet stepping cleanly: each foot 20 mm up once per stride, in contact otherwise."""
    period = int(round(1 / (f * dtc)))
    t = n_strides * period + 1
    k = np.arange(t)
    ph = (k % period) / period
    clear = np.zeros((1, t, 2))
    clear[0, :, 0] = np.where(ph < 0.3, 0.02 * np.sin(np.pi * ph / 0.3), -0.001)
    clear[0, :, 1] = np.where((ph >= 0.5) & (ph < 0.8), 0.015 * np.sin(np.pi * (ph - 0.5) / 0.3), -0.002)
    contact = np.repeat(clear[0, :t - 1] <= 0, sub, axis=0)[None]
    share = np.where(clear[0, :, 0] > 0, 1.0, np.where(clear[0, :, 1] > 0, 0.0, 0.5))[None]
    roll = np.where(share > 0.9, 0.05, np.where(share < 0.1, -0.05, 0.0))
    roll = np.where(np.arange(t)[None] % 2 == 0, roll, -roll * (share != 0.5))   # half the time the wrong way
    pitch = 0.1 * np.sin(2 * np.pi * k / period)[None]
    return dict(clear=clear, loop_violation=np.full((1, t), 1e-4), share_r=share, load_n=np.full((1, t), 20.0),
                roll=roll, pitch=pitch, contact=contact, k_m0=0, k_end=np.array([t - 1]), sub=sub,
                f=np.array([f]), dtc=dtc, weight_n=23.0, clip_ticks=np.array([(t - 1) / 4]))


def test_metrics_on_a_synthetic_clean_step():
    g = gait_check_metrics(**_synthetic())
    assert set(g) == set(GAIT_CHECK_COLUMNS) - {"torso_clamp_frac"}   # the runner counts that one itself
    assert g["clear_l_max_m"][0] == pytest.approx(0.02, abs=2e-4)
    assert g["clear_r_max_m"][0] == pytest.approx(0.015, abs=2e-4)
    assert g["clear_med_m"][0] == pytest.approx(0.015, abs=2e-4)          # the smaller foot's
    assert g["contact_changes_per_stride"][0] == pytest.approx(2.0, abs=0.2)
    assert g["penetration_max_m"][0] == pytest.approx(0.002)
    assert g["loop_violation_max_m"][0] == pytest.approx(1e-4)
    assert g["torso_pitch_range_deg"][0] == pytest.approx(math.degrees(0.2), rel=1e-3)
    assert g["vel_clip_frac"][0] == pytest.approx(0.25)
    assert 0.45 < g["single_load_frac"][0] < 0.65                          # 60 % of the cycle in swing
    assert g["lean_loaded_frac"][0] == pytest.approx(0.5, abs=0.05)        # every other tick leans wrong
    rms = math.degrees(math.sqrt(0.05 ** 2 * g["single_load_frac"][0]))
    assert g["torso_roll_rms_deg"][0] == pytest.approx(rms, rel=0.05)


def test_metrics_of_a_fall_before_the_window_are_nan():
    s = _synthetic()
    s["k_end"] = np.array([0])
    g = gait_check_metrics(**s)
    assert g and all(np.isnan(v[0]) for v in g.values())


def test_short_real_rollout_is_sane():
    from pengu_sim.runner import rollout_batch

    cfg, mu, *p = WALKERS["C6"]
    a = np.array([p, [1.5, 20, 80, 12, 25]], float)
    rows = rollout_batch(cfg, mu, f_hz=a[:, 0], hip_phase_deg=a[:, 1], leg_amp_deg=a[:, 2], hip_amp_deg=a[:, 3],
                         hip_offset_deg=a[:, 4], rollout_s=4.0)
    for c in GAIT_CHECK_COLUMNS:
        assert rows[c].shape == (2,) and np.all(np.isfinite(rows[c])), c
    assert np.all(rows["clear_l_max_m"] > -0.01) and np.all(rows["clear_l_max_m"] < 0.06)
    assert np.all(rows["clear_med_m"] <= np.minimum(rows["clear_l_max_m"], rows["clear_r_max_m"]) + 1e-12)
    assert np.all((rows["penetration_max_m"] >= 0) & (rows["penetration_max_m"] < 0.02))
    assert np.all((rows["loop_violation_max_m"] >= 0) & (rows["loop_violation_max_m"] < 0.005))
    for c in ("single_load_frac", "lean_loaded_frac", "vel_clip_frac"):
        assert np.all((rows[c] >= 0) & (rows[c] <= 1)), c
    assert np.all(rows["contact_changes_per_stride"] >= 0)
    assert np.all((rows["torso_roll_rms_deg"] >= 0) & (rows["torso_roll_rms_deg"] < 45))
    assert np.all((rows["torso_pitch_range_deg"] >= 0) & (rows["torso_pitch_range_deg"] < 90))
    # the firmware's limiter column is the complement of the "firmware" velocity reading
    np.testing.assert_allclose(rows["vel_clip_frac"], 1.0 - rows["vel_ok_frac_firmware"])
