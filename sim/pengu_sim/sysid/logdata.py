"""A telemetry log (.plog) as identification and replay read it.

What is used, all from frames that exist today (telemetry, event, and the
host's TX records):

- per telemetry frame: the firmware time ``time_ms``, the state, the goals
  after the limiter (``goal_rad``: what the firmware handed the servo bus),
  present position and current, the IMU quaternion;
- the host's frames (TX records) with their host times, for replay.

Present velocity is not in the telemetry frame: replay's velocities are
central differences of the present position on firmware time, for the log
and the simulation alike. A log recorded with the SYSID profile also carries,
per frame, its ``telemetry_sysid`` frame (:attr:`RobotLog.sysid`: the tick
count, the board's microsecond clock, the goals as written to the servos and
Present Velocity), which the servo fit reads (:mod:`pengu_sim.sysid.sysid_input`).

Refusals, one line each (:class:`pengu.errors.LogFormatError`): a log cut off
(a partial record at its end), a log with frames missing (a telemetry seq
gap, or firmware time jumping by more than 1.5 telemetry periods), a log with
too few telemetry frames, and — for a fit — one whose goals do not move
(no excitation).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pengu.constants import JOINTS
from pengu.errors import LogFormatError

#: Fewest telemetry frames a log needs (1 s at 100 Hz).
MIN_FRAMES = 100
#: A log excites the servos when some joint's goal spans at least this [rad]
#: (5°, 57 encoder ticks: 20x the 0.088° quantisation of the reading).
MIN_EXCITATION_RAD = np.radians(5.0)
#: Torque-off states: the servos are limp (IDLE, FAULT), the goal is the reading.
TORQUE_OFF_STATES = ("IDLE", "FAULT")


@dataclass
class RobotLog:
    path: Path
    fw_t_s: np.ndarray            # firmware time of each telemetry frame [s]
    state: np.ndarray             # state names
    goal_rad: np.ndarray          # (n, 5)
    pos_rad: np.ndarray           # (n, 5)
    current_a: np.ndarray         # (n, 5)
    imu_roll_rad: np.ndarray
    imu_pitch_rad: np.ndarray
    tx: list = field(default_factory=list)        # (host_time_s absolute, body)
    host_offset_s: float = 0.0    # host clock - firmware clock (smallest over the telemetry frames)
    period_s: float = 0.01
    meta: dict = field(default_factory=dict)
    #: the SYSID profile's columns (pengu.telemetry.export.sysid_columns: tick, tick_us,
    #: servo_goal_<joint>_rad, vel_<joint>_rad_s, ...), None for a log without them
    sysid: dict | None = None

    @property
    def n(self) -> int:
        return len(self.fw_t_s)

    def torque_window(self) -> slice:
        """Frames of the first stretch with the servos' torque on (not IDLE/FAULT)."""
        on = ~np.isin(self.state, TORQUE_OFF_STATES)
        if not on.any():
            raise LogFormatError(f"{self.path}: the servos' torque is never on (state IDLE/FAULT "
                                 f"throughout): nothing to identify")
        i0 = int(np.argmax(on))
        off_after = np.flatnonzero(~on[i0:])
        i1 = i0 + int(off_after[0]) if off_after.size else self.n
        return slice(i0, i1)

    def check_control_rate(self, control_rate_hz: float) -> None:
        """The fit drives the model with every tick's goal: telemetry at the control rate."""
        want = 1.0 / control_rate_hz
        if abs(self.period_s - want) > 0.1 * want:
            raise LogFormatError(
                f"{self.path}: telemetry every {self.period_s * 1000:.0f} ms; a fit needs every control tick's "
                f"goal ({want * 1000:.0f} ms: record with `pengu telemetry log --rate {control_rate_hz:.0f}`)")

    def check_excitation(self, window: slice | None = None) -> None:
        w = self.torque_window() if window is None else window
        span = np.ptp(self.goal_rad[w], axis=0)
        if span.max() < MIN_EXCITATION_RAD:
            j = int(np.argmax(span))
            raise LogFormatError(
                f"{self.path}: no excitation: the goals span at most {np.degrees(span[j]):.2f}° "
                f"({JOINTS[j]}) while the torque is on; a fit needs a joint moving by at least "
                f"{np.degrees(MIN_EXCITATION_RAD):.0f}° (run the stand excitation, docs/sim-to-real.md)")


def load_log(path) -> RobotLog:
    """Read a .plog for replay or identification; refuses damaged logs in one line."""
    from pengu.protocol import generated as g  # noqa: F401  (the codec's tables)
    from pengu.telemetry.export import load
    from pengu.telemetry.logfile import Kind, LogReader

    path = Path(path)
    cols, meta = load(path)
    if meta["truncated"]:
        raise LogFormatError(f"{path}: truncated log ({meta['trailing_bytes']} bytes at its end are not a "
                             f"whole record): replay and fit need a complete recording")
    n = meta["telemetry_frames"]
    if n < MIN_FRAMES:
        raise LogFormatError(f"{path}: {n} telemetry frames; replay and fit need at least {MIN_FRAMES} "
                             f"(1 s at 100 Hz: `pengu telemetry log --rate 100`)")
    t = cols["fw_time_s"]
    dts = np.diff(t)
    period = float(np.median(dts))
    lost = int(meta["lost_frames"])
    big = np.flatnonzero(dts > 1.5 * period)
    if lost or big.size or (dts <= 0).any():
        k = int(big[0]) if big.size else int(np.argmax(cols["lost_before"] > 0)) - 1
        k = max(k, 0)
        raise LogFormatError(f"{path}: frames missing: {lost} lost (seq gaps), first gap after firmware time "
                             f"{t[k]:.3f} s ({dts[k] * 1000:.0f} ms between frames, telemetry period "
                             f"{period * 1000:.0f} ms); replay and fit need an unbroken recording")
    reader = LogReader(path)
    tx = [(r.host_time_s, r.data) for r in reader.frames(Kind.TX)]
    t0 = meta["header"]["started_unix_s"]
    host_abs = cols["host_time_s"] + t0
    offset = float(np.min(host_abs - t))
    stack = lambda fmt: np.stack([cols[fmt.format(j)] for j in JOINTS], axis=1)  # noqa: E731
    return RobotLog(path=path, fw_t_s=t, state=cols["state"], goal_rad=stack("goal_{}_rad"),
                    pos_rad=stack("pos_{}_rad"), current_a=stack("current_{}_a"),
                    imu_roll_rad=cols["imu_roll_rad"], imu_pitch_rad=cols["imu_pitch_rad"], tx=tx,
                    host_offset_s=offset, period_s=period, meta=meta, sysid=_sysid_columns(cols))


def _sysid_columns(cols: dict) -> dict | None:
    from pengu.telemetry.export import sysid_columns

    names = sysid_columns()
    if not all(c in cols for c in names):
        return None
    return {c: cols[c] for c in names}
