"""Transports, framing and the link client against `loop://` and a
pseudo-terminal peer, and every error path the CLI reports."""
from __future__ import annotations

import random
import time

import pytest

from pengu.errors import LinkTimeout, Nacked, PortError, SchemaMismatch
from pengu.link.client import Client
from pengu.link.transport import open_pty, open_transport
from pengu.protocol import codec
from pengu.protocol import generated as g
from pengu.protocol.framing import StreamParser

from fake_robot import OTHER_HASH, FakeRobot


def telemetry(i: int) -> g.Telemetry:
    # values exact in binary32, so a decoded frame equals what was sent
    return g.Telemetry(time_ms=10 * i, state=g.State.WALKING, phase_rad=(i % 64) / 16,
                       goal_rad=(0.0, i / 8, -0.25, 0.5, 0.75), quat=(1.0, 0.0, 0.0, 0.0))


# ------------------------------------------------------------------ loop://
def test_loop_transport_round_trips_frames():
    t = open_transport("loop://")
    parser = StreamParser()
    frames = b"".join(codec.encode_message(telemetry(i), i) for i in range(20))
    t.write(frames)
    got = []
    deadline = time.monotonic() + 2
    while len(got) < 20 and time.monotonic() < deadline:
        got += parser.feed(t.read(4096, 0.05))
    t.close()
    assert [f.seq for f in got] == list(range(20))
    assert codec.decode_frame(got[7]) == telemetry(7)
    assert parser.counters.lost_frames == 0 and parser.counters.rx_errors == 0


def test_client_over_loop_times_out_with_bounded_retries():
    # loop:// echoes our own hello back: no info ever comes.
    with Client(open_transport("loop://"), timeout_s=0.1, retries=2) as c:
        t0 = time.monotonic()
        with pytest.raises(LinkTimeout, match="no answer to hello"):
            c.handshake()
        assert 0.25 < time.monotonic() - t0 < 1.5
        assert c.frames_sent == 3  # first try + 2 retries
        with pytest.raises(LinkTimeout, match=r"no ack for start .* \(sent 3 times\)"):
            c.command(g.Start())


def test_client_delivers_typed_telemetry_over_loop():
    with Client(open_transport("loop://")) as c:
        for i in range(5):
            c.transport.write(codec.encode_message(telemetry(i), i))
        rec = c.wait_telemetry(2.0)
        assert isinstance(rec.msg, g.Telemetry) and rec.seq == 0
        assert rec.msg.state == g.State.WALKING
        assert abs(rec.host_time_s - time.time()) < 5


# ------------------------------------------------------------------ long run with byte errors
def test_long_run_with_injected_byte_errors_counts_lost_frames_and_never_decodes_a_bad_one():
    rng = random.Random(1234)
    n = 3000
    stream = bytearray()
    corrupted: set[int] = set()
    dropped: set[int] = set()
    for i in range(n):
        frame = bytearray(codec.encode_message(telemetry(i), i & 0xFFFF))
        r = rng.random()
        if r < 0.05:  # flip one byte inside the frame (not the delimiter)
            k = rng.randrange(len(frame) - 1)
            frame[k] ^= 1 << rng.randrange(8)
            corrupted.add(i)
        elif r < 0.08:  # the frame never arrives
            dropped.add(i)
            continue
        elif r < 0.09:  # a run of garbage between frames
            stream += bytes(rng.randrange(1, 256) for _ in range(rng.randrange(1, 40))) + b"\x00"
        stream += frame
    parser = StreamParser()
    got = []
    pos = 0
    while pos < len(stream):  # random chunking, as a serial port delivers
        k = rng.randrange(1, 300)
        got += parser.feed(stream[pos:pos + k])
        pos += k
    good = [f for f in got]
    seqs = [f.seq for f in good]
    # Every delivered frame decodes to exactly what was sent: nothing bad gets through.
    for f in good:
        assert codec.decode_frame(f) == telemetry(f.seq)
    # Exactly the intact frames arrive, in order: a bit flip never touches the 0x00
    # delimiter, so a corrupted frame cannot swallow its neighbour, and a CRC-16
    # catches every flip this seed makes (in a COBS code byte too).
    expected_seqs = [i for i in range(n) if i not in dropped and i not in corrupted]
    assert seqs == expected_seqs
    # Lost-frame count equals the gaps in what arrived.
    gaps = sum(b - a - 1 for a, b in zip(seqs, seqs[1:]))
    assert parser.counters.lost_frames == gaps == n - len(seqs) - seqs[0] - (n - 1 - seqs[-1])
    # Every other non-empty 0x00-ended chunk of the stream (corrupted frames, the
    # pieces of one whose flip made a 0x00, garbage runs) is counted as one rx error.
    chunks = [c for c in bytes(stream).split(b"\x00") if c]
    assert parser.counters.rx_errors == len(chunks) - len(seqs)
    assert parser.counters.rx_errors >= len(corrupted)


