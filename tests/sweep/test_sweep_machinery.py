"""Resume, refusal, determinism, shards and merge — with the TEST DOUBLE evaluator."""
from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pengu.errors import SimError
from pengu_sim.sweep import store
from pengu_sim.columns import COLUMNS, KEY_COLUMNS
from pengu_sim.sweep.engine import SweepSpec, run_sweep
from pengu_sim.sweep.grid import PRESETS

from .conftest import FAKE, pengu, same_rows

QUICK = PRESETS["quick"]


def spec(out, **kw) -> SweepSpec:
    kw.setdefault("workers", 1)
    return SweepSpec(grid=kw.pop("grid", QUICK), out=Path(out), evaluator=FAKE, **kw)


def keys(table) -> list[tuple]:
    cols = [table.column(c).to_pylist() for c in KEY_COLUMNS]
    return list(zip(*cols))


def test_smoke_cli_then_rerun_does_nothing(tmp_path):
    out = tmp_path / "smoke"
    r = pengu("sim", "sweep", "--preset", "smoke", "--out", str(out), "--evaluator", FAKE, "--json")
    s = json.loads(r.stdout)
    assert s["rollouts_run"] == PRESETS["smoke"].n_rollouts and s["complete"]
    assert not s["nothing_to_do"]
    manifest = json.loads((out / "_manifest.json").read_text())
    assert manifest["grid"] == PRESETS["smoke"].to_dict()
    assert {"code_version", "model_hash", "criteria", "evaluator"} <= set(manifest)
    table = store.load_table(out)
    assert table.num_rows == PRESETS["smoke"].n_rollouts
    assert list(COLUMNS) == table.column_names[:len(COLUMNS)]
    mtimes = {p.name: p.stat().st_mtime_ns for p in (out / "chunks").iterdir()}
    r2 = pengu("sim", "sweep", "--preset", "smoke", "--out", str(out), "--evaluator", FAKE)
    assert "nothing to do" in r2.stderr + r2.stdout
    assert mtimes == {p.name: p.stat().st_mtime_ns for p in (out / "chunks").iterdir()}
    r3 = pengu("sim", "sweep", "--preset", "smoke", "--out", str(out), "--evaluator", FAKE, "--json")
    s3 = json.loads(r3.stdout)
    assert s3["nothing_to_do"] and s3["rollouts_run"] == 0


def test_other_version_grid_or_criteria_refused(tmp_path):
    out = tmp_path / "s"
    run_sweep(spec(out, grid=PRESETS["smoke"]))
    m = json.loads((out / "_manifest.json").read_text())
    # another code version in the folder
    (out / "_manifest.json").write_text(json.dumps({**m, "code_version": "0.0.1+deadbeef"}))
    r = pengu("sim", "sweep", "--preset", "smoke", "--out", str(out), "--evaluator", FAKE, check=False)
    assert r.returncode != 0
    assert "code_version" in r.stderr and "0.0.1+deadbeef" in r.stderr and "Traceback" not in r.stderr
    (out / "_manifest.json").write_text(json.dumps({**m, "model_hash": "other"}))
    with pytest.raises(SimError, match="model_hash"):
        run_sweep(spec(out, grid=PRESETS["smoke"]))
    (out / "_manifest.json").write_text(json.dumps(m))
    with pytest.raises(SimError, match="criteria differ: min_fwd_speed_m_s"):
        run_sweep(spec(out, grid=PRESETS["smoke"], criteria_overrides={"min_fwd_speed_m_s": "0.1"}))
    with pytest.raises(SimError, match="grid differs in configs"):
        run_sweep(spec(out, grid=PRESETS["smoke"].replace(configs=["C2"])))
    assert run_sweep(spec(out, grid=PRESETS["smoke"]))["nothing_to_do"]


def test_deterministic_across_workers_batches_and_shards(tmp_path):
    a = run_sweep(spec(tmp_path / "a", workers=1, batch=128))
    assert a["complete"]
    ref = store.load_table(tmp_path / "a")
    run_sweep(spec(tmp_path / "b", workers=2, batch=7))
    for k in (1, 2, 3):
        run_sweep(spec(tmp_path / "c", workers=1, batch=25, shard=(k, 3)))
    for other in ("b", "c"):
        t = store.load_table(tmp_path / other)
        assert same_rows(t, ref), other
    # the chunk files themselves are byte-identical
    for p in (tmp_path / "a" / "chunks").iterdir():
        assert p.read_bytes() == (tmp_path / "c" / "chunks" / p.name).read_bytes()


