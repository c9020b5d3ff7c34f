"""Run a sweep: work units → batches (tasks) → backend → chunks.

Only the driver process writes files; workers (local processes or Ray
tasks) return column arrays.  A unit's chunk is written once every batch of
its plane is back, with `robust` computed on the complete plane.  Killing
the driver at any moment loses at most the units still in flight; a re-run
skips every unit whose chunk verifies (a bad one is named and recomputed),
so nothing written is recomputed and no rollout appears twice.  A lock
(`lock.FolderLock`) keeps a second sweep of the same shard out of the folder,
and workers die with the driver (`lifeline`).
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from pengu.errors import InvalidValue, SimError

from . import evaluator as ev
from pengu_sim.columns import COLUMNS, coerce
from .grid import Grid, Unit, split_batches
from .robust import robust_plane
from . import shortcuts as sc
from . import store
from .lifeline import tie_to_parent
from .lock import FolderLock

ROBUST_RULE = ("4-neighbourhood in the f x hip-phase plane (±1 f step, ±1 phase step); "
               "hip phase circular when the swept phases close the circle; "
               "f (and a non-circular phase axis) edges need only the neighbours that exist")
#: rollouts per runner call: a whole paper plane (612) in one, so the runner's
#: per-tick Python work and the shared settle are amortised over the plane's
#: kept rows (measured: 6 % less CPU per kept rollout than calls of 128 on a
#: paper plane; ~0.2 MB of traces per rollout, ~130 MB per worker)
DEFAULT_BATCH = 640


@dataclass
class SweepSpec:
    grid: Grid
    out: Path
    evaluator: str = ev.REAL
    criteria_overrides: dict = field(default_factory=dict)
    preset: str | None = None
    shard: tuple[int, int] = (1, 1)
    workers: int = 0            # 0 = every core
    batch: int | None = None    # rollouts per runner call (None: the folder's, else DEFAULT_BATCH)
    backend: str = "local"
    address: str | None = None
    simulate_all: bool = False  # True: no shortcut (every row simulated)
    variant: str = "default"    # the model variant (pengu_sim.model.variants); part of the folder's identity
    allow_mixed_versions: bool = False  # resume a folder whose rows other software versions computed


@dataclass(frozen=True)
class Task:
    unit: Unit
    part: int
    n_parts: int
    start: int
    stop: int

    @property
    def size(self) -> int:
        return self.stop - self.start


# ---- worker side -------------------------------------------------------------
_CRITERIA_CACHE: dict = {}
_MODEL_CACHE: dict = {}


def _model(config: str, mu: float, variant: str = "default"):
    key = (config, mu, variant)
    if key not in _MODEL_CACHE:
        from pengu_sim.runner import build_rollout_model   # the model + the gait check's foot-force sensors

        if len(_MODEL_CACHE) > 8:
            _MODEL_CACHE.clear()
        _MODEL_CACHE[key] = build_rollout_model(config, mu, variant=variant)
    return _MODEL_CACHE[key]


def limit_threads() -> None:
    """One BLAS/OpenMP thread per worker (the workers are the parallelism). A spawned worker has
    imported numpy, and with it OpenBLAS, before its initializer runs, so the parent sets this
    before it starts the pool and the workers inherit it; the initializer sets it again for a
    worker started some other way."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def init_worker(evaluator: str, driver_pid: int | None = None) -> None:
    if driver_pid is not None:
        tie_to_parent(driver_pid)
    limit_threads()
    ev.resolve(evaluator)


