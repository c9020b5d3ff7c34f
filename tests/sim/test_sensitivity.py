"""`pengu sim sensitivity` (pengu_sim.report.sensitivity)."""
from __future__ import annotations

import json
import math

from click.testing import CliRunner

from pengu_sim.report import sensitivity as sens


def _row(config, fell, speed, creep=0.3, seed=0):
    return {"variant": "v", "config": config, "mu": 0.1, "seed": seed, "success": not fell, "fell": fell,
            "fwd_speed_m_s": speed, "clear_med_m": 0.02, "single_support_frac": 0.9, "double_support_frac": 0.1,
            "contact_changes_per_stride": 2.0 + speed, "stance_creep_frac": creep, "foot_sideways_speed_m_s": 0.01,
            "power_w": 5.0, "cot": 2.0, "torso_lateral_amp_m": 0.005}


def test_summary_counts_falls_and_averages_the_standing_rollouts():
    rows = [_row("C1", False, 0.1, 0.2), _row("C3", True, 0.01, 0.9), _row("C6", False, 0.12, 0.4)]
    s = sens.summarize("v", rows)
    assert (s["rollouts"], s["falls"], s["successful"]) == (3, 1, 2)
    assert s["fallen"] == ["C3 μ0.1 s0"]
    assert math.isclose(s["speed_mean_m_s"], 0.11) and (s["speed_min_m_s"], s["speed_max_m_s"]) == (0.1, 0.12)
    assert math.isclose(s["stance_creep_frac"], 0.3) and s["contact_changes_max"] == 2.12
    line = sens.markdown([s])[2]
    assert line.startswith("| `v` | 1/3 | 2/3 | 0.110 (0.100–0.120) | 20.0 |") and "C3 μ0.1 s0" in line


def test_unknown_variant_is_one_line():
    from pengu.cli.main import cli as main

    res = CliRunner().invoke(main, ["sim", "sensitivity", "--variants", "default,slushy"])
    assert res.exit_code != 0 and "unknown model variant 'slushy'" in res.output and "Traceback" not in res.output


