"""Sweep workers start with one BLAS thread: the parallelism is the worker processes."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
PROC_ENVIRON = Path("/proc/self/environ")    # a process's environment as it was started


@pytest.mark.skipif(not PROC_ENVIRON.exists(), reason="reads a worker's start environment from /proc (Linux)")
def test_spawned_workers_inherit_one_blas_thread():
    """A spawned worker imports numpy (and OpenBLAS, which fixes its thread count then) before its
    initializer runs, so the limit must be in the environment the worker starts with."""
    from pengu_sim.sweep.engine import ProcessBackend

    saved = {v: os.environ.pop(v) for v in THREAD_VARS if v in os.environ}
    try:
        backend = ProcessBackend("pengu_sim.runner:rollout_batch", 1)
        try:
            start_env = backend.pool.submit(PROC_ENVIRON.read_bytes).result(timeout=300).split(b"\0")
        finally:
            backend.pool.shutdown()
    finally:
        for v in THREAD_VARS:
            os.environ.pop(v, None)
        os.environ.update(saved)
    for v in THREAD_VARS:
        assert f"{v}=1".encode() in start_env, v
