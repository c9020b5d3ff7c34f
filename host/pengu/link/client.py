"""The robot-link client: handshake, commands with acks, watchdog heartbeats,
telemetry as typed records.

Layers: a :class:`~pengu.link.transport.Transport` moves
bytes; the protocol's :class:`~pengu.protocol.framing.StreamParser` turns
them into frames (COBS, CRC, lengths, lost-frame counting); the codec
(:mod:`pengu.protocol.codec`) turns frames into typed messages; this client
adds the session rules:

- **handshake** (:meth:`Client.handshake`): send ``hello`` with our protocol
  version and schema hash, wait for ``info``; a robot built from another
  schema raises :class:`~pengu.errors.SchemaMismatch` naming both hashes.
- **commands** (:meth:`Client.command`): every frame gets the next sequence
  number; a command waits for the ``ack``/``nack`` whose ``ack_seq`` is its
  seq, for ``timeout_s``, and is sent again (with a new seq) at most
  ``retries`` times before :class:`~pengu.errors.LinkTimeout`. A ``nack``
  raises :class:`~pengu.errors.Nacked` naming the field, the value and why.
  Every command of the schema is idempotent at the robot (a repeated
  set_gait/stop/estop does the same thing again), so a retry after a lost
  ack is safe; a repeated ``start`` while already walking is accepted by the
  firmware as a no-op or nacked BAD_STATE, which the message says.
- **watchdog** (:meth:`Client.keepalive`): while a gait runs the firmware stops
  it when the host is silent for ``watchdog_s`` (default 1 s); a background
  thread sends a ``heartbeat`` whenever nothing else was sent for
  ``heartbeat_s``.
- **telemetry**: every ``telemetry`` and ``event`` frame is put, as a
  :class:`Received` record (host receive time, seq, typed message), on
  :attr:`Client.inbox`; :meth:`Client.on_frame` callbacks see every valid
  frame as it arrives (the logger records them from there).

The reader runs in one background thread; a port that goes away (unplug,
simulator stopped) is re-raised as :class:`~pengu.errors.PortError` from
whatever the caller waits on next.
"""
from __future__ import annotations

import math
import queue
import threading
import time
from dataclasses import dataclass
from typing import Callable

from pengu.errors import LinkError, LinkTimeout, Nacked, PortError, SchemaMismatch
from pengu.link.transport import Transport
from pengu.protocol import codec
from pengu.protocol import generated as g
from pengu.protocol.framing import Frame, SeqCounter, StreamParser

DEFAULT_TIMEOUT_S = 0.5
DEFAULT_RETRIES = 2
HEARTBEAT_S = 0.25


@dataclass(frozen=True)
class Received:
    """One valid frame from the robot, decoded."""

    host_time_s: float  # time.time() when its last byte was read
    seq: int
    msg: codec.Message

    @property
    def name(self) -> str:
        return type(self.msg).NAME


FrameCallback = Callable[[float, Frame, "codec.Message | None"], None]


def describe_nack(nack: g.Nack, sent: codec.Message | None, state: str | None = None) -> str:
    """One sentence for a nack (field name, value and range in SI)."""
    try:
        ms = codec.spec(nack.msg_id)
        what = ms.name
    except Exception:
        ms, what = None, f"message {nack.msg_id}"
    reason = g.NackReason(nack.reason).name if nack.reason in g.NackReason._value2member_map_ else str(nack.reason)
    text = f"the robot refused {what}: {reason}"
    if ms is not None and nack.field != 255 and nack.field < len(ms.fields):
        fs = ms.fields[nack.field]
        unit = f" {fs.unit}" if fs.unit else ""
        value = "" if isinstance(nack.value, float) and math.isnan(nack.value) else f" = {nack.value:.6g}{unit}"
        rng = ""
        if fs.min is not None or fs.max is not None:
            rng = f" (schema range [{fs.min}, {fs.max}]{unit}"
            rng += "; the firmware also keeps peak goals inside each joint's range)" if what == "set_gait" else ")"
        text += f", field {fs.name}{value}{rng}"
    hints = {
        g.NackReason.BAD_STATE: "not allowed in the robot's present state" + (f" ({state})" if state else ""),
        g.NackReason.FAULT_LATCHED: "a fault is latched: `pengu gait clear-fault` after fixing its cause",
        g.NackReason.NOT_CONNECTED: "no handshake yet",
        g.NackReason.SCHEMA_MISMATCH: "host and firmware schemas differ (`pengu info`)",
    }
    if nack.reason in hints:
        text += f": {hints[g.NackReason(nack.reason)]}"
    return text


