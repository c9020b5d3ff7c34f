"""Model variants (pengu_sim.model.variants), the stance slip split (pengu_sim.slip) and the
electrical model (pengu_sim.electrical)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from sim_helpers import WALKERS
from pengu.errors import InvalidValue
from pengu_sim import electrical
from pengu_sim.model import build_model
from pengu.constants import JOINTS
from pengu_sim.model.variants import FULL_PWM_ERROR_RAD, STANDARD_SET, VARIANTS, Variant, get_variant


def _fields(model):
    """The model numbers a variant may change."""
    j = model.jnt_dofadr[model.joint("hip_l").id]
    foot = model.geom("foot_l").id
    mesh = model.geom_dataid[foot]
    a, k = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    return dict(timestep=float(model.opt.timestep), cone=int(model.opt.cone), impratio=float(model.opt.impratio),
                solref=tuple(model.pair_solref[0]), damping=float(model.dof_damping[j]),
                forcerange=tuple(model.actuator_forcerange[1]), kp=float(model.actuator_gainprm[1, 0]), foot_pos=tuple(model.geom_pos[foot]),
                site_pos=tuple(model.site_pos[model.site("foot_l").id]), verts=model.mesh_vert[a:a + k].tobytes())


def test_default_variant_is_the_documented_model():
    """The variants' defaults are the model's own numbers (so each variant moves only its one choice)."""
    d = Variant("x", "x")
    m = build_model("C1", 0.1)
    f = _fields(m)
    assert f["timestep"] == d.timestep_s and f["impratio"] == d.impratio and f["cone"] == 0   # pyramidal
    assert f["solref"] == (d.contact_timeconst_s, d.contact_dampratio)
    assert f["forcerange"] == (-d.stall_torque_nm, d.stall_torque_nm)
    assert f["damping"] == pytest.approx(d.servo_damping, rel=1e-4)      # 0.8042 in pengu.xml = 4.8 / 342 deg/s
    assert m.actuator_gainprm[0, 0] == pytest.approx(d.servo_kp, rel=1e-3)   # 22.1 in pengu.xml
    assert (d.stall_torque_nm, d.supply_v) == (4.8, 14.8)                # the 14.8 V row (two 2S in series)
    assert _fields(build_model("C1", 0.1, variant="default")) == f
    assert get_variant(None).is_default and get_variant("default").is_default


@pytest.mark.parametrize("name", [n for n in STANDARD_SET if n != "default"])
def test_each_variant_changes_only_its_choice(name):
    v = VARIANTS[name]
    base, var = _fields(build_model("C3", 0.3)), _fields(build_model("C3", 0.3, variant=name))
    changed = {k for k in base if base[k] != var[k]}
    expect = set()
    if v.timestep_s != 0.001:
        expect.add("timestep")
    if v.cone != "pyramidal":
        expect.add("cone")
    if v.impratio != 1.0:
        expect.add("impratio")
    if (v.contact_timeconst_s, v.contact_dampratio) != (0.03, 2.0):
        expect.add("solref")
    if v.name.startswith("supply-") or v.name == "servo-study-figures":
        expect |= {"damping", "forcerange", "kp"}
    if v.sole_radius_scale != 1.0:   # (MuJoCo recentres a mesh on its centroid: the compiled geom frame moves too)
        expect |= {"verts", "foot_pos"}
    if v.sole_lateral_shift_m:
        expect |= {"foot_pos", "site_pos"}
    assert expect and changed == expect
    m = build_model("C3", 0.3, variant=name)
    if "solref" in expect:
        assert tuple(m.pair_solref[0]) == pytest.approx((v.contact_timeconst_s, v.contact_dampratio))
    if v.sole_lateral_shift_m:    # the left sole moves along +y by the shift (outward), the right along -y
        dy = m.site_pos[m.site("foot_l").id][1] - build_model("C3", 0.3).site_pos[m.site("foot_l").id][1]
        dyr = m.site_pos[m.site("foot_r").id][1] - build_model("C3", 0.3).site_pos[m.site("foot_r").id][1]
        assert dy == pytest.approx(v.sole_lateral_shift_m) and dyr == pytest.approx(-v.sole_lateral_shift_m)


def test_supply_variants_follow_the_data_sheet_line():
    torque, speed = electrical.supply_servo_figures(12.0)
    assert torque == 4.1 and math.degrees(speed) == pytest.approx(276.0)       # 46 rev/min
    # the data sheet's other rows, as printed (not scaled from 12 V)
    torque, speed = electrical.supply_servo_figures(14.8)
    assert torque == 4.8 and math.degrees(speed) == pytest.approx(342.0)       # 57 rev/min
    torque, speed = electrical.supply_servo_figures(11.1)
    assert torque == 3.8 and math.degrees(speed) == pytest.approx(258.0)       # 43 rev/min
    torque, speed = electrical.supply_servo_figures(13.4)                      # halfway 12 .. 14.8
    assert torque == pytest.approx(4.45) and math.degrees(speed) == pytest.approx(309.0)
    # below the rating: the 11.1 V row scaled by V / 11.1 V
    torque, speed = electrical.supply_servo_figures(7.4)
    assert torque == pytest.approx(3.8 * 7.4 / 11.1) and math.degrees(speed) == pytest.approx(258 * 7.4 / 11.1)
    m = build_model("C1", 0.1, variant="supply-7.4v")
    j = m.jnt_dofadr[m.joint("leg_l").id]
    assert m.actuator_forcerange[3, 1] == pytest.approx(2.533, abs=1e-3)
    assert m.actuator_forcerange[3, 1] / m.dof_damping[j] == pytest.approx(math.radians(172.0), rel=1e-3)
    assert m.actuator_gainprm[3, 0] == pytest.approx(m.actuator_forcerange[3, 1] / FULL_PWM_ERROR_RAD)   # kp follows the supply
    assert "supply-14.8v" not in VARIANTS            # the default is the 14.8 V row


def test_standard_supply_variants_span_the_robots_four_cells():
    """The standard set's supplies are the ends of the supply the robot walks on: the firmware's
    low-battery limit (4 x 3.2 V) and a full charge (4 x 4.2 V), the data sheet's rows linear
    between 12 and 14.8 V and the 14.8 V row scaled by V / 14.8 V above it. The readings of the
    supply before it was settled, all below the low-battery limit, are alternative models."""
    from pengu import _shim, supply

    low, full = VARIANTS["supply-12.8v"], VARIANTS["supply-16.8v"]
    assert low.supply_v == supply.LOW_V == pytest.approx(float(_shim.LOW_BATTERY_V))
    assert full.supply_v == supply.FULL_V == 16.8
    assert low.stall_torque_nm == pytest.approx(4.1 + 0.8 / 2.8 * 0.7)
    assert math.degrees(low.no_load_speed_rad_s) == pytest.approx((46.0 + 0.8 / 2.8 * 11.0) * 6.0)
    assert full.stall_torque_nm == pytest.approx(4.8 * 16.8 / 14.8)
    assert math.degrees(full.no_load_speed_rad_s) == pytest.approx(57.0 * 6.0 * 16.8 / 14.8)
    supplies = [n for n in STANDARD_SET if n.startswith("supply-")]
    assert supplies == ["supply-12.8v", "supply-16.8v"]
    for old in ("supply-7.4v", "supply-11.1v", "supply-12v"):
        assert old in VARIANTS and old not in STANDARD_SET and VARIANTS[old].supply_v < supply.LOW_V


def test_servo_study_figures_is_the_model_before_the_supply_was_settled():
    """The old default servo, exactly: 4.1 N·m clamp, kp 19, damping 0.6636 (354 deg/s), 12 V power."""
    v = VARIANTS["servo-study-figures"]
    m = build_model("C1", 0.1, variant=v)
    for i, joint in enumerate(JOINTS):
        assert m.actuator_forcerange[i, 1] == 4.1 and m.actuator_gainprm[i, 0] == 19.0
        assert m.actuator_biasprm[i, 1] == -19.0
        assert m.dof_damping[m.jnt_dofadr[m.joint(joint).id]] == 0.6636
    assert v.supply_v == 12.0 and v.name in STANDARD_SET


def test_unknown_variant_is_one_line():
    with pytest.raises(InvalidValue, match=r"unknown model variant 'ice'; one of default, cone-elliptic"):
        get_variant("ice")
    from pengu.cli.main import cli as main

    res = CliRunner().invoke(main, ["sim", "run", "--variant", "ice"])
    assert res.exit_code != 0
    assert "unknown model variant 'ice'" in res.output and "supply-7.4v" in res.output
    assert "Traceback" not in res.output


def test_servo_power_known_answers():
    d = np.full(5, electrical.XM430_STALL_TORQUE_NM / electrical.XM430_NO_LOAD_RAD_S)
    stall = electrical.servo_power_w(np.full(5, 4.1), np.zeros(5), d)
    assert stall == pytest.approx(np.full(5, 12.0 * 2.3))             # at stall the supply gives V · I_stall
    free = electrical.servo_power_w(d * electrical.XM430_NO_LOAD_RAD_S, np.full(5, electrical.XM430_NO_LOAD_RAD_S), d)
    assert free == pytest.approx(np.zeros(5), abs=1e-12)                # no load, no friction: no current
    # overhauled: the joint turns faster than the torque-speed line of its drive (0 < F < d ω), the
    # motor generates (P = u V I < 0 with duty u = F / stall torque): not returned to the supply
    brake = electrical.servo_power_w(np.full(5, 1.0), np.full(5, 3.0), d)
    assert (brake == 0).all()
    u, current = 1.0 / 4.1, (1.0 - d[0] * 3.0) / electrical.K_T_NM_A
    assert u * 12.0 * current < 0
    # driving: the supply power is the duty times V times the motor current (P = I^2 R + K_e I w)
    drive = electrical.servo_power_w(np.full(5, 2.0), np.full(5, 1.0), d)
    assert drive == pytest.approx(np.full(5, (2.0 / 4.1) * 12.0 * (2.0 - d[0]) / electrical.K_T_NM_A))
    assert electrical.standing_power_w(12.0) == pytest.approx(5 * 0.04 * 12 + electrical.BOARD_W + electrical.IMU_W)


def test_slip_meter_classifies_and_measures_travel():
    """Synthetic sensor rows: a loaded foot sliding at the friction limit, one creeping inside it,
    and a rolling sole whose material point at the centre of pressure does not move."""
    from pengu_sim.runner import build_rollout_model
    from pengu_sim.sensors import SensorLayout
    from pengu_sim.slip import SlipMeter

    mu = 0.1
    m = build_rollout_model("C1", mu)
    lay = SensorLayout(m)
    meter = SlipMeter(m, lay, 3, mu)
    assert meter.ok and not meter.elliptic
    rec = np.zeros((3, 10, m.nsensordata))
    fn = 20.0
    for foot in range(2):
        rec[:, :, meter.force[foot] + 2] = fn if foot == 0 else 0.0        # the left foot carries the robot
    rec[0, :, meter.force[0]] = mu * fn                                    # at the limit
    rec[0, :, meter.lin[0]] = 0.05                                         # sliding 0.05 m/s forward
    rec[1, :, meter.force[0]] = 0.5 * mu * fn                              # inside it
    rec[1, :, meter.lin[0] + 1] = 0.02                                     # creeping 0.02 m/s sideways
    # rolling about x at 1 rad/s with the contact 0.05 m below the site: v_site = +0.05 y cancels ω × r
    rec[2, :, meter.force[0] + 1] = 0.6 * mu * fn
    rec[2, :, meter.ang[0]] = 1.0
    rec[2, :, meter.cop[0] + 2] = -0.05
    rec[2, :, meter.lin[0] + 1] = -0.05
    rec[:, :, meter.lin[1]] = 1.0                                          # the unloaded foot moves: not stance
    meter.add(rec, np.arange(3), 0.001)
    assert meter.slide[0, 0] == pytest.approx(0.05 * 0.01) and meter.creep[0, 0] == 0
    assert meter.creep[1, 0] == pytest.approx(0.02 * 0.01) and meter.slide[1, 0] == 0
    assert meter.slide[2].sum() + meter.creep[2].sum() == pytest.approx(0.0, abs=1e-15)
    assert (meter.slide[:, 1] == 0).all() and (meter.creep[:, 1] == 0).all()
    cols = meter.columns(np.array([0.5, 0.5, 0.5]))
    assert cols["stance_slide_m_per_stride"][0] == pytest.approx(0.05 * 0.01 * 0.5 / 0.5)
    assert cols["stance_creep_frac"][0] == 0 and cols["stance_creep_frac"][1] == 1
    assert math.isnan(cols["stance_creep_frac"][2])
    # the pyramidal cone bounds |f_x| + |f_y|: a diagonal force at 0.71 mu f_n each way is at the limit
    m2 = SlipMeter(m, lay, 1, mu)
    r2 = np.zeros((1, 1, m.nsensordata))
    r2[0, 0, meter.force[0]:meter.force[0] + 3] = (0.5 * mu * fn, 0.5 * mu * fn, fn)
    r2[0, 0, meter.lin[0]] = 0.1
    m2.add(r2, np.arange(1), 0.001)
    assert m2.slide[0, 0] > 0 and m2.creep[0, 0] == 0


def test_slip_meter_on_one_point_feet_uses_the_whole_elliptic_cone():
    """On feet-under-hips-patch (one contact per foot, elliptic cone, condim 6) the limit test is
    ||(f_t/mu, tau_spin/mu_spin, tau_roll/mu_roll)|| >= (1 - eps) f_n: a foot whose rolling torque
    uses the cone slides with little tangential force; the soles' models carry no torque sensors."""
    from pengu_sim.runner import build_rollout_model
    from pengu_sim.sensors import SensorLayout
    from pengu_sim.slip import TORQUE_SENSORS, SlipMeter

    mu, fn = 0.1, 20.0
    m = build_rollout_model("C6", mu, variant="feet-under-hips-patch")
    meter = SlipMeter(m, SensorLayout(m), 3, mu)
    assert meter.ok and meter.elliptic and meter.torque is not None
    rec = np.zeros((3, 10, m.nsensordata))
    rec[:, :, meter.force[0] + 2] = fn
    rec[:, :, meter.lin[0] + 1] = 0.02                                       # 0.02 m/s sideways
    rec[:, :, meter.force[0] + 1] = 0.3 * mu * fn                            # tangential force 0.3 mu f_n
    rec[0, :, meter.torque[0]] = 0.99 * 0.01 * fn                            # rolling at the patch's limit
    rec[1, :, meter.torque[0] + 2] = 0.99 * m.pair_friction[0][2] * fn       # spinning at its limit
    meter.add(rec, np.arange(3), 0.001)                                      # row 2: neither: creep
    assert meter.slide[0, 0] > 0 and meter.creep[0, 0] == 0
    assert meter.slide[1, 0] > 0 and meter.creep[1, 0] == 0
    assert meter.creep[2, 0] == pytest.approx(0.02 * 0.01) and meter.slide[2, 0] == 0
    for variant in (None, "cone-elliptic", "feet-under-hips"):              # meshes or pyramidal: no torques
        mm = build_rollout_model("C6", mu, variant=variant)
        assert not any(mm.sensor(i).name in TORQUE_SENSORS for i in range(mm.nsensor))
        assert SlipMeter(mm, SensorLayout(mm), 1, mu).torque is None