def run_task(evaluator: str, criteria: dict, config: str, mu: float,
             inputs: dict[str, list[float]], shortcuts: tuple[str, ...] = (), variant: str = "default",
             replica: int = 0) -> tuple[dict[str, np.ndarray], float, str]:
    """Evaluate one batch of rollouts; returns (coerced columns, seconds, worker's code version).

    variant: the model variant (the real runner's model is built with it); every row gets the
    column ``variant``. replica: the seed of the IMU noise and the pose perturbation (the real
    runner's ``seed``; 0 = a single run's), recorded in the column ``replica``.

    With the velocity shortcut (shortcuts.VELOCITY) the rows that fail the
    velocity criterion analytically are recorded without simulating them; the
    runner's shortcuts (shortcuts.SHARED_SETTLE, DECIDED_STOP) are passed on.
    """
    t0 = time.perf_counter()
    key = (evaluator, repr(sorted(criteria.items())))
    if key not in _CRITERIA_CACHE:
        _CRITERIA_CACHE[key] = ev.criteria_from_dict(evaluator, criteria)
    crit = _CRITERIA_CACHE[key]
    arrays = {k: np.asarray(v, dtype=np.float64) for k, v in inputs.items()}
    n = len(arrays["f_hz"])
    if sc.VELOCITY not in shortcuts:
        cols = sc.mark(_simulate(evaluator, crit, config, mu, arrays, shortcuts, variant, replica), np.ones(n, bool),
                       np.full(n, ""))
        return _with_variant(cols, variant, replica), time.perf_counter() - t0, ev.code_version(evaluator)
    skip, readings = sc.skip_mask(crit, arrays)
    rows = coerce(sc.skipped_rows(config, mu, crit, arrays, readings), n)
    skipped = sc.mark({**rows, **arrays}, rows["simulated"], rows["skip_reason"])
    sim = None
    if not skip.all():
        sim = _simulate(evaluator, crit, config, mu, {k: a[~skip] for k, a in arrays.items()}, shortcuts, variant,
                        replica)
        m = int((~skip).sum())
        sim = sc.mark(sim, np.ones(m, bool), np.full(m, ""))
    return (_with_variant(sc.combine(sim, skipped, skip), variant, replica), time.perf_counter() - t0,
            ev.code_version(evaluator))


def _with_variant(cols: dict[str, np.ndarray], variant: str, replica: int = 0) -> dict[str, np.ndarray]:
    """cols with the row's model variant and seed replica as the last columns (columns.SWEEP_COLUMNS)."""
    n = len(cols["f_hz"])
    return {**cols, "variant": np.full(n, variant, dtype=object), "replica": np.full(n, replica, dtype=np.int64)}


def _simulate(evaluator: str, crit, config: str, mu: float,
              arrays: dict[str, np.ndarray], shortcuts: tuple[str, ...] = (),
              variant: str = "default", replica: int = 0) -> dict[str, np.ndarray]:
    fn = ev.resolve(evaluator)
    kwargs = dict(arrays)
    if crit is not None:
        kwargs["criteria"] = crit
    if evaluator == ev.REAL:
        kwargs["model"] = _model(config, mu, variant)  # built once per process and (config, mu, variant)
        kwargs["variant"] = variant
        kwargs["seed"] = replica
        kwargs.update(sc.runner_options(shortcuts))
    elif replica:
        kwargs["seed"] = replica   # an evaluator that takes no seed cannot run replicas: its TypeError says so
    n = len(arrays["f_hz"])
    try:
        rows = fn(config, mu, **kwargs)
    except Exception as exc:  # noqa: BLE001 - named and re-raised with the batch it failed on
        raise SimError(f"the runner failed on {n} rollouts of {config}, mu={mu:g} "
                       f"(A_leg={arrays['leg_amp_deg'][0]:g}, A_hip={arrays['hip_amp_deg'][0]:g}, "
                       f"offset={arrays['hip_offset_deg'][0]:g}): {type(exc).__name__}: {exc}") from exc
    cols = coerce(rows, n)
    for k, a in arrays.items():
        if not np.allclose(cols[k], a):
            raise SimError(f"runner returned rows out of order: column {k} differs from its inputs")
        cols[k] = a  # the exact grid values, bit for bit
    return cols


# ---- driver side -------------------------------------------------------------
def build_manifest(spec: SweepSpec, criteria_dict: dict) -> dict:
    import pengu

    from pengu_sim.versions import machine, software_versions

    return {
        "format": store.FORMAT,
        "grid": spec.grid.to_dict(),
        "evaluator": spec.evaluator,
        "code_version": ev.code_version(spec.evaluator),
        "model_hash": ev.model_hash(spec.evaluator),
        "criteria": criteria_dict,
        "variant": spec.variant,
        "variant_params": _variant_params(spec.variant),
        "shortcuts": sc.active(spec.evaluator, criteria_dict, spec.simulate_all),
        "rollout_conditions": _rollout_conditions(spec.evaluator, criteria_dict),
        "robust_rule": ROBUST_RULE,
        "batch": spec.batch or DEFAULT_BATCH,
        "preset": spec.preset,
        "units": spec.grid.n_units,
        "rollouts": spec.grid.n_rollouts,
        "columns": list(COLUMNS),
        "pengu_version": pengu.__version__,
        "versions": software_versions(),
        "machine": machine(),
        "created_utc": store.now_utc(),
    }


