"""Telemetry log -> table (CSV or Parquet) with the docs/DESIGN.md §4 columns.

Columns, one row per telemetry frame, in this order:

- ``t_s``: firmware time (``time_ms``) relative to the first telemetry frame
  of the log [s] — jitter-free, the time axis for gait analysis;
  ``fw_time_s``: firmware time since boot [s]; ``host_time_s``: host receive
  time relative to the log's start [s]; ``seq``: the frame's sequence
  number; ``lost_before``: frames missing (seq gap) just before this one.
- ``state``, ``gait``, ``stance``: enum names (``WALKING``, ``R``, ``LEFT``);
  ``state_code``: the number.
- ``phase_rad``, ``amp_scale``.
- for each joint ``torso_roll, hip_l, hip_r, leg_l, leg_r``:
  ``goal_<joint>_rad``, ``pos_<joint>_rad``, ``current_<joint>_a``.
- ``bus_voltage_v``, ``quat_w/x/y/z``, ``gyro_x/y/z_rad_s``,
  ``imu_roll_rad``, ``imu_pitch_rad`` (from the quaternion by the firmware core's
  ``quat_to_roll_pitch``, through the shim: ZYX Euler angles
  of world-from-torso), ``roll_est_rad``, ``roll_target_rad``.
- ``fault_flags``, ``loop_overruns``, ``vel_clip_count``, ``rx_errors``.

A log recorded with the SYSID telemetry profile (``pengu telemetry log --profile
sysid``) has, after each telemetry frame, a ``telemetry_sysid`` frame of the same
tick; its values are added to that frame's row (:func:`sysid_columns`; NaN, or -1
for the integer columns, where a row's sysid frame was lost). A log without them
gets exactly the columns above:

- ``tick`` (control ticks since boot), ``tick_us`` (the board's microsecond clock);
- for each joint ``servo_goal_<joint>_rad`` (the Goal Position written to the
  servo, servo side; NaN with torque off), ``vel_<joint>_rad_s`` (Present
  Velocity, joint side), ``servo_voltage_<joint>_v``, ``servo_temperature_<joint>_c``;
- ``torque_mask``, ``ok_mask`` (bit j: joint j).

Frames that fail to decode (they cannot: the recorder stores only frames the
parser accepted, but a file could be edited) are counted, never guessed.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pengu.constants import JOINTS
from pengu.errors import InvalidValue, LogFormatError
from pengu.telemetry.logfile import Kind, LogReader


def columns() -> list[str]:
    cols = ["t_s", "fw_time_s", "host_time_s", "seq", "lost_before", "state", "state_code", "gait",
            "stance", "phase_rad", "amp_scale"]
    for j in JOINTS:
        cols += [f"goal_{j}_rad", f"pos_{j}_rad", f"current_{j}_a"]
    cols += ["bus_voltage_v", "quat_w", "quat_x", "quat_y", "quat_z", "gyro_x_rad_s", "gyro_y_rad_s",
             "gyro_z_rad_s", "imu_roll_rad", "imu_pitch_rad", "roll_est_rad", "roll_target_rad",
             "fault_flags", "loop_overruns", "vel_clip_count", "rx_errors"]
    return cols


def sysid_columns() -> list[str]:
    cols = ["tick", "tick_us"]
    for j in JOINTS:
        cols += [f"servo_goal_{j}_rad", f"vel_{j}_rad_s", f"servo_voltage_{j}_v", f"servo_temperature_{j}_c"]
    return cols + ["torque_mask", "ok_mask"]


SYSID_INT_COLUMNS = ("tick", "tick_us", "torque_mask", "ok_mask")


def load(path: str | Path) -> tuple[dict[str, np.ndarray], dict]:
    """(columns, meta) of a log; meta has header, truncated, counts, notes."""
    from pengu import _shim
    from pengu.protocol import codec
    from pengu.protocol import generated as g

    reader = LogReader(path)
    rows: dict[str, list] = {c: [] for c in columns()}
    t0_host = reader.header.get("started_unix_s", 0.0)
    if isinstance(t0_host, bool) or not isinstance(t0_host, (int, float)) or not math.isfinite(t0_host):
        raise LogFormatError(f"{path}: header started_unix_s {t0_host!r} is not a time in seconds")
    first_ms = None
    prev_seq = None
    bad = 0
    events = []
    sysid: dict[int, object] = {}  # telemetry row -> its telemetry_sysid frame
    last_ms = None
    for rec in reader.frames(Kind.RX):
        body = rec.data
        if len(body) < 3:
            bad += 1
            continue
        msg_id, seq, payload = body[0], body[1] | (body[2] << 8), body[3:]
        try:
            msg = codec.decode(msg_id, payload)
        except Exception:
            bad += 1
            continue
        gap = 0
        if prev_seq is not None:
            d = (seq - prev_seq - 1) & 0xFFFF
            gap = d if d < 0x8000 else 0
        prev_seq = seq
        if isinstance(msg, g.Event):
            events.append({"host_time_s": rec.host_time_s - t0_host, "fw_time_s": msg.time_ms / 1000,
                           "kind": g.EventKind(msg.kind).name, "from": g.State(msg.state_from).name,
                           "to": g.State(msg.state_to).name, "fault_flags": msg.fault_flags})
        if isinstance(msg, g.TelemetrySysid):
            row = len(rows["t_s"]) - 1
            if row >= 0 and msg.time_ms == last_ms and row not in sysid:  # the frame of the row's tick
                sysid[row] = msg
            continue
        if not isinstance(msg, g.Telemetry):
            continue
        last_ms = msg.time_ms
        if first_ms is None:
            first_ms = msg.time_ms
        r = rows
        r["t_s"].append((msg.time_ms - first_ms) / 1000.0)
        r["fw_time_s"].append(msg.time_ms / 1000.0)
        r["host_time_s"].append(rec.host_time_s - t0_host)
        r["seq"].append(seq)
        r["lost_before"].append(gap)
        r["state"].append(g.State(msg.state).name if msg.state in g.State._value2member_map_ else str(msg.state))
        r["state_code"].append(int(msg.state))
        r["gait"].append(g.Gait(msg.gait).name if msg.gait in g.Gait._value2member_map_ else str(msg.gait))
        r["stance"].append(g.Stance(msg.stance).name if msg.stance in g.Stance._value2member_map_ else str(msg.stance))
        r["phase_rad"].append(msg.phase_rad)
        r["amp_scale"].append(msg.amp_scale)
        for i, j in enumerate(JOINTS):
            r[f"goal_{j}_rad"].append(msg.goal_rad[i])
            r[f"pos_{j}_rad"].append(msg.pos_rad[i])
            r[f"current_{j}_a"].append(msg.current_a[i])
        r["bus_voltage_v"].append(msg.bus_voltage_v)
        for k, v in zip("wxyz", msg.quat):
            r[f"quat_{k}"].append(v)
        for k, v in zip("xyz", msg.gyro_rad_s):
            r[f"gyro_{k}_rad_s"].append(v)
        roll, pitch = _shim.quat_to_roll_pitch(list(msg.quat))  # the firmware's own conversion
        r["imu_roll_rad"].append(roll)
        r["imu_pitch_rad"].append(pitch)
        r["roll_est_rad"].append(msg.roll_est_rad)
        r["roll_target_rad"].append(msg.roll_target_rad)
        r["fault_flags"].append(msg.fault_flags)
        r["loop_overruns"].append(msg.loop_overruns)
        r["vel_clip_count"].append(msg.vel_clip_count)
        r["rx_errors"].append(msg.rx_errors)
    out: dict[str, np.ndarray] = {}
    for c, v in rows.items():
        if c in ("state", "gait", "stance"):
            out[c] = np.array(v, dtype=object)
        elif c in ("seq", "lost_before", "state_code", "fault_flags", "loop_overruns", "vel_clip_count", "rx_errors"):
            out[c] = np.array(v, dtype=np.int64)
        else:
            out[c] = np.array(v, dtype=np.float64)
    if sysid:
        out.update(_sysid_arrays(sysid, len(out["t_s"])))
    meta = {"header": reader.header, "truncated": reader.truncated, "trailing_bytes": reader.trailing_bytes,
            "records": len(reader.records), "telemetry_frames": len(out["t_s"]), "undecodable": bad,
            "lost_frames": int(out["lost_before"].sum()) if len(out["t_s"]) else 0,
            "events": events, "notes": reader.notes(), "bad_notes": reader.bad_notes,
            "sysid_frames": len(sysid)}
    return out, meta


def _sysid_arrays(sysid: dict, n: int) -> dict[str, np.ndarray]:
    out = {c: (np.full(n, -1, np.int64) if c in SYSID_INT_COLUMNS else np.full(n, np.nan)) for c in sysid_columns()}
    for row, m in sysid.items():
        out["tick"][row] = m.tick
        out["tick_us"][row] = m.tick_us
        out["torque_mask"][row] = m.torque_mask
        out["ok_mask"][row] = m.ok_mask
        for i, j in enumerate(JOINTS):
            out[f"servo_goal_{j}_rad"][row] = m.servo_goal_rad[i]
            out[f"vel_{j}_rad_s"][row] = m.vel_rad_s[i]
            out[f"servo_voltage_{j}_v"][row] = m.servo_voltage_v[i]
            out[f"servo_temperature_{j}_c"][row] = m.servo_temperature_c[i]
    return out


def write_csv(cols: dict[str, np.ndarray], path: str | Path) -> None:
    import csv

    names = list(cols)
    n = len(cols[names[0]]) if names else 0
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        arrays = [cols[c] for c in names]
        for i in range(n):
            w.writerow([a[i] if a.dtype == object else (repr(float(a[i])) if a.dtype.kind == "f" else int(a[i]))
                        for a in arrays])


def write_parquet(cols: dict[str, np.ndarray], path: str | Path, meta: dict | None = None) -> None:
    import json

    import pyarrow as pa
    import pyarrow.parquet as pq

    arrays = {c: (pa.array(list(v), type=pa.string()) if v.dtype == object else pa.array(v))
              for c, v in cols.items()}
    table = pa.table(arrays)
    if meta is not None:
        table = table.replace_schema_metadata({"pengu": json.dumps(
            {"header": meta["header"], "truncated": meta["truncated"], "lost_frames": meta["lost_frames"]})})
    pq.write_table(table, path)


def export(path: str | Path, csv: str | Path | None = None, parquet: str | Path | None = None) -> dict:
    if csv is None and parquet is None:
        raise InvalidValue("give --csv OUT or --parquet OUT (or both)")
    from pengu.files import atomic_output

    cols, meta = load(path)
    # each output is complete or absent: written aside, renamed at the end
    if csv is not None:
        with atomic_output(csv, "CSV") as tmp:
            write_csv(cols, tmp)
    if parquet is not None:
        with atomic_output(parquet, "Parquet") as tmp:
            write_parquet(cols, tmp, meta)
    return meta