def test_slip_meter_does_not_split_rolling_mesh_feet():
    """Rolling resistance without a torque test (a mesh foot with the patch, feet-under-hips-mesh-patch;
    a one-point foot with the patch on the pyramidal cone) has no friction-limit test
    (pengu_sim.slip): the slip columns are NaN, not the force test's creep; the one-point patch
    feet on the elliptic cone and the soles on either cone keep theirs."""
    from pengu_sim.runner import build_rollout_model, rollout_batch
    from pengu_sim.sensors import SensorLayout
    from pengu_sim.slip import SlipMeter

    pyramid_patch = Variant("x", "x", feet="ellipsoids", rolling_patch_m=0.01)   # no torque test on the pyramid
    for variant, measured in (("feet-under-hips-mesh-patch", False), (pyramid_patch, False),
                              ("feet-under-hips-patch", True), ("cone-elliptic", True), (None, True)):
        m = build_rollout_model("C6", 0.1, variant=variant)
        assert SlipMeter(m, SensorLayout(m), 1, 0.1).ok is measured, variant
    r = rollout_batch("C6", 0.1, f_hz=[1.6], hip_phase_deg=[330.0], leg_amp_deg=[70.0], hip_amp_deg=[12.0],
                      hip_offset_deg=[30.0], variant="feet-under-hips-mesh-patch", rollout_s=6.0)
    for col in ("stance_slide_m_per_stride", "stance_creep_m_per_stride", "stance_creep_frac"):
        assert np.isnan(r[col][0]), col
    assert np.isfinite(r["fwd_speed_m_s"][0])


