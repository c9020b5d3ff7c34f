"""`pengu sim …` with bad input: one line on stderr naming the bad value and
what is allowed, the exit code of pengu.errors (the README's table), no
traceback; and the library raises the same tree (InvalidValue stays a
ValueError for callers that catch that)."""
from __future__ import annotations

import subprocess
import sys

import pytest

from pengu.errors import InvalidValue, SimError

BAD = InvalidValue.exit_code


def pengu(*args: str, cwd) -> subprocess.CompletedProcess:
    """The real command in a child process: its exit status and its stderr as a user sees them."""
    return subprocess.run([sys.executable, "-m", "pengu.cli.main", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120, env={"PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"})


@pytest.mark.parametrize("args, says", [
    (["sim", "run", "--config", "C9"], ["'C9'", "C1, C2, C3, C4, C5, C6"]),
    (["sim", "run", "--mu", "5"], ["--mu 5", "0.01..2"]),
    (["sim", "run", "--mu", "-0.5"], ["--mu -0.5", "0.01..2"]),
    (["sim", "sweep", "--preset", "smoke", "--out", "o", "--criteria", "velocity_reading=steps"],
     ["velocity_reading=steps", "peak_to_peak, literal, hips_only, simulated, firmware"]),
    (["sim", "sweep", "--preset", "smoke", "--out", "o", "--criteria", "warmup_s=99"],
     ["warmup_s=99", "outside 0..13"]),
    (["sim", "sweep", "--preset", "huge", "--out", "o"], ["'huge'", "'smoke', 'quick', 'slice', 'paper'"]),
    (["sim", "serve", "--plant", "mujoco", "--speed", "-1"], ["--speed", "-1"]),
], ids=lambda a: " ".join(a[1:]) if isinstance(a, list) and a and a[0] == "sim" else None)
def test_sim_bad_input_is_one_line_and_exit_2(tmp_path, args, says):
    res = pengu(*args, cwd=tmp_path)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == BAD, (res.returncode, res.stderr)
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    for text in says:
        assert text in lines[0], (text, lines[0])
    assert not (tmp_path / "o").exists(), "a refused sweep must not create its folder"


@pytest.mark.parametrize("args, says", [
    (["sim", "sweep", "--out", "empty", "--status"], "empty: no sweep here"),
    (["sim", "report", "empty"], "empty: no _manifest.json; not a sweep folder"),
    (["sim", "merge", "empty", "--out", "merged"], "empty: no _manifest.json; not a sweep folder"),
], ids=lambda a: " ".join(a[1:3]) if isinstance(a, list) else None)
def test_a_folder_that_is_no_sweep_is_bad_input(tmp_path, args, says):
    (tmp_path / "empty").mkdir()
    res = pengu(*args, cwd=tmp_path)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == BAD and len(lines) == 1 and says in lines[0], (res.returncode, res.stderr)
    assert not (tmp_path / "merged").exists()


def test_library_bad_values_raise_invalid_value():
    from pengu_sim.bno055 import Bno055
    from pengu_sim.configs import Config, get_config
    from pengu_sim.runner import Criteria
    from pengu_sim.sitl.plant import make_plant

    cases = [
        (lambda: get_config("C0"), "C1, C2, C3, C4, C5, C6"),
        (lambda: Config("C7", "X", 1.2), "'X': one of U, R"),
        (lambda: Config("C7", "U", 2.0), "com_ratio 2.0 outside 1.0..1.5"),
        (lambda: Criteria(velocity_reading="feet"), "'feet': one of"),
        (lambda: Criteria(imu="perfect"), "'perfect': one of bno055, ideal"),
        (lambda: Criteria(warmup_s=-1.0), "warmup_s -1.0 outside 0..13"),
        (lambda: Bno055(output_rate_hz=0.0), "output_rate_hz 0.0 outside 1..1000"),
        (lambda: make_plant("ghost", "C6", 0.1), "'ghost': one of kinematic, mujoco, emulated"),
    ]
    for make, says in cases:
        with pytest.raises(InvalidValue, match=None) as exc:
            make()
        assert isinstance(exc.value, ValueError)
        assert says in str(exc.value), (says, str(exc.value))


def test_export_of_a_fallen_rollout_is_a_sim_error(tmp_path):
    """A rollout that fell before the metric window has nothing to export: SimError, exit 1."""
    import numpy as np

    from pengu_sim.mocap_export import export_trial

    rows = {"trace": {"t_s": [np.arange(0, 1.0, 0.01)], "k_end": [1]}, "fall_time_s": [0.01]}
    with pytest.raises(SimError, match="fell at 0.01 s: nothing to export"):
        export_trial("C6", 0.1, tmp_path / "m.c3d", None, f_hz=1.6, hip_phase_deg=240, leg_amp_deg=70,
                     hip_amp_deg=12, hip_offset_deg=30, rows=rows, model=object())
    assert SimError.exit_code == 1