def test_sensitivity_runs_the_walkers_of_a_variant():
    """One variant: six walkers, each row the runner's own for that variant and seed."""
    import numpy as np

    from pengu import constants as C
    from pengu.cli.main import cli as main
    from pengu_sim.runner import rollout_batch

    res = CliRunner().invoke(main, ["sim", "sensitivity", "--variants", "contact-tc-0.04", "--no-sweep", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert [tuple(c) for c in out["cases"]] == list(sens.CASES) and len(out["rows"]) == len(sens.CASES)
    assert out["summary"][0]["variant"] == "contact-tc-0.04" and out["summary"][0]["rollouts"] == 6
    r = out["rows"][3]
    ref = rollout_batch(r["config"], r["mu"], f_hz=[C.DEFAULT_FREQ_HZ], hip_phase_deg=[C.DEFAULT_HIP_PHASE_DEG],
                        leg_amp_deg=[C.DEFAULT_LEG_AMP_DEG], hip_amp_deg=[C.DEFAULT_HIP_AMP_DEG],
                        hip_offset_deg=[C.DEFAULT_HIP_OFFSET_DEG], variant="contact-tc-0.04")
    assert r["fell"] == bool(ref["fell"][0])
    v = float(np.asarray(ref["fwd_speed_m_s"])[0])
    assert (r["fwd_speed_m_s"] is None and math.isnan(v)) or r["fwd_speed_m_s"] == v


def test_reduced_sweep_counts_follow_the_edge_rule(monkeypatch):
    """The reduced sweep's counts are the sweep's edge rule on the rows the runner returns."""
    import numpy as np

    from pengu_sim import runner

    calls = []

    def fake(config, mu, *, f_hz, hip_phase_deg, **kw):
        calls.append((config, mu, kw.get("variant")))
        n = len(f_hz)
        ok = np.ones(n, bool)
        ok[7] = False                                   # f 1.55 Hz, phase 230 deg
        return {"success": ok, "fwd_speed_m_s": np.arange(n) / 100.0}

    monkeypatch.setattr(runner, "rollout_batch", fake)
    out = sens.run_sweep_variant("impratio-10")
    assert calls == [(c, 0.1, "impratio-10") for c in sens.SWEEP_CONFIGS]
    e = out["C1"]
    # the failed point and its four neighbours (all inside the 5 x 6 plane) are not robust
    assert e["successful"] == 29 and e["robust"] == 30 - 5
    assert e["top5_speed_m_s"] == np.mean([0.29, 0.28])   # ceil(0.05 * 29) = 2 fastest
    line = sens.sweep_markdown(["impratio-10"], [out])[2]
    assert line.startswith("| `impratio-10` | 29 / 25 / 0.285 |")


def _walker(config, *, ds, ss, torso_m, changes=2.0, clear_m=0.02, creep=0.1, fell=False, mu=0.1, seed=0):
    r = _row(config, fell, 0.1, creep, seed)
    r.update(double_support_frac=ds, single_support_frac=ss, torso_lateral_amp_m=torso_m,
             contact_changes_per_stride=changes, clear_med_m=clear_m, mu=mu)
    return r


def test_findings_are_the_study_pattern_on_the_walkers():
    """Each finding from the walker rows at mu 0.1 (means over the seeds that stood), and the table."""
    study = [_walker("C1", ds=0.7, ss=0.3, torso_m=0.004), _walker("C1", ds=0.6, ss=0.4, torso_m=0.006, seed=1),
             _walker("C6", ds=0.3, ss=0.7, torso_m=0.009), _walker("C4", ds=0.5, ss=0.5, torso_m=0.1, mu=0.5)]
    f = sens.findings(study)
    assert all(f[k] is True for k, _ in sens.FINDINGS), f
    soles = [_walker("C1", ds=0.05, ss=0.95, torso_m=0.002, creep=0.44),
             _walker("C6", ds=0.04, ss=0.96, torso_m=0.0075, creep=0.27)]
    f = sens.findings(soles)
    assert f == {"walkers stand": True, "C1 mostly double support": False, "C6 single ≥ 1.5 × C1": False,
                 "C6 larger torso sway": True, "real steps": True, "creep < 25 %": False}
    chatter = [_walker("C1", ds=1.0, ss=0.0, torso_m=0.01, changes=42, clear_m=0.0),
               _walker("C6", ds=0.55, ss=0.45, torso_m=0.011, changes=32, clear_m=0.0026),
               _walker("C3", ds=0.5, ss=0.5, torso_m=0.01, fell=True)]
    f = sens.findings(chatter)
    assert f["walkers stand"] is False and f["real steps"] is False and f["C6 single ≥ 1.5 × C1"] is True
    c1_fell = [_walker("C1", ds=0.7, ss=0.3, torso_m=0.004, fell=True), _walker("C6", ds=0.3, ss=0.7, torso_m=0.009)]
    f = sens.findings(c1_fell)
    assert f["C1 mostly double support"] is None and f["real steps"] is None      # not measurable
    table = sens.findings_markdown(["a", "b"], [study, soles])
    assert table[2].startswith("| `a` | yes | yes | yes | yes | yes | yes |")
    assert table[-1] == "| holds in | 2 of 2 | 1 of 2 | 1 of 2 | 2 of 2 | 2 of 2 | 1 of 2 |"


def test_creep_finding_is_not_measurable_where_the_meter_has_no_test():
    """NaN creep on every walker (the slip meter refuses the feet, pengu_sim.slip) is "–", not a failure;
    one measured share over the limit still fails it."""
    nan = float("nan")
    rows = [_row("C1", False, 0.1, nan), _row("C6", False, 0.12, nan)]
    assert sens.findings(rows)["creep < 25 %"] is None
    assert sens.findings([_row("C1", False, 0.1, 0.2), _row("C6", False, 0.12, 0.3)])["creep < 25 %"] is False
    assert sens.findings([_row("C1", False, 0.1, 0.2), _row("C6", False, 0.12, 0.1)])["creep < 25 %"] is True


def test_walkers_and_the_sweep_band_move_with_the_gait(monkeypatch):
    """--f and --phase: the walkers at that gait, the reduced sweep's phase band moved with the phase
    (modulo 360, neighbours kept in order); out-of-range values are refused with their range."""
    import numpy as np

    from pengu.cli.main import cli as main
    from pengu_sim import runner

    assert sens.sweep_phases_deg() == sens.SWEEP_PHASE_DEG
    assert sens.sweep_phases_deg(340.0) == (320.0, 330.0, 340.0, 350.0, 0.0, 10.0)
    assert sens._band(sens.SWEEP_PHASE_DEG) == "220-270" and sens._band((350.0, 0.0)) == "350/0"
    seen = []

    def fake(config, mu, *, f_hz, hip_phase_deg, **kw):
        seen.append((config, tuple(np.atleast_1d(f_hz)), tuple(np.atleast_1d(hip_phase_deg))))
        n = len(f_hz)
        nan = np.full(n, np.nan)
        return {k: nan for k in sens.ROW_FIELDS} | {"success": np.ones(n, bool), "fell": np.zeros(n, bool),
                                                     "fwd_speed_m_s": np.full(n, 0.1)}

    monkeypatch.setattr(runner, "rollout_batch", fake)
    rows = sens.run_variant("default", 1, 1.65, 340.0)
    assert len(rows) == len(sens.CASES) and all(s[1:] == ((1.65,), (340.0,)) for s in seen)
    seen.clear()
    sens.run_sweep_variant("default", 340.0)
    assert set(seen[0][2]) == {320.0, 330.0, 340.0, 350.0, 0.0, 10.0}
    for args, fragment in ((["--phase", "400"], "400"), (["--f", "9"], "9"), (["--f", "nan"], "--f nan"),
                           (["--phase", "nan"], "--phase nan")):
        res = CliRunner().invoke(main, ["sim", "sensitivity", "--no-sweep", *args])
        assert res.exit_code != 0 and fragment in res.output and "Traceback" not in res.output


def test_hip_amplitude_moves_the_walkers_and_the_sweep(monkeypatch):
    """--hip-amp: the walkers and the reduced sweep at that hip amplitude (the default gait's without it);
    out-of-range and NaN values are refused with the option and its range."""
    import json

    import numpy as np

    from pengu import constants as C
    from pengu.cli.main import cli as main
    from pengu_sim import runner

    seen = []

    def fake(config, mu, *, hip_amp_deg, **kw):
        seen.append(tuple(np.atleast_1d(hip_amp_deg)))
        n = len(seen[-1])
        nan = np.full(n, np.nan)
        return {k: nan for k in sens.ROW_FIELDS} | {"success": np.ones(n, bool), "fell": np.zeros(n, bool),
                                                     "fwd_speed_m_s": np.full(n, 0.1)}

    monkeypatch.setattr(runner, "rollout_batch", fake)
    sens.run_variant("default", 1)
    assert set(seen) == {(C.DEFAULT_HIP_AMP_DEG,)}
    seen.clear()
    sens.run_variant("default", 1, hip_amp_deg=28.0)
    sens.run_sweep_variant("default", hip_amp_deg=28.0)
    assert len(seen) == len(sens.CASES) + len(sens.SWEEP_CONFIGS) and all(set(s) == {28.0} for s in seen)
    res = CliRunner().invoke(main, ["sim", "sensitivity", "--no-sweep", "--hip-amp", "28", "--variants", "default",
                                    "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["gait"]["hip_amp_deg"] == 28.0
    for args, fragment in ((["--hip-amp", "61"], "61"), (["--hip-amp", "nan"], "--hip-amp nan")):
        res = CliRunner().invoke(main, ["sim", "sensitivity", "--no-sweep", *args])
        assert res.exit_code != 0 and fragment in res.output and "Traceback" not in res.output