def test_run_json_has_the_variant_slip_and_power():
    from pengu.cli.main import cli as main

    cfg, mu, f, ph, la, ha, ho = WALKERS["C1"]
    args = ["sim", "run", "--config", cfg, "--mu", str(mu), "--json"]
    res = CliRunner().invoke(main, args)
    assert res.exit_code == 0, res.output
    row = json.loads(res.output)
    assert row["variant"] == "default" and row["success"]
    slide, creep = row["stance_slide_m_per_stride"], row["stance_creep_m_per_stride"]
    assert slide > 0 and creep > 0 and row["stance_creep_frac"] == pytest.approx(creep / (slide + creep))
    # the robot walks: more than its standing draw, a COT from its own speed
    assert row["power_w"] > electrical.standing_power_w(12.0)
    assert row["cot"] == pytest.approx(row["power_w"] / (2.29 * 9.81 * row["fwd_speed_m_s"]))
    res = CliRunner().invoke(main, [*args, "--variant", "timestep-0.5ms"])
    assert res.exit_code == 0, res.output
    half = json.loads(res.output)
    assert half["variant"] == "timestep-0.5ms" and half["sim_steps"] == 2 * row["sim_steps"]


def test_feet_under_hips_are_ellipsoids_under_the_hips():
    """The alternative feet: one ellipsoid per leg, centred under its hip (5 mm inward for -in5mm),
    lowest point where the sole's was (so the robot stands at the same hip height)."""
    import mujoco

    from pengu_sim.model import reset_neutral

    for name, inward_m in (("feet-under-hips", 0.0), ("feet-under-hips-in5mm", 0.005)):
        m = build_model("C3", 0.1, variant=name)
        d = mujoco.MjData(m)
        reset_neutral(m, d)
        for side, sign in (("l", 1.0), ("r", -1.0)):
            g = m.geom(f"foot_{side}").id
            assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_ELLIPSOID
            ax, ay, az = m.geom_size[g]
            assert ax ** 2 / az == pytest.approx(0.36) and ay ** 2 / az == pytest.approx(0.09)   # radii
            assert d.geom_xpos[g][1] == pytest.approx(sign * (0.055 - inward_m), abs=1e-4)
            assert d.geom_xpos[g][2] - az == pytest.approx(0.0, abs=2e-3)      # lowest point on the floor
    assert "feet-under-hips" not in STANDARD_SET and "friction-stiff" not in STANDARD_SET


