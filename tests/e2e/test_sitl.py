"""The `pengu` CLI against `pengu sim serve`, as it would drive the robot.

Most tests use the kinematic plant (no physics: quick to start, never
falls) because they test the link, the firmware core and the CLI; the
issue-4 acceptance test runs the default MuJoCo plant (C6, μ = 0.1).
"""
from __future__ import annotations

import csv
import json
import math
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from pengu.cli.gait import GAIT_OPTIONS

from e2e_helpers import oscillation_hz, pengu, pengu_json


def read_csv(path) -> dict[str, np.ndarray]:
    rows = list(csv.DictReader(open(path)))
    out = {}
    for k in rows[0]:
        try:
            out[k] = np.array([float(r[k]) for r in rows])
        except ValueError:
            out[k] = np.array([r[k] for r in rows])
    return out


def test_info(kinematic):
    d = pengu_json("info", "--port", kinematic.port, "--json")
    assert d["board"] == "HOST_SITL" and d["schema_match"] and d["state"] == "IDLE"
    assert d["servos_found"] == ["torso_roll", "hip_l", "hip_r", "leg_l", "leg_r"]
    assert d["control_rate_hz"] == 100 and d["bus_voltage_v"] > 7
    table = pengu("info", "--port", kinematic.port).stdout
    assert "matches this host" in table


def test_gait_set_start_stop_estop(kinematic, tmp_path):
    p = kinematic.port
    pengu("gait", "limits", "--port", p, "--watchdog", "5")
    out = pengu("gait", "set", "--port", p, "--f", "1.2", "--phase", "90", "--gait", "U", "--ramp", "0.5",
                "--start")
    assert "gait U set" in out.stdout
    log = tmp_path / "walk.plog"
    s = pengu_json("telemetry", "log", "--port", p, "-o", log, "--duration", "2.5")
    assert s["lost_frames"] == 0 and s["bad_frames"] == 0 and s["last_state"] == "WALKING"
    show = pengu_json("gait", "show", "--port", p, "--json", "--duration", "1.0")
    assert show["state"] == "WALKING" and show["gait"] == "U"
    assert show["freq_hz_measured"] == pytest.approx(1.2, abs=0.01)
    # hips swing about the default hip offset (unset options take the firmware's defaults)
    assert show["joints"]["hip_l"]["mean_deg"] == pytest.approx(GAIT_OPTIONS["hip_offset"][2], abs=3)
    pengu("gait", "stop", "--port", p)
    show = pengu_json("gait", "show", "--port", p, "--json", "--duration", "0.3")
    assert show["state"] in ("STOPPING", "STANDING")
    pengu("gait", "estop", "--port", p)
    assert pengu_json("info", "--port", p, "--json")["state"] == "FAULT"
    res = pengu("gait", "start", "--port", p, check=False)
    assert res.returncode == 5 and "FAULT_LATCHED" in res.stderr and "Traceback" not in res.stderr
    pengu("gait", "clear-fault", "--port", p)
    assert pengu_json("info", "--port", p, "--json")["state"] == "IDLE"


def test_firmware_range_check_nacks(kinematic):
    # Inside the schema range (torso_amp <= 30 deg), outside the firmware's
    # torso joint range (28.6 deg): the firmware's own check refuses it (host
    # validation passes it on). Hip amplitudes are peak-to-peak, so no hip
    # offset and amplitude of the schema reach past the hip's joint range.
    res = pengu("gait", "set", "--port", kinematic.port, "--torso-amp", "29.5", check=False)
    assert res.returncode == 5, res.stderr
    assert "refused set_gait: OUT_OF_RANGE" in res.stderr and "torso_amp_rad" in res.stderr
    assert "Traceback" not in res.stderr


