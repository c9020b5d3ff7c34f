"""Typed messages of the Pengu wire protocol: encode, decode, validate.

Every message of protocol/schema.toml is a frozen dataclass here (generated
into :mod:`pengu.protocol.generated`, re-exported): ``Hello``, ``Info``,
``Ack``, ``Nack``, ``SetGait``, ``Start``, ``Stop``, ``Estop``, ``Heartbeat``,
``SetTelemetryRate``, ``Stand``, ``Relax``, ``ClearFault``, ``SetLimits``,
``SetCalibration``, ``Telemetry``, ``Event``; enums ``Joint``, ``State``,
``Gait``, ``Stance``, ``Board``, ``NackReason``, ``EventKind`` (IntEnum) and
``Fault`` (IntFlag). All values are SI (rad, rad/s, Hz, s, A, V) as on the
wire; arrays are tuples in Joint order. Each class has ``NAME``, ``ID``,
``SIZE`` and ``SPEC`` (its :class:`~pengu.protocol.spec.MessageSpec`).

API::

    msg = SetGait(gait=Gait.R, freq_hz=1.6, hip_phase_rad=0.7, ...)   # unset fields are 0
    validate(msg)                       # raises FieldOutOfRange (an InvalidValue) naming
                                        #   message.field, the value and the range, in SI
    first_invalid(msg) -> int           # like C++ validate(): index of the first bad field, -1 if ok
    encode(msg, check=True) -> bytes    # payload only (validates first unless check=False)
    decode(key, payload) -> Message     # key: id, name or class; exact length or BadFrame;
                                        #   values are not validated (see validate)
    encode_message(msg, seq, check=True, schema_hash=SCHEMA_HASH) -> bytes   # a whole frame
    decode_frame(frame) -> Message      # a framing.Frame from StreamParser.feed; a handshake
                                        #   frame from another schema raises SchemaMismatch
                                        #   naming both hashes
    check_peer(msg)                     # Hello/Info: SchemaMismatch unless hash (and
                                        #   version) equal ours
    spec(key) -> MessageSpec            # by id, name, class or instance
    to_dict(msg) / from_dict(key, d)    # plain dicts (enums as ints, arrays as lists)
    MESSAGES, BY_ID, BY_NAME, SCHEMA_HASH, PROTOCOL_VERSION, MAX_PAYLOAD

Range rules (the same as the generated C++ ``validate``): an enum field must
hold one of its values; a field with ``min``/``max`` must lie within them
inclusive, compared after rounding to the wire type (so a value that
survives an encode/decode round trip still validates), and NaN fails any
range; a field without a range only has to fit its wire type (any float,
NaN and infinities included, for f32).
"""
from __future__ import annotations

import enum
import math
import struct
from enum import IntEnum
from typing import Any

from pengu.errors import BadFrame, FieldOutOfRange, InvalidValue, SchemaMismatch
from pengu.protocol import framing
from pengu.protocol import generated as g
from pengu.protocol.generated import *  # noqa: F401,F403  (messages and enums)
from pengu.protocol.generated import (
    BY_ID,
    BY_NAME,
    HANDSHAKE_IDS,
    MAX_PAYLOAD,
    MESSAGES,
    PROTOCOL_VERSION,
    SCHEMA_HASH,
)
from pengu.protocol.spec import FieldSpec, Message, MessageSpec

_INT_RANGE = {
    "u8": (0, 0xFF), "i8": (-0x80, 0x7F), "u16": (0, 0xFFFF), "i16": (-0x8000, 0x7FFF),
    "u32": (0, 0xFFFFFFFF), "i32": (-0x80000000, 0x7FFFFFFF),
}


def spec(key: int | str | type | Message) -> MessageSpec:
    """The MessageSpec of a message id, schema name, class or instance."""
    if isinstance(key, Message):
        return type(key).SPEC
    if isinstance(key, type) and issubclass(key, Message):
        return key.SPEC
    if isinstance(key, int) and not isinstance(key, bool):
        try:
            return BY_ID[key]
        except KeyError:
            raise InvalidValue(f"message id {key} is not in the schema") from None
    if isinstance(key, str):
        try:
            return BY_NAME[key]
        except KeyError:
            raise InvalidValue(f"no message named {key!r} (known: {', '.join(BY_NAME)})") from None
    raise InvalidValue(f"not a message, id or name: {key!r}")


def _f32(v: float) -> float:
    return struct.unpack("<f", struct.pack("<f", v))[0]


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, IntEnum):
        return f"{v.name} ({int(v)})"
    return repr(v)