def test_friction_stiff_sets_the_friction_rows_solref_on_an_elliptic_cone():
    m = build_model("C1", 0.1, variant="friction-stiff")
    assert int(m.opt.cone) == 1      # elliptic
    assert tuple(m.pair_solreffriction[0]) == (0.005, 1.0) and tuple(m.pair_solref[0]) == (0.03, 2.0)


@pytest.mark.parametrize("kwargs, fragment", [
    (dict(feet="hooves"), "soles, ellipsoids or hip-meshes"),
    (dict(feet="ellipsoids", foot_semi_axes_m=(0.06, 0.0, 0.01)), "three semi-axes"),
    (dict(feet="ellipsoids", foot_inward_m=0.2), "foot_inward_m 0.2 outside"),
    (dict(foot_inward_m=0.01), "apply to feet under the hips"),
    (dict(friction_solref=(0.005, 1.0)), "needs cone='elliptic'"),
    (dict(cone="elliptic", friction_solref=(0.0, 1.0)), "friction_solref"),
    (dict(torsional_patch_m=0.0), "torsional_patch_m 0.0: a length in"),
    (dict(contact_solimp_width_m=float("nan")), "contact_solimp_width_m nan: a length in"),
    (dict(rolling_patch_m=0.0), "rolling_patch_m 0.0: a length in"),
    (dict(rolling_patch_m=0.5), "rolling_patch_m 0.5: a length in"),
])
def test_alternative_fields_refuse_bad_values(kwargs, fragment):
    with pytest.raises(InvalidValue, match=fragment):
        Variant("bad", "bad", **kwargs)