def test_telemetry_log_export_plot(kinematic, tmp_path):
    p = kinematic.port
    log = tmp_path / "t.plog"
    s = pengu_json("telemetry", "log", "--port", p, "-o", log, "--duration", "3", "--start", "--rate", "50")
    assert s["telemetry_frames"] >= 100 and s["lost_frames"] == 0
    out = pengu("telemetry", "export", log, "--csv", tmp_path / "t.csv", "--parquet", tmp_path / "t.parquet")
    assert "0 lost" in out.stdout
    cols = read_csv(tmp_path / "t.csv")
    assert {"t_s", "state", "goal_hip_l_rad", "pos_leg_r_rad", "imu_roll_rad", "imu_pitch_rad"} <= set(cols)
    assert "WALKING" in set(cols["state"])
    dt = np.diff(cols["t_s"])
    assert np.allclose(dt, 0.02, atol=1e-6)  # 50 Hz, firmware time
    import pyarrow.parquet as pq

    assert pq.read_table(tmp_path / "t.parquet").num_rows == len(cols["t_s"])
    pengu("telemetry", "plot", log, "-o", tmp_path / "t.png")
    assert (tmp_path / "t.png").stat().st_size > 10_000
    # The log holds the commands we sent too, and the robot's events.
    from pengu.telemetry.export import load
    from pengu.telemetry.logfile import Kind, LogReader

    r = LogReader(log)
    assert any(rec.data[0] == 5 for rec in r.frames(Kind.TX))  # start
    _cols, meta = load(log)
    assert any(e["to"] == "WALKING" for e in meta["events"])


def test_calibration_is_sent_and_applied(kinematic, tmp_path):
    """The firmware takes the new calibration: its info reports the new servo id map."""
    from pengu.servo.calibration import DEFAULT_IDS, Calibration, JointCalibration

    joints = ("torso_roll", "hip_l", "hip_r", "leg_l", "leg_r")
    ids = (11, 12, 13, 14, 15)
    assert set(ids).isdisjoint(DEFAULT_IDS)
    before = pengu_json("info", "--port", kinematic.port, "--json")["servo_ids"]
    assert before == dict(zip(joints, DEFAULT_IDS))
    cal = Calibration(tuple(JointCalibration(j, ids[i], 0.01 * i, -1 if j == "hip_r" else 1)
                            for i, j in enumerate(joints)))
    cal.save(tmp_path / "cal.toml")
    out = pengu("servo", "send-calibration", tmp_path / "cal.toml", "--port", kinematic.port)
    assert "sent" in out.stdout
    after = pengu_json("info", "--port", kinematic.port, "--json")
    assert after["servo_ids"] == dict(zip(joints, ids)) and after["state"] == "IDLE"
    # only in IDLE: while walking the firmware refuses it and keeps the map it has
    pengu("gait", "set", "--port", kinematic.port, "--start")
    res = pengu("servo", "send-calibration", tmp_path / "cal.toml", "--port", kinematic.port, check=False)
    assert res.returncode == 5 and "BAD_STATE" in res.stderr, res.stderr


def test_watchdog_stops_a_gait_when_the_host_goes_silent(kinematic):
    p = kinematic.port
    pengu("gait", "set", "--port", p, "--ramp", "0.2", "--start")
    time.sleep(2.5)  # silence: the 1 s watchdog ramps the gait down
    show = pengu_json("gait", "show", "--port", p, "--json", "--duration", "0.3")
    assert show["state"] in ("STOPPING", "STANDING"), show


def test_speed_runs_firmware_time_faster(sitl_factory, tmp_path):
    s = sitl_factory("--plant", "kinematic", "--speed", "4")
    log = tmp_path / "fast.plog"
    pengu("telemetry", "log", "--port", s.port, "-o", log, "--duration", "1.5", "--rate", "20")
    from pengu.telemetry.export import load

    cols, _ = load(log)
    ratio = (cols["fw_time_s"][-1] - cols["fw_time_s"][0]) / (cols["host_time_s"][-1] - cols["host_time_s"][0])
    assert 2.5 < ratio < 4.5


def test_shutdown_on_sigint_and_sigterm(sitl_factory):
    for sig in (signal.SIGINT, signal.SIGTERM):
        s = sitl_factory("--plant", "kinematic")
        pengu("info", "--port", s.port)
        rc, out, err = s.stop(sig)
        assert rc == 0, err
        assert "SITL stopped" in err and "Traceback" not in err
        assert not s.port_file.exists()
        # no process of its session is left
        left = subprocess.run(["pgrep", "-s", str(s.proc.pid)], capture_output=True, text=True).stdout
        assert left.strip() == ""


def test_exit_on_disconnect(sitl_factory):
    s = sitl_factory("--plant", "kinematic", "--exit-on-disconnect")
    pengu("info", "--port", s.port)
    assert s.proc.wait(timeout=10) == 0
    assert not s.port_file.exists()


