"""One serial link, many local clients (as MAVProxy / mavlink-router share
one autopilot link among ground tools).

The firmware has one host session. The process that holds the port runs a
:class:`Hub` on its :class:`~pengu.link.client.Client`: other processes
connect to its Unix socket (:mod:`pengu.link.shared`) and speak the same
framed protocol as on the serial line. The hub

- answers their ``hello`` itself with the robot's ``info`` (state brought up
  to date from the last telemetry): the robot's session is the holder's;
- sends each of their commands on the link with the next link sequence
  number (the holder's counter, so seqs stay in order on the wire) and routes
  the robot's ``ack``/``nack`` back to that client only, with the client's own
  seq in ``ack_seq``, and the ``servo_reg`` that answers a ``servo_read`` /
  ``servo_write`` the same way (its ``request_seq``);
- fans out every telemetry and event frame to every client, numbered per
  client so that its lost-frame count shows the link's real losses only.

Heartbeats of clients are forwarded like any command, so the robot's link
watchdog sees whoever keeps the link alive. Commands from every client are
recorded by the holder's logger (its send callbacks see them).
"""
from __future__ import annotations

import dataclasses
import json
import os
import select
import socket
import threading
import time

from pengu.errors import LinkError
from pengu.link import shared
from pengu.protocol import codec
from pengu.protocol import generated as g
from pengu.protocol.framing import StreamParser

SEND_TIMEOUT_S = 0.1   # a local client that does not read for this long is dropped
MAX_ROUTES = 4096      # replies awaited at once (older ones were lost on the link)


class _Peer:
    """One local client: its socket and its own outgoing sequence numbers."""

    def __init__(self, sock: socket.socket, lost_now: int):
        self.sock = sock
        self.sock.settimeout(SEND_TIMEOUT_S)
        self.parser = StreamParser()
        self.next_seq = 0
        self.lost_seen = lost_now
        self.lock = threading.Lock()
        self.alive = True

    def send(self, msg: codec.Message, link_lost: int) -> None:
        with self.lock:
            if not self.alive:
                return
            # skip as many seqs as the link really lost since the last frame
            seq = (self.next_seq + link_lost - self.lost_seen) & 0xFFFF
            self.lost_seen = link_lost
            self.next_seq = (seq + 1) & 0xFFFF
            try:
                self.sock.sendall(codec.encode_message(msg, seq, check=False))
            except OSError:
                self.close()

    def close(self) -> None:
        self.alive = False
        try:
            self.sock.close()
        except OSError:
            pass


