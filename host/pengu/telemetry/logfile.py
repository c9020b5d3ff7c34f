"""The telemetry log file: every frame of a session with its host receive time,
written so that a kill, a crash or an unplug loses at most the frames not yet
received, and the file stays readable.

Format (``.plog``, little-endian)::

    file    = MAGIC record*
    MAGIC   = b"PENGULOG" 0x01 0x0A            (10 bytes: name, format version 1, newline)
    record  = length:u32  kind:u8  host_time_s:f64  data[length]  crc:u32
    crc     = CRC-32 (zlib.crc32, the IEEE 802.3 polynomial) over kind, host_time_s and data

Record kinds:

- ``HEADER`` (0), first record: UTF-8 JSON ``{"format": 1, "pengu_version",
  "schema_hash", "protocol_version", "port", "started_unix_s", "started_iso"}``;
  `pengu telemetry log` adds ``info`` (the robot's, as `pengu info --json`),
  ``telemetry_rate_hz`` and ``telemetry_profile`` (``default`` or ``sysid``: with
  ``sysid`` each telemetry frame is followed by a ``telemetry_sysid`` frame of the
  same tick, recorded like any frame).
- ``RX`` (1): one frame as received from the robot, the COBS-decoded frame
  body ``msg_id seq payload crc`` exactly as it came off the wire (its CRC is
  kept, so a reader re-checks it with the codec; nothing is decoded at
  record time, so recording never depends on the codec being right).
- ``TX`` (2): one frame the host sent (same form), so a log shows the
  commands next to their effect.
- ``BAD`` (3): bytes between two delimiters that the framing layer rejected
  (bad COBS, bad CRC, wrong length); kept for forensics, never decoded.
- ``NOTE`` (4): UTF-8 JSON from the host (``{"event": "port_gone", ...}``,
  ``{"event": "end", "lost_frames": n, ...}``).

``host_time_s`` is the host's wall clock (``time.time()``) when the bytes of
the frame were read from the port.

Crash safety: records are appended with one ``write`` each and flushed to
the operating system at once (a killed process loses nothing written), and
``os.fsync`` runs at most every :data:`FSYNC_PERIOD_S` (a power loss loses at
most that much). A record cut short by a crash fails its length or CRC and
ends the reading there: :class:`LogReader` reports it as ``truncated`` and
returns every record before it.
"""
from __future__ import annotations

import json
import os
import struct
import time
import zlib
from dataclasses import dataclass
from enum import IntEnum
from pathlib import Path
from typing import BinaryIO, Iterator

from pengu.errors import LogFormatError, PenguError

MAGIC = b"PENGULOG\x01\n"
FORMAT_VERSION = 1
_HEAD = struct.Struct("<IBd")  # length, kind, host_time_s
_CRC = struct.Struct("<I")
#: Longest record data accepted when reading (a frame is < 256 bytes).
MAX_RECORD = 1 << 20
FSYNC_PERIOD_S = 1.0


class Kind(IntEnum):
    HEADER = 0
    RX = 1
    TX = 2
    BAD = 3
    NOTE = 4


@dataclass(frozen=True)
class Record:
    kind: Kind
    host_time_s: float
    data: bytes

    def json(self) -> dict:
        return json.loads(self.data.decode("utf-8"))


def encode_record(kind: int, host_time_s: float, data: bytes) -> bytes:
    head = _HEAD.pack(len(data), int(kind), float(host_time_s))
    crc = zlib.crc32(head[4:])
    crc = zlib.crc32(data, crc)
    return head + data + _CRC.pack(crc)


