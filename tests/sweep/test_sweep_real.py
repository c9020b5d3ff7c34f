"""End to end with the real runner (MuJoCo + firmware core): smoke sweep, report, determinism."""
from __future__ import annotations

import json

import numpy as np
import pytest

from pengu_sim.sweep import store
from pengu_sim.columns import COLUMNS
from pengu_sim.sweep.grid import PRESETS

from .conftest import pengu, same_rows

SMOKE = PRESETS["smoke"]


@pytest.fixture(scope="module")
def smoke_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("real") / "smoke"
    r = pengu("sim", "sweep", "--preset", "smoke", "--out", str(out), "--workers", "2", "--json")
    s = json.loads(r.stdout)
    assert s["complete"] and s["rollouts_run"] == SMOKE.n_rollouts, s
    assert s["evaluator"] == "pengu_sim.runner:rollout_batch"
    return out


def test_smoke_sweep_rows_and_rerun(smoke_dir):
    table = store.load_table(smoke_dir)
    assert table.num_rows == SMOKE.n_rollouts
    assert table.column_names[:len(COLUMNS)] == list(COLUMNS)
    cols = store.table_to_numpy(table)
    assert set(cols["config"]) == set(SMOKE.configs)
    assert (cols["sim_steps"] > 0).all() and (cols["sim_steps"] <= 15000).all()
    assert not (cols["robust"] & ~cols["success"]).any()
    m = json.loads((smoke_dir / "_manifest.json").read_text())
    assert m["criteria"]["velocity_reading"] and m["model_hash"] and "+" in m["code_version"]
    r = pengu("sim", "sweep", "--preset", "smoke", "--out", str(smoke_dir))
    assert "nothing to do" in r.stdout + r.stderr


def test_smoke_report(smoke_dir):
    r = pengu("sim", "report", str(smoke_dir), "--json")
    res = json.loads(r.stdout)
    rep = smoke_dir / "_report"
    for name in ("report.md", "summary.csv", "robust_region.png", "success_heatmaps.png"):
        assert (rep / name).exists(), name
    assert res["rows"] == SMOKE.n_rollouts


def test_real_rows_same_for_any_worker_count_and_shard(smoke_dir, tmp_path):
    out = tmp_path / "sharded"
    for k in (1, 2):
        pengu("sim", "sweep", "--preset", "smoke", "--out", str(out), "--workers", "1", "--shard", f"{k}/2")
    assert same_rows(store.load_table(out), store.load_table(smoke_dir))


def test_real_design_columns_do_not_depend_on_the_batch(smoke_dir, tmp_path):
    """Runner contract: a row does not depend on its batch (DESIGN §4 columns, to 1e-12)."""
    out = tmp_path / "b5"
    pengu("sim", "sweep", "--preset", "smoke", "--configs", "C6", "--out", str(out), "--workers", "1",
          "--batch", "5")
    a = store.table_to_numpy(store.load_table(out))
    ref = store.table_to_numpy(store.load_table(smoke_dir))
    sel = ref["config"] == "C6"
    for name, kind in COLUMNS.items():
        x, y = a[name], ref[name][sel]
        if kind == "float64":
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-15, equal_nan=True, err_msg=name)
        else:
            assert np.array_equal(x, y), name


