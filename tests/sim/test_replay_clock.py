"""`pengu sim replay` of logs recorded elsewhere: from a SITL (or robot) that had
been running before the log started, and under another protocol schema."""
from __future__ import annotations

import pytest

from pengu.telemetry.logfile import LogReader, LogWriter
from test_sysid import pengu


def _late_log(path, late_s: float, rate_hz: int = 100, profile: str = "default"):
    """A stand session recorded by a host that connects late_s after SITL's boot: SITL
    runs alone until then (nobody on the port), and the log holds what the host saw
    from its connection on, with the host's own clock (its times start at 0)."""
    from pengu_sim.model import NEUTRAL_GOALS_RAD
    from pengu_sim.sysid.excite import stand_program
    from pengu_sim.sysid.servo import ServoParams, build_servo_model
    from pengu_sim.sysid.session import ServoPlant, host_script, run_session, write_log

    cmds, dur = stand_program(step_s=1.0)
    plant = ServoPlant(ServoParams.from_model(build_servo_model()), seed=5, initial_pos_rad=NEUTRAL_GOALS_RAD)
    frames = [(t + late_s, b) for t, b in host_script(cmds, end_s=dur, rate_hz=rate_hz, profile=profile)]
    rx, tx = run_session(plant, frames, dur + late_s)
    rx = [(t - late_s, b) for t, b in rx if t >= late_s]
    tx = [(t - late_s, b) for t, b in tx]
    write_log(path, rx, tx, profile=None if profile == "default" else profile)


@pytest.mark.parametrize("late_s, rate_hz", [(3.01, 100), (3.01, 50), (12.345, 100)])
def test_replay_of_a_log_from_an_already_running_sitl_compares_every_frame(tmp_path, late_s, rate_hz):
    """The firmware's time_ms counts from its own boot: the replay boots it on the log's
    clock and dates its frames back, rather than comparing frames seconds apart."""
    from pengu.telemetry.export import load
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.replay import replay

    path = tmp_path / "late.plog"
    _late_log(path, late_s, rate_hz, profile="sysid" if rate_hz == 100 else "default")
    lg = load_log(path)
    assert lg.fw_t_s[0] > late_s and lg.state[0] == "IDLE"
    if rate_hz == 100:
        cols, _ = load(path)
        assert cols["tick"][0] > 100 * late_s                # the board's tick count since its boot
    rep = replay(lg, fixed_base=True, seed=11)
    assert rep["frames_compared"] == rep["frames_in_log"] > 250
    for j, v in rep["joints"].items():
        assert v["pos_rms_err_deg"] < 0.5 and v["goal_rms_diff_deg"] < 0.5, (j, v)
        assert v["pos_range_deg"] > 20, (j, v)                # the joints did move
    assert rep["torso_roll_rms_err_deg"] < 1.0


def _with_header(src, dst, drop=(), hello=None, **changes):
    """src rewritten with header changes (keys in drop removed); hello: (version, hash) of the
    host's hello frames instead of theirs."""
    import struct

    from pengu.protocol import generated as g
    from pengu.telemetry.logfile import Kind

    r = LogReader(src)
    with LogWriter(dst) as w:
        w.start({k: v for k, v in {**r.header, **changes}.items() if k not in drop})
        for rec in r.records[1:]:
            data = rec.data
            if hello is not None and rec.kind == Kind.TX and data[0] == g.Hello.ID:
                data = data[:3] + struct.pack("<HI", *hello) + data[9:]
            w.write(rec.kind, data, rec.host_time_s)


def test_replay_refuses_a_log_of_another_protocol_schema_in_one_line(tmp_path):
    from pengu.protocol import codec

    _late_log(tmp_path / "ok.plog", 0.5)
    _with_header(tmp_path / "ok.plog", tmp_path / "v2.plog", schema_hash="0x0BADF00D", protocol_version=2)
    _with_header(tmp_path / "ok.plog", tmp_path / "hash.plog", schema_hash="0badf00d")
    # a header that does not say (not written by pengu): the host's hello in the log tells
    _with_header(tmp_path / "ok.plog", tmp_path / "hello.plog", drop=("schema_hash", "protocol_version"),
                 hello=(2, 0x0BADF00D))
    here = f"protocol v{codec.PROTOCOL_VERSION} (schema hash 0x{codec.SCHEMA_HASH:08X})"
    for name, theirs in (("v2.plog", "protocol v2 (schema hash 0x0BADF00D)"),
                         ("hash.plog", f"protocol v{codec.PROTOCOL_VERSION} (schema hash 0x0BADF00D)"),
                         ("hello.plog", "protocol v2 (schema hash 0x0BADF00D)")):
        res = pengu("sim", "replay", name, "--fixed-base", cwd=tmp_path)
        lines = res.stderr.strip().splitlines()
        assert res.returncode != 0 and len(lines) == 1 and lines[0].startswith("error: "), res.stderr
        assert f"{name}: recorded under {theirs}; this firmware speaks {here}" in lines[0], lines[0]
        assert "record it again" in lines[0] and "telemetry frames" not in lines[0]
    res = pengu("sim", "replay", "ok.plog", "--fixed-base", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
