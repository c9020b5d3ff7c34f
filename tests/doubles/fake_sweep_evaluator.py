"""TEST DOUBLE — a deterministic fake of `pengu_sim.runner.rollout_batch`.

No physics at all: every column is a cheap closed-form function of the
rollout's own inputs, so that the sweep machinery (work units, chunks,
resume, shards, merge, robust, report) can be tested in milliseconds.  It
has the real runner's signature and docs/DESIGN.md §4 columns.  Select it with the
hidden option ``pengu sim sweep --evaluator fake_sweep_evaluator:fake_rollout_batch``
(the tests do, with tests/doubles on PYTHONPATH: it is not part of the
package); results made with it are marked by the evaluator name in the
manifest and can never be mixed with real ones in one folder.

Environment knobs (for the kill-and-resume test):
  PENGU_FAKE_DELAY_S   sleep this long per rollout (default 0)
  PENGU_FAKE_LOG       append one line per evaluated rollout to this file
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass

import numpy as np

from pengu.study import CONFIG_COM_RATIO as COM_RATIO

FULL_STEPS = 15000  # 2 s settle + 13 s rollout at 1 ms
SETTLE_STEPS = 2000


@dataclass(frozen=True)
class Criteria:
    """Same idea as the runner's criteria (names differ; it is a fake)."""

    min_fwd_speed_m_s: float = 0.05
    max_heading_err_deg: float = 90.0
    min_vel_ok_frac: float = 0.75


def _noise(*keys: float) -> float:
    """A deterministic pseudo-random number in [0, 1) from the inputs."""
    h = 0
    for k in keys:
        h = (h * 1000003) ^ int(round(k * 1000))
        h &= 0xFFFFFFFFFFFF
    h = (h * 2654435761) & 0xFFFFFFFF
    return h / 2**32


def fake_rollout_batch(config, mu, *, f_hz, hip_phase_deg, leg_amp_deg, hip_amp_deg,
                       hip_offset_deg, criteria: Criteria = Criteria(), seed: int = 0):
    f = np.asarray(f_hz, dtype=np.float64)
    ph = np.asarray(hip_phase_deg, dtype=np.float64)
    la = np.asarray(leg_amp_deg, dtype=np.float64)
    ha = np.asarray(hip_amp_deg, dtype=np.float64)
    ho = np.asarray(hip_offset_deg, dtype=np.float64)
    n = f.shape[0]
    delay = float(os.environ.get("PENGU_FAKE_DELAY_S", "0") or 0)
    if delay:
        time.sleep(delay * n)
    log = os.environ.get("PENGU_FAKE_LOG")
    if log:
        with open(log, "a") as fh:
            for i in range(n):
                fh.write(f"{config} {mu:g} {la[i]:g} {ha[i]:g} {ho[i]:g} {f[i]:g} {ph[i]:g}\n")
    cr = COM_RATIO[config]
    gait = "U" if config in ("C1", "C2", "C3") else "R"
    # forward speed: a band of phase walks forward (centre 60 deg for U, 90 for R)
    centre = 60.0 if gait == "U" else 90.0
    d = np.deg2rad(ph - centre)
    speed = (0.06 + 0.12 * mu) * np.cos(d) * (0.6 + 0.4 * (f - 1.2) / 0.8) * (la / 100.0)
    extra = (float(seed),) if seed else ()      # a seed replica redraws the noise; seed 0 as before
    noise = np.array([_noise(COM_RATIO[config], mu, *t, *extra) for t in zip(f, ph, la, ha, ho)])
    speed = speed + 0.02 * (noise - 0.5)
    # falls: more likely with a high COM, low friction and gait U
    fall_risk = (cr - 1.0) * 1.5 + (0.3 - mu) * 0.8 + (0.15 if gait == "U" else 0.0) + 0.3 * noise
    fell = fall_risk > 0.75
    fall_time = np.where(fell, 2.0 + 13.0 * (1.0 - noise), np.nan)
    sim_steps = np.where(fell, SETTLE_STEPS + np.round((fall_time - 2.0) * 1000), FULL_STEPS).astype(np.int64)
    heading = np.abs(np.rad2deg(d)) * 0.8
    heading = np.where(speed < 0, 180.0 - heading * 0.2, heading)
    vel_ok = np.clip(1.35 - (la * f) / 400.0, 0, 1)
    flight = noise > 0.97
    success = ((~fell) & (speed > criteria.min_fwd_speed_m_s)
               & (heading < criteria.max_heading_err_deg)
               & (vel_ok >= criteria.min_vel_ok_frac) & (~flight))
    duty = np.clip(0.55 + 0.2 * (1.0 - (f - 1.2) / 0.8) - 0.05 * mu + 0.02 * noise, 0.5, 1.0)
    return {
        "config": np.array([config] * n, dtype=object),
        "gait": np.array([gait] * n, dtype=object),
        "com_ratio": np.full(n, cr),
        "mu": np.full(n, float(mu)),
        "f_hz": f, "hip_phase_deg": ph, "leg_amp_deg": la, "hip_amp_deg": ha, "hip_offset_deg": ho,
        "fell": fell,
        "fall_time_s": fall_time,
        "fwd_speed_m_s": np.where(fell, np.nan, speed),
        "heading_err_max_deg": heading,
        "vel_ok_frac": vel_ok,
        "flight": flight,
        "success": success,
        "duty_factor": duty,
        "double_support_frac": 2 * duty - 1,
        "single_support_frac": 2 * (1 - duty),
        "com_lateral_amp_m": 0.01 + 0.01 * (cr - 1.0) + 0.005 * (gait == "R"),
        "torso_lateral_amp_m": 0.015 + 0.02 * (cr - 1.0) + 0.01 * (gait == "R") + 0 * f,
        "foot_sideways_speed_m_s": 0.01 + 0.01 * noise,
        "sim_steps": sim_steps,
    }


