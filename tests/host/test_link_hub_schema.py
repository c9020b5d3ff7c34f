"""A client of another schema that reaches the robot through the link hub
hears the same answer the firmware gives it: info, whose frozen prefix names
the robot's schema hash (a nack would carry a CRC seeded with a hash the
client does not have, so it could never read it)."""
from __future__ import annotations

import socket
import struct
import time

import pytest

from pengu.link import shared
from pengu.link.session import connect
from pengu.protocol import codec
from pengu.protocol import generated as g
from pengu.protocol.framing import StreamParser, encode_frame

from fake_robot import OTHER_HASH, FakeRobot


@pytest.fixture(autouse=True)
def _private_runtime_dir(tmp_path, monkeypatch):
    d = tmp_path / "run"
    d.mkdir()
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(d))


def _ask(sock: socket.socket, frame: bytes, parser: StreamParser, timeout_s: float = 5.0):
    sock.sendall(frame)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        sock.settimeout(max(0.01, deadline - time.monotonic()))
        try:
            data = sock.recv(4096)
        except socket.timeout:
            break
        if not data:
            break
        frames = parser.feed(data)
        if frames:
            return frames
    return []


def test_a_foreign_hello_through_the_hub_gets_the_robots_info():
    with FakeRobot() as robot, connect(robot.port) as holder:
        assert holder.hub is not None
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
            sock.connect(str(shared.socket_path(robot.port)))
            hello = struct.pack("<HI", codec.PROTOCOL_VERSION, OTHER_HASH)  # another schema's hello
            frames = _ask(sock, encode_frame(g.Hello.ID, 0, hello, OTHER_HASH), StreamParser(schema_hash=OTHER_HASH))
    assert [f.msg_id for f in frames] == [g.Info.ID], frames
    version, robot_hash = codec.read_handshake_prefix(frames[0].payload)
    assert robot_hash == codec.SCHEMA_HASH != OTHER_HASH and frames[0].foreign_hash == codec.SCHEMA_HASH
    assert version == codec.PROTOCOL_VERSION
