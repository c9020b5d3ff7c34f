"""`pengu analyze trial|table` end to end on synthetic trials written as C3D + power CSV."""
from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from pengu.cli.main import cli


@pytest.fixture()
def runner():
    return CliRunner()


def test_trial_json_is_one_object_with_the_sweep_names(tmp_path, runner, model, write_trial, write_mass_model):
    c3d, power, syn = write_trial(tmp_path, "walk", power_w=3.0)
    mm = write_mass_model(tmp_path, model)
    res = runner.invoke(cli, ["analyze", "trial", str(c3d), "--power", str(power), "--mass-model", str(mm),
                              "--json", "--plots", str(tmp_path / "plots")])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["fwd_speed_m_s"] == pytest.approx(0.12, rel=1e-3)
    assert out["mean_power_w"] == pytest.approx(3.0, rel=1e-4)
    assert out["cot"] == pytest.approx(3.0 / (2.29 * 9.81 * out["fwd_speed_m_s"]))
    for key in ("foot_sideways_speed_m_s", "com_lateral_amp_m", "heading_err_max_deg", "strides", "gaps_flagged"):
        assert key in out
    assert len(out["plots"]) == 3
    assert all((tmp_path / "plots" / p.split("/")[-1]).stat().st_size > 1000 for p in out["plots"])


def test_trial_errors_exit_nonzero_with_one_line(tmp_path, runner, model, write_trial, write_mass_model):
    c3d, _, _ = write_trial(tmp_path, "short", duration_s=0.5)
    mm = write_mass_model(tmp_path, model)
    res = runner.invoke(cli, ["analyze", "trial", str(c3d), "--mass-model", str(mm), "--json"])
    assert res.exit_code == 1
    assert "too short for one stride" in res.output and "Traceback" not in res.output
    # a CSV trial without the left toe marker against the shipped Pengu model of C1
    from pengu.analysis.io import MocapTrial, write_mocap_csv
    from synthetic_trials import synthetic_trial

    tr = synthetic_trial(model).trial
    keep = [i for i, m in enumerate(tr.labels) if m != "TOE_L"]
    write_mocap_csv(tmp_path / "cut.csv", MocapTrial(tr.t_s, [tr.labels[i] for i in keep], tr.xyz[:, keep]))
    res = runner.invoke(cli, ["analyze", "trial", str(tmp_path / "cut.csv"), "--mass-model", "C1"])
    assert res.exit_code == 1 and "pengu-com1.05" in res.output
    assert "'TOE_L' (segment lower_leg_l) not in the trial" in res.output


def test_table_from_a_trial_list(tmp_path, runner, model, write_trial, write_mass_model):
    mm = write_mass_model(tmp_path, model)
    lines = [f'mass_model = "{mm.name}"']
    speeds = {"C1": 0.10, "C4": 0.14}
    for surface in (0.1, 0.5):
        for cfg, v in speeds.items():
            for k in range(2):
                name = f"{cfg}_{surface}_{k}"
                write_trial(tmp_path, name, power_w=3.0 + k, speed_m_s=v * (1 + surface) + 0.005 * k,
                            duration_s=4.0, seed=k)
                lines += ["[[trial]]", f'config = "{cfg}"', f"surface = {surface}", f'mocap = "{name}.c3d"',
                          f'power = "{name}_power.csv"']
    (tmp_path / "trials.toml").write_text("\n".join(lines) + "\n")
    out_dir = tmp_path / "out"
    res = runner.invoke(cli, ["analyze", "table", str(tmp_path / "trials.toml"), "--out", str(out_dir), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    rows = out["rows"]
    assert [(r["surface"], r["config"], r["n"]) for r in rows] == [("0.1", "C1", 2), ("0.1", "C4", 2),
                                                                    ("0.5", "C1", 2), ("0.5", "C4", 2)]
    assert rows[1]["fwd_speed_m_s_mark"] == "best" and rows[0]["fwd_speed_m_s_mark"] == "worst"
    assert rows[1]["gait"] == "R" and rows[1]["com_ratio"] == 1.05
    assert rows[2]["fwd_speed_m_s_mean"] == pytest.approx(0.1525, rel=2e-3)
    for f in ("table.md", "table.csv", "table.tex", "trials.csv"):
        assert (out_dir / f).stat().st_size > 100
    assert len(list((out_dir / "plots").glob("*.png"))) == 3 * 8
    md = runner.invoke(cli, ["analyze", "table", str(tmp_path / "trials.toml")])
    assert md.exit_code == 0 and "| 0.1 | C1 | U | 1.05 | 2 |" in md.stdout
