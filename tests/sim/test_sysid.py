"""Sim-to-real: known-answer tests of `pengu sim fit` and `pengu sim replay`.

The robot's logs are replaced by logs of the in-process SITL
(pengu_sim.sysid.session: SITL's own loop and firmware core, the BNO055 model's
noise, 4096-tick positions, 2.69 mA currents) on a stand, from a model whose
servo numbers were perturbed by known amounts. Short stand logs (5.2 s) keep
the fit to seconds.
"""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from pengu.errors import LogFormatError
from pengu.telemetry.logfile import Kind, LogReader, LogWriter
from deps import optional

TRUTH = {"kp_scale": 0.8, "damping_scale": 1.3, "armature_scale": 2.0, "delay_s": 0.008}


def _make_log(path, seed, **perturb):
    from pengu_sim.model import NEUTRAL_GOALS_RAD
    from pengu_sim.sysid.excite import stand_program
    from pengu_sim.sysid.servo import ServoParams, build_servo_model
    from pengu_sim.sysid.session import ServoPlant, host_script, run_session, write_log

    truth = ServoParams.from_model(build_servo_model()).perturbed(**perturb)
    cmds, dur = stand_program(step_s=1.0)
    plant = ServoPlant(truth, seed=seed, initial_pos_rad=NEUTRAL_GOALS_RAD)
    rx, tx = run_session(plant, host_script(cmds, end_s=dur), dur)
    write_log(path, rx, tx)
    return truth


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    d = tmp_path_factory.mktemp("sysid")
    nominal = _make_log(d / "nominal.plog", seed=5)
    truth = _make_log(d / "perturbed.plog", seed=3, **TRUTH)
    return {"dir": d, "nominal": d / "nominal.plog", "perturbed": d / "perturbed.plog",
            "nominal_params": nominal, "truth": truth}


def test_delayed_controls_whole_ms_is_a_pure_shift_and_fractions_blend():
    from pengu_sim.sysid.servo import delayed_controls

    gt = np.array([0.0, 0.01, 0.02])
    g = np.array([[0.0] * 5, [1.0] * 5, [2.0] * 5])
    steps = np.arange(0.0, 0.03, 0.001)
    c = delayed_controls(gt, g, steps, 0.008, 0.001)[:, 0]
    assert np.array_equal(c[:18], np.r_[np.zeros(18)]) and c[18] == 1.0 and c[27] == 1.0 and c[28] == 2.0
    c = delayed_controls(gt, g, steps, 0.0085, 0.001)[:, 0]
    assert c[18] == pytest.approx(0.5) and c[19] == 1.0


def test_replay_of_an_unperturbed_log_reproduces_the_joints(logs):
    """Another IMU noise seed than the log's: the replay does not know the realisation."""
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.replay import replay

    rep = replay(load_log(logs["nominal"]), fixed_base=True, seed=11)
    assert rep["frames_compared"] == rep["frames_in_log"] > 400
    for j, v in rep["joints"].items():
        assert v["pos_rms_err_deg"] < 0.5, (j, v)
        assert v["pos_range_deg"] > 20, (j, v)      # the joints did move
    assert rep["torso_roll_rms_err_deg"] < 1.0


def test_replay_sees_a_perturbed_servo_and_the_fitted_file_removes_it(logs, tmp_path):
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.replay import replay

    lg = load_log(logs["perturbed"])
    off = replay(lg, fixed_base=True, seed=11)
    assert off["pos_rms_err_deg_max"] > 1.0, off["joints"]          # the metric can fail
    f = tmp_path / "truth.json"
    logs["truth"].save(f)
    from pengu_sim.sysid.servo import ServoParams

    on = replay(lg, ServoParams.load(f), fixed_base=True, seed=11)
    assert on["pos_rms_err_deg_max"] < 0.5, on["joints"]


