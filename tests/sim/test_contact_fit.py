"""`pengu sim fit --params contact` (pengu_sim.sysid.contact): mu from walking trials with motion capture."""
from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from pengu.errors import InvalidValue
from pengu_sim.sysid import contact

TRUE_MU = 0.15
GAITS = ((1.6, 240.0), (1.55, 250.0))      # two C4 gaits that walk at mu 0.1-0.5 (docs/walkers.md)


@pytest.fixture(scope="module")
def trials(tmp_path_factory):
    """Two simulated trials of C4 at mu 0.15 (seed 0), exported as a mocap system would record them."""
    from pengu_sim.mocap_export import export_trial

    d = tmp_path_factory.mktemp("walking")
    paths = []
    for i, (f, ph) in enumerate(GAITS):
        p = d / f"c4_{i}.c3d"
        export_trial("C4", TRUE_MU, p, None, f_hz=f, hip_phase_deg=ph, leg_amp_deg=70.0, hip_amp_deg=12.0,
                     hip_offset_deg=30.0, seed=0)
        paths.append(str(p))
    return paths


def test_known_answer_mu_0_15_is_recovered(trials):
    """The friction of the trials (0.15, not the model's 0.1) comes back within 10 % and inside its
    95 % interval, from other seeds than the trials' own (measured on this grid: 0.1464,
    [0.1345, 0.1607]; 0.1505, [0.135, 0.166] on the command's default grid)."""
    loaded = [contact.load_trial(p) for p in trials]
    assert [t.config for t in loaded] == ["C4", "C4"] and loaded[1].gait["f_hz"] == 1.55
    res = contact.fit_mu(loaded, seeds=(1, 2), coarse_points=9, fine_points=5)
    lo, hi = res["ci95"]
    assert res["determined"] and lo <= TRUE_MU <= hi, res
    assert abs(res["mu"] - TRUE_MU) <= 0.1 * TRUE_MU or hi - lo > 0.2 * TRUE_MU, res
    assert hi - lo < 0.1      # the trials do determine it
    c = dict((round(m, 4), v) for m, v in res["curve"])
    assert c[0.1] > res["chi2_min"] + contact.CHI2_95     # the model's own mu is refused by the trials


def test_a_trial_without_its_gait_is_one_line(tmp_path, trials):
    from pengu.analysis.io import read_mocap, write_mocap_c3d

    m = read_mocap(trials[0])
    m.meta = {k: v for k, v in m.meta.items() if k not in ("f_hz", "hip_phase_deg")}
    p = tmp_path / "bare.c3d"
    write_mocap_c3d(p, m)
    with pytest.raises(InvalidValue, match="lack f_hz, hip_phase_deg"):
        contact.load_trial(str(p))


def test_misfit_and_interval_rules():
    t = [contact.WalkingTrial("t", "C4", {}, {"fwd_speed_m_s": 0.1, "com_lateral_amp_m": 0.004,
                                                 "foot_sideways_speed_m_s": 0.001})]
    sims = np.array([[[0.1, 0.004, 0.001], [0.1, 0.004, 0.001]]])
    assert contact.chi2(t, sims) == 0.0
    sims[0, 0, 0] = 0.104; sims[0, 1, 0] = 0.104         # 2 floors off, no spread
    assert contact.chi2(t, sims) == pytest.approx(4.0)
    sims[0, 1, :] = np.nan                                 # a fall: a penalty per statistic
    assert contact.chi2(t, sims) == pytest.approx(contact.FALL_PENALTY * 3)
    mu = np.array([0.1, 0.2, 0.3, 0.4])
    lo, hi, closed = contact._interval(mu, np.array([10.0, 0.0, 2.0, 10.0]))
    assert closed and 0.1 < lo < 0.2 < 0.3 < hi < 0.4
    assert contact._interval(mu, np.array([0.0, 1.0, 2.0, 10.0]))[2] is False    # reaches the edge
    with pytest.raises(InvalidValue, match="at least two"):
        contact.fit_mu(t, seeds=(1,))


