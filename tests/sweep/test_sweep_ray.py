"""The Ray backend on a local Ray instance (ray is optional: the `ray` and `test` extras install it)."""
from __future__ import annotations

import json

from pengu_sim.sweep import store
from pengu_sim.sweep.engine import SweepSpec, run_sweep
from pengu_sim.sweep.grid import PRESETS

from deps import optional

from .conftest import FAKE, pengu, same_rows

ray = optional("ray", "only `pengu sim sweep --backend ray` uses it (pip install 'pengu[ray]')")


def test_ray_backend_same_rows_as_local(tmp_path):
    grid = PRESETS["smoke"]
    run_sweep(SweepSpec(grid=grid, out=tmp_path / "local", evaluator=FAKE, workers=1))
    # half the units on Ray …
    r = pengu("sim", "sweep", "--preset", "smoke", "--out", str(tmp_path / "ray"), "--evaluator", FAKE,
              "--backend", "ray", "--workers", "2", "--shard", "1/2", "--batch", "5", "--json", timeout=240)
    s = json.loads(r.stdout)
    assert s["backend"] == "ray" and s["units_run"] == len(grid.shard_units((1, 2)))
    # … the rest locally into the same folder: same work units, same layout
    run_sweep(SweepSpec(grid=grid, out=tmp_path / "ray", evaluator=FAKE, workers=1, shard=(2, 2)))
    assert same_rows(store.load_table(tmp_path / "ray"), store.load_table(tmp_path / "local"))