def test_fit_recovers_the_perturbation(logs, tmp_path):
    """Through the command, as a user runs it: report, parameter file, before/after plots."""
    import json

    optional("scipy", "mujoco.sysid's least squares (the sysid extra: pip install -e '.[sysid]')")
    from pengu_sim.sysid.servo import ServoParams

    res = pengu("sim", "fit", str(logs["perturbed"]), "--out", "fit.json", "--json", "--plots", "plots",
                "--report", "fit.html", cwd=tmp_path, timeout=300)
    assert res.returncode == 0, res.stderr
    rep = json.loads(res.stdout)
    t = logs["truth"]
    truth = {"kp": t.kp[0], "damping": t.damping[0], "armature": t.armature[0], "frictionloss": 0.0,
             "delay_s": t.delay_s}
    assert not rep["ill_conditioned"], rep["condition_number"]
    assert [row["name"] for row in rep["parameters"]] == list(truth)
    # a log without the SYSID profile: the telemetry goals drive the model, no velocity residual
    from pengu_sim.sysid.fit import COMMAND_TELEMETRY

    assert rep["inputs"] == [{"log": str(logs["perturbed"]), "command": COMMAND_TELEMETRY,
                              "signals": ["present position", "present current"], "stale_readings_left_out": 0}]
    for row in rep["parameters"]:
        true, est, half = truth[row["name"]], row["estimate"], row["ci95_half"]
        lo, hi = row["ci95"]
        assert lo <= true <= hi, (row, true)                 # the interval contains the truth
        if true:
            assert abs(est - true) <= max(0.10 * abs(true), half), (row, true)
        assert row["determined"], row
    back = ServoParams.load(tmp_path / "fit.json")
    assert back.kp[0] == pytest.approx(rep["parameters"][0]["estimate"])
    assert back.delay_s == pytest.approx(rep["parameters"][-1]["estimate"])
    assert back.to_dict()["fit"]["logs"] == [str(logs["perturbed"])]
    (r,) = rep["replays"]
    assert r["before_pos_rms_err_deg_max"] > 1.0 > 0.5 > r["after_pos_rms_err_deg_max"]
    for tag in ("before", "after"):
        assert (tmp_path / "plots" / f"perturbed_{tag}.png").stat().st_size > 10_000
    html = (tmp_path / "fit.html").read_text()
    assert "damping" in html and "Covariance" in html


def test_fit_of_an_unperturbed_log_finds_the_model_with_the_delay_on_its_bound(logs):
    """Truth delay 0 ms sits on the bound: it must come out determined, not ill-conditioned."""
    optional("scipy", "mujoco.sysid's least squares (the sysid extra: pip install -e '.[sysid]')")
    from pengu_sim.sysid.fit import fit_servo
    from pengu_sim.sysid.logdata import load_log

    res = fit_servo([load_log(logs["nominal"])])
    t = logs["nominal_params"]
    truth = {"kp": t.kp[0], "damping": t.damping[0], "armature": t.armature[0], "frictionloss": 0.0,
             "delay_s": 0.0}
    assert not res["ill_conditioned"], res["condition_number"]
    for row in res["parameters"]:
        lo, hi = row["ci95"]
        assert lo <= truth[row["name"]] <= hi and row["determined"], row
    assert res["parameters"][-1]["ci95"][1] < 0.0005        # the delay: below half a millisecond


def _rewrite(src, dst, keep):
    r = LogReader(src)
    with LogWriter(dst) as w:
        w.start(r.header)
        for rec in r.records[1:]:
            if keep(rec):
                w.write(rec.kind, rec.data, rec.host_time_s)