def test_feet_under_hips_give_the_high_com_more_single_support():
    """The mechanism of README "Feet under the hips": on feet 110 mm apart, the high COM falls back
    more slowly, so C6 unloads a foot for a third of the cycle where C1 stays in double support
    (measured 0.33 against 0.00; seed 0, phase 60 deg, A_leg 70 deg, mu 0.1)."""
    from pengu_sim.runner import rollout_batch

    ss = {}
    for cfg in ("C1", "C6"):
        r = rollout_batch(cfg, 0.1, f_hz=[1.6], hip_phase_deg=[60.0], leg_amp_deg=[70.0], hip_amp_deg=[12.0],
                          hip_offset_deg=[30.0], variant="feet-under-hips", early_stop=False)
        assert not r["fell"][0]
        ss[cfg] = float(r["single_support_frac"][0])
    assert ss["C1"] < 0.1 and ss["C6"] > ss["C1"] + 0.2, ss


def test_a_fit_parameter_file_is_a_variant_named_by_its_content(tmp_path):
    """`--variant FILE`: the identified servo numbers replace the XML's; the name carries the file's
    hash so that a changed file is refused; a delay (not a model field) is refused."""
    from pengu_sim.model.variants import fit_file_variant
    from pengu_sim.sysid.servo import ServoParams

    nominal = ServoParams.from_model(build_model("C6", 0.1))
    fitted = nominal.perturbed(kp_scale=0.8, damping_scale=1.3, armature_scale=2.0, frictionloss_add=0.02,
                               torque_limit_nm=3.8)
    path = tmp_path / "fit.json"
    fitted.save(path)
    v = get_variant(str(path))
    assert v.name.startswith(f"{path}@") and len(v.name.split("@")[-1]) == 12
    got = ServoParams.from_model(build_model("C6", 0.1, variant=v))
    for k in ("kp", "damping", "armature", "frictionloss", "torque_limit_nm"):
        assert np.allclose(getattr(got, k), getattr(fitted, k)), k
    m = build_model("C6", 0.1, variant=v)
    assert np.allclose(m.actuator_biasprm[:, 1], -fitted.kp)          # position actuator: bias = -kp
    assert get_variant(v.name) == v                                   # a worker resolves the name again
    fitted.perturbed(kp_scale=1.1).save(path)
    with pytest.raises(InvalidValue, match="has changed since"):
        get_variant(v.name)
    fitted.perturbed(delay_s=0.008).save(path)
    with pytest.raises(InvalidValue, match="delay_s 0.008"):
        fit_file_variant(str(path))
    with pytest.raises(InvalidValue, match="no such parameter file"):
        get_variant(str(tmp_path / "missing.json"))