def _range_text(fs: FieldSpec) -> str:
    if fs.enum is not None:
        return "one of " + ", ".join(f"{e.name}={int(e)}" for e in fs.enum)
    if fs.min is None and fs.max is None:
        if fs.scalar == "f32":
            return "a binary32 float"
        lo, hi = _INT_RANGE[fs.scalar]
        return f"[{lo}, {hi}] ({fs.scalar})"
    lo = "-inf" if fs.min is None else repr(fs.min)
    hi = "inf" if fs.max is None else repr(fs.max)
    unit = f" {fs.unit}" if fs.unit else ""
    return f"[{lo}, {hi}]{unit}"


def _problem(ms: MessageSpec, fs: FieldSpec, v: Any) -> str | None:
    """Why a single element is invalid, or None."""
    if fs.enum is not None:
        if isinstance(v, bool) or not isinstance(v, int):
            return "is not an integer"
        if v not in fs.enum._value2member_map_:
            return "is not a valid value"
        return None
    if fs.scalar == "f32":
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            return "is not a number"
        v = float(v)
        if math.isfinite(v) and math.isinf(_f32_or_inf(v)):
            return "does not fit binary32"
        if fs.min is None and fs.max is None:
            return None
        if math.isnan(v):
            return "is NaN"
        w = _f32_or_inf(v)
        if fs.min is not None and w < _f32(fs.min):
            return "is below the minimum"
        if fs.max is not None and w > _f32(fs.max):
            return "is above the maximum"
        return None
    if isinstance(v, bool) or not isinstance(v, int):
        return "is not an integer"
    lo, hi = _INT_RANGE[fs.scalar]
    if fs.min is not None:
        lo = fs.min
    if fs.max is not None:
        hi = fs.max
    if not lo <= v <= hi:
        return "is out of range"
    return None


def _f32_or_inf(v: float) -> float:
    try:
        return _f32(v)
    except OverflowError:
        return math.copysign(math.inf, v)


def _check(msg: Message) -> FieldOutOfRange | None:
    ms = spec(msg)
    for fs in ms.fields:
        v = getattr(msg, fs.name)
        if fs.is_array:
            if not isinstance(v, tuple) or len(v) != fs.count:
                n = len(v) if isinstance(v, tuple) else "not a sequence"
                return FieldOutOfRange(
                    f"{ms.name}.{fs.name} needs {fs.count} values, got {n}",
                    message=ms.name, field=fs.name, index=fs.index, value=v,
                    min=fs.min, max=fs.max, unit=fs.unit)
            items = list(enumerate(v))
        else:
            items = [(None, v)]
        for j, x in items:
            why = _problem(ms, fs, x)
            if why is None:
                continue
            where = f"{ms.name}.{fs.name}" + (f"[{j}]" if j is not None else "")
            unit = f" {fs.unit}" if fs.unit and isinstance(x, (int, float)) and fs.enum is None else ""
            return FieldOutOfRange(
                f"{where} = {_fmt(x)}{unit} {why}: allowed {_range_text(fs)}",
                message=ms.name, field=fs.name, index=fs.index, value=x,
                min=fs.min, max=fs.max, unit=fs.unit, element=j)
    return None


def validate(msg: Message) -> None:
    """Raise FieldOutOfRange (an InvalidValue) at the first invalid field."""
    err = _check(msg)
    if err is not None:
        raise err


def first_invalid(msg: Message) -> int:
    """Index of the first invalid field, -1 if all are valid (as C++ validate())."""
    err = _check(msg)
    return -1 if err is None else err.index


def _flat(ms: MessageSpec, msg: Message) -> list[Any]:
    out: list[Any] = []
    for fs in ms.fields:
        v = getattr(msg, fs.name)
        if fs.is_array:
            out.extend(int(x) if fs.enum is not None else x for x in v)
        else:
            out.append(int(v) if fs.enum is not None else v)
    return out


def encode(msg: Message, check: bool = True) -> bytes:
    """The payload bytes of `msg` (fields packed LE in schema order)."""
    ms = spec(msg)
    if check:
        validate(msg)
    try:
        return struct.pack(ms.format, *_flat(ms, msg))
    except (struct.error, OverflowError, TypeError, ValueError) as exc:
        err = _check(msg)
        if err is not None:
            raise err from exc
        raise InvalidValue(f"{ms.name}: cannot encode: {exc}") from exc


