"""The firmware's per-joint chirp through SITL (`pengu sim serve`, the same core): `pengu
telemetry log --profile sysid` records while `pengu gait excite --signal chirp` runs; the
logged goals are the documented chirp on the tick clock and the joint followed them."""
from __future__ import annotations

import math
import subprocess
import sys
import time

import numpy as np

from e2e_helpers import pengu

AMP_DEG, F0, F1, DUR = 20.0, 0.3, 2.0, 6.0


def smoothstep(x):
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def test_a_chirp_on_one_joint_is_logged_and_followed(kinematic, tmp_path):
    from pengu.constants import EXCITE_TAPER_S as T
    from pengu.telemetry.export import load

    log = tmp_path / "chirp.plog"
    rec = subprocess.Popen([sys.executable, "-m", "pengu.cli.main", "telemetry", "log", "--port", kinematic.port,
                            "-o", str(log), "--duration", "10", "--rate", "100", "--profile", "sysid",
                            "--no-panel"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 20
        while not log.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        res = pengu("gait", "excite", "--port", kinematic.port, "--signal", "chirp", "--joint", "leg_l",
                    "--amp", str(AMP_DEG), "--f-start", str(F0), "--f-end", str(F1), "--duration", str(DUR))
        assert "excitation done" in res.stdout
        _, err = rec.communicate(timeout=30)
        assert rec.returncode == 0, err
    finally:
        if rec.poll() is None:
            rec.kill()
            rec.wait()
    cols, meta = load(log)
    kinds = [e["kind"] for e in meta["events"]]
    assert "EXCITE_START" in kinds and "EXCITE_END" in kinds, kinds
    t_start = next(e["fw_time_s"] for e in meta["events"] if e["kind"] == "EXCITE_START")
    fw_t = np.asarray(cols["fw_time_s"] if "fw_time_s" in cols else cols["time_ms"] / 1000.0)
    row0 = int(np.argmin(abs(fw_t - t_start)))
    assert abs(fw_t[row0] - t_start) < 1e-6, "the event's tick has a telemetry row (100 Hz)"
    tick_us = np.asarray(cols["tick_us"], dtype=np.int64)
    t = ((tick_us - tick_us[row0]) % (1 << 32)) * 1e-6
    goal, pos = np.asarray(cols["goal_leg_l_rad"]), np.asarray(cols["pos_leg_l_rad"])
    hold = goal[row0]
    run = (np.arange(len(t)) >= row0) & (t < DUR - 0.02)
    amp = math.radians(AMP_DEG)
    tr = t[run]
    want = hold + smoothstep(tr / T) * smoothstep((DUR - tr) / T) * amp * np.sin(
        2 * np.pi * (F0 * tr + (F1 - F0) * tr * tr / (2 * DUR)))
    assert run.sum() > 0.9 * DUR * 100
    assert np.max(abs(goal[run] - want)) < 2e-3
    assert np.ptp(goal[run]) > 1.8 * amp * 0.9
    # the joint followed: the kinematic plant's servo lags its goal, so compare at the best lag
    g_run, p_run = goal[run], pos[run]
    lag, corr = max(((k, np.corrcoef(g_run[:len(g_run) - k], p_run[k:])[0, 1]) for k in range(0, 15)),
                    key=lambda kc: kc[1])
    assert corr > 0.995, (lag, corr)
    rms = np.sqrt(np.mean((p_run[lag:] - g_run[:len(g_run) - lag]) ** 2))
    assert rms < 0.05 * amp, (lag, rms)
    others = np.asarray(cols["goal_hip_l_rad"])[run]
    assert np.ptp(others) < 1e-5, "the other joints hold"