def test_simulator_gone_mid_log_is_one_line(kinematic, tmp_path):
    log = tmp_path / "cut.plog"
    proc = subprocess.Popen([sys.executable, "-m", "pengu.cli.main", "telemetry", "log", "--port", kinematic.port,
                             "-o", str(log), "--duration", "30"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(2.0)
    kinematic.stop()
    _out, err = proc.communicate(timeout=15)
    assert proc.returncode == 3 and "went away" in err and "Traceback" not in err
    from pengu.telemetry.export import load

    cols, meta = load(log)
    assert len(cols["t_s"]) > 20 and not meta["truncated"]


def test_issue4_acceptance_gait_R_at_1_6_hz(sitl_factory, tmp_path):
    """Issue 4: start serve (MuJoCo, C6, μ = 0.1), run
    `pengu gait set --port <pty> --f 1.6 --phase 40 --gait R --start`, record
    telemetry, assert the goal positions oscillate at 1.6 Hz and the state is
    walking."""
    s = sitl_factory()  # the defaults: --plant mujoco --config C6 --mu 0.1
    # A longer link watchdog, so that the gap between two CLI processes on a
    # loaded machine cannot stop the gait before the recording starts.
    pengu("gait", "limits", "--port", s.port, "--watchdog", "5")
    pengu("gait", "set", "--port", s.port, "--f", "1.6", "--phase", "40", "--gait", "R", "--start")
    log = tmp_path / "r.plog"
    pengu("telemetry", "log", "--port", s.port, "-o", log, "--duration", "4.0", "--rate", "100")
    pengu("telemetry", "export", log, "--csv", tmp_path / "r.csv")
    cols = read_csv(tmp_path / "r.csv")
    walking = cols["state"] == "WALKING"
    assert walking.sum() >= 250, set(cols["state"])
    # with the default amplitudes (80/16/25 deg) the simulated robot keeps walking: no fall, no fault
    assert cols["state"][-1] == "WALKING" and set(cols["state"]) <= {"IDLE", "STANDING", "WALKING"}
    assert set(cols["gait"][walking]) == {"R"}
    ramp = walking & (cols["amp_scale"] > 0.1)
    t, env = cols["t_s"][ramp], cols["amp_scale"][ramp]
    # The hips (±16° at 1.6 Hz: 161°/s peak) are pure ramped sinusoids.
    for joint in ("hip_l", "hip_r"):
        f = oscillation_hz(t, cols[f"goal_{joint}_rad"][ramp], env)
        assert f == pytest.approx(1.6, abs=0.02), (joint, f)
    # The legs (±80° at 1.6 Hz would need 804°/s) are cut by the 354°/s
    # velocity limit into a lagging, distorted wave: over a ~1 s ramp its
    # best sinusoid is only roughly 1.6 Hz; the limit itself must hold, and
    # the two legs move in antiphase.
    for joint in ("leg_l", "leg_r"):
        f = oscillation_hz(t, cols[f"goal_{joint}_rad"][ramp], env)
        assert f == pytest.approx(1.6, abs=0.2), (joint, f)
        rate = np.abs(np.diff(cols[f"goal_{joint}_rad"][walking]) / np.diff(cols["t_s"][walking]))
        assert math.degrees(rate.max()) <= 354 * 1.01
    corr = np.corrcoef(cols["goal_leg_l_rad"][ramp], cols["goal_leg_r_rad"][ramp])[0, 1]
    assert corr < -0.95
    # The gait phase the firmware reports advances at exactly 1.6 Hz.
    ph = np.unwrap(cols["phase_rad"][walking])
    tw = cols["t_s"][walking]
    assert (ph[-1] - ph[0]) / (tw[-1] - tw[0]) / (2 * math.pi) == pytest.approx(1.6, abs=0.005)


def test_sigterm_ends_a_recording_cleanly(kinematic, tmp_path):
    log = tmp_path / "term.plog"
    proc = subprocess.Popen([sys.executable, "-m", "pengu.cli.main", "telemetry", "log", "--port", kinematic.port,
                             "-o", str(log), "--start"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(2.5)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=15)
    assert proc.returncode == 0, err
    assert json.loads(out)["telemetry_frames"] > 20
    from pengu.telemetry.logfile import LogReader

    end = LogReader(log).notes()[-1]
    assert end["event"] == "end" and end["interrupted"] and end["lost_frames"] == 0
    # --start also stops the gait at the end of the recording
    show = pengu_json("gait", "show", "--port", kinematic.port, "--json", "--duration", "0.3")
    assert show["state"] in ("STOPPING", "STANDING")


def test_serve_usage_errors_are_one_line():
    for args, text in ((["--view"], "--view needs a display"),
                       (["--speed", "0"], "'--speed': 0 is outside the allowed (0, 1000]"),
                       (["--view", "--plant", "kinematic"], "--view needs the mujoco plant")):
        res = pengu("sim", "serve", *args, check=False, env={"DISPLAY": "", "WAYLAND_DISPLAY": ""})
        assert res.returncode != 0 and "Traceback" not in res.stderr
        assert res.stderr.strip().splitlines()[-1].startswith("error: ") and text in res.stderr, res.stderr


def test_a_client_that_stops_reading_does_not_stall_the_simulator(kinematic):
    import serial

    from pengu.protocol import codec
    from pengu.protocol import generated as g

    s = serial.Serial(kinematic.port, timeout=0.5)
    s.write(codec.encode_message(g.Hello(protocol_version=codec.PROTOCOL_VERSION, schema_hash=codec.SCHEMA_HASH), 0))
    s.write(codec.encode_message(g.SetTelemetryRate(rate_hz=100), 1))
    t0 = time.monotonic()
    time.sleep(3.0)  # ~30 kB of telemetry nobody reads
    s.close()
    log_t = []
    from pengu.link.session import connect

    with connect(kinematic.port) as c:
        c.command(g.SetTelemetryRate(rate_hz=50))
        a = c.wait_telemetry(2.0).msg.time_ms
        time.sleep(1.0)
        b = c.wait_telemetry(2.0)
        while not c.inbox.empty():
            b = c.inbox.get()
        log_t = (a, b.msg.time_ms)
    # the firmware clock kept pace with the wall clock all along
    assert log_t[1] / 1000.0 >= time.monotonic() - t0 - 1.5
    assert 0.7 < (log_t[1] - log_t[0]) / 1000.0 < 1.6


def test_the_sysid_profile_is_logged_and_exported_with_the_default_unchanged(kinematic, tmp_path):
    """`telemetry log --profile sysid`: at the control rate, every telemetry frame followed by its
    telemetry_sysid frame (same tick), exported as extra columns; the default profile's log and
    table stay as they were."""
    p = kinematic.port
    log = tmp_path / "sysid.plog"
    s = pengu_json("telemetry", "log", "--port", p, "-o", log, "--duration", "2.0", "--profile", "sysid",
                   "--start", "--no-panel")
    assert s["profile"] == "sysid" and s["lost_frames"] == 0 and s["last_state"] == "WALKING"
    from pengu.telemetry.logfile import LogReader

    assert LogReader(log).header["telemetry_profile"] == "sysid"
    assert LogReader(log).header["telemetry_rate_hz"] == 100
    out = tmp_path / "sysid.csv"
    pengu("telemetry", "export", log, "--csv", out)
    t = read_csv(out)
    n = len(t["t_s"])
    assert n >= 150 and np.all(np.diff(t["fw_time_s"]) == pytest.approx(0.01))  # 100 Hz
    paired = t["tick"] >= 0  # a row whose sysid frame was not recorded (the log's last) has -1 / NaN
    assert paired[:-1].all(), np.flatnonzero(~paired)
    t = {k: v[paired] for k, v in t.items()}
    assert np.all(np.diff(t["tick"]) == 1) and np.all(np.diff(t["tick_us"]) == 10_000)
    on = t["torque_mask"] == 31
    assert on.sum() > 100 and np.all(t["ok_mask"] == 31)
    for j in ("torso_roll", "hip_l", "hip_r", "leg_l", "leg_r"):
        # SITL's default calibration: servo side = joint side
        assert np.allclose(t[f"servo_goal_{j}_rad"][on], t[f"goal_{j}_rad"][on], atol=1e-6)
        assert np.all(np.isnan(t[f"servo_goal_{j}_rad"][~on]))
        assert np.allclose(t[f"servo_voltage_{j}_v"], t["bus_voltage_v"])
    assert np.max(np.abs(t["vel_leg_l_rad_s"][on])) > 1.0  # the crank swings (Present Velocity)
    # back to the default profile: the next log has the default frames and columns only
    plain = tmp_path / "plain.plog"
    pengu_json("telemetry", "log", "--port", p, "-o", plain, "--duration", "0.5", "--no-panel")
    pengu("telemetry", "export", plain, "--csv", tmp_path / "plain.csv")
    header = open(tmp_path / "plain.csv").readline().strip().split(",")
    from pengu.telemetry.export import columns

    assert header == columns()
    pengu("gait", "stop", "--port", p)