def test_bench_prints_the_ratio_with_the_real_runner():
    r = pengu("sim", "bench", "--n", "2", "--bare-steps", "3000", "--repeat", "1", "--exit-sample", "2",
              "--kept-sample", "0", "--unit-sample", "0", "--workers", "2")
    assert "ratio runner/bare per core:" in r.stdout and "with the sweep's shortcut (82.4 %" in r.stdout
    b = json.loads(pengu("sim", "bench", "--n", "2", "--bare-steps", "3000", "--repeat", "1",
                         "--exit-sample", "0", "--kept-sample", "3", "--unit-sample", "0", "--workers", "1", "--json").stdout)
    # the shortcut's figures: the exact skipped share, 3 kept rollouts, CPU-hours from them
    assert b["analytic_skip_frac"] == round(1 - 39 / 221, 6) and b["sample_kept_rollouts"] == 3
    assert b["paper_cpu_hours_full"] == b["paper_cpu_hours"]
    kept_steps = b["paper_rollouts"] * (39 / 221) * b["kept_steps_per_rollout"]
    expect = kept_steps / b["runner_steps_per_cpu_s_per_core"] / 3600
    assert abs(b["paper_cpu_hours_velocity_shortcut_only"] - expect) <= 0.06 + 1e-3 * expect
    # the shared settle: once per runner call of kept rows instead of once per kept row, the
    # first 1 s of the settle (1000 steps) and the stand-up's open-loop probe (the IMU sign
    # check's 0.4 s, and the tick after it whose roll-loop blend weight is still 0: 410 steps);
    # the paper grid's 5,728,320 rows make 9,360 planes of 612 rows, each one runner call
    # (--batch 640); 7 of the 13 A_leg values (<= 100 deg) keep rows
    saved = b["shared_settle_saved_steps"]
    kept_rows = round(b["paper_rollouts"] * 39 / 221)
    assert b["shared_settle_steps_per_call"] == 1000 + 400 + 10
    assert saved == (kept_rows - 9360 * 7 // 13) * 1410
    expect_all = (kept_steps - saved) / b["runner_steps_per_cpu_s_per_core"] / 3600
    assert abs(b["paper_cpu_hours_shortcuts"] - expect_all) <= 0.06 + 1e-3 * expect_all
    # Timings are figures, not pass/fail: what is checked is that each printed ratio is the
    # ratio of the printed rates (to their rounding), whatever this machine's speed.
    rates = ("runner_steps_per_s_per_core", "bare_steps_per_s_per_core", "bare_same_motion_steps_per_s_per_core",
             "bare_same_motion_plain_model_steps_per_s_per_core")
    assert all(b[k] > 0 for k in rates) and b["paper_cpu_hours"] > 0
    for ratio, den in (("runner_over_bare", "bare_steps_per_s_per_core"),
                       ("runner_over_bare_same_motion", "bare_same_motion_steps_per_s_per_core"),
                       ("runner_over_bare_same_motion_plain_model", "bare_same_motion_plain_model_steps_per_s_per_core")):
        assert b[ratio] == pytest.approx(b["runner_steps_per_s_per_core"] / b[den], rel=1e-5, abs=1e-4), ratio
    # the same-motion baseline replays the runner's own goals: the very same trajectories
    assert b["same_motion_max_final_qpos_dev"] == 0.0
    assert b["evaluator"] == "pengu_sim.runner:rollout_batch"


def test_bench_unit_sample_runs_whole_units_as_the_sweep_does():
    """The measured paper-grid cost: whole units through the sweep's run_task with its shortcuts;
    the CPU-hours are the per-A_leg mean CPU-seconds times that A_leg's units. A unit whose rows
    all fail the velocity criterion simulates nothing."""
    from pengu_sim.bench import unit_sample
    from pengu_sim.sweep import evaluator as ev
    from pengu_sim.sweep.grid import Grid

    g = Grid(configs=("C1", "C6"), mu=(0.3,), f_hz=(1.6, 1.75), hip_phase_deg=(240.0, 250.0),
             leg_amp_deg=(70.0, 130.0), hip_amp_deg=(12.0,), hip_offset_deg=(30.0,))
    r = unit_sample(1, 0, ev.REAL, grid=g)
    assert r["units"] == 2
    assert r["simulated_rollouts"] == 2      # A_leg 70 keeps f 1.60 only (2 phases); A_leg 130 keeps none
    by = r["cpu_s_per_unit_by_leg_amp"]
    assert set(by) == {70.0, 130.0} and by[70.0] > 0 and by[130.0] >= 0
    # 2 units of each A_leg in the grid (C1, C6), one sampled each: cost = 2 x the sampled unit's
    assert abs(r["paper_cpu_hours"] - 2 * (by[70.0] + by[130.0]) / 3600) < 1e-3 / 3600 * 4
    assert r["paper_cpu_hours_se"] is None            # one unit per A_leg: no spread to go by
    # every unit sampled, on two processes: the cost is their sum and its standard error 0
    a = unit_sample(2, 0, ev.REAL, grid=g, workers=2)
    assert a["units"] == 4 and a["workers"] == 2 and a["simulated_rollouts"] == 4
    assert abs(a["paper_cpu_hours"] - sum(a["cpu_s_per_unit"].values()) / 3600) <= 4 * 5e-4 / 3600  # rounding
    assert a["paper_cpu_hours_se"] == 0.0