class Hub:
    def __init__(self, client, port: str, command: str | None = None):
        self.client = client
        self.port = port
        self.command = command or shared.this_command()
        self.path = shared.socket_path(port)
        self.info_path = self.path.with_suffix(".json")
        self.peers: list[_Peer] = []
        self.forwarded = 0           # commands sent on behalf of local clients
        self._routes: dict[int, tuple[_Peer, int]] = {}   # link seq -> (peer, its seq)
        self._reg_routes: dict[int, tuple[_Peer, int]] = {}  # link seq of a servo_read/write -> (peer, its seq)
        self._lock = threading.Lock()
        self._lost = 0               # frames the link lost (robot seq gaps)
        self._last_robot_seq: int | None = None
        self._stop = threading.Event()
        self._server: socket.socket | None = None
        self._threads: list[threading.Thread] = []

    # ------------------------------------------------------------ lifecycle
    def start(self) -> "Hub":
        self.path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
        if not shared.private_dir_ok(self.path.parent):
            raise PermissionError(f"{self.path.parent} is not a private folder of this user")
        if self.path.exists():  # left by a holder that is gone: we hold the port now
            self.path.unlink()
        server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        server.bind(str(self.path))
        os.chmod(self.path, 0o600)
        server.listen(8)
        self._server = server
        record = {"pid": os.getpid(), "port": self.port, "socket": str(self.path),
                  "command": self.command, "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        tmp = self.info_path.with_name(f".{self.info_path.name}.{os.getpid()}")
        tmp.write_text(json.dumps(record) + "\n")
        os.replace(tmp, self.info_path)
        self.client.on_frame(self._on_robot_frame)
        t = threading.Thread(target=self._accept_loop, name="pengu-hub-accept", daemon=True)
        t.start()
        self._threads.append(t)
        return self

    def close(self) -> None:
        self._stop.set()
        if self._server is not None:
            try:
                self._server.close()
            except OSError:
                pass
        try:
            if (shared.holder_info(self.port) or {}).get("pid") == os.getpid():
                self.info_path.unlink(missing_ok=True)
                self.path.unlink(missing_ok=True)
        except OSError:
            pass
        for p in list(self.peers):
            p.close()
        for t in self._threads:
            t.join(0.5)

    def __enter__(self) -> "Hub":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------ local side
    def _accept_loop(self) -> None:
        while not self._stop.is_set():
            try:
                ready, _, _ = select.select([self._server], [], [], 0.2)
                if not ready:
                    continue
                sock, _ = self._server.accept()
            except (OSError, ValueError):
                return
            peer = _Peer(sock, self._lost)
            with self._lock:
                self.peers.append(peer)
            t = threading.Thread(target=self._peer_loop, args=(peer,), name="pengu-hub-peer", daemon=True)
            t.start()
            self._threads = [x for x in self._threads if x.is_alive()] + [t]

    def _peer_loop(self, peer: _Peer) -> None:
        try:
            while not self._stop.is_set() and peer.alive:
                try:
                    ready, _, _ = select.select([peer.sock], [], [], 0.2)
                    if not ready:
                        continue
                    data = peer.sock.recv(4096)
                except (OSError, ValueError):
                    break
                if not data:
                    break
                for frame in peer.parser.feed(data):
                    self._from_peer(peer, frame)
        finally:
            peer.close()
            with self._lock:
                if peer in self.peers:
                    self.peers.remove(peer)

    def _from_peer(self, peer: _Peer, frame) -> None:
        if frame.msg_id == g.Hello.ID:
            # Every hello gets the robot's info, as the firmware answers it: a
            # client of another schema reads its frozen prefix (both hashes),
            # where a nack's CRC, seeded with our hash, would fail for it.
            peer.send(self._info(), self._lost)
            return
        try:
            msg = codec.decode_frame(frame)
        except Exception:  # another schema or a bad payload: the robot would nack it
            peer.send(g.Nack(ack_seq=frame.seq, msg_id=frame.msg_id, reason=g.NackReason.SCHEMA_MISMATCH
                             if frame.msg_id in g.HANDSHAKE_IDS else g.NackReason.BAD_LENGTH,
                             field=255, value=float("nan")), self._lost)
            return
        try:
            codec.validate(msg)
        except codec.FieldOutOfRange:  # as the firmware would answer it
            i = codec.first_invalid(msg)
            peer.send(g.Nack(ack_seq=frame.seq, msg_id=frame.msg_id, reason=g.NackReason.OUT_OF_RANGE,
                             field=i if 0 <= i < 255 else 255, value=float("nan")), self._lost)
            return

        def route(link_seq: int) -> None:
            with self._lock:
                self._routes[link_seq] = (peer, frame.seq)
                while len(self._routes) > MAX_ROUTES:
                    self._routes.pop(next(iter(self._routes)))
                if isinstance(msg, (g.ServoRead, g.ServoWrite)):  # a servo_reg follows its ack
                    self._reg_routes[link_seq] = (peer, frame.seq)
                    while len(self._reg_routes) > MAX_ROUTES:
                        self._reg_routes.pop(next(iter(self._reg_routes)))

        try:
            self.client.send(msg, on_seq=route)
            self.forwarded += 1
        except LinkError:
            peer.close()  # the link is gone: the peer sees its socket close

    def _info(self) -> g.Info:
        info = self.client.info
        last = self.client.last_telemetry
        if last is not None:
            info = dataclasses.replace(info, state=last.msg.state)
        return info

    # ------------------------------------------------------------ robot side
    def _on_robot_frame(self, _now: float, frame, msg) -> None:
        if frame.msg_id not in g.HANDSHAKE_IDS:
            if self._last_robot_seq is not None:
                gap = (frame.seq - self._last_robot_seq - 1) & 0xFFFF
                if gap < 0x8000:
                    self._lost += gap
            self._last_robot_seq = frame.seq
        if msg is None or isinstance(msg, g.Info):
            return
        if isinstance(msg, (g.Ack, g.Nack)):
            with self._lock:
                route = self._routes.pop(msg.ack_seq, None)
            if route is not None:
                peer, seq = route
                peer.send(dataclasses.replace(msg, ack_seq=seq), self._lost)
            return
        if isinstance(msg, g.ServoReg):
            with self._lock:
                route = self._reg_routes.pop(msg.request_seq, None)
            if route is not None:
                peer, seq = route
                peer.send(dataclasses.replace(msg, request_seq=seq), self._lost)
            return
        with self._lock:
            peers = list(self.peers)
        for p in peers:
            p.send(msg, self._lost)