def test_shards_in_separate_folders_merge_to_unsharded(tmp_path):
    run_sweep(spec(tmp_path / "full"))
    ref = store.load_table(tmp_path / "full")
    dirs = []
    for k in (1, 2, 3, 4):
        d = tmp_path / f"shard{k}"
        s = run_sweep(spec(d, shard=(k, 4)))
        assert not s["complete"] and s["units_run"] == len(QUICK.shard_units((k, 4)))
        dirs.append(d)
    # the report/loader reads all shards at once
    assert same_rows(store.load_table(dirs), ref)
    st = json.loads(pengu("sim", "sweep", "--out", str(dirs[0]), "--status", "--shard", "1/4", "--json").stdout)
    assert not st["complete"] and st["shard_units_present"] == st["shard_units_total"] == st["units_present"]
    r = pengu("sim", "merge", *map(str, dirs), "--out", str(tmp_path / "merged"), "--json")
    m = json.loads(r.stdout)
    assert m["complete"] and m["rows"] == QUICK.n_rollouts
    assert same_rows(store.load_table(tmp_path / "merged"), ref)
    import pyarrow.parquet as pq

    single = tmp_path / "all.parquet"
    pengu("sim", "merge", *map(str, dirs), "--out", str(tmp_path / "merged"), "--single-file", str(single))
    assert same_rows(pq.read_table(single), ref)
    # merging an incomplete set says what is missing
    r = pengu("sim", "merge", str(dirs[0]), "--out", str(tmp_path / "part"), check=False)
    assert r.returncode == 1 and "missing" in r.stderr


def _chunk_state(out: Path) -> dict[str, tuple[int, int]]:
    """Committed chunks (their checksum record written last exists): inode and mtime."""
    d = out / "chunks"
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in d.glob("*.parquet")
            if (d / f"_{p.stem}.json").exists()}


def _start(out: Path, log: Path) -> subprocess.Popen:
    env = {**os.environ, "PENGU_FAKE_DELAY_S": "0.004", "PENGU_FAKE_LOG": str(log)}
    return subprocess.Popen([sys.executable, "-m", "pengu.cli.main", "sim", "sweep", "--preset", "quick",
                             "--out", str(out), "--evaluator", FAKE, "--workers", "2", "--batch", "20",
                             "--no-progress"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)


def _read_log(log: Path) -> list[tuple]:
    if not log.exists():
        return []
    out = []
    for line in log.read_text().splitlines():
        c, *vals = line.split()
        out.append((c, *map(float, vals)))
    return out


def test_sigkill_mid_sweep_then_resume(tmp_path):
    out = tmp_path / "killed"
    n_units = QUICK.n_units
    written_before: dict[str, tuple[int, int]] = {}
    for attempt, target in enumerate((3, 11)):
        log = tmp_path / f"log{attempt}.txt"
        proc = _start(out, log)
        deadline = time.time() + 60
        while time.time() < deadline and len(_chunk_state(out)) < target:
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)  # the driver and its workers, at once
        proc.wait()
        state = _chunk_state(out)
        assert target <= len(state) < n_units, "kill the sweep mid-way"
        # chunks written before this attempt are untouched
        assert {k: state[k] for k in written_before} == written_before
        # nothing evaluated in this attempt belongs to a unit already written before it
        done_units = {name[:-8] for name in written_before}

        ids = {u.id: u for u in QUICK.units()}
        for row in _read_log(log):
            for uid in done_units:
                u = ids[uid]
                assert not (row[0] == u.config and row[1] == u.mu and row[2] == u.leg_amp_deg), row
        written_before = state
    log = tmp_path / "final.txt"
    r = pengu("sim", "sweep", "--preset", "quick", "--out", str(out), "--evaluator", FAKE,
              "--workers", "2", "--json", env={"PENGU_FAKE_LOG": str(log)})
    s = json.loads(r.stdout)
    assert s["complete"] and s["units_already_done"] == len(written_before)
    assert s["rollouts_run"] == (n_units - len(written_before)) * QUICK.plane_size
    assert len(_read_log(log)) == s["rollouts_run"]  # only the missing units were computed
    state = _chunk_state(out)
    assert {k: state[k] for k in written_before} == written_before
    assert not list((out / "chunks").glob(".tmp-*"))
    table = store.load_table(out)
    k = keys(table)
    assert len(k) == len(set(k)) == QUICK.n_rollouts  # every rollout exactly once
    ref = tmp_path / "ref"
    run_sweep(spec(ref))
    assert same_rows(table, store.load_table(ref))