def _variant_params(name: str) -> dict | None:
    """Every parameter of the model variant (pengu_sim.model.variants), for the record."""
    try:
        from pengu_sim.model.variants import get_variant
    except ImportError:   # a sweep without the simulation part (a test double's)
        return None
    return get_variant(name).to_dict()


def _rollout_conditions(evaluator: str, criteria_dict: dict) -> dict | None:
    """The evaluator's trial conditions with every parameter (IMU model, pose perturbation), if it names them."""
    import importlib

    fn = getattr(importlib.import_module(evaluator.split(":", 1)[0]), "rollout_conditions", None)
    return fn(ev.criteria_from_dict(evaluator, criteria_dict)) if callable(fn) else None


def make_tasks(grid: Grid, units: list[Unit], batch: int) -> list[Task]:
    tasks = []
    for u in units:
        parts = split_batches(grid.plane_size, batch)
        for i, (a, b) in enumerate(parts):
            tasks.append(Task(u, i, len(parts), a, b))
    return tasks


def task_args(spec: SweepSpec, criteria: dict, grid: Grid, t: Task, shortcuts: tuple[str, ...] = ()):
    inputs = {k: v[t.start:t.stop] for k, v in t.unit.inputs(grid).items()}
    return (spec.evaluator, criteria, t.unit.config, t.unit.mu, inputs, tuple(shortcuts), spec.variant,
            t.unit.replica)


def finalize_unit(grid: Grid, unit: Unit, parts: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    cols = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    nf, nph = grid.plane_shape
    robust = robust_plane(cols["success"].reshape(nf, nph), grid.phase_circular).reshape(-1)
    ordered: dict[str, np.ndarray] = {}
    for name in COLUMNS:
        ordered[name] = robust if name == "robust" else cols[name]
    for name in cols:
        if name not in ordered:
            ordered[name] = cols[name]
    return ordered


def n_workers(requested: int) -> int:
    if requested and requested > 0:
        return requested
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover
        return max(1, os.cpu_count() or 1)


class _Backend:
    """Runs tasks; yields (task, (columns, seconds, code version)) as they finish."""

    def run(self, tasks: list[Task], args_of: Callable[[Task], tuple]) -> Iterator:
        raise NotImplementedError

    def close(self, abort: bool = False) -> None:
        pass


class InlineBackend(_Backend):
    def __init__(self, evaluator: str):
        init_worker(evaluator)

    def run(self, tasks, args_of):
        for t in tasks:
            yield t, run_task(*args_of(t))


class ProcessBackend(_Backend):
    def __init__(self, evaluator: str, workers: int):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        self.workers = workers
        limit_threads()         # inherited by the spawned workers, before their numpy loads
        self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                                        initializer=init_worker, initargs=(evaluator, os.getpid()))

    def run(self, tasks, args_of):
        from concurrent.futures import FIRST_COMPLETED, wait

        window = 2 * self.workers
        it = iter(tasks)
        pending: dict = {}
        for t in it:
            pending[self.pool.submit(run_task, *args_of(t))] = t
            if len(pending) >= window:
                break
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                t = pending.pop(fut)
                yield t, fut.result()
            for t in it:
                pending[self.pool.submit(run_task, *args_of(t))] = t
                if len(pending) >= window:
                    break

    def close(self, abort: bool = False) -> None:
        if abort:  # Ctrl-C or an error: do not wait for the batches in flight
            procs = list(getattr(self.pool, "_processes", {}).values())
            self.pool.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                p.terminate()
            return
        self.pool.shutdown(wait=True, cancel_futures=True)