# ------------------------------------------------------------------ pty peer
def test_pty_peer_handshake_and_commands():
    with FakeRobot(telemetry_hz=50) as robot:
        with Client(open_transport(robot.port), timeout_s=0.3) as c:
            info = c.handshake()
            assert info.schema_hash == codec.SCHEMA_HASH and info.board == g.Board.HOST_SITL
            ack = c.command(g.Start())
            assert ack.msg_id == g.Start.ID
            states = [c.wait_telemetry(2.0).msg.state for _ in range(5)]
            assert states[-1] == g.State.WALKING  # earlier ones may predate the ack
            c.keepalive(True)
            time.sleep(0.6)
            beats = sum(isinstance(m, g.Heartbeat) for m in robot.received)
            assert beats >= 1
        assert c.counters.lost_frames == 0


def test_retry_after_a_lost_ack():
    with FakeRobot(drop_first_acks=1) as robot:
        with Client(open_transport(robot.port), timeout_s=0.2, retries=2) as c:
            c.handshake()
            c.command(g.Stop())
        assert sum(isinstance(m, g.Stop) for m in robot.received) == 2


def test_schema_mismatch_names_both_hashes():
    with FakeRobot(schema_hash=OTHER_HASH) as robot:
        with Client(open_transport(robot.port), timeout_s=0.3) as c:
            with pytest.raises(SchemaMismatch) as err:
                c.handshake()
    text = str(err.value)
    assert f"0x{codec.SCHEMA_HASH:08X}" in text and "0xDEADBEEF" in text


def test_nack_names_field_and_reason():
    with FakeRobot(nack={"set_gait": g.NackReason.OUT_OF_RANGE, "start": g.NackReason.BAD_STATE}) as robot:
        with Client(open_transport(robot.port), timeout_s=0.3) as c:
            c.handshake()
            with pytest.raises(Nacked, match=r"refused set_gait: OUT_OF_RANGE, field freq_hz = 1\.6 Hz"):
                c.command(g.SetGait(gait=g.Gait.R, freq_hz=1.6, ramp_s=1.0))
            with pytest.raises(Nacked, match="BAD_STATE"):
                c.command(g.Start())


def test_silent_robot_times_out():
    with FakeRobot(silent=True) as robot:
        with Client(open_transport(robot.port), timeout_s=0.1, retries=1) as c:
            with pytest.raises(LinkTimeout, match="no Pengu firmware on this port"):
                c.handshake()


def test_unplug_mid_run_is_a_port_error():
    robot = FakeRobot(telemetry_hz=100)
    c = Client(open_transport(robot.port), timeout_s=0.3).start()
    try:
        c.handshake()
        c.wait_telemetry(1.0)
        robot.vanish()
        with pytest.raises(PortError, match="went away"):
            for _ in c.records(0.1):
                pass
    finally:
        c.close()


def test_missing_and_busy_ports():
    with pytest.raises(PortError, match="does not exist"):
        open_transport("/dev/ttyPENGU-nope")
    pty = open_pty()
    try:
        first = open_transport(pty.slave_path)
        with pytest.raises(PortError, match="busy"):
            open_transport(pty.slave_path)
        first.close()
    finally:
        pty.close()


def test_pty_master_tracks_client_connections():
    pty = open_pty()
    try:
        assert not pty.poll_connected()
        pty.write(b"dropped while nobody listens")
        c = open_transport(pty.slave_path)
        assert pty.poll_connected()
        assert c.read(100, 0.05) == b""  # nothing stale
        pty.write(b"\x00\x11\x13\r\n")  # raw: no translation, no flow control
        assert c.read(100, 0.5) == b"\x00\x11\x13\r\n"
        c.close()
        assert not pty.poll_connected()
        assert pty.connections == 1
    finally:
        pty.close()


def test_client_over_a_noisy_pty_delivers_only_good_frames():
    rng = random.Random(99)
    pty = open_pty()
    c = Client(open_transport(pty.slave_path)).start()
    try:
        deadline = time.monotonic() + 2
        while not pty.poll_connected() and time.monotonic() < deadline:
            time.sleep(0.01)
        sent_ok = 0
        for i in range(1500):
            frame = bytearray(codec.encode_message(telemetry(i), i))
            if rng.random() < 0.1:
                frame[rng.randrange(len(frame) - 1)] ^= 0x5A  # corrupt
            elif rng.random() < 0.05:
                continue  # lost
            else:
                sent_ok += 1
            pty.write(bytes(frame))
            if i % 100 == 0:
                time.sleep(0.01)
        got = []
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            try:
                got.append(c.inbox.get(timeout=0.3))
            except Exception:
                break
        seqs = [r.seq for r in got]
        for r in got:
            assert r.msg == telemetry(r.seq)  # never a bad one
        assert len(seqs) >= sent_ok - 3 and seqs == sorted(seqs)
        assert c.counters.lost_frames == sum(b - a - 1 for a, b in zip(seqs, seqs[1:]))
        assert c.counters.rx_errors > 50 and c.decode_errors == 0
    finally:
        c.close()
        pty.close()
