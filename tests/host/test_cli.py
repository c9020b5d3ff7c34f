"""The `pengu` robot commands: help speed, ports/flash, and every error a
user can meet printed as one line with a non-zero exit code."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest
from click.testing import CliRunner

from pengu.cli.main import cli
from pengu.protocol import generated as g

from fake_robot import OTHER_HASH, FakeRobot

HELP_COMMANDS = [
    [], ["ports"], ["flash"], ["info"], ["gait"], ["gait", "set"], ["gait", "start"], ["gait", "stop"],
    ["gait", "estop"], ["gait", "show"], ["gait", "limits"], ["telemetry"], ["telemetry", "log"],
    ["telemetry", "export"], ["telemetry", "plot"], ["servo"], ["servo", "scan"], ["servo", "set-id"],
    ["servo", "set-baud"], ["servo", "calibrate"], ["servo", "send-calibration"], ["sim", "serve"],
    ["gait", "excite"], ["sim", "replay"], ["sim", "fit"], ["sim", "synth-log"],
]
HEAVY = ("numpy", "mujoco", "pyarrow", "matplotlib", "ray", "serial", "dynamixel_sdk", "pengu._shim", "rich")


def pengu(*args, env=None, timeout=30):
    return subprocess.run([sys.executable, "-m", "pengu.cli.main", *args], capture_output=True, text=True,
                          timeout=timeout, env={**os.environ, **(env or {})})


@pytest.mark.parametrize("args", HELP_COMMANDS, ids=lambda a: " ".join(a) or "pengu")
def test_help_is_fast(args):
    best = 9.9
    for _ in range(3):  # up to 3 tries: the machine is shared, a busy moment is not the CLI's fault
        best = min(best, _timed_help(args))
        if best < 0.5:
            break
    assert best < 0.5, f"pengu {' '.join(args)} --help took {best:.2f} s"


def _timed_help(args) -> float:
    t0 = time.perf_counter()
    res = pengu(*args, "--help")
    dt = time.perf_counter() - t0
    assert res.returncode == 0, res.stderr
    assert "Usage:" in res.stdout
    return dt


def test_help_imports_nothing_heavy():
    code = ("import sys\nfrom pengu.cli.main import cli\n"
            "for args in %r:\n"
            "    try:\n        cli.main(args + ['--help'], standalone_mode=False)\n"
            "    except SystemExit:\n        pass\n"
            "print('HEAVY:' + ','.join(sorted(m for m in %r if m in sys.modules)))\n") % (
        [a for a in HELP_COMMANDS if a[:1] != ["sim"]], HEAVY)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().splitlines()[-1] == "HEAVY:", "heavy imports at --help: " + res.stdout[-200:]


# ------------------------------------------------------------------ ports / flash
def test_ports_marks_the_mkr(monkeypatch):
    from pengu.link import ports as P

    fake = [P.PortInfo("/dev/ttyS0", "ttyS0", None, None, None),
            P.PortInfo("/dev/ttyACM0", "Arduino MKR WiFi 1010", 0x2341, 0x8054, "ABC123")]
    monkeypatch.setattr(P, "list_ports", lambda: sorted(fake, key=lambda p: (not p.is_pengu_board, p.device)))
    res = CliRunner().invoke(cli, ["ports", "--json"])
    data = json.loads(res.output)["ports"]
    assert data[0]["device"] == "/dev/ttyACM0" and data[0]["pengu_board"] and data[0]["usb_id"] == "2341:8054"
    assert not data[1]["pengu_board"]
    assert CliRunner().invoke(cli, ["ports", "--port", "auto"]).output.strip() == "/dev/ttyACM0"
    res = CliRunner().invoke(cli, ["ports"])
    assert "Pengu" in res.output and "--port auto picks" in res.output


def test_auto_port_says_what_it_found(monkeypatch):
    from pengu.errors import PortError
    from pengu.link import ports as P

    none = [P.PortInfo("/dev/ttyS0", "ttyS0", None, None, None)]
    with pytest.raises(PortError, match="no MKR WiFi 1010 .* seen: /dev/ttyS0"):
        P.auto_port(none)
    two = [P.PortInfo(f"/dev/ttyACM{i}", "", 0x2341, pid, f"S{i}") for i, pid in enumerate((0x8054, 0x0054))]
    with pytest.raises(PortError, match="several Pengu boards found: /dev/ttyACM0 .*/dev/ttyACM1 .*bootloader"):
        P.auto_port(two)
    monkeypatch.setattr(P, "list_ports", lambda: none)
    res = CliRunner().invoke(cli, ["info", "--port", "auto"], env={"PENGU_PORT": ""})
    assert res.exit_code == 3 and res.output.startswith("error: no MKR WiFi 1010")


def test_flash_dry_run_prints_the_exact_command():
    res = pengu("flash", "--dry-run", "--port", "/dev/ttyACM7")
    assert res.returncode == 0, res.stderr
    cmd = res.stdout.strip()
    assert cmd.endswith("run -d " + os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
                        + " -e mkrwifi1010 -t upload --upload-port /dev/ttyACM7")


def test_flash_without_platformio_is_one_line(tmp_path):
    # A PATH without pio and a Python that cannot import platformio.
    env = {"PATH": str(tmp_path), "PYTHONPATH": str(tmp_path)}
    (tmp_path / "platformio").mkdir()
    (tmp_path / "platformio" / "__init__.py").write_text("raise ImportError('hidden for the test')")
    code = ("import importlib.util, sys; importlib.util.find_spec = lambda n, *a: None if n == 'platformio' "
            "else __import__('importlib.machinery').machinery.PathFinder.find_spec(n);"
            "from pengu.cli.main import cli; sys.argv=['pengu','flash','--port','/dev/x']; cli()")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env={**os.environ, **env})
    assert res.returncode == 6
    assert res.stderr.strip() == ("error: PlatformIO is not installed: `pip install platformio` (it is a "
                                  "dependency of pengu, so `pip install -e .` installs it)")


def test_flash_offline_is_one_line(tmp_path):
    fake = tmp_path / "pio"
    fake.write_text("#!/bin/sh\necho 'Platform Manager: Installing atmelsam'\necho 'HTTPClientError: '\nexit 1\n")
    fake.chmod(0o755)
    res = pengu("flash", "--port", "/dev/ttyACM0", env={"PATH": f"{tmp_path}:{os.environ['PATH']}"})
    assert res.returncode == 6
    last = res.stderr.strip().splitlines()[-1]
    assert last.startswith("error: PlatformIO could not reach its registry")
    assert "Traceback" not in res.stderr


# ------------------------------------------------------------------ robot commands: errors as one line
def _one_line_error(res, code: int, text: str):
    assert res.returncode == code, (res.returncode, res.stdout, res.stderr)
    err = res.stderr.strip()
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    assert err.startswith("error: ") and text in err, err


def test_no_port():
    _one_line_error(pengu("info", "--port", "/dev/ttyPENGU-none"), 3, "does not exist")


def test_busy_port():
    with FakeRobot() as robot:
        import serial

        holder = serial.Serial(robot.port, exclusive=True)
        try:
            _one_line_error(pengu("info", "--port", robot.port), 3, "is busy")
        finally:
            holder.close()


def test_env_port_is_used():
    with FakeRobot() as robot:
        res = pengu("info", "--json", env={"PENGU_PORT": robot.port})
        assert res.returncode == 0, res.stderr
        d = json.loads(res.stdout)
        assert d["port"] == robot.port and d["schema_match"] and d["servos_missing"] == ["hip_r"]
        assert d["imu_calibration"] == {"system": 3, "gyro": 3, "accel": 2, "mag": 0}


def test_info_shows_the_frames_the_firmware_dropped():
    """info.tx_overflows: frames to the host the firmware dropped on a full output buffer."""
    with FakeRobot(tx_overflows=1234) as robot:
        res = pengu("info", "--json", "--port", robot.port)
        assert res.returncode == 0, res.stderr
        assert json.loads(res.stdout)["tx_overflows"] == 1234
        text = pengu("info", "--port", robot.port).stdout
        assert "tx dropped" in text and "1,234 frames to the host since boot" in text
    with FakeRobot() as robot:
        assert "0 frames since boot" in pengu("info", "--port", robot.port).stdout


def test_timeout():
    with FakeRobot(silent=True) as robot:
        _one_line_error(pengu("info", "--port", robot.port, "--timeout", "0.1"), 3, "no answer to hello")


def test_nack():
    with FakeRobot(nack={"set_gait": g.NackReason.OUT_OF_RANGE}) as robot:
        _one_line_error(pengu("gait", "set", "--port", robot.port, "--f", "1.6"), 5,
                        "refused set_gait: OUT_OF_RANGE, field freq_hz = 1.6 Hz")


def test_schema_mismatch_names_both_hashes():
    from pengu.protocol import codec

    with FakeRobot(schema_hash=OTHER_HASH) as robot:
        res = pengu("info", "--port", robot.port)
        _one_line_error(res, 4, "schema mismatch")
        assert f"0x{codec.SCHEMA_HASH:08X}" in res.stderr and "0xDEADBEEF" in res.stderr
        res = pengu("info", "--port", robot.port, "--json")
        assert res.returncode == 4
        d = json.loads(res.stdout)
        assert d["schema_match"] is False and d["schema_hash"] == "0xDEADBEEF"


def test_host_side_validation_in_degrees():
    res = pengu("gait", "set", "--port", "/dev/never-opened", "--phase", "400")
    _one_line_error(res, 2, "--phase 400 deg is outside the allowed [0, 360] deg")
    res = pengu("gait", "set", "--port", "/dev/never-opened", "--leg-amp", "200")
    _one_line_error(res, 2, "--leg-amp 200 deg is outside the allowed [0, 150] deg")
    res = pengu("gait", "limits", "--port", "/dev/never-opened", "--watchdog", "20")
    _one_line_error(res, 2, "--watchdog 20 s is outside the allowed [0.1, 10] s")


def test_gait_set_dry_run_is_si():
    res = CliRunner().invoke(cli, ["gait", "set", "--f", "1.6", "--phase", "90", "--gait", "R", "--dry-run"])
    d = json.loads(res.output)
    assert d["gait"] == 1 and abs(d["hip_phase_rad"] - 1.5707963) < 1e-6 and d["freq_hz"] == 1.6


def test_unplugged_mid_log(tmp_path):
    robot = FakeRobot(telemetry_hz=100)
    out = tmp_path / "cut.plog"
    proc = subprocess.Popen([sys.executable, "-m", "pengu.cli.main", "telemetry", "log", "--port", robot.port,
                             "-o", str(out), "--duration", "20"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and (not out.exists() or out.stat().st_size < 3000):
            time.sleep(0.05)
        robot.vanish()
        _stdout, stderr = proc.communicate(timeout=10)
    finally:
        proc.kill()
    assert proc.returncode == 3
    assert "went away" in stderr and "Traceback" not in stderr
    from pengu.telemetry.export import load

    cols, meta = load(out)
    assert meta["telemetry_frames"] > 10 and not meta["truncated"]
    assert any(n.get("event") == "link_error" for n in meta["notes"])


def test_ports_on_this_machine():
    """The installed command lists what pyserial sees here, each port once, Pengu boards first,
    marked by their USB id (on a machine without serial ports: an empty list)."""
    from serial.tools import list_ports

    res = pengu("ports", "--json")
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)["ports"]
    seen = {p.device: p for p in list_ports.comports()}
    assert sorted(p["device"] for p in got) == sorted(seen)
    for p in got:
        ref = seen[p["device"]]
        usb = f"{ref.vid:04x}:{ref.pid:04x}" if ref.vid is not None and ref.pid is not None else ""
        assert p["usb_id"] == usb and p["serial_number"] == ref.serial_number, p
        assert p["pengu_board"] == (usb in ("2341:8054", "2341:0054")), p
    flags = [p["pengu_board"] for p in got]
    assert flags == sorted(flags, reverse=True)