def test_cli_writes_the_fit_and_refuses_other_files(tmp_path, trials, monkeypatch):
    from pengu.cli.main import cli as main

    def fake(loaded, *, seeds):
        assert [t.path for t in loaded] == trials[:1] and seeds == (1, 2, 3)
        return {"kind": contact.FILE_KIND, "mu": 0.149, "ci95": [0.13, 0.17], "determined": True,
                "chi2_min": 0.5, "dof": 2, "rollouts": 60, "wall_s": 1.0}

    monkeypatch.setattr(contact, "fit_mu", fake)
    out = tmp_path / "contact.json"
    res = CliRunner().invoke(main, ["sim", "fit", "--params", "contact", trials[0], "--seeds", "3", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "mu 0.1490  95 % interval [0.1300, 0.1700]" in res.output
    assert json.loads(out.read_text())["mu"] == 0.149
    csv = tmp_path / "trial.csv"
    csv.write_text("t,x\n")
    res = CliRunner().invoke(main, ["sim", "fit", "--params", "contact", str(csv)])
    assert res.exit_code == 2 and "reads walking trials with motion capture (.c3d)" in res.output


def test_params_all_routes_the_trials_and_the_stand_logs(tmp_path, trials, monkeypatch):
    """--params all: the .c3d files go to the contact fit, the others to the servo fit, each to its file."""
    from pengu.cli.main import cli as main
    from pengu_sim.sysid import cli as sysid_cli

    seen = {}

    def fake_servo(logs, *args, as_json):
        seen["servo"] = list(logs)
        seen["servo_out"] = args[4]       # (per_joint, config, mu, max_iters, out, ...)
        return {"kind": "servo"}

    def fake_mu(loaded, *, seeds):
        seen["contact"] = [t.path for t in loaded]
        return {"kind": contact.FILE_KIND, "mu": 0.15, "ci95": [0.14, 0.16], "determined": True, "chi2_min": 0.1,
                "dof": 2, "rollouts": 8, "wall_s": 0.1}

    monkeypatch.setattr(sysid_cli, "_fit_servo", fake_servo)
    monkeypatch.setattr(contact, "fit_mu", fake_mu)
    stand = tmp_path / "stand.plog"
    stand.write_bytes(b"x")
    res = CliRunner().invoke(main, ["sim", "fit", "--params", "all", str(stand), trials[0], "--out",
                                    str(tmp_path / "servo.json"), "--contact-out", str(tmp_path / "contact.json"),
                                    "--json"])
    assert res.exit_code == 0, res.output
    assert seen == {"servo": [str(stand)], "servo_out": str(tmp_path / "servo.json"), "contact": trials[:1]}
    out = json.loads(res.output)
    assert out["servo"] == {"kind": "servo"} and out["contact"]["mu"] == 0.15
    assert json.loads((tmp_path / "contact.json").read_text())["mu"] == 0.15
    res = CliRunner().invoke(main, ["sim", "fit", "--params", "all", trials[0]])
    assert res.exit_code == 2 and "needs stand logs and walking trials" in res.output


def test_a_dip_away_from_the_best_point_makes_it_undetermined():
    """A chaotic misfit that dips within the 95 % level away from its interval: NOT DETERMINED."""
    x = np.array([0.005, 0.01, 0.02, 0.03, 0.04, 0.06, 0.1])
    c = np.array([2.0, 16.0, 9.0, 0.0, 9.0, 18.0, 3.0])
    lo, hi, closed = contact._interval(x, c)
    assert closed and 0.02 < lo < 0.03 < hi < 0.04
    assert contact.outside_within_level(x, c, lo, hi) == [0.005, 0.1]
    c[0] = c[-1] = 5.0           # above the level: the interval stands alone
    assert contact.outside_within_level(x, c, lo, hi) == []


def test_contact_params_parse_and_set_the_model():
    import mujoco

    from pengu_sim.runner import build_rollout_model

    assert contact.parse_contact_params("mu") == ()
    assert contact.parse_contact_params("torsional, MU,timeconst") == ("timeconst", "torsional")
    assert contact.parse_contact_params("solimp,dampratio") == ("dampratio", "solimp")
    with pytest.raises(InvalidValue, match="'mu,rigidity': a comma-separated list of mu, timeconst, dampratio, "
                                           "torsional, solimp"):
        contact.parse_contact_params("mu,rigidity")
    with pytest.raises(InvalidValue, match="a comma-separated list"):
        contact.parse_contact_params("mu,,")
    for param, value, check in (
            ("timeconst", 0.012, lambda m, i: m.pair_solref[i][0] == 0.012),
            ("dampratio", 0.8, lambda m, i: m.pair_solref[i][1] == 0.8),
            ("torsional", 0.02, lambda m, i: m.pair_friction[i][2] == pytest.approx(0.02 * 0.15)),
            ("solimp", 0.004, lambda m, i: m.pair_solimp[i][2] == 0.004)):
        model = build_rollout_model("C4", 0.15, **contact.contact_model_kwargs(param, value))
        default = build_rollout_model("C4", 0.15)
        for name in ("foot_l_floor", "foot_r_floor"):
            i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_PAIR, name)
            assert check(model, i) and not check(default, i), (param, name)


def test_cli_prints_each_profile_and_its_verdict(tmp_path, trials, monkeypatch):
    from pengu.cli.main import cli as main

    def fake_mu(loaded, *, seeds):
        return {"kind": contact.FILE_KIND, "mu": 0.15, "ci95": [0.14, 0.16], "determined": True, "chi2_min": 0.1,
                "dof": 2, "rollouts": 8, "wall_s": 0.1, "also_within_95": []}

    def fake_profile(loaded, name, mu, *, seeds):
        assert mu == 0.15 and seeds == (1, 2)
        spec = contact.PROFILE_PARAMS[name]
        det = name == "dampratio"
        return {"param": name, "meaning": spec.meaning, "unit": spec.unit, "at_mu": mu, "best": 1.0 if det else 0.005,
                "ci95": [0.8, 1.3] if det else [0.004, 0.1], "determined": det,
                "also_within_95": [] if det else [0.1], "chi2_min": 0.2, "model_value": spec.model_value,
                "chi2_model_value": 9.0, "curve": [], "bounds": list(spec.bounds), "rollouts": 28, "wall_s": 1.0}

    monkeypatch.setattr(contact, "fit_mu", fake_mu)
    monkeypatch.setattr(contact, "profile_param", fake_profile)
    out = tmp_path / "contact.json"
    res = CliRunner().invoke(main, ["sim", "fit", "--params", "contact", trials[0], "--out", str(out),
                                    "--contact-params", "mu,dampratio,timeconst"])
    assert res.exit_code == 0, res.output
    assert "dampratio (foot-floor solref damping ratio) at mu 0.1500: best 1  95 % interval [0.8, 1.3]" in res.output
    assert "timeconst (foot-floor solref time constant) at mu 0.1500: NOT DETERMINED over [0.005, 0.1] s" \
        in res.output and "within the 95 % level also at 0.1" in res.output
    assert sorted(json.loads(out.read_text())["profiles"]) == ["dampratio", "timeconst"]
    res = CliRunner().invoke(main, ["sim", "fit", "--params", "contact", trials[0], "--contact-params", "stiff"])
    assert res.exit_code == 2 and "--contact-params 'stiff'" in res.output


def test_known_answer_damping_ratio_profile(tmp_path):
    """Trials made with the contact's damping ratio 1.0 (the model's: 2.0): the profile at the
    trials' μ refuses the model's value and finds about 1 (measured here: best 0.84, 95 % interval
    [0.750, 1.008], χ² 1.03 against 13.5 at 2.0; docs/sim-to-real.md has the 7-point profile)."""
    from pengu_sim.mocap_export import export_trial
    from pengu_sim.runner import build_rollout_model

    truth = 1.0
    model = build_rollout_model("C4", TRUE_MU, **contact.contact_model_kwargs("dampratio", truth))
    paths = []
    for i, (f, ph) in enumerate(GAITS):
        p = tmp_path / f"c4_damp_{i}.c3d"
        export_trial("C4", TRUE_MU, p, None, f_hz=f, hip_phase_deg=ph, leg_amp_deg=70.0, hip_amp_deg=12.0,
                     hip_offset_deg=30.0, seed=0, model=model)
        paths.append(str(p))
    res = contact.profile_param([contact.load_trial(p) for p in paths], "dampratio", TRUE_MU, seeds=(1, 2),
                                points=5)
    lo, hi = res["ci95"]
    assert res["determined"] and not res["also_within_95"], res
    assert lo <= 1.1 * truth and hi >= 0.9 * truth, res          # the truth, within 10 % of the interval
    assert hi < res["model_value"] and res["chi2_model_value"] > res["chi2_min"] + contact.CHI2_95, res


def test_a_contact_file_is_a_model_variant(tmp_path):
    """`--variant contact_params.json` sets what the profiles determined, keeps the rest, and names μ."""
    import mujoco

    from pengu_sim.model import build_spec
    from pengu_sim.model.variants import get_variant

    fit = {"kind": contact.FILE_KIND, "mu": 0.15, "profiles": {
        "dampratio": {"determined": True, "best": 0.84},
        "timeconst": {"determined": False, "best": 0.0368},
        "solimp": {"determined": True, "best": 0.003}}}
    path = tmp_path / "contact_params.json"
    path.write_text(json.dumps(fit))
    v = get_variant(str(path))
    assert v.name.startswith(f"{path}@") and v.contact_dampratio == 0.84 and v.contact_solimp_width_m == 0.003
    assert v.contact_timeconst_s == 0.03 and v.torsional_patch_m is None        # not determined / not profiled
    assert "timeconst not determined" in v.description and "mu 0.15 is the sweep's --mu" in v.description
    m = build_spec("C4", 0.1, variant=v).compile()
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_PAIR, "foot_l_floor")
    assert list(m.pair_solref[i]) == [0.03, 0.84] and m.pair_solimp[i][2] == 0.003
    assert get_variant(v.name) == v                                          # a worker's PATH@SHA
    fit["profiles"]["dampratio"]["best"] = -1.0
    path.write_text(json.dumps(fit))
    with pytest.raises(InvalidValue, match="has changed since"):
        get_variant(v.name)
    with pytest.raises(InvalidValue, match="profile 'dampratio': best -1.0 must be a positive number"):
        get_variant(str(path))
    fit["profiles"] = {"hardness": {"determined": True, "best": 1.0}}
    path.write_text(json.dumps(fit))
    with pytest.raises(InvalidValue, match="profile 'hardness': one of timeconst, dampratio, torsional, solimp"):
        get_variant(str(path))