class RayBackend(_Backend):
    def __init__(self, evaluator: str, address: str | None, workers: int):
        try:
            import ray
        except ImportError as exc:
            raise SimError("--backend ray needs Ray: pip install 'pengu[ray]'") from exc
        self.ray = ray
        kw = {"ignore_reinit_error": True, "log_to_driver": False, "include_dashboard": False}
        if address in (None, "", "local"):
            if workers:
                kw["num_cpus"] = workers
            if address == "local":
                kw["address"] = "local"
        else:
            kw["address"] = address
        try:
            ray.init(**kw)
        except Exception as exc:  # ray raises ConnectionError and friends
            raise SimError(f"--backend ray: cannot reach Ray at {address or 'a new local instance'}: {exc}") from exc
        self.cpus = int(ray.cluster_resources().get("CPU", 1))
        self.remote = ray.remote(num_cpus=1, max_retries=2)(run_task)

    def run(self, tasks, args_of):
        ray = self.ray
        window = 2 * self.cpus
        it = iter(tasks)
        pending: dict = {}

        def fill():
            for t in it:
                pending[self.remote.remote(*args_of(t))] = t
                if len(pending) >= window:
                    break

        fill()
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                t = pending.pop(ref)
                yield t, ray.get(ref)
            fill()

    def close(self, abort: bool = False) -> None:
        self.ray.shutdown()


def make_backend(spec: SweepSpec, workers: int) -> _Backend:
    if spec.backend == "ray":
        return RayBackend(spec.evaluator, spec.address, spec.workers)
    if spec.backend != "local":
        raise InvalidValue(f"--backend {spec.backend!r}: choose local or ray")
    if workers == 1:
        return InlineBackend(spec.evaluator)
    return ProcessBackend(spec.evaluator, workers)


def run_sweep(spec: SweepSpec, on_start: Callable | None = None,
              on_progress: Callable | None = None) -> dict:
    """Run (or resume) a sweep; returns the summary dict.

    on_start(total_rollouts_to_run, already_done_rollouts); on_progress(n_rollouts, sim_steps).
    The summary's `notes` say which stale locks were taken over and which bad
    chunks were recomputed.
    """
    out = Path(spec.out)
    criteria = ev.make_criteria(spec.evaluator, spec.criteria_overrides)
    before = _claim_state(out)
    manifest = store.ensure_manifest(out, build_manifest(spec, ev.criteria_to_dict(criteria)),
                                     allow_mixed_versions=spec.allow_mixed_versions)
    try:
        with FolderLock(out, spec.shard, "pengu sim sweep") as lock:
            summary = _run_locked(spec, manifest, on_start, on_progress)
    except BaseException:
        _unclaim(out, before)
        raise
    summary["notes"] = lock.notes + summary["notes"]
    return summary


def _claim_state(out: Path) -> dict[str, bool]:
    """Which of the folder, its chunks folder and its manifest exist before a sweep starts."""
    return {"out": out.exists(), "chunks": (out / store.CHUNKS).exists(),
            "manifest": (out / store.MANIFEST).exists()}


def _unclaim(out: Path, before: dict[str, bool]) -> None:
    """A sweep that failed before its first chunk does not claim the folder: the
    manifest it created goes (it would refuse the corrected command), and so do
    the folders it created, when nothing else is in them. A folder with a chunk
    or another sweep's lock (a shard still running) is left as it is."""
    import contextlib

    if before["manifest"]:
        return
    try:
        if store.done_unit_ids(out) or any(out.glob("_lock-*.json")) or any((out / store.CHUNKS).iterdir()):
            return
    except OSError:
        return
    with contextlib.suppress(OSError):
        (out / store.MANIFEST).unlink()
    for folder, existed in ((out / store.CHUNKS, before["chunks"]), (out, before["out"])):
        if not existed:
            with contextlib.suppress(OSError):
                folder.rmdir()  # only when empty