def test_noslip_variant_changes_only_the_noslip_iterations():
    base, var = build_model("C3", 0.3), build_model("C3", 0.3, variant="noslip-10")
    assert base.opt.noslip_iterations == 0 and var.opt.noslip_iterations == 10
    assert _fields(base) == _fields(var)
    assert "noslip-10" not in STANDARD_SET
    with pytest.raises(InvalidValue, match=r"noslip_iterations 101.*\[0, 100\]"):
        Variant("x", "x", noslip_iterations=101)
    with pytest.raises(InvalidValue, match=r"noslip_iterations 2\.5"):
        Variant("x", "x", noslip_iterations=2.5)


def test_feet_under_hips_patch_resists_rolling_with_the_patch():
    """The contact patch's resistance to rolling: condim 6 with the roll coefficients set to the
    patch (0.01 m) at every mu, on the elliptic cone at 0.018 s; the default keeps condim 4."""
    import mujoco

    for mu, name in ((0.1, "feet-under-hips-patch"), (0.5, "feet-under-hips-patch"),
                     (0.1, "feet-under-hips-patch-deep")):
        m = build_model("C6", mu, variant=name)
        assert int(m.opt.cone) == int(mujoco.mjtCone.mjCONE_ELLIPTIC)
        for i in range(m.npair):
            assert int(m.pair_dim[i]) == 6
            assert tuple(m.pair_friction[i][:2]) == (mu, mu)
            assert tuple(m.pair_friction[i][3:]) == (0.01, 0.01)
            assert m.pair_solref[i][0] == pytest.approx(0.018)
        g = m.geom("foot_l").id
        assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_ELLIPSOID
        ax, ay, az = m.geom_size[g]
        assert ax ** 2 / az == pytest.approx(0.36) and ay ** 2 / az == pytest.approx(0.09)   # radii at the bottom
        assert az == pytest.approx(0.04 if name.endswith("deep") else 0.01)
    base = build_model("C6", 0.1)
    assert all(int(d) == 4 for d in base.pair_dim) and base.pair_friction[0][3] == pytest.approx(1e-4)
    assert "feet-under-hips-patch" not in STANDARD_SET


