"""Run one bench function on several fresh processes at once (spawned: no state shared)."""
from __future__ import annotations


def in_processes(fn, args_list: list[tuple]) -> list[dict]:
    """fn(*args) for every args on its own process, all at once; the results in order."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    from pengu_sim.sweep.engine import limit_threads

    limit_threads()     # one BLAS thread per process, before the spawned processes import numpy
    with ProcessPoolExecutor(max_workers=len(args_list), mp_context=mp.get_context("spawn")) as pool:
        futs = [pool.submit(fn, *a) for a in args_list]
        return [f.result() for f in futs]
