"""A sweep folder reads as one table in common data tools (every row, once, nothing else)."""
from __future__ import annotations

import socket

import pytest

from pengu_sim.sweep import store
from pengu_sim.sweep.engine import SweepSpec, run_sweep
from pengu_sim.sweep.grid import PRESETS

from deps import optional

from .conftest import FAKE, pengu, same_rows

QUICK = PRESETS["quick"]


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A finished sweep with everything a folder may hold besides rows: report, run log,
    merge output, a lock and a temp file of a running writer."""
    out = tmp_path_factory.mktemp("tools") / "sweep"
    run_sweep(SweepSpec(grid=QUICK, out=out, evaluator=FAKE, workers=1))
    pengu("sim", "report", str(out), "--no-support")
    pengu("sim", "merge", str(out))
    assert (out / store.REPORT / "summary.csv").exists() and (out / store.RUN_LOG).exists()
    (out / "_lock-1of2.json").write_text('{"pid": 1}')
    (out / "chunks" / f".tmp-x.parquet-{socket.gethostname()}-1").write_bytes(b"half a chunk")
    return out


def _sorted(table):
    return table.sort_by([(c, "ascending") for c in ("config", "mu", "f_hz", "hip_phase_deg")])


def test_pandas_read_parquet_dir_returns_every_row(folder):
    pd = optional("pandas", "no command uses it; this shows the sweep's Parquet folder reads in pandas")
    df = pd.read_parquet(folder)
    assert len(df) == QUICK.n_rollouts
    assert not df.duplicated(["config", "mu", "f_hz", "hip_phase_deg"]).any()
    assert list(df.columns[:3]) == ["config", "gait", "com_ratio"]


def test_pyarrow_dataset_reads_the_same_rows_as_the_loader(folder):
    import pyarrow as pa
    import pyarrow.dataset as ds

    table = ds.dataset(folder).to_table()
    ref = store.load_table(folder)
    assert table.num_rows == QUICK.n_rollouts
    assert same_rows(_sorted(table.select(ref.column_names)), _sorted(ref))
    assert isinstance(table, pa.Table)


def test_duckdb_glob_reads_every_row(folder):
    duckdb = optional("duckdb", "no command uses it; this shows the sweep's Parquet folder reads in DuckDB")
    con = duckdb.connect()
    n, configs = con.execute(f"SELECT count(*), count(DISTINCT config) FROM read_parquet('{folder}/**/*.parquet')"
                             ).fetchone()
    assert n == QUICK.n_rollouts and configs == len(QUICK.configs)


def test_merge_single_file_is_refused_inside_a_sweep_folder(folder, tmp_path):
    r = pengu("sim", "merge", str(folder), "--single-file", str(folder / "all.parquet"), check=False)
    assert r.returncode == 2 and "count its rows twice" in r.stderr  # a bad --single-file: exit 2 and "Traceback" not in r.stderr
    assert not (folder / "all.parquet").exists()
