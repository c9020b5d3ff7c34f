"""`pengu sim replay LOG --mocap TRIAL`: the replay's body path against a motion-capture trial."""
from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner



@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    """A SITL walking log (the default gait, C6, mu 0.1) and the motion-capture trial of the same
    walk: the session's own body poses as virtual markers, from 2 s to 6 s of firmware time."""
    from pengu import _shim
    from pengu.analysis.io import MocapTrial, write_mocap_c3d
    from pengu.protocol import generated as g
    from pengu_sim.mocap_export import markers_from_qpos
    from pengu_sim.model import NEUTRAL_GOALS_RAD
    from pengu_sim.sysid.session import ServoPlant, host_script, run_session, write_log

    d = tmp_path_factory.mktemp("walk")
    gait = dict(_shim.DEFAULT_GAIT)
    gait["gait"] = g.Gait(gait["gait"])
    cmds = [(0.1, g.SetGait(**gait)), (0.12, g.Start()), (7.0, g.Stop())]
    plant = ServoPlant(fixed_base=False, seed=4, initial_pos_rad=NEUTRAL_GOALS_RAD, record_poses=True)
    rx, tx = run_session(plant, host_script(cmds, end_s=7.5), 7.5)
    write_log(d / "walk.plog", rx, tx)
    t = np.asarray(plant.poses_t)
    sel = (t >= 2.0 - 1e-9) & (t <= 6.0 + 1e-9)
    labels, xyz, _, _ = markers_from_qpos(plant.model, "C6", np.asarray(plant.poses)[sel])
    meta = {"config": "C6", "fw_t0_s": f"{t[sel][0]:.4f}"}
    write_mocap_c3d(d / "walk.c3d", MocapTrial(t[sel] - t[sel][0], labels, xyz, str(d / "walk.c3d"), meta))
    return d


def _trial_from_replay(walk, seed, name):
    """A trial made of a replay's own poses (2-6 s): what the replay must reproduce exactly."""
    from pengu.analysis.io import MocapTrial, write_mocap_c3d
    from pengu_sim.mocap_export import markers_from_qpos
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.replay import simulate_log

    _, plant = simulate_log(load_log(walk / "walk.plog"), None, config="C6", mu=0.1, seed=seed, record_poses=True)
    t = plant.fw_t0_s + np.asarray(plant.poses_t)
    sel = (t >= 2.0 - 1e-9) & (t <= 6.0 + 1e-9)
    labels, xyz, _, _ = markers_from_qpos(plant.model, "C6", np.asarray(plant.poses)[sel])
    path = walk / name
    write_mocap_c3d(path, MocapTrial(t[sel] - t[sel][0], labels, xyz, str(path), {"config": "C6"}))
    return str(path), float(t[sel][0])


def test_replay_against_its_own_path_is_exact_and_alignment_matters(walk):
    """The comparison itself: a trial made of the replay's own poses comes back exactly (same seed,
    the replay is deterministic), and the same trial placed 0.1 s off does not."""
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.replay import replay

    c3d, t0 = _trial_from_replay(walk, 9, "own.c3d")
    m = replay(load_log(walk / "walk.plog"), seed=9, mocap=c3d, mocap_t0_s=t0)["mocap"]
    # (the C3D keeps the markers as float32: 0.3 m to about 3e-8 m)
    assert m["frames"] == 401 and m["com_path_rms_err_m"] < 1e-6
    for key in ("fwd_speed_m_s", "foot_sideways_speed_m_s", "com_lateral_amp_m"):
        assert m[key]["ratio"] == pytest.approx(1.0, abs=1e-5), key
    off = replay(load_log(walk / "walk.plog"), seed=9, mocap=c3d, mocap_t0_s=t0 + 0.1)["mocap"]
    assert off["com_path_rms_err_m"] > 1e-3


def test_replay_against_the_trial_of_the_logged_walk(walk):
    """Against the walk the log was recorded from: the replay starts from a settled pose (the base's
    place is not in the telemetry), and the rocking biped amplifies that: measured, forward speed
    0.092 against 0.072 m/s (ratio 1.28) and the COM paths 28 mm apart (RMS) over the 4 s. The report
    says so; this pins that the comparison runs on the right window and stays in that range."""
    from pengu_sim.sysid.logdata import load_log
    from pengu_sim.sysid.replay import replay

    m = replay(load_log(walk / "walk.plog"), seed=9, mocap=str(walk / "walk.c3d"))["mocap"]
    assert m["frames"] == 401 and m["t0_s"] == pytest.approx(2.0, abs=0.011)
    assert m["fwd_speed_m_s"]["trial"] > 0.05 and 0.7 < m["fwd_speed_m_s"]["ratio"] < 1.5, m
    assert m["com_path_rms_err_m"] < 0.06, m


def test_cli_prints_the_mocap_comparison_and_refuses_what_it_cannot_align(walk, tmp_path):
    from pengu.analysis.io import read_mocap, write_mocap_c3d
    from pengu.cli.main import cli as main

    log, c3d = str(walk / "walk.plog"), str(walk / "walk.c3d")
    png = tmp_path / "replay.png"
    res = CliRunner().invoke(main, ["sim", "replay", log, "--mocap", c3d, "--json", "--plot", str(png)])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert out["mocap"]["frames"] == 401 and "_paths" not in out["mocap"]     # the paths are the plot's only
    import matplotlib.image as mpimg

    img = mpimg.imread(png)          # the joints, torso roll and pitch, and the COM panel below them
    assert img.shape[0] > 1.1 * img.shape[1] and img.shape[0] > 1500, img.shape
    res = CliRunner().invoke(main, ["sim", "replay", log, "--mocap", c3d, "--mocap-t0", "5.0"])
    assert res.exit_code == 2 and "the trial must lie inside the log" in res.output
    m = read_mocap(c3d)
    m.meta = {"config": "C6"}
    bare = tmp_path / "nosync.c3d"
    write_mocap_c3d(bare, m)
    res = CliRunner().invoke(main, ["sim", "replay", log, "--mocap", str(bare)])
    assert res.exit_code == 2 and "give --mocap-t0" in res.output
    res = CliRunner().invoke(main, ["sim", "replay", log, "--mocap", c3d, "--fixed-base"])
    assert res.exit_code == 2 and "not with --fixed-base" in res.output