def test_feet_under_hips_patch_low_com_shuffles_high_com_steps():
    """README "Feet under the hips, with the contact patch": C1 stays in double support on every
    gait tried, C6 stands on at least one of them with real steps (>= 3 mm clearance median,
    <= 4 contact changes per foot per stride) and single support of at least half the cycle
    (measured at hip phase 0/30/330 deg, A_leg 70 deg, seed 0: C1 single support 0.04-0.14,
    C6 0.38-0.75, all standing). A fall of C6 at the margin on another machine leaves one
    standing gait of three."""
    from pengu_sim.runner import rollout_batch

    rows = {}
    for cfg in ("C1", "C6"):
        rows[cfg] = rollout_batch(cfg, 0.1, f_hz=[1.6] * 3, hip_phase_deg=[0.0, 30.0, 330.0], leg_amp_deg=[70.0] * 3,
                                  hip_amp_deg=[12.0] * 3, hip_offset_deg=[30.0] * 3,
                                  variant="feet-under-hips-patch", early_stop=False)
    c1, c6 = rows["C1"], rows["C6"]
    assert not c1["fell"].any() and (c1["single_support_frac"] < 0.3).all(), c1["single_support_frac"]
    steps = (~c6["fell"]) & (c6["single_support_frac"] >= 0.5) & (c6["clear_med_m"] >= 0.003) \
        & (c6["contact_changes_per_stride"] <= 4)
    assert steps.any(), (c6["fell"], c6["single_support_frac"], c6["clear_med_m"], c6["contact_changes_per_stride"])


def test_feet_under_hips_mesh_patch_is_a_constant_radius_foot_under_the_hip():
    """feet-under-hips-mesh-patch: a mesh foot centred under each hip (the soles' 118 mm length,
    60 mm wide), every bottom vertex on the surface of the two constant radii (0.36 m fore-aft,
    0.09 m sideways), the patch model's contact; its grid and radius scale are the variant's."""
    import mujoco

    from pengu_sim.model import feet

    m = build_model("C6", 0.1, variant="feet-under-hips-mesh-patch")
    assert int(m.opt.cone) == int(mujoco.mjtCone.mjCONE_ELLIPTIC)
    assert all(int(d) == 6 for d in m.pair_dim) and tuple(m.pair_friction[0][3:]) == (0.01, 0.01)
    for side in ("l", "r"):
        g = m.geom(f"foot_{side}").id
        assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
        assert m.geom_pos[g][1] == pytest.approx(0.0, abs=1e-9)   # under the hip (MuJoCo recentres z)
        assert tuple(m.site_pos[m.site(f"foot_{side}").id]) == pytest.approx((0.0, 0.0, -feet.FOOT_BELOW_PIN_M))
    v = feet.hip_foot_vertices()
    assert 0.055 < v[:, 0].max() <= feet.SOLE_HALF_LENGTH_M and v[:, 1].max() == pytest.approx(0.03)
    bottom = v[v[:, 2] < feet.SOLE_TOP_M - 1e-9]
    for x, y, z in bottom:
        assert z == pytest.approx(0.09 - (0.09 ** 2 - y * y) ** 0.5 + 0.36 - (0.36 ** 2 - x * x) ** 0.5, abs=1e-6)
    scaled = build_model("C6", 0.1, variant=Variant("x", "x", feet="hip-meshes", sole_radius_scale=1.2, sole_grid=20))
    mesh = int(scaled.geom_dataid[scaled.geom("foot_l").id])
    assert scaled.mesh_vertnum[mesh] == len(feet.hip_foot_vertices(0.108, 0.432, 20))
    assert "feet-under-hips-mesh-patch" not in STANDARD_SET
    with pytest.raises(InvalidValue, match="foot_semi_axes_m applies"):
        Variant("x", "x", feet="hip-meshes", foot_semi_axes_m=(0.1, 0.05, 0.02))
    with pytest.raises(InvalidValue, match="radius_lateral_m 0.02: must be above the foot's half-length, 0.059 m"):
        feet.hip_foot_vertices(0.02)


