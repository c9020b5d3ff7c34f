"""Run one bench function on several fresh processes at once (spawned: no state shared)."""
from __future__ import annotations


def in_processes(fn, args_list: list[tuple]) -> list[dict]:
    """fn(*args) for every args on its own process, all at once; the results in order."""
    import multiprocessing as mp
    import os
    from concurrent.futures import ProcessPoolExecutor

    # one BLAS thread per process, set before the spawned processes import numpy (and OpenBLAS)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    with ProcessPoolExecutor(max_workers=len(args_list), mp_context=mp.get_context("spawn")) as pool:
        futs = [pool.submit(fn, *a) for a in args_list]
        return [f.result() for f in futs]
