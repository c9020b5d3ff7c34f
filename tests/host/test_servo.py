"""`pengu servo …` against a fake Protocol 2.0 bus on a pseudo-terminal
(tests/doubles/fake_dxl.py, built from the ROBOTIS spec); dynamixel-sdk talks to
it exactly as to a U2D2."""
from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

from pengu.cli.main import cli
from pengu.servo.calibration import Calibration

from fake_dxl import FakeBus, FakeServo, crc16, packet, stuff, unstuff


def test_crc16_check_value():
    # CRC-16/BUYPASS (poly 0x8005, init 0, no reflection): the CRC catalogue's
    # check value for "123456789" is 0xFEE8.
    assert crc16(b"123456789") == 0xFEE8


def test_ping_packet_matches_the_spec_example():
    # ROBOTIS e-Manual, Protocol 2.0, "Ping" example: ID 1 instruction packet
    # FF FF FD 00 01 03 00 01 19 4E.
    assert packet(1, 0x01, b"") == bytes.fromhex("FFFFFD0001030001194E")


def test_byte_stuffing_round_trip():
    body = b"\x03\xff\xff\xfd\x10"
    assert stuff(body) == b"\x03\xff\xff\xfd\xfd\x10"
    assert unstuff(stuff(body)) == body


@pytest.fixture(autouse=True)
def patient_sdk(monkeypatch):
    # dynamixel-sdk waits 2 x LATENCY_TIMER (16 ms, the FTDI default) + 2 ms for
    # a status packet; the fake bus is a Python thread on a shared machine, so
    # give it the time a slow USB adapter would get.
    import dynamixel_sdk.port_handler as ph

    monkeypatch.setattr(ph, "LATENCY_TIMER", 150)