def _run_locked(spec: SweepSpec, manifest: dict, on_start, on_progress) -> dict:
    out = Path(spec.out)
    grid = spec.grid
    criteria_dict = manifest["criteria"]
    # Every chunk of a folder is computed with the same cut of its plane into
    # runner calls, so rows cannot differ even by rounding between resumes.
    batch = int(manifest.get("batch") or spec.batch or DEFAULT_BATCH)
    notes = []
    if spec.batch and spec.batch != batch:
        notes.append(f"--batch {spec.batch} ignored: this folder was started with --batch {batch}")
    store.clean_stale_temps(out)

    units = grid.shard_units(spec.shard)
    done, bad = store.scan_chunks(out, grid.plane_size)
    mine = {u.id for u in units}
    redo = {uid: why for uid, why in bad.items() if uid in mine}
    for uid in redo:
        store.remove_chunk(out, uid)
    if redo:
        first = next(iter(sorted(redo)))
        notes.append(f"recomputing {len(redo)} bad chunk(s), e.g. {store.chunk_path(out, first)}: {redo[first]}")
    todo = [u for u in units if u.id not in done]
    n_before = len(units) - len(todo)
    workers = n_workers(spec.workers)
    summary = {
        "out": str(out), "preset": spec.preset, "evaluator": spec.evaluator,
        "code_version": manifest["code_version"], "model_hash": manifest["model_hash"],
        "shard": f"{spec.shard[0]}/{spec.shard[1]}", "backend": spec.backend,
        "workers": workers if spec.backend == "local" else None, "batch": batch,
        "batch_note": notes[0] if notes and notes[0].startswith("--batch") else None,
        "units_in_shard": len(units), "units_already_done": n_before, "units_run": 0,
        "units_recomputed": sorted(redo),
        "rollouts_in_shard": len(units) * grid.plane_size,
        "rollouts_already_done": n_before * grid.plane_size, "rollouts_run": 0, "rollouts_skipped": 0,
        "shortcuts": list(manifest.get("shortcuts") or []),
        "sim_steps_run": 0, "wall_s": 0.0, "rollouts_per_s": 0.0, "sim_steps_per_s": 0.0,
        "nothing_to_do": not todo,
    }
    t0 = time.perf_counter()
    if todo:
        tasks = make_tasks(grid, todo, batch)
        if on_start:
            on_start(len(todo) * grid.plane_size, n_before * grid.plane_size)
        backend = make_backend(spec, workers)
        if spec.backend == "ray":
            summary["workers"] = backend.cpus
        buffers: dict[str, dict[int, dict]] = {}
        busy_s = 0.0
        aborted = True
        try:
            shortcuts = tuple(manifest.get("shortcuts") or ())
            for t, (cols, secs, version) in backend.run(
                    tasks, lambda t: task_args(spec, criteria_dict, grid, t, shortcuts)):
                if version != manifest["code_version"]:
                    raise SimError(
                        f"a worker runs code version {version}, this folder holds {manifest['code_version']}: "
                        "install the same pengu everywhere (Ray workers) and do not change the code mid-sweep; "
                        "the chunks already written are kept")
                busy_s += secs
                parts = buffers.setdefault(t.unit.id, {})
                parts[t.part] = cols
                steps = int(cols["sim_steps"].sum())
                summary["rollouts_run"] += t.size
                summary["rollouts_skipped"] += int((~cols["simulated"]).sum())
                summary["sim_steps_run"] += steps
                if len(parts) == t.n_parts:
                    rows = finalize_unit(grid, t.unit, [parts[i] for i in range(t.n_parts)])
                    store.write_chunk(out, t.unit.id, rows, meta={"unit": t.unit.id, "index": t.unit.index})
                    del buffers[t.unit.id]
                    summary["units_run"] += 1
                if on_progress:
                    on_progress(t.size, steps)
            aborted = False
        finally:
            backend.close(abort=aborted)
        summary["worker_busy_s"] = round(busy_s, 3)
    wall = time.perf_counter() - t0
    summary["wall_s"] = round(wall, 3)
    if summary["rollouts_run"]:
        summary["rollouts_per_s"] = round(summary["rollouts_run"] / wall, 3)
        summary["sim_steps_per_s"] = round(summary["sim_steps_run"] / wall, 1)
    summary.update(folder_status(out, grid))
    summary["notes"] = notes
    if summary["rollouts_run"]:
        _log_run(out, summary)
    return summary


def _log_run(out: Path, summary: dict) -> None:
    """Append this run's summary to DIR/_sweep_log.jsonl (provenance, rates for the report)."""
    import socket

    store.append_run_log(out, {"finished_utc": store.now_utc(), "host": socket.gethostname(), **summary})


def folder_status(out: Path, grid: Grid) -> dict:
    """Completeness of the whole folder (all shards), its success/robust counts and bad chunks."""
    done, bad = store.scan_chunks(out, grid.plane_size)
    all_ids = {u.id for u in grid.units()}
    present = done & all_ids
    status = {"units_total": len(all_ids), "units_present": len(present),
              "complete": present == all_ids, "bad_chunks": bad}
    if present:
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.parquet as pq

        tables = [pq.read_table(store.chunk_path(out, uid), columns=["success", "robust"])
                  for uid in sorted(present)]
        table = pa.concat_tables(tables)
        status["rollouts_present"] = table.num_rows
        status["success"] = int(pc.sum(table.column("success")).as_py() or 0)
        status["robust"] = int(pc.sum(table.column("robust")).as_py() or 0)
    else:
        status.update(rollouts_present=0, success=0, robust=0)
    return status