def pengu(*args, cwd, timeout: float = 120):
    return subprocess.run([sys.executable, "-m", "pengu.cli.main", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env={"PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"})


def test_damaged_or_unexciting_logs_give_one_line_not_a_fit(logs, tmp_path):
    from pengu.protocol import generated as g
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.session import ServoPlant, host_script, run_session, write_log

    src = logs["nominal"]
    data = src.read_bytes()
    (tmp_path / "cut.plog").write_bytes(data[: len(data) * 2 // 3 + 7])
    t0 = LogReader(src).header["started_unix_s"]
    _rewrite(src, tmp_path / "gap.plog", lambda r: not (r.kind == Kind.RX and 2.0 < r.host_time_s - t0 < 2.3))
    rx, tx = run_session(ServoPlant(seed=1), host_script([(0.1, g.Stand())], end_s=2.5), 2.5)
    write_log(tmp_path / "still.plog", rx, tx)
    rx, tx = run_session(ServoPlant(seed=1), host_script([(0.1, g.Stand())], end_s=2.5, rate_hz=50), 2.5)
    write_log(tmp_path / "slow.plog", rx, tx)
    cases = {"cut.plog": "truncated log", "gap.plog": "frames missing", "still.plog": "no excitation",
             "slow.plog": "every 20 ms; a fit needs every control tick's goal (10 ms"}
    with pytest.raises(LogFormatError, match="truncated"):
        load_log(tmp_path / "cut.plog")
    with pytest.raises(LogFormatError, match="frames missing"):
        load_log(tmp_path / "gap.plog")
    for name, says in cases.items():
        res = pengu("sim", "fit", name, "--out", "p.json", cwd=tmp_path)
        lines = res.stderr.strip().splitlines()
        assert res.returncode != 0 and len(lines) == 1 and lines[0].startswith("error: "), res.stderr
        assert says in lines[0] and name in lines[0], lines[0]
        assert not (tmp_path / "p.json").exists()
    res = pengu("sim", "replay", "gap.plog", "--fixed-base", cwd=tmp_path)
    assert res.returncode != 0 and "frames missing" in res.stderr and len(res.stderr.strip().splitlines()) == 1


def test_params_file_out_of_bounds_is_one_line(logs, tmp_path):
    import json

    f = tmp_path / "p.json"
    d = logs["nominal_params"].to_dict()
    d["servo"]["hip_l"]["kp"] = 500.0
    f.write_text(json.dumps(d))
    res = pengu("sim", "replay", str(logs["nominal"]), "--fixed-base", "--params", "p.json", cwd=tmp_path)
    line = res.stderr.strip()
    assert res.returncode != 0 and line.startswith("error: ") and "kp of hip_l = 500" in line \
        and "[5, 60]" in line, line


def test_conditioning_names_what_the_logs_cannot_tell_apart():
    from pengu_sim.sysid.fit import ILL_CONDITION, conditioning

    rng = np.random.default_rng(0)
    J = rng.normal(size=(200, 3))
    names = ["kp", "damping", "armature"]
    cond, weak = conditioning(J, np.ones(3), names)
    assert cond < ILL_CONDITION and weak == []
    J[:, 2] = 2.0 * J[:, 1] + 1e-9 * rng.normal(size=200)     # armature moves the traces as damping does
    cond, weak = conditioning(J, np.ones(3), names)
    assert cond > ILL_CONDITION and set(weak) == {"damping", "armature"}
    J[:, 2] = 0.0                                              # a parameter the logs do not see at all
    cond, weak = conditioning(J, np.ones(3), names)
    assert cond == float("inf") and weak == ["armature"]


def test_replay_on_the_floor_follows_a_walking_log(tmp_path):
    """Free base: the replay starts from the logged joints settled on the floor (the base's
    position is not in the telemetry), so it is not bit-exact; it must stay within 1°."""
    from pengu import _shim
    from pengu.protocol import generated as g
    from pengu_sim.model import NEUTRAL_GOALS_RAD
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.replay import replay
    from pengu_sim.sysid.session import ServoPlant, host_script, run_session, write_log

    gait = dict(_shim.DEFAULT_GAIT)
    gait["gait"] = g.Gait(gait["gait"])
    cmds = [(0.1, g.SetGait(**gait)), (0.12, g.Start()), (4.0, g.Stop())]
    plant = ServoPlant(fixed_base=False, seed=4, initial_pos_rad=NEUTRAL_GOALS_RAD)
    rx, tx = run_session(plant, host_script(cmds, end_s=5.0), 5.0)
    write_log(tmp_path / "walk.plog", rx, tx)
    lg = load_log(tmp_path / "walk.plog")
    assert "WALKING" in set(lg.state)
    rep = replay(lg, fixed_base=False, seed=9)
    assert rep["frames_compared"] == rep["frames_in_log"]
    assert rep["joints"]["leg_l"]["pos_range_deg"] > 30
    for j, v in rep["joints"].items():
        assert v["pos_rms_err_deg"] < 1.0, (j, v)
    # on a stand the same log's cranks would not move the torso: on the floor they rock it
    assert rep["_traces"]["roll"].std() > np.radians(0.5)


def test_fit_torque_limit_where_the_cranks_saturate(tmp_path):
    """--torque-limit: the cranks saturate at the 2 Hz step, so a shared limit is seen.
    (Its interval is not held to the truth: a saturated current reads the same quantised
    value frame after frame, a bias rather than noise; docs/sim-to-real.md.)"""
    optional("scipy", "mujoco.sysid's least squares (the sysid extra: pip install -e '.[sysid]')")
    from pengu_sim.sysid.fit import fit_servo
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.servo import ServoParams

    truth = _make_log(tmp_path / "weak.plog", seed=6, torque_limit_nm=3.5)
    lg = load_log(tmp_path / "weak.plog")
    assert np.abs(lg.current_a[:, 3]).max() == pytest.approx(3.5 / 1.7826, abs=0.003)   # saturated
    res = fit_servo([lg], torque_limit=True)
    est = {row["name"]: row["estimate"] for row in res["parameters"]}
    assert est["torque_limit_nm"] == pytest.approx(3.5, rel=0.01)
    assert est["kp"] == pytest.approx(truth.kp[0], rel=0.01)
    p = res["params"]
    assert isinstance(p, ServoParams) and np.allclose(p.torque_limit_nm, est["torque_limit_nm"])


def test_outputs_are_written_all_or_nothing(tmp_path, monkeypatch):
    """A parameter file or a synthetic log that fails while being written leaves the
    file that was there, and no temporary one."""
    from pengu.errors import PenguError
    from pengu_sim.sysid.servo import ServoParams, build_servo_model
    from pengu_sim.sysid.session import write_log

    params = ServoParams.from_model(build_servo_model("C6"))
    out = tmp_path / "servo.json"
    out.write_text("old\n")
    monkeypatch.setattr(ServoParams, "to_dict", lambda self: {"bad": object()})   # json.dumps fails
    with pytest.raises(TypeError):
        params.save(out)
    monkeypatch.undo()
    assert out.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["servo.json"]
    params.save(out)
    assert ServoParams.load(out).to_dict() == params.to_dict()

    log = tmp_path / "s.plog"
    log.write_bytes(b"old")

    class Boom(bytes):
        def __len__(self):
            raise OSError(28, "No space left on device")

    with pytest.raises((OSError, PenguError)):
        write_log(log, [(0.0, b"\x01\x00\x00")], [(0.0, Boom(b"x"))])
    assert log.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.plog", "servo.json"]


def test_a_sysid_profile_log_carries_velocity_and_the_servo_goals_and_replays_as_the_default(logs, tmp_path):
    """SITL logging with the SYSID telemetry profile (`telemetry log --profile sysid`): Present
    Velocity from the model's joint velocity sensors, the goals as written to the servos, the tick
    clock; the same session's replay is unchanged by the extra frames."""
    from pengu.telemetry.export import load
    from pengu_sim.model import NEUTRAL_GOALS_RAD
    from pengu_sim.sysid.excite import stand_program
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.replay import replay
    from pengu_sim.sysid.servo import ServoParams, build_servo_model
    from pengu_sim.sysid.session import ServoPlant, host_script, run_session, write_log

    cmds, dur = stand_program(step_s=1.0)
    plant = ServoPlant(ServoParams.from_model(build_servo_model()), seed=5, initial_pos_rad=NEUTRAL_GOALS_RAD)
    rx, tx = run_session(plant, host_script(cmds, end_s=dur, profile="sysid"), dur)
    path = tmp_path / "sysid.plog"
    write_log(path, rx, tx, profile="sysid")
    cols, meta = load(path)
    assert meta["header"]["telemetry_profile"] == "sysid"
    assert meta["sysid_frames"] == meta["telemetry_frames"] and meta["lost_frames"] == 0
    assert np.all(np.diff(cols["tick"]) == 1) and np.all(np.diff(cols["tick_us"]) == 10_000)
    on = cols["torque_mask"] == 31
    t = cols["fw_time_s"]
    for j in ("torso_roll", "hip_l", "hip_r", "leg_l", "leg_r"):
        assert np.allclose(cols[f"servo_goal_{j}_rad"][on], cols[f"goal_{j}_rad"][on], atol=1e-6)
        # Present Velocity against the central difference of the present position (4096 ticks, 10 ms)
        vel, pos = cols[f"vel_{j}_rad_s"], cols[f"pos_{j}_rad"]
        diff = (pos[2:] - pos[:-2]) / (t[2:] - t[:-2])
        moving = on[1:-1]
        assert np.sqrt(np.mean((vel[1:-1][moving] - diff[moving]) ** 2)) < 0.35 * np.sqrt(np.mean(diff[moving] ** 2))
    assert np.ptp(cols["vel_leg_l_rad_s"][on]) > 2.0
    a = replay(load_log(logs["nominal"]), fixed_base=True, seed=7)
    b = replay(load_log(path), fixed_base=True, seed=7)
    assert a["joints"] == b["joints"]