def _run(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


@pytest.fixture
def bus():
    b = FakeBus([FakeServo(1), FakeServo(2), FakeServo(7, baud=1_000_000, position=3072)])
    yield b
    b.close()


def test_scan_finds_servos_at_their_baud(bus):
    res = _run("servo", "scan", "--port", bus.port, "-b", "57600", "-b", "1000000", "--json")
    assert res.exit_code == 0, res.output
    found = json.loads(res.output)["servos"]
    assert [(s["id"], s["baud"]) for s in found] == [(1, 57600), (2, 57600), (7, 1_000_000)]
    assert all(s["model"] == "XM430-W350" for s in found)


def test_scan_by_id_and_table(bus):
    res = _run("servo", "scan", "--port", bus.port, "-b", "57600", "--ids", "1-3")
    assert res.exit_code == 0, res.output
    assert "XM430-W350" in res.output and "hip_l" in res.output


def test_set_id_and_set_baud(bus):
    res = _run("servo", "set-id", "--port", bus.port, "1", "5")
    assert res.exit_code == 0, res.output
    assert bus.servos[0].id == 5
    res = _run("servo", "set-id", "--port", bus.port, "5", "2")  # taken
    assert res.exit_code != 0 and "already taken" in res.output
    res = _run("servo", "set-baud", "--port", bus.port, "--id", "5", "1000000")
    assert res.exit_code == 0, res.output
    assert bus.servos[0].baud == 1_000_000


def test_missing_servo_is_one_line_timeout(bus):
    res = _run("servo", "set-id", "--port", bus.port, "9", "10")
    assert res.exit_code == 3
    assert res.output.startswith("error: servo 9 did not answer")


def test_no_port_is_one_line():
    res = _run("servo", "scan", "--port", "/dev/nope-nothing", "-b", "57600")
    assert res.exit_code == 3 and "does not exist" in res.output


def test_calibrate_writes_a_file_the_firmware_takes(tmp_path):
    servos = [FakeServo(i, baud=1_000_000, position=p)
              for i, p in zip(range(1, 6), (2048, 2100, 1990, 3072, 1024))]
    with FakeBus(servos) as b:
        out = tmp_path / "cal.toml"
        res = _run("servo", "calibrate", "--port", b.port, "--all-at-once", "--reverse", "hip_r",
                   "-o", str(out))
        assert res.exit_code == 0, res.output
    cal = Calibration.load(out)
    assert cal.servo_ids == [1, 2, 3, 4, 5]
    assert cal.direction == [1, 1, -1, 1, 1]
    assert cal.zero_offset_rad[0] == 0.0
    assert math.isclose(cal.zero_offset_rad[3], math.pi / 2, rel_tol=1e-9)
    assert math.isclose(cal.zero_offset_rad[4], -math.pi / 2, rel_tol=1e-9)


def test_calibration_validation(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("format = 1\n[joints.hip_l]\nid = 2\nzero_offset_rad = 0.0\n")
    res = _run("servo", "send-calibration", str(p), "--port", "loop://")
    assert res.exit_code == 2 and "no entry for torso_roll" in res.output


def test_calibrate_prompts_one_joint_at_a_time(tmp_path):
    servos = [FakeServo(i, baud=1_000_000) for i in (11, 12, 13, 14, 15)]
    with FakeBus(servos) as b:
        out = tmp_path / "cal.toml"

        res = CliRunner().invoke(cli, ["servo", "calibrate", "--port", b.port, "--ids", "11-15", "-o", str(out)],
                                 input="\n" * 5, catch_exceptions=False)
        assert res.exit_code == 0, res.output
        assert res.output.count("at its zero pose, then press Enter") == 5
    cal = Calibration.load(out)
    assert cal.servo_ids == [11, 12, 13, 14, 15]
    assert all(s.table[64] == 0 for s in servos)  # torque left off


def test_calibrate_needs_five_ids():
    res = _run("servo", "calibrate", "--port", "/dev/null-never", "--ids", "1-3", "--all-at-once")
    assert res.exit_code == 2 and "needs 5 ids" in res.output


# ------------------------------------------------- against the XM430 emulator
# The same commands against pengu.servo.xm430 (the e-Manual's control-table
# rules: EEPROM locked while torque is on, Return Delay Time in 2 µs units)
# behind a pty, as a U2D2 would present it.
from pengu.servo.xm430 import XM430Chain  # noqa: E402
from pengu.servo.xm430.port import PtyBridge  # noqa: E402


@pytest.fixture
def chain():
    c = XM430Chain(ids=(1, 2, 3, 4, 5), baud=1_000_000)
    with PtyBridge(c) as bridge:
        c.port = bridge.port
        yield c


def test_scan_against_the_emulator(chain):
    chain.power_off(4)
    res = _run("servo", "scan", "--port", chain.port, "-b", "1000000", "-b", "57600", "--json")
    assert res.exit_code == 0, res.output
    found = json.loads(res.output)["servos"]
    assert [(f["id"], f["baud"], f["model"]) for f in found] == \
        [(i, 1_000_000, "XM430-W350") for i in (1, 2, 3, 5)]


def test_set_id_against_the_emulator_turns_torque_off_first(chain):
    s = chain.servo(2)
    s.write(64, b"\x01")  # torque on: the ID (EEPROM) write alone would get an Access Error
    res = _run("servo", "set-id", "--port", chain.port, "-b", "1000000", "2", "9")
    assert res.exit_code == 0, res.output
    assert s.id == 9 and not s.torque
    res = _run("servo", "set-id", "--port", chain.port, "-b", "1000000", "9", "1")
    assert res.exit_code != 0 and "already taken" in res.output


def test_set_return_delay_against_the_emulator(chain):
    ping = bytes.fromhex("FFFFFD0001030001194E")
    before = chain.reply_delay_s(ping)
    chain.servo(1).write(64, b"\x01")
    res = _run("servo", "set-return-delay", "--port", chain.port, "--id", "1", "--id", "2")
    assert res.exit_code == 0, res.output
    assert [chain.servo(i).get(9) for i in (1, 2, 3)] == [10, 10, 250]  # 20 µs = 10 x 2 µs
    assert before - chain.reply_delay_s(ping) == pytest.approx(480e-6)
    res = _run("servo", "set-return-delay", "--port", chain.port, "--id", "3", "0")
    assert res.exit_code == 0 and chain.servo(3).get(9) == 0


@pytest.mark.parametrize("bad", ["509", "7", "-2"])
def test_set_return_delay_rejects_what_the_register_cannot_hold(chain, bad):
    res = _run("servo", "set-return-delay", "--port", chain.port, "--id", "1", "--", bad)
    assert res.exit_code == 2
    assert res.output.strip().splitlines()[-1] == \
        f"error: return delay {bad} µs: an even number of µs in 0..508"


def test_emulator_served_on_a_pty_for_rehearsal():
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "pengu.servo.xm430", "--ids", "3,4", "--baud", "57600"],
                            stdout=subprocess.PIPE, text=True)
    try:
        port = proc.stdout.readline().strip()
        res = _run("servo", "scan", "--port", port, "-b", "57600", "--json")
        assert res.exit_code == 0, res.output
        assert [f["id"] for f in json.loads(res.output)["servos"]] == [3, 4]
    finally:
        proc.terminate()
        assert proc.wait(10) == 0