def test_error_inside_a_chunk_write_leaves_no_chunk_and_no_temp(tmp_path, monkeypatch):
    out = tmp_path / "crash"
    grid = PRESETS["smoke"]
    real_replace = os.replace
    calls = {"n": 0}

    def dying_replace(src, dst):
        if str(dst).endswith(".parquet") and "chunks" in str(dst):
            calls["n"] += 1
            if calls["n"] == 2:
                raise OSError("simulated crash between fsync and rename")
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", dying_replace)
    with pytest.raises(SimError, match="simulated crash"):
        run_sweep(spec(out, grid=grid))
    monkeypatch.setattr(os, "replace", real_replace)
    assert len(store.done_unit_ids(out)) == 1  # the second chunk never appeared
    assert not list((out / "chunks").glob(".tmp-*"))
    # a temp left by a process killed mid-write (dead pid of this host) is removed on resume
    dead = out / "chunks" / f".tmp-x.parquet-{socket.gethostname()}-999999999"
    dead.write_bytes(b"half")
    s = run_sweep(spec(out, grid=grid))
    assert s["units_run"] == 1 and s["complete"]
    assert not dead.exists()
    assert store.load_table(out).num_rows == grid.n_rollouts


def test_grid_file_flags_and_dry_run(tmp_path):
    g = tmp_path / "g.toml"
    g.write_text('configs = ["C2"]\nmu = [0.5]\nf_hz = {start = 1.2, stop = 1.4, step = 0.1}\n'
                 'hip_phase_deg = {start = 0, stop = 270, step = 90}\n'
                 'leg_amp_deg = [70, 75]\nhip_amp_deg = [16]\nhip_offset_deg = [25]\n')
    r = pengu("sim", "sweep", "--grid", str(g), "--out", str(tmp_path / "x"), "--dry-run", "--json")
    d = json.loads(r.stdout)
    assert d["rollouts"] == 3 * 4 * 2 and d["units"] == 2
    assert not (tmp_path / "x").exists()
    r = pengu("sim", "sweep", "--preset", "smoke", "--configs", "C3", "--mu", "0.1,0.7", "--phase", "0:180:90",
              "--out", str(tmp_path / "y"), "--evaluator", FAKE, "--json")
    s = json.loads(r.stdout)
    assert s["rollouts_run"] == 2 * 3 * 3 and s["complete"]
    t = store.load_table(tmp_path / "y")
    assert set(t.column("config").to_pylist()) == {"C3"}
    assert sorted(set(t.column("hip_phase_deg").to_pylist())) == [0.0, 90.0, 180.0]
    bad = pengu("sim", "sweep", "--preset", "smoke", "--shard", "0/2", "--out", str(tmp_path / "z"), check=False)
    assert bad.returncode == 2 and "1 <= K <= N" in bad.stderr


def test_sigkill_at_arbitrary_moments_until_done(tmp_path):
    """Kill -9 right at start-up, mid-unit and mid-write, again and again; then finish."""
    out = tmp_path / "many"
    for delay in (0.05, 0.3, 0.7, 1.1, 1.6):
        proc = _start(out, tmp_path / "log.txt")
        time.sleep(delay)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        if (out / "_manifest.json").exists():
            json.loads((out / "_manifest.json").read_text())  # never half-written
    s = run_sweep(spec(out, batch=20))
    assert s["complete"]
    table = store.load_table(out)
    k = keys(table)
    assert len(k) == len(set(k)) == QUICK.n_rollouts
    ref = tmp_path / "ref"
    run_sweep(spec(ref, batch=20))
    assert same_rows(table, store.load_table(ref))