def merge(dirs: list[Path], out: Path, single_file: Path | None = None,
          allow_mixed_versions: bool = False) -> dict:
    """Gather the verified chunks of several folders (shards) of one sweep into `out`.

    Every folder must carry the same manifest identity and only intact
    chunks (a bad one is named and refused).  Chunks are copied (atomically,
    checked against their record) into out/chunks unless already there, so
    `out` reads as one table in any Parquet tool.  `single_file`, when given,
    also gets every row in unit order in one Parquet file.  Missing units
    are listed, not invented.
    """
    dirs = [Path(d) for d in dirs]
    out = Path(out)
    manifests = []
    for d in dirs:
        m = store.read_manifest(d)
        if m is None:
            raise InvalidValue(f"{d}: no {store.MANIFEST}; not a sweep folder")
        manifests.append(m)
    for d, m in zip(dirs[1:], manifests[1:]):
        diffs = store.describe_mismatch(manifests[0], m)
        if diffs:
            raise InvalidValue(f"{d} and {dirs[0]} are different sweeps: " + "; ".join(diffs))
        versions = store.describe_version_mismatch(manifests[0], m, str(dirs[0]), str(d))
        if versions and not allow_mixed_versions:
            raise InvalidValue(f"{d} and {dirs[0]} hold rows of other software ({versions}); "
                               "refusing to merge them, unless --allow-mixed-versions")
    manifest = dict(manifests[0])
    if allow_mixed_versions:
        others = [m.get("versions") for m in manifests[1:] if m.get("versions") != manifest.get("versions")]
        mixed = list(manifest.get("mixed_versions", []))
        for v in others:
            if v not in mixed:
                mixed.append(v)
        if mixed:
            manifest["mixed_versions"] = mixed
    grid = Grid.from_dict(manifest["grid"])
    if single_file is not None:
        _check_single_file(Path(single_file), [out, *dirs])
    files = store.verified_chunk_files(dirs)  # refuses a bad chunk, naming it
    store.ensure_manifest(out, manifest, allow_mixed_versions=allow_mixed_versions)
    with FolderLock(out, (1, 1), "pengu sim merge"):
        result = _merge_locked(dirs, out, grid, files, single_file)
    return result


def _check_single_file(path: Path, folders: list[Path]) -> None:
    for d in folders:
        try:
            path.resolve().relative_to(d.resolve())
        except ValueError:
            continue
        raise InvalidValue(f"--single-file {path}: inside the sweep folder {d}, where Parquet tools would "
                       "count its rows twice; put it outside")
    if path.suffix != ".parquet":
        raise InvalidValue(f"--single-file {path}: name a .parquet file")


def _merge_locked(dirs, out: Path, grid: Grid, files: dict[str, Path], single_file) -> dict:
    units = grid.units()
    known = {u.id for u in units}
    unknown = sorted(set(files) - known)
    if unknown:
        raise SimError(f"chunks that are not units of this grid: {unknown[:5]}…")
    _, bad_out = store.scan_chunks(out, grid.plane_size)
    if bad_out:
        raise store.bad_chunks_error(out, bad_out, "delete it or run the sweep into this folder to recompute it")
    copied = 0
    for uid, src in files.items():
        dst = store.chunk_path(out, uid)
        if dst.exists():  # verified above, like every chunk of out
            continue
        data, record = store.read_verified(src.parent.parent, uid, grid.plane_size)
        store.atomic_write_bytes(dst, data)
        store.atomic_write_bytes(store.record_path(out, uid), record)
        copied += 1
    present = [u for u in units if u.id in files]
    missing = [u.id for u in units if u.id not in files]
    result = {"out": str(out), "inputs": [str(d) for d in dirs], "units_total": len(units),
              "units_present": len(present), "units_missing": len(missing),
              "missing_examples": missing[:10], "chunks_copied": copied, "complete": not missing,
              "rows": len(present) * grid.plane_size}
    # the single file is all the rows or nothing: never a table that looks whole and is not
    if present and single_file is not None and not missing:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = store.load_table([out])
        sink = pa.BufferOutputStream()
        pq.write_table(table, sink, compression="zstd")
        store.atomic_write_bytes(Path(single_file), sink.getvalue().to_pybytes())
        result["rows"] = table.num_rows
        result["single_file"] = str(single_file)
    return result