def decode(key: int | str | type, payload: bytes | bytearray | memoryview) -> Message:
    """Decode a payload of exactly the message's size (BadFrame otherwise)."""
    ms = spec(key)
    payload = bytes(payload)
    if len(payload) != ms.size:
        raise BadFrame(f"{ms.name}: payload is {len(payload)} bytes, expected {ms.size}")
    flat = struct.unpack(ms.format, payload)
    kwargs: dict[str, Any] = {}
    i = 0
    for fs in ms.fields:
        if fs.is_array:
            kwargs[fs.name] = tuple(flat[i:i + fs.count])
            i += fs.count
        else:
            kwargs[fs.name] = flat[i]
            i += 1
    return ms.cls(**kwargs)


def encode_message(msg: Message, seq: int, check: bool = True, schema_hash: int = SCHEMA_HASH) -> bytes:
    """A complete frame (COBS + delimiter) carrying `msg` with sequence number `seq`."""
    return framing.encode_frame(spec(msg).id, seq, encode(msg, check=check), schema_hash)


def _mismatch(peer_version: int, peer_hash: int, what: str) -> SchemaMismatch:
    err = SchemaMismatch(
        f"schema mismatch: this side has schema hash 0x{SCHEMA_HASH:08X} (protocol v{PROTOCOL_VERSION}), "
        f"the {what} has schema hash 0x{peer_hash:08X} (protocol v{peer_version}); build both from "
        f"the same protocol/schema.toml (reflash the firmware, or install the matching host)")
    err.local_hash = SCHEMA_HASH  # type: ignore[attr-defined]
    err.remote_hash = peer_hash  # type: ignore[attr-defined]
    err.local_version = PROTOCOL_VERSION  # type: ignore[attr-defined]
    err.remote_version = peer_version  # type: ignore[attr-defined]
    return err


def read_handshake_prefix(payload: bytes) -> tuple[int, int]:
    """(protocol_version, schema_hash) from the frozen prefix of a hello/info payload."""
    if len(payload) < 6:
        raise BadFrame(f"handshake payload of {len(payload)} bytes is shorter than its 6-byte frozen prefix")
    return struct.unpack_from(g.HANDSHAKE_PREFIX_FORMAT, payload, 0)


def decode_frame(frame: framing.Frame) -> Message:
    """Typed message of a parsed frame.

    A hello/info frame whose frozen prefix names another schema raises
    SchemaMismatch naming both hashes (whatever its length); other frames
    from another schema never get here (their CRC fails in the parser).
    """
    if frame.msg_id in HANDSHAKE_IDS:
        version, peer_hash = read_handshake_prefix(frame.payload)
        if peer_hash != SCHEMA_HASH:
            who = "robot" if frame.msg_id == g.Info.ID else "host"
            raise _mismatch(version, peer_hash, who)
    return decode(frame.msg_id, frame.payload)


def check_peer(msg: Message) -> None:
    """Hello or Info: SchemaMismatch unless the peer's schema hash and version are ours."""
    if not isinstance(msg, (g.Hello, g.Info)):
        raise InvalidValue(f"check_peer takes hello or info, not {type(msg).NAME}")
    if msg.schema_hash != SCHEMA_HASH or msg.protocol_version != PROTOCOL_VERSION:
        raise _mismatch(msg.protocol_version, msg.schema_hash, "robot" if isinstance(msg, g.Info) else "host")


def to_dict(msg: Message) -> dict[str, Any]:
    return msg.to_dict()


def from_dict(key: int | str | type, d: dict[str, Any]) -> Message:
    """Build a message from a dict of field values (unknown keys are an error)."""
    ms = spec(key)
    names = {f.name for f in ms.fields}
    extra = set(d) - names
    if extra:
        raise InvalidValue(f"{ms.name} has no field(s) {sorted(extra)} (fields: {sorted(names)})")
    return ms.cls(**d)


__all__ = [
    "BY_ID", "BY_NAME", "FieldOutOfRange", "MAX_PAYLOAD", "MESSAGES", "Message", "MessageSpec",
    "PROTOCOL_VERSION", "SCHEMA_HASH", "check_peer", "decode", "decode_frame", "encode",
    "encode_message", "first_invalid", "from_dict", "read_handshake_prefix", "spec", "to_dict",
    "validate",
] + [m.cls.__name__ for m in MESSAGES] + [
    n for n in dir(g) if isinstance(getattr(g, n), type) and issubclass(getattr(g, n), enum.Enum)
    and getattr(g, n).__module__ == g.__name__
]
