"""The sweep's shortcuts change no result: success, robust and the successful rows' metrics.

A small real grid across the velocity boundary (A_leg 70 deg: the peak-to-peak
reading passes up to f ~ 1.74 Hz), swept with the shortcuts (the default: the
velocity criterion, the decided stop and the shared settle) and with
--simulate-all.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from pengu_sim.sweep import store
from pengu_sim.columns import COLUMNS

from .conftest import pengu

GRID = ["--preset", "smoke", "--configs", "C1,C6", "--mu", "0.3", "--f", "1.6,1.65,1.7,1.75", "--phase", "210,240,270,300,330",
        "--leg-amp", "70", "--hip-amp", "12", "--hip-offset", "30", "--workers", "1"]
N = 2 * 4 * 5


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    base = tmp_path_factory.mktemp("shortcuts")
    runs = {}
    for mode, extra in (("short", []), ("full", ["--simulate-all"])):
        out = base / mode
        s = json.loads(pengu("sim", "sweep", *GRID, *extra, "--out", str(out), "--json").stdout)
        runs[mode] = (out, s, store.table_to_numpy(store.load_table(out)))
    return runs


def _bits(a: np.ndarray) -> np.ndarray:
    return a.view(np.uint64 if a.itemsize == 8 else np.uint32)


def test_shortcut_skips_exactly_the_analytic_velocity_failures(both):
    _, s, rows = both["short"]
    _, s_full, full = both["full"]
    assert s["shortcuts"] == ["shared_settle", "decided_stop", "velocity_criterion"] and s_full["shortcuts"] == []
    skipped = ~rows["simulated"]
    assert 0 < skipped.sum() < N, "the grid must straddle the velocity boundary"
    assert s["rollouts_skipped"] == skipped.sum() and s_full["rollouts_skipped"] == 0
    assert full["simulated"].all() and (full["skip_reason"] == "").all()
    # the skipped rows are those the full run fails on the velocity criterion
    assert np.array_equal(skipped, full["vel_ok_frac"] < 0.75)
    assert (rows["sim_steps"][skipped] == 0).all() and not rows["success"][skipped].any()
    assert np.isnan(rows["fwd_speed_m_s"][skipped]).all() and not rows["fell"][skipped].any()
    assert all(r.startswith("velocity criterion: vel_ok_frac ") for r in rows["skip_reason"][skipped])
    for name in ("vel_ok_frac", "vel_ok_frac_peak_to_peak", "vel_ok_frac_literal", "f_hz", "hip_phase_deg"):
        assert np.array_equal(_bits(rows[name]), _bits(full[name])), name
    assert list(rows["config"]) == list(full["config"]) and list(rows["gait"]) == list(full["gait"])


def test_success_robust_and_successful_metrics_identical(both):
    _, _, rows = both["short"]
    _, _, full = both["full"]
    # the grid must hold successful and robust rows (f 1.7 beside the skipped 1.75 is not robust)
    assert full["success"].sum() >= 4 and full["robust"].sum() >= 2
    assert np.array_equal(rows["success"], full["success"])
    assert np.array_equal(rows["robust"], full["robust"])
    ok = full["success"]
    sim = rows["simulated"]
    # a row the decided stop ended has failed in the full run, on the reason it was stopped for
    stopped = sim & np.isfinite(rows["decided_at_s"]) & ~rows["fell"]
    assert not full["success"][stopped].any()
    assert ((full["heading_err_max_deg"][stopped] >= 90) | full["flight"][stopped]).all()
    assert np.isnan(full["decided_at_s"][~full["fell"]]).all()   # --simulate-all stops only on falls
    same = sim & ~stopped
    for name in full:
        if name in ("simulated", "skip_reason"):
            continue
        a, b = rows[name][same], full[name][same]  # every other simulated row, successful or not
        if a.dtype.kind == "f":
            assert np.array_equal(_bits(a), _bits(b)), name
        else:
            assert np.array_equal(a, b), name
    assert not (ok & ~sim).any()


def test_the_parquet_types_do_not_change(both):
    a = store.load_table(both["short"][0])
    b = store.load_table(both["full"][0])
    assert a.schema.equals(b.schema)
    assert a.column_names[:len(COLUMNS)] == list(COLUMNS)


def test_the_mode_is_part_of_the_folder_identity(both):
    out = both["short"][0]
    r = pengu("sim", "sweep", *GRID, "--simulate-all", "--out", str(out), check=False)
    assert r.returncode != 0 and "shortcuts" in r.stderr and "refusing to mix" in r.stderr


def test_report_names_the_shortcut_and_counts_no_skipped_row_as_a_fall(both, tmp_path):
    from pengu_sim.report import analysis

    out, _, rows = both["short"]
    pengu("sim", "report", str(out), "--out", str(tmp_path / "rep"))
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "- shortcuts: shared_settle, decided_stop, velocity_criterion" in md and "not simulated %" in md
    full_md_dir = tmp_path / "rep_full"
    pengu("sim", "report", str(both["full"][0]), "--out", str(full_md_dir))
    assert "- shortcuts: none (every row simulated in full, --simulate-all)" in (full_md_dir / "report.md").read_text()
    for r in analysis.summarize(rows, {}):
        m = rows["config"] == r["config"]
        sim = m & rows["simulated"]
        assert r["simulated"] == sim.sum() and r["fell_frac"] == rows["fell"][sim].mean()
        assert r["not_simulated_frac"] == (m & ~rows["simulated"]).sum() / m.sum()
        assert r["fail_slow"] == (sim & ~rows["fell"] & (rows["fwd_speed_m_s"] <= 0.05)).sum()


def test_dry_run_gives_the_exact_skipped_share(both, tmp_path):
    r = json.loads(pengu("sim", "sweep", *GRID, "--out", str(tmp_path / "d"), "--dry-run", "--json").stdout)
    skipped = (~both["short"][2]["simulated"]).sum()
    assert r["skip_frac"] == skipped / N
    r = json.loads(pengu("sim", "sweep", *GRID, "--simulate-all", "--out", str(tmp_path / "d"),
                         "--dry-run", "--json").stdout)
    assert r["skip_frac"] == 0.0
