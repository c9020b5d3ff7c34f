"""The e-stop fast path (pengu.link.fastestop): the frame it sends is
the codec's byte for byte, it imports nothing heavy, it reaches a robot on a
free port and through a holder's socket without a handshake, and whenever it
cannot, the ordinary command runs and reports as before."""
from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from pengu.link import fastestop
from pengu.link import shared
from pengu.protocol import codec
from pengu.protocol import generated as g

from fake_robot import FakeRobot

#: What the fast path must not import (beyond what the interpreter loaded at start-up).
HEAVY = ("click", "serial", "numpy", "rich", "pengu.protocol", "pengu.cli.main", "pengu.link.client",
         "socket", "hashlib", "pathlib")

ENTRY = ("import sys\n"
         "before = set(sys.modules)  # what the interpreter loaded at start-up (site, .pth files)\n"
         "sys.argv = ['pengu'] + sys.argv[1:]\n"
         "from pengu.cli.entry import main\n"
         "try:\n"
         "    main()\n"
         "except SystemExit as e:\n"
         "    code = e.code\n"
         "print('MODULES', sorted(m for m in set(sys.modules) - before if m.startswith({heavy!r})), "
         "file=sys.stderr)\n"
         "sys.exit(code)\n")


def _entry(*args, env=None, timeout=60):
    """`pengu ARGS` through the console-script entry point, in a fresh interpreter."""
    script = ENTRY.format(heavy=HEAVY)
    return subprocess.run([sys.executable, "-c", script, *args], capture_output=True, text=True,
                          timeout=timeout, env={**os.environ, **(env or {})})


def _modules(stderr: str) -> list[str]:
    line = next(ln for ln in stderr.splitlines() if ln.startswith("MODULES "))
    return eval(line[len("MODULES "):])  # noqa: S307 - our own printed list


def test_the_constants_are_generated_py_s():
    schema_hash, ids = fastestop.constants()
    assert schema_hash == g.SCHEMA_HASH
    assert ids == {"Estop": g.Estop.ID, "Ack": g.Ack.ID, "Nack": g.Nack.ID}


@pytest.mark.parametrize("seq", [0, 1, 255, 256, 0x1234, 0xFFFF])
def test_the_frame_is_the_codec_s_byte_for_byte(seq):
    assert fastestop.estop_frame(g.SCHEMA_HASH, g.Estop.ID, seq) == codec.encode_message(g.Estop(), seq)


def test_replies_are_read_as_the_codec_writes_them():
    h, ids = fastestop.constants()
    ack = codec.encode_message(g.Ack(ack_seq=0, msg_id=g.Estop.ID), 9)
    nack = codec.encode_message(g.Nack(ack_seq=0, msg_id=g.Estop.ID, reason=g.NackReason.BUSY, field=255,
                                       value=float("nan")), 9)
    other = codec.encode_message(g.Ack(ack_seq=0, msg_id=g.Stop.ID), 9)
    wrong_seq = codec.encode_message(g.Ack(ack_seq=5, msg_id=g.Estop.ID), 9)
    foreign = codec.encode_message(g.Ack(ack_seq=0, msg_id=g.Estop.ID), 9, schema_hash=0xDEADBEEF)
    tel = codec.encode_message(g.Telemetry(quat=(1.0, 0.0, 0.0, 0.0)), 3)
    assert fastestop.reply_to(tel + ack, h, ids) == "ack"
    assert fastestop.reply_to(b"\x01\x02\x00" + nack, h, ids) == "nack"  # garbage, then the nack
    for data in (other, wrong_seq, foreign, tel, b"", ack[:-3]):
        assert fastestop.reply_to(data, h, ids) is None


def test_the_socket_path_is_the_holder_s(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(tmp_path))
    for port in ("/dev/ttyACM0", "/dev/pts/7", str(tmp_path / "weird name:1")):
        assert fastestop._socket_path(port) == str(shared.socket_path(port))
    monkeypatch.delenv("XDG_RUNTIME_DIR")
    assert fastestop._socket_path("/dev/ttyACM0") == str(shared.socket_path("/dev/ttyACM0"))


@pytest.mark.parametrize("argv, port", [
    (["gait", "estop", "--port", "/dev/x"], "/dev/x"),
    (["estop", "-p", "/dev/x"], "/dev/x"),
    (["estop", "--port=/dev/x"], "/dev/x"),
    (["estop"], "/dev/env"),
    (["gait", "estop", "--port", "/dev/x", "--hold", "1"], None),
    (["estop", "--help"], None),
    (["estop", "--port", "auto"], None),
    (["estop", "--port", "socket://localhost:1"], None),
    (["gait", "stop", "--port", "/dev/x"], None),
    (["estop", "--port"], None),
    (["gait"], None),
])
def test_which_command_lines_take_the_fast_path(monkeypatch, argv, port):
    monkeypatch.setenv("PENGU_PORT", "/dev/env")
    assert fastestop.parse(argv) == port


def test_without_a_port_anywhere_it_is_the_ordinary_command(monkeypatch):
    monkeypatch.delenv("PENGU_PORT", raising=False)
    assert fastestop.parse(["estop"]) is None


@pytest.mark.parametrize("argv", [["gait", "estop"], ["estop"]])
def test_a_free_port_gets_the_estop_without_a_handshake_or_heavy_imports(argv):
    with FakeRobot() as robot:
        res = _entry(*argv, "--port", robot.port)
        assert res.returncode == 0, res.stderr
        assert res.stdout.strip() == fastestop.DONE
        time.sleep(0.05)
        names = [type(m).NAME for m in robot.received]
    assert names == ["estop"], "the fast path sends the e-stop alone: no hello, nothing else"
    assert _modules(res.stderr) == []