class Client:
    def __init__(self, transport: Transport, *, timeout_s: float = DEFAULT_TIMEOUT_S,
                 retries: int = DEFAULT_RETRIES, heartbeat_s: float = HEARTBEAT_S,
                 inbox_size: int = 10_000):
        self.transport = transport
        self.timeout_s = timeout_s
        self.retries = retries
        self.heartbeat_s = heartbeat_s
        self.parser = StreamParser()
        self.seq = SeqCounter()
        self.info: g.Info | None = None
        self.last_telemetry: Received | None = None
        self.inbox: "queue.Queue[Received]" = queue.Queue(maxsize=inbox_size)
        self.inbox_dropped = 0  # records not queued because nobody drained the inbox
        self.decode_errors = 0  # frames the parser passed but the codec refused (never decoded)
        self.frames_sent = 0
        self._callbacks: list[FrameCallback] = []
        self._tx_callbacks: list[Callable[[float, bytes], None]] = []
        self._write_lock = threading.Lock()
        self._cond = threading.Condition()
        self._replies: dict[int, codec.Message] = {}  # ack_seq -> ack/nack, for awaited seqs only
        self._pending: set[int] = set()  # seqs whose reply someone waits for
        self._regs: dict[int, g.ServoReg] = {}  # request_seq -> servo_reg, for awaited seqs only
        self._regs_pending: set[int] = set()
        self.unawaited_replies = 0  # acks/nacks nobody waited for (heartbeats, late replies)
        self._infos: list[tuple[g.Info | None, Exception | None]] = []
        self._error: BaseException | None = None
        self._stop = threading.Event()
        self._last_tx = 0.0
        self._keepalive = threading.Event()
        self._reader = threading.Thread(target=self._read_loop, name="pengu-link-rx", daemon=True)
        self._beater = threading.Thread(target=self._heartbeat_loop, name="pengu-link-hb", daemon=True)
        self._started = False

    # ------------------------------------------------------------ lifecycle
    def start(self) -> "Client":
        if not self._started:
            self._started = True
            self._reader.start()
            self._beater.start()
        return self

    def close(self) -> None:
        self._stop.set()
        self._keepalive.clear()
        if self._started:
            self._reader.join(1.0)
            self._beater.join(1.0)
        self.transport.close()

    def __enter__(self) -> "Client":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()

    def on_frame(self, callback: FrameCallback) -> None:
        """Call ``callback(host_time_s, frame, msg_or_None)`` for every valid frame received."""
        self._callbacks.append(callback)

    def on_sent(self, callback: Callable[[float, bytes], None]) -> None:
        """Call ``callback(host_time_s, body)`` for every frame sent (body = id, seq, payload)."""
        self._tx_callbacks.append(callback)

    @property
    def counters(self):
        """The parser's LinkCounters (frames, lost_frames, crc_errors, …)."""
        return self.parser.counters

    def check(self) -> None:
        """Raise the reader's error (port gone) if there was one."""
        if self._error is not None:
            raise self._error

    # ------------------------------------------------------------ reading
    def _read_loop(self) -> None:
        while not self._stop.is_set():
            try:
                data = self.transport.read(4096, 0.05)
            except PortError as exc:
                self._fail(exc)
                return
            except Exception as exc:  # a bug or an OS error: report it, do not hang waiters
                self._fail(PortError(f"reading {self.transport.name} failed: {exc}"))
                return
            if not data:
                continue
            now = time.time()
            for frame in self.parser.feed(data):
                self._dispatch(now, frame)

    def _fail(self, exc: BaseException) -> None:
        with self._cond:
            self._error = exc
            self._cond.notify_all()

    def _dispatch(self, now: float, frame: Frame) -> None:
        msg: codec.Message | None = None
        err: Exception | None = None
        try:
            msg = codec.decode_frame(frame)
        except SchemaMismatch as exc:
            err = exc
        except Exception:
            self.decode_errors += 1
        for cb in self._callbacks:
            cb(now, frame, msg)
        if err is not None:
            with self._cond:
                self._infos.append((None, err))
                self._cond.notify_all()
            return
        if msg is None:
            return
        if isinstance(msg, (g.Ack, g.Nack)):
            with self._cond:
                if msg.ack_seq in self._pending:
                    self._pending.discard(msg.ack_seq)
                    self._replies[msg.ack_seq] = msg
                    self._cond.notify_all()
                else:
                    self.unawaited_replies += 1
            return
        if isinstance(msg, g.ServoReg):
            with self._cond:
                if msg.request_seq in self._regs_pending:
                    self._regs_pending.discard(msg.request_seq)
                    self._regs[msg.request_seq] = msg
                    self._cond.notify_all()
            return
        if isinstance(msg, g.Info):
            with self._cond:
                self.info = msg
                self._infos.append((msg, None))
                self._cond.notify_all()
            return
        rec = Received(now, frame.seq, msg)
        if isinstance(msg, g.Telemetry):
            self.last_telemetry = rec
        try:
            self.inbox.put_nowait(rec)
        except queue.Full:
            self.inbox_dropped += 1

    # ------------------------------------------------------------ sending
    def send(self, msg: codec.Message, await_reply: bool = False,
             on_seq: Callable[[int], None] | None = None) -> int:
        """Send one frame (validated against the schema first); its seq.

        With ``await_reply`` its ack/nack is kept for :meth:`command`'s wait;
        other replies (heartbeats' acks) are counted and dropped. ``on_seq(seq)``
        runs before the frame is written (the link hub routes its reply).
        """
        self.check()
        codec.validate(msg)  # FieldOutOfRange names the field, value and range
        with self._write_lock:
            seq = self.seq.next()
            if await_reply:
                with self._cond:
                    self._pending.add(seq)
            if on_seq is not None:
                on_seq(seq)
            frame = codec.encode_message(msg, seq, check=False)
            self.transport.write(frame)
            self._last_tx = time.monotonic()
            self.frames_sent += 1
        if self._tx_callbacks:
            body = bytes([type(msg).ID]) + seq.to_bytes(2, "little") + codec.encode(msg, check=False)
            now = time.time()
            for cb in self._tx_callbacks:
                cb(now, body)
        return seq

    def _wait(self, predicate, timeout_s: float):
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while True:
                if self._error is not None:
                    raise self._error
                got = predicate()
                if got is not None:
                    return got
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self._cond.wait(left)

    def command(self, msg: codec.Message, *, timeout_s: float | None = None,
                retries: int | None = None) -> g.Ack:
        """Send ``msg`` and wait for its ack; Nacked / LinkTimeout otherwise."""
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        retries = self.retries if retries is None else retries
        name = type(msg).NAME
        for _attempt in range(retries + 1):
            seq = self.send(msg, await_reply=True)
            reply = self._wait(lambda: self._replies.pop(seq, None), timeout_s)
            if reply is None:
                with self._cond:
                    self._pending.discard(seq)
                continue
            if isinstance(reply, g.Nack):
                state = None
                if self.last_telemetry is not None:
                    state = g.State(self.last_telemetry.msg.state).name
                raise Nacked(describe_nack(reply, msg, state))
            if reply.msg_id != type(msg).ID:
                raise LinkError(f"the robot acknowledged message {reply.msg_id} for our {name} (seq {seq})")
            return reply
        raise LinkTimeout(f"no ack for {name} from {self.transport.name} within {timeout_s:g} s "
                          f"(sent {retries + 1} times): is the firmware running and is this its port?")

    def servo_access(self, msg: "g.ServoRead | g.ServoWrite", *, timeout_s: float | None = None,
                     retries: int | None = None) -> g.ServoReg:
        """A servo_read / servo_write through the robot: its ack, then the servo_reg that
        answers it (the firmware runs it on its servo bus in the tick that acked it). Both
        are idempotent, so a lost ack or servo_reg is sent again like any command; a nack
        raises Nacked (BAD_STATE: torque is on; OUT_OF_RANGE: an item or value the firmware
        does not write)."""
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        retries = self.retries if retries is None else retries
        name = type(msg).NAME

        def want(seq: int) -> None:
            with self._cond:
                self._regs_pending.add(seq)

        for _attempt in range(retries + 1):
            seq = self.send(msg, await_reply=True, on_seq=want)
            reply = self._wait(lambda: self._replies.pop(seq, None), timeout_s)
            if reply is not None and isinstance(reply, g.Nack):
                with self._cond:
                    self._regs_pending.discard(seq)
                raise Nacked(describe_nack(reply, msg))
            reg = self._wait(lambda: self._regs.pop(seq, None), timeout_s) if reply is not None else None
            with self._cond:
                self._pending.discard(seq)
                self._regs_pending.discard(seq)
            if reg is not None:
                return reg
        raise LinkTimeout(f"no answer to {name} from {self.transport.name} within {timeout_s:g} s "
                          f"(sent {retries + 1} times): is the firmware running and is this its port?")

    def handshake(self, *, timeout_s: float | None = None, retries: int | None = None) -> g.Info:
        """hello -> info; SchemaMismatch (both hashes) when the robot's schema differs."""
        timeout_s = self.timeout_s if timeout_s is None else timeout_s
        retries = self.retries if retries is None else retries
        hello = g.Hello(protocol_version=codec.PROTOCOL_VERSION, schema_hash=codec.SCHEMA_HASH)
        for _attempt in range(retries + 1):
            with self._cond:
                self._infos.clear()
            # The firmware and the link hub answer every hello with info, never
            # a nack; another schema's info raises SchemaMismatch here.
            self.send(hello)
            got = self._wait(lambda: self._infos.pop(0) if self._infos else None, timeout_s)
            if got is None:
                continue
            info, err = got
            if err is not None:
                raise err
            codec.check_peer(info)
            # The session starts here: bytes before it (a frame cut in half
            # when the port was opened mid-stream) are not this session's errors.
            self.parser.reset_counters()
            self.decode_errors = 0
            return info
        raise LinkTimeout(f"no answer to hello on {self.transport.name} within {timeout_s:g} s "
                          f"({retries + 1} tries): no Pengu firmware on this port (wrong port, "
                          f"firmware not flashed, or the board is in its bootloader)")

    # ------------------------------------------------------------ watchdog
    def keepalive(self, on: bool = True) -> None:
        """Feed the robot's link watchdog from a background thread (heartbeats)."""
        if on:
            self._keepalive.set()
        else:
            self._keepalive.clear()

    def _heartbeat_loop(self) -> None:
        hb = g.Heartbeat()
        while not self._stop.is_set():
            if not self._keepalive.wait(0.1):
                continue
            if self._error is not None:
                return
            if time.monotonic() - self._last_tx >= self.heartbeat_s:
                try:
                    self.send(hb)
                except LinkError as exc:
                    self._fail(exc)
                    return
            time.sleep(min(0.05, self.heartbeat_s / 4))

    # ------------------------------------------------------------ telemetry
    def records(self, timeout_s: float = 0.5):
        """Yield received telemetry/event records; ``None`` every ``timeout_s`` of silence.

        Raises PortError when the port goes away.
        """
        while True:
            self.check()
            try:
                yield self.inbox.get(timeout=timeout_s)
            except queue.Empty:
                self.check()
                yield None

    def wait_telemetry(self, timeout_s: float = 1.0) -> Received:
        """The next telemetry record (LinkTimeout when none comes)."""
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise LinkTimeout(f"no telemetry from {self.transport.name} within {timeout_s:g} s")
            self.check()
            try:
                rec = self.inbox.get(timeout=min(left, 0.1))
            except queue.Empty:
                continue
            if isinstance(rec.msg, g.Telemetry):
                return rec
