"""`pengu sim fit --params servo` on logs with the SYSID telemetry profile: Present
Velocity in the residual, the goals as written to the servos on the tick clock as
the command input (pengu_sim.sysid.sysid_input); the known answer of
docs/sim-to-real.md's worked example with `synth-log --profile sysid`."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from deps import optional
from pengu.constants import JOINTS
from pengu.errors import LogFormatError
from test_sysid import pengu

PERTURB = ("--kp-scale", "0.8", "--damping-scale", "1.3", "--armature-scale", "2", "--delay-ms", "8")


def _check_known_answer(rows, truth):
    for row in rows:
        true, est, half = truth[row["name"]], row["estimate"], row["ci95_half"]
        lo, hi = row["ci95"]
        assert lo <= true <= hi, (row, true)                 # the interval contains the truth
        if true:
            assert abs(est - true) <= max(0.10 * abs(true), half), (row, true)
        assert row["determined"], row


def test_fit_of_a_sysid_log_adds_velocity_and_drives_the_model_with_the_written_goals(tmp_path):
    optional("scipy", "mujoco.sysid's least squares (the sysid extra: pip install -e '.[sysid]')")
    from pengu_sim.sysid.fit import COMMAND_SYSID, fit_servo
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.servo import ServoParams, build_servo_model

    res = pengu("sim", "synth-log", "p.plog", *PERTURB, "--step-s", "1", "--seed", "3", "--profile", "sysid",
                cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    res = pengu("sim", "fit", "p.plog", "--out", "fit.json", "--json", cwd=tmp_path, timeout=300)
    assert res.returncode == 0, res.stderr
    with_vel = json.loads(res.stdout)
    signals = ["present position", "present current", "present velocity"]
    assert with_vel["inputs"] == [{"log": "p.plog", "command": COMMAND_SYSID, "signals": signals,
                                   "stale_readings_left_out": 0}]
    assert with_vel["signals"] == signals
    t = ServoParams.from_model(build_servo_model()).perturbed(0.8, 1.3, 2.0, 0.0, 0.008)
    truth = {"kp": t.kp[0], "damping": t.damping[0], "armature": t.armature[0], "frictionloss": 0.0,
             "delay_s": t.delay_s}
    assert not with_vel["ill_conditioned"], with_vel["condition_number"]
    _check_known_answer(with_vel["parameters"], truth)

    lg = load_log(tmp_path / "p.plog")
    frames = lg.torque_window().stop - lg.torque_window().start - 1
    assert with_vel["residuals"] == 3 * 5 * frames          # positions, currents, velocities
    no_vel = fit_servo([lg], use_velocity=False)
    assert no_vel["signals"] == signals[:2] and no_vel["residuals"] == 2 * 5 * frames
    _check_known_answer(no_vel["parameters"], truth)
    # a servo that did not answer (ok_mask bit clear) repeats a reading: it is left out, not fitted
    w = lg.torque_window()
    ok = lg.sysid["ok_mask"]
    ok[w.start + 100:w.start + 160] &= ~0b01000                  # leg_l silent for 0.6 s
    lg.pos_rad[w.start + 100:w.start + 160, 3] = lg.pos_rad[w.start + 99, 3]
    lg.sysid["vel_leg_l_rad_s"][w.start + 100:w.start + 160] = lg.sysid["vel_leg_l_rad_s"][w.start + 99]
    stale = fit_servo([lg])
    assert stale["inputs"][0]["stale_readings_left_out"] == 60
    _check_known_answer(stale["parameters"], truth)
    for a, b in zip(stale["parameters"], with_vel["parameters"]):  # fitted, they would widen ~100x
        assert a["ci95_half"] < 1.5 * b["ci95_half"], (a, b)
    print("\n95 % half-widths, with / without Present Velocity in the residual:")
    for a, b in zip(with_vel["parameters"], no_vel["parameters"]):
        print(f"  {a['name']:<13} {a['ci95_half']:.3g} / {b['ci95_half']:.3g} {a['unit']}  "
              f"(estimates {a['estimate']:.6g} / {b['estimate']:.6g}, truth {truth[a['name']]:.6g})")


def _log_with_sysid(n=200, direction=(1, -1, 1, 1, -1), zero=(0.0, 0.3, 0.0, -0.2, 0.1), start_us=0):
    """A RobotLog whose SYSID columns are built from its goals through a calibration."""
    from pengu_sim.sysid.logdata import RobotLog

    t = 5.0 + 0.01 * np.arange(n)
    goal = 0.3 * np.sin(2 * np.pi * 1.0 * t)[:, None] * np.arange(1, 6)[None, :]
    pos = goal - 0.01
    sysid = {"tick": np.arange(500, 500 + n), "tick_us": (start_us + 10_000 * np.arange(n)) % (1 << 32),
             "torque_mask": np.full(n, 31), "ok_mask": np.full(n, 31)}
    for i, j in enumerate(JOINTS):
        sysid[f"servo_goal_{j}_rad"] = (zero[i] + direction[i] * goal[:, i]).astype(np.float32).astype(float)
        sysid[f"vel_{j}_rad_s"] = np.gradient(pos[:, i], t)
    return RobotLog(path=Path("x.plog"), fw_t_s=t, state=np.array(["STANDING"] * n, object), goal_rad=goal,
                    pos_rad=pos, current_a=np.zeros((n, 5)), imu_roll_rad=np.zeros(n),
                    imu_pitch_rad=np.zeros(n), sysid=sysid)


def test_the_written_goals_come_back_to_the_joint_side_through_the_calibration_the_log_shows():
    from pengu_sim.sysid.sysid_input import sysid_input

    lg = _log_with_sysid(start_us=(1 << 32) - 50_000)            # the µs clock wraps 5 ticks in
    inp = sysid_input(lg, slice(0, lg.n))
    assert list(inp.direction) == [1, -1, 1, 1, -1]
    assert inp.zero_rad == pytest.approx([0.0, 0.3, 0.0, -0.2, 0.1], abs=1e-6)
    assert np.abs(inp.goal_rad - lg.goal_rad).max() < 1e-6
    assert inp.t_s == pytest.approx(lg.fw_t_s, abs=1e-9)          # unwrapped, on the firmware time axis
    # a goal not written (torque off on that joint) holds the joint's present position
    lg.sysid["servo_goal_hip_l_rad"][10] = np.nan
    inp = sysid_input(lg, slice(0, lg.n))
    assert inp.goal_rad[10, 1] == lg.pos_rad[10, 1]


def test_a_sysid_log_that_cannot_drive_the_fit_is_one_line():
    from pengu_sim.sysid.sysid_input import sysid_input

    lg = _log_with_sysid()
    lg.sysid["tick"][40] = -1                                      # that row's sysid frame lost
    with pytest.raises(LogFormatError, match=r"1 of 200 telemetry frames .* no telemetry_sysid frame .* 5\.400 s"):
        sysid_input(lg, slice(0, lg.n))
    lg = _log_with_sysid()
    lg.sysid["tick"][41:] += 1                                     # a tick skipped
    with pytest.raises(LogFormatError, match=r"tick count goes from 540 to 542 at firmware time 5\.400 s"):
        sysid_input(lg, slice(0, lg.n))
    lg = _log_with_sysid()
    lg.sysid["servo_goal_leg_l_rad"][100:] += 0.05                 # not what the telemetry says was sent
    with pytest.raises(LogFormatError, match=r"leg_l's goals as written .* not its telemetry goals"):
        sysid_input(lg, slice(0, lg.n))
    lg.sysid = None                                                # a default-profile log: the old path
    assert sysid_input(lg, slice(0, lg.n)) is None