def test_through_a_holder_s_socket(tmp_path):
    from pengu.link.session import connect

    env = {"XDG_RUNTIME_DIR": str(tmp_path)}
    os.environ["XDG_RUNTIME_DIR"] = str(tmp_path)
    try:
        with FakeRobot() as robot, connect(robot.port) as holder:
            assert holder.hub is not None and shared.socket_path(robot.port).exists()
            before = len(robot.received)
            res = _entry("estop", "--port", robot.port, env=env)
            assert res.returncode == 0, res.stderr
            assert res.stdout.strip() == fastestop.DONE
            time.sleep(0.05)
            names = [type(m).NAME for m in robot.received[before:]]
            assert names == ["estop"]
            assert holder.hub.forwarded == 1
        assert _modules(res.stderr) == []
    finally:
        del os.environ["XDG_RUNTIME_DIR"]


def test_no_ack_means_the_ordinary_command_runs_and_says_so():
    with FakeRobot(silent=True) as robot:
        t0 = time.monotonic()
        res = _entry("gait", "estop", "--port", robot.port)
        took = time.monotonic() - t0
        names = [type(m).NAME for m in robot.received]
    assert res.returncode == 3, res.stderr
    err = [ln for ln in res.stderr.splitlines() if not ln.startswith("MODULES ")]
    assert len(err) == 1 and err[0].startswith("error: "), res.stderr
    assert names[0] == "estop" and "hello" in names  # fast first, then the ordinary handshake
    assert took < 30


def test_a_nacked_estop_is_the_ordinary_command_s_exit_5():
    with FakeRobot(nack={"estop": g.NackReason.BUSY}) as robot:
        res = _entry("estop", "--port", robot.port)
    assert res.returncode == 5, res.stderr
    assert "error: " in res.stderr and "estop" in res.stderr


def test_a_missing_port_is_the_ordinary_one_line_error(tmp_path):
    res = _entry("estop", "--port", str(tmp_path / "no-such-port"))
    assert res.returncode == 3
    err = [ln for ln in res.stderr.splitlines() if not ln.startswith("MODULES ")]
    assert err == [f"error: port {tmp_path / 'no-such-port'} does not exist (is the robot plugged in? "
                   f"`pengu ports` lists ports)"]


def test_pengu_estop_is_in_the_command_tree():
    from click.testing import CliRunner

    from pengu.cli.main import cli

    res = CliRunner().invoke(cli, ["estop", "--help"])
    assert res.exit_code == 0 and "Emergency stop" in res.output
    res = CliRunner().invoke(cli, ["--help"])
    assert "estop" in res.output


def test_the_panel_s_space_key_sends_the_estop_within_one_frame(monkeypatch):
    """`telemetry log`'s live panel: from a press of space (at any moment) to the
    e-stop arriving at the robot, at the default 50 Hz telemetry (one frame: 20 ms)."""
    import statistics

    import rich.console

    from pengu.link.session import connect
    from pengu.telemetry import live

    monkeypatch.setattr(rich.console.Console, "is_terminal", property(lambda self: True))
    presses_at = [0.3, 0.55, 0.8, 1.05, 1.3]   # seconds into the panel, between the reads
    pressed: list[float] = []

    class Keys:  # stands in for the terminal: space pressed at those moments
        def __init__(self):
            self.t0 = time.monotonic()

        def read(self) -> str:
            due = [t for t in presses_at[len(pressed):] if time.monotonic() - self.t0 >= t]
            if not due:
                return ""
            pressed.append(self.t0 + due[0])
            return " "

        def close(self) -> None:
            pass

    monkeypatch.setattr(live, "_Keys", Keys)
    with FakeRobot(telemetry_hz=50) as robot:
        arrived: list[float] = []
        answer = robot._answer

        def timed(frame, msg):
            if isinstance(msg, g.Estop):
                arrived.append(time.monotonic())
            answer(frame, msg)

        robot._answer = timed
        with connect(robot.port, share=False) as client:
            live.run_panel(client, 1.6, None, show=True)
    lat = [a - p for a, p in zip(arrived, pressed)]
    print(f"\npanel space key -> e-stop at the robot: {', '.join(f'{x * 1e3:.1f}' for x in lat)} ms")
    assert len(arrived) == len(presses_at) == len(pressed)
    assert statistics.median(lat) < 0.020


def test_a_half_frame_left_on_the_line_does_not_swallow_the_estop():
    """A host that died mid-frame leaves bytes without their delimiter in the robot's
    parser; the fast path's leading 0x00 ends them, so the e-stop still arrives whole."""
    import os

    from pengu.protocol.framing import StreamParser

    half = codec.encode_message(g.Heartbeat(), 7)[:-3]          # cut mid-frame, no delimiter
    frame = fastestop.estop_frame(g.SCHEMA_HASH, g.Estop.ID)
    assert StreamParser().feed(half + frame) == []               # what a frame alone would meet
    with FakeRobot() as robot:
        fd = os.open(robot.port, os.O_WRONLY | os.O_NOCTTY)
        try:
            os.write(fd, half)                                   # the dead host's last bytes
        finally:
            os.close(fd)
        time.sleep(0.05)
        res = _entry("estop", "--port", robot.port)
        assert res.returncode == 0, res.stderr
        time.sleep(0.05)
        names = [type(m).NAME for m in robot.received]
    assert names == ["estop"]