def test_sole_grid_variants_cut_the_same_surface_finer():
    """sole-grid-20/40: more mesh vertices on the same sole surface (every vertex's height is the
    surface's), nothing else; the default's mesh is the 10-point one."""
    from pengu_sim.model import feet

    base, fine = build_model("C1", 0.1), build_model("C1", 0.1, variant="sole-grid-40")
    mid = feet.sole_mid_y_m()
    for m, grid in ((base, 10), (fine, 40)):
        g = m.geom("foot_l").id
        mesh = int(m.geom_dataid[g])
        assert m.mesh_vertnum[mesh] == len(feet.sole_vertices("l", grid=grid)), grid
    assert fine.mesh_vertnum[int(fine.geom_dataid[fine.geom("foot_l").id])] > 10 * base.mesh_vertnum[0]
    assert tuple(base.pair_friction[0]) == tuple(fine.pair_friction[0])
    v = feet.sole_vertices("l", grid=40)
    bottom = v[v[:, 2] < feet.SOLE_TOP_M - 1e-9]
    for x, y, z in bottom[:: max(1, len(bottom) // 20)]:
        assert z == pytest.approx(feet.sole_height_m(x, y + mid), abs=1e-6)
    assert "sole-grid-40" not in STANDARD_SET
    with pytest.raises(InvalidValue, match="sole_grid 1: an integer"):
        Variant("x", "x", sole_grid=1)


def test_compose_moves_a_standard_choice_onto_another_model():
    """BASE+MOVED: what MOVED changes of the default, BASE gets (the contact's time constant and damping
    ratio and the radius scale relative, the placement shifted, the rest set; the cone flipped);
    composing on the default is the moved variant itself, so its rows stay the standard set's."""
    from pengu_sim.model.variants import compose

    base = get_variant("feet-under-hips-patch-deep")
    tc = get_variant("feet-under-hips-patch-deep+contact-tc-0.02")
    assert tc.name == "feet-under-hips-patch-deep+contact-tc-0.02"
    assert tc.contact_timeconst_s == pytest.approx(base.contact_timeconst_s * 0.02 / 0.03)
    assert tc.cone == base.cone == "elliptic" and tc.rolling_patch_m == base.rolling_patch_m
    assert tc.foot_semi_axes_m == base.foot_semi_axes_m and tc.feet == base.feet
    assert get_variant("feet-under-hips-patch-deep+cone-elliptic").cone == "pyramidal"   # flipped
    assert get_variant("feet-under-hips-patch+cone-elliptic").contact_timeconst_s == base.contact_timeconst_s
    shifted = compose(Variant("b", "b", sole_lateral_shift_m=0.004, sole_radius_scale=1.1), VARIANTS["sole-out-10mm"])
    assert shifted.sole_lateral_shift_m == pytest.approx(0.014) and shifted.sole_radius_scale == 1.1
    scaled = compose(Variant("b", "b", sole_radius_scale=1.1), VARIANTS["sole-radii-0.8"])
    assert scaled.sole_radius_scale == pytest.approx(0.88)
    supply = get_variant("feet-under-hips-patch+supply-12.8v")
    assert (supply.supply_v, supply.stall_torque_nm) == (VARIANTS["supply-12.8v"].supply_v,
                                                           VARIANTS["supply-12.8v"].stall_torque_nm)
    for name in STANDARD_SET:
        assert compose(VARIANTS["default"], VARIANTS[name]) is VARIANTS[name]
    assert get_variant("default+impratio-10") is VARIANTS["impratio-10"]
    two = get_variant("feet-under-hips-patch+impratio-10+timestep-0.5ms")
    assert (two.impratio, two.timestep_s, two.feet) == (10.0, 0.0005, "ellipsoids")
    with pytest.raises(InvalidValue, match="unknown model variant 'feet-under-hips-patch\\+slushy'"):
        get_variant("feet-under-hips-patch+slushy")
    # the composed model is the base model with the moved choice: here the solver's impratio alone
    m0, m1 = build_model("C6", 0.1, variant=base), build_model("C6", 0.1, variant="feet-under-hips-patch-deep+impratio-10")
    assert m1.opt.impratio == 10.0 and m0.opt.impratio == 1.0
    assert np.array_equal(m0.geom_size, m1.geom_size) and np.array_equal(m0.pair_solref, m1.pair_solref)


def test_sensitivity_base_runs_the_model_then_the_choices_moved_onto_it():
    from pengu.cli.main import cli as main

    res = CliRunner().invoke(main, ["sim", "sensitivity", "--base", "feet-under-hips-patch", "--variants",
                                    "default,impratio-10", "--no-sweep", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert [s["variant"] for s in out["summary"]] == ["feet-under-hips-patch", "feet-under-hips-patch+impratio-10"]
    assert {r["variant"] for r in out["rows"]} == {"feet-under-hips-patch", "feet-under-hips-patch+impratio-10"}
    assert all(s["rollouts"] == 6 for s in out["summary"])