class LogWriter:
    """Append records to a log; one flushed write per record."""

    def __init__(self, path: str | os.PathLike, header: dict | None = None):
        """Open path and probe it: the magic is written and synced at once, so a full
        disk, /dev/full or an unwritable path fails here, before anything is recorded.
        The header follows now, or with :meth:`start` once it is known (after the
        robot's handshake). Until then a regular file is written under a temporary
        name beside it, so a file already at path is replaced only by a log with a
        header (a robot that never answers destroys nothing)."""
        self.path = Path(path)
        special = self.path.exists() and not self.path.is_file()      # a device, a FIFO
        self._pending = None if special else self.path.with_name(
            f".{self.path.name}.tmp-{os.getpid()}")
        try:
            self._f: BinaryIO = open(self._pending or self.path, "wb", buffering=0)
        except OSError as exc:
            raise PenguError(f"cannot write {self.path}: {exc.strerror}") from exc
        self._last_sync = time.monotonic()
        self.records = 0
        self._started = False
        try:
            self._guard(lambda: (self._write_all(MAGIC), os.fsync(self._f.fileno())))
        except PenguError:
            self._remove_pending()
            raise
        if header is not None:
            self.start(header)

    def _guard(self, action) -> None:
        """Run a write of the file's head; on OSError close it and raise one PenguError line."""
        try:
            action()
        except OSError as exc:
            self._f.close()
            raise PenguError(f"cannot write {self.path}: {exc.strerror or exc}") from exc

    def start(self, header: dict) -> None:
        """Write the header record (once), synced; the log then takes its name."""
        if self._started:
            raise ValueError(f"{self.path}: header already written")
        now = time.time()
        header = {"format": FORMAT_VERSION, "started_unix_s": now,
                  "started_iso": time.strftime("%Y-%m-%dT%H:%M:%S%z", time.localtime(now)),
                  **header}
        try:
            self._guard(lambda: (self.write(Kind.HEADER, json.dumps(header).encode(), now),
                                 os.fsync(self._f.fileno())))
            if self._pending is not None:
                self._guard(lambda: os.replace(self._pending, self.path))
                self._pending = None
        except PenguError:
            self._remove_pending()
            raise
        self._started = True

    @property
    def started(self) -> bool:
        """Whether the header has been written (a log a reader can open, at its name)."""
        return self._started

    def discard(self) -> None:
        """Close a log that never got its header, leaving no file behind."""
        self.close()
        self._remove_pending()

    def _remove_pending(self) -> None:
        if self._pending is not None:
            try:
                self._pending.unlink(missing_ok=True)
            except OSError:
                pass  # nothing was recorded in it; a stray magic is harmless
            self._pending = None

    def write(self, kind: int, data: bytes, host_time_s: float | None = None) -> None:
        """Append one record; OSError (full disk, …) propagates. A record cut
        short by it fails its CRC, so a reader stops just before it."""
        t = time.time() if host_time_s is None else host_time_s
        self._write_all(encode_record(kind, t, data))
        self.records += 1
        now = time.monotonic()
        if now - self._last_sync >= FSYNC_PERIOD_S:
            os.fsync(self._f.fileno())
            self._last_sync = now

    def _write_all(self, data: bytes) -> None:
        """Unbuffered, straight to the OS; a short write is retried (a full disk then raises)."""
        rest = memoryview(data)
        while rest:
            n = self._f.write(rest)
            if not n:
                raise OSError(28, "No space left on device", str(self.path))
            rest = rest[n:]

    def note(self, **fields) -> None:
        self.write(Kind.NOTE, json.dumps(fields).encode())

    def close(self) -> None:
        if self._f.closed:
            return
        try:
            os.fsync(self._f.fileno())
        except OSError:
            pass  # already reported by the write that failed; what is written stays
        finally:
            self._f.close()

    def __enter__(self) -> "LogWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class LogReader:
    """Read a log; survives a cut-off tail (see :attr:`truncated`).

    A file that is not a log, or whose header record is not a JSON object, is
    refused with :class:`LogFormatError` (one line). A NOTE record that is not
    JSON is skipped and counted in :attr:`bad_notes` (the frames around it are
    still good).
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        if self.path.is_dir():
            raise LogFormatError(f"{self.path} is a folder, not a telemetry log")
        try:
            self._data = self.path.read_bytes()
        except OSError as exc:
            raise PenguError(f"cannot read {self.path}: {exc.strerror}") from exc
        if not self._data.startswith(MAGIC[:8]):
            raise LogFormatError(f"{self.path} is not a Pengu telemetry log (no PENGULOG magic)")
        if len(self._data) < len(MAGIC):
            raise LogFormatError(f"{self.path}: a log cut off inside its magic ({len(self._data)} bytes)")
        if self._data[8] != FORMAT_VERSION:
            raise LogFormatError(f"{self.path}: log format {self._data[8]} (this pengu reads "
                                 f"{FORMAT_VERSION})")
        #: True when the file ends in a partial or corrupt record (crash, kill, full disk).
        self.truncated = False
        #: Bytes at the end that did not form a whole record.
        self.trailing_bytes = 0
        #: NOTE records whose data is not a JSON object (skipped by :meth:`notes`).
        self.bad_notes = 0
        self.records: list[Record] = list(self._parse())
        if not self.records or self.records[0].kind != Kind.HEADER:
            raise LogFormatError(f"{self.path}: no header record")
        header = _json_object(self.records[0].data)
        if header is None:
            raise LogFormatError(f"{self.path}: the header record is not a JSON object")
        self.header: dict = header

    def _parse(self) -> Iterator[Record]:
        data, pos = self._data, len(MAGIC)
        while pos < len(data):
            if pos + _HEAD.size > len(data):
                break
            length, kind, t = _HEAD.unpack_from(data, pos)
            end = pos + _HEAD.size + length + _CRC.size
            if length > MAX_RECORD or end > len(data) or kind not in Kind._value2member_map_:
                break
            body = data[pos + _HEAD.size: pos + _HEAD.size + length]
            crc = zlib.crc32(data[pos + 4: pos + _HEAD.size])
            crc = zlib.crc32(body, crc)
            if crc != _CRC.unpack_from(data, end - _CRC.size)[0]:
                break
            yield Record(Kind(kind), t, bytes(body))
            pos = end
        if pos < len(data):
            self.truncated = True
            self.trailing_bytes = len(data) - pos

    def __iter__(self) -> Iterator[Record]:
        return iter(self.records)

    def frames(self, kind: Kind = Kind.RX) -> Iterator[Record]:
        return (r for r in self.records if r.kind == kind)

    def notes(self) -> list[dict]:
        out, bad = [], 0
        for r in self.records:
            if r.kind != Kind.NOTE:
                continue
            note = _json_object(r.data)
            if note is None:
                bad += 1
            else:
                out.append(note)
        self.bad_notes = bad
        return out


def _json_object(data: bytes) -> dict | None:
    """A record's UTF-8 JSON object, or None when it is not one."""
    try:
        obj = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError):
        return None
    return obj if isinstance(obj, dict) else None
