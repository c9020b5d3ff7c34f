"""Seeded, counter-based random numbers: every draw a pure function of (seed, stream, tick, column).

A row's noise (the IMU's, the sensor noise, the pose perturbation) is keyed by
its own inputs (``stream_ids``), never by its place in a batch, so a row does
not depend on which other rollouts share its batch (pengu_sim.runner). Used by
pengu_sim.sensors, pengu_sim.bno055 and pengu_sim.perturb.
"""
from __future__ import annotations

import numpy as np

_SM_ADD, _SM_M1, _SM_M2 = np.uint64(0x9E3779B97F4A7C15), np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31 = np.uint64(30), np.uint64(27), np.uint64(31)


def splitmix64(x: np.ndarray) -> np.ndarray:
    """The splitmix64 finaliser, elementwise on uint64 (a counter-based generator's step)."""
    # uint64 arithmetic wraps modulo 2^64 by itself: no masks needed
    with np.errstate(over="ignore"):
        x = x + _SM_ADD
        x = (x ^ (x >> _S30)) * _SM_M1
        x = (x ^ (x >> _S27)) * _SM_M2
        return x ^ (x >> _S31)


def hash_normal(seed: int, stream: np.ndarray, tick: int, k: int) -> np.ndarray:
    """(len(stream), k) standard normals, a pure function of (seed, stream[i], tick, column).

    stream: uint64 per instance (e.g. a hash of the rollout's inputs); tick: an int
    or one per instance.
    """
    stream = np.asarray(stream, dtype=np.uint64)
    tick = np.asarray(tick).astype(np.uint64)   # a scalar, or one tick per instance
    with np.errstate(over="ignore"):
        base = splitmix64(stream ^ splitmix64(np.uint64(seed & 0xFFFFFFFFFFFFFFFF) + tick))
        cols = np.arange(2 * k, dtype=np.uint64)
        u = splitmix64(base[:, None] + cols[None, :] * np.uint64(0xD1B54A32D192ED03))
    u = ((u >> np.uint64(11)).astype(np.float64) + 0.5) / float(1 << 53)   # (0, 1)
    u1, u2 = u[:, :k], u[:, k:]
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


def hash_uniform(seed: int, stream: np.ndarray, tick, k: int) -> np.ndarray:
    """(len(stream), k) uniforms in [-1, 1), a pure function of (seed, stream[i], tick, column)."""
    stream = np.asarray(stream, dtype=np.uint64)
    tick = np.asarray(tick).astype(np.uint64)
    with np.errstate(over="ignore"):
        base = splitmix64(stream ^ splitmix64(np.uint64(seed & 0xFFFFFFFFFFFFFFFF) + tick))
        u = splitmix64(base[:, None] + np.arange(k, dtype=np.uint64)[None, :] * np.uint64(0xD1B54A32D192ED03))
    return 2.0 * ((u >> np.uint64(11)).astype(np.float64) / float(1 << 53)) - 1.0


def stream_ids(*columns: np.ndarray) -> np.ndarray:
    """A uint64 noise stream per row from its input values (batch-independent)."""
    h = np.zeros(len(columns[0]), dtype=np.uint64)
    for c in columns:
        bits = np.ascontiguousarray(np.asarray(c, dtype=np.float64)).view(np.uint64)
        h = splitmix64(h ^ bits)
    return h
