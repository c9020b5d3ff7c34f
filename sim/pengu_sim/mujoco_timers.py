"""MuJoCo's profiler timers off: a no-op clock for ``mjcb_time`` (pengu._shim).

MuJoCo 4 (through its Python bindings) times every stage of every ``mj_step``
with a steady clock into ``mjData.timer`` — about 30 clock reads per step,
~4 % of a rollout's CPU on this model. Nothing in Pengu reads the timers, so
the runner installs a C function returning 0 as the clock: ``mjData.timer``
then reads 0, and nothing else changes (a timer writes only ``mjData.timer``;
tests/sim/test_mujoco_timers.py checks a trajectory is bit-identical).

The clock is global to the process (every MjData, every thread of
``mujoco.batch``); ``restore()`` puts the default back for code that wants
the timers.
"""
from __future__ import annotations

import ctypes

import mujoco

_CLOCK = ctypes.CFUNCTYPE(ctypes.c_double)
_no_clock = None     # kept alive while installed


def disable() -> None:
    """Install the no-op clock (idempotent)."""
    global _no_clock
    if _no_clock is None:
        from pengu import _shim

        _no_clock = _CLOCK(_shim.no_clock_address())
    mujoco.set_mjcb_time(_no_clock)


def restore() -> None:
    """MuJoCo's default clock again (the timers count)."""
    mujoco.set_mjcb_time(None)


def disabled() -> bool:
    """Whether the no-op clock is installed."""
    return _no_clock is not None and mujoco.get_mjcb_time() is not None
