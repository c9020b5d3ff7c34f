"""protocol/robot.toml is the one source of the robot constants.

- the loader refuses bad files, naming the key, the value and what is allowed;
- a change to robot.toml without `pengu protocol gen` makes `pengu protocol
  check` name exactly the files generated from it (C++ header, Python module,
  MJCF) and not the schema's;
- the generated C++ (through the shim), Python and MJCF carry the same values;
- no hand copy of a constant comes back in host/, sim/ or firmware/ (a scan,
  shown to catch a planted copy).

Mutations happen in temporary copies, never in the real tree.
"""
from __future__ import annotations

import re
import struct
from pathlib import Path

import pytest
from click.testing import CliRunner

from pengu import constants as C
from pengu.cli.main import cli
from pengu.protocol import codegen
from pengu.protocol import robot_codegen as rcg
from pengu.protocol import xm430_codegen as xcg
from pengu.protocol.robot import ROBOT_PATH, RobotConstantsError, load_robot, parse_robot
from pengu.protocol.schema import REPO_ROOT, load_schema
from protocol_testlib import copy_protocol_tree, run_protocol
from repo_files import code_sources, python_code

SCHEMA = load_schema()
ROBOT_TEXT = ROBOT_PATH.read_text(encoding="utf-8")
SCHEMA_FILES = [codegen.CPP_HEADER, codegen.PY_TABLE, codegen.README, codegen.VECTORS, codegen.BAD_VECTORS]
ROBOT_FILES = [rcg.CPP_HEADER, rcg.PY_MODULE, rcg.MJCF]
XM430_FILES = [xcg.CPP_HEADER, xcg.PY_MODULE]


def f32(v: float) -> float:
    return struct.unpack("<f", struct.pack("<f", v))[0]


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    return copy_protocol_tree(tmp_path, [*SCHEMA_FILES, *ROBOT_FILES, *XM430_FILES])


run = run_protocol


# ---------------------------------------------------------------- the loader


def test_the_real_file_loads():
    rc = load_robot(SCHEMA)
    assert [j.name for j in rc.joints] == [n.lower() for n, _ in sorted(SCHEMA.enum("Joint").values, key=lambda v: v[1])]


BAD = [
    # (what is replaced, by what, a piece of the error)
    ("[joints.hip_l]\nservo_id = 2", "[joints.hip_x]\nservo_id = 2", "must be enum Joint's"),
    ("[joints.leg_r]\nservo_id = 5\nmin_rad = -2.5\nmax_rad = 2.5\n", "", "must be enum Joint's"),
    ("min_rad = -0.5 ", "min_rad = 0.6 ", "min_rad 0.6 must be below max_rad 0.5"),
    ("servo_id = 3", "servo_id = 2", "already another joint's servo"),
    ("servo_id = 4", "servo_id = 253", "must be an integer in [0, 252]"),
    ("freq_hz = 1.6", "freq_hz = 3.0", "outside the schema's set_gait.freq_hz range [0.2, 2.5]"),
    ("vel_limit_deg_s = 354.0", "vel_limit_deg_s = 360.0", "set_limits.vel_limit_rad_s range"),
    ("servo_id = 4\nmin_rad = -2.5", "servo_id = 4\nmin_rad = -0.5", "leave leg range"),
    ("-80 .. +97 deg\nmax_rad = 1.7", "-80 .. +97 deg\nmax_rad = 0.6", "leave hip range"),
    ('gait = "U"', 'gait = "X"', "not a value of enum Gait (U, R)"),
    ("rate_hz = 100", "rate_hz = 50", "below the schema's largest telemetry rate"),
    ("rate_hz = 100", "rate_hz = 100.0", "must be an integer"),
    ("ramp_s = 2.0", "ramp_s = 2.0\nramp_time = 1.0", "unknown key"),
    ("ki_per_s = 0.3", "ki_per_s = -0.3", "must be > 0"),
    ("[sim_trial]\nramp_s = 1.0", "", "[sim_trial]: missing section"),
    ("watchdog_s = 1.0", "watchdog_s = nan", "must be a finite number"),
    ("hip_vertical_deg = 30.0", "hip_vertical_deg = 120.0", "must lie inside the hips' range"),
    ("[model]\nhip_vertical_deg = 30.0", "", "[model]: missing section"),
]


@pytest.mark.parametrize("old,new,error", BAD, ids=[b[2][:30] for b in BAD])
def test_the_loader_refuses(old, new, error):
    assert old in ROBOT_TEXT, old
    with pytest.raises(RobotConstantsError) as exc:
        parse_robot(ROBOT_TEXT.replace(old, new, 1), SCHEMA)
    assert error in str(exc.value)
    assert str(exc.value).startswith("robot.toml: ")


# ---------------------------------------------------------------- staleness


def test_a_constant_changed_without_regeneration_is_stale(tree):
    p = tree / "protocol" / "robot.toml"
    old = "[joints.hip_r]\nservo_id = 3\nmin_rad = -1.4\nmax_rad = 1.7\n"
    assert old in ROBOT_TEXT
    p.write_text(ROBOT_TEXT.replace(old, old.replace("1.7", "1.75")), encoding="utf-8")
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0
    stale = {line.split(": ", 1)[1] for line in r.output.splitlines() if line.startswith("stale:")}
    assert stale == set(ROBOT_FILES)  # not the schema's files: the wire does not change
    assert run("gen", "--root", str(tree)).exit_code == 0
    assert run("check", "--root", str(tree)).exit_code == 0
    assert "{-1.4f, 1.75f},  // hip_r" in (tree / rcg.CPP_HEADER).read_text(encoding="utf-8")
    assert 'joint="hip_r" ctrlrange="-1.4 1.75"' in (tree / rcg.MJCF).read_text(encoding="utf-8")
    assert 'joint="hip_l" ctrlrange="-1.4 1.7"' in (tree / rcg.MJCF).read_text(encoding="utf-8")
    assert "JOINT_MAX_RAD: tuple[float, ...] = (0.5, 1.7, 1.75, 2.5, 2.5)" in \
        (tree / rcg.PY_MODULE).read_text(encoding="utf-8")


def test_the_hip_zero_is_generated_into_the_mjcf_and_the_constants(tree):
    """[model] hip_vertical_deg is the hips' MJCF ref (6 decimals) and pengu.constants.HIP_VERTICAL_RAD;
    a hand-edited ref is stale."""
    p = tree / "protocol" / "robot.toml"
    p.write_text(ROBOT_TEXT.replace("hip_vertical_deg = 30.0", "hip_vertical_deg = 25.0"), encoding="utf-8")
    assert run("check", "--root", str(tree)).exit_code != 0
    assert run("gen", "--root", str(tree)).exit_code == 0
    mjcf = (tree / rcg.MJCF).read_text(encoding="utf-8")
    assert mjcf.count('ref="0.436332"') == 2 and 'ref="0.523599"' not in mjcf
    assert "HIP_VERTICAL_RAD = 0.4363323129985824" in (tree / rcg.PY_MODULE).read_text(encoding="utf-8")
    (tree / rcg.MJCF).write_text(mjcf.replace('ref="0.436332"', 'ref="0.44"', 1), encoding="utf-8")
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0 and f"stale: {rcg.MJCF}" in r.output


def test_an_mjcf_without_a_servo_actuator_is_stale(tree):
    p = tree / rcg.MJCF
    text = p.read_text(encoding="utf-8")
    line = next(ln for ln in text.splitlines(keepends=True) if 'joint="leg_r" ctrlrange=' in ln)
    p.write_text(text.replace(line, ""), encoding="utf-8")
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0 and f"stale: {rcg.MJCF}" in r.output


def test_an_mjcf_without_the_do_not_edit_mark_is_stale(tree):
    p = tree / rcg.MJCF
    p.write_text(p.read_text(encoding="utf-8").replace(rcg.MJCF_MARK, "ranges"), encoding="utf-8")
    r = run("check", "--root", str(tree))
    assert r.exit_code != 0 and f"stale: {rcg.MJCF}" in r.output


def test_a_bad_robot_file_is_a_clear_error(tree):
    p = tree / "protocol" / "robot.toml"
    p.write_text(ROBOT_TEXT.replace("freq_hz = 1.6", "freq_hz = 3.0"), encoding="utf-8")
    r = CliRunner().invoke(cli, ["protocol", "check", "--root", str(tree)])
    assert r.exit_code != 0
    assert "[default_gait].freq_hz: 3.0 (3 Hz) is outside the schema's set_gait.freq_hz range [0.2, 2.5] Hz" in r.output


# ---------------------------------------------------------------- one value everywhere


def test_the_firmware_has_the_same_values(shim):
    """The C++ constants (through the shim) are the Python ones, rounded to float."""
    assert shim.JOINT_NAMES == C.JOINTS and shim.NUM_JOINTS == C.N_JOINTS
    assert shim.JOINT_MIN_RAD == tuple(f32(v) for v in C.JOINT_MIN_RAD)
    assert shim.JOINT_MAX_RAD == tuple(f32(v) for v in C.JOINT_MAX_RAD)
    assert shim.CONTROL_RATE_HZ == C.CONTROL_RATE_HZ and shim.STAND_UP_S == f32(C.STAND_UP_S)
    assert shim.DEFAULT_GAIT["gait"] == C.GAIT_CODES[C.DEFAULT_GAIT]
    for k, v in C.DEFAULT_GAIT_SI.items():
        assert shim.DEFAULT_GAIT[k] == pytest.approx(f32(v), rel=2e-7), k
    assert shim.DEFAULT_VEL_LIMIT_RAD_S == pytest.approx(f32(C.DEFAULT_VEL_LIMIT_RAD_S), rel=2e-7)
    assert shim.DEFAULT_FALL_ANGLE_RAD == pytest.approx(f32(C.DEFAULT_FALL_ANGLE_RAD), rel=2e-7)
    assert shim.DEFAULT_WATCHDOG_S == f32(C.DEFAULT_WATCHDOG_S)


def test_the_simulated_servos_have_the_joint_ranges():
    from pengu_sim.model import ACTUATORS, JOINTS, build_model

    model = build_model("C6", 0.5)
    assert JOINTS == C.JOINTS
    for i, (act, j) in enumerate(zip(ACTUATORS, C.JOINTS)):
        a = model.actuator(act)
        assert model.joint(int(model.actuator_trnid[a.id, 0])).name == j
        assert tuple(model.actuator_ctrlrange[a.id]) == (C.JOINT_MIN_RAD[i], C.JOINT_MAX_RAD[i]), j


# ---------------------------------------------------------------- no hand copies

JOINT_SEQ = re.compile(r"""["']torso_roll["'],\s*["']hip_l["'],\s*["']hip_r["'],\s*["']leg_l["'],\s*["']leg_r["']""")
#: Names that once held a hand copy, assigned a literal (not an import or a reference).
PY_COPY = re.compile(
    r"^\s*(JOINTS|N_JOINTS|GAIT_CODES|VEL_LIMIT_DEG_S|VEL_LIMIT_RAD_S|TORSO_AMP_DEG|TORSO_PHASE_DEG|RAMP_S|"
    r"DEFAULT_IDS|IDS|CONTROL_RATE_HZ|STAND_UP_S)\s*(:[^=]*)?=\s*[-({\d]", re.M)
PY_SNIPPETS = [re.compile(p, re.M) for p in (r"radians\(354", r"default=354", r"default=1\.6\b", r"_shim\.STAND_UP_S\s*\)\s*$",
                                        r"except \(ImportError, AttributeError\):\s*\n\s*return 1(00)?\.0")]
CPP_COPY = re.compile(r"(kJointRange\[[^\]]*\]\s*=(?!=)|kDefaultGait\s*=\s*\{[^}]*\d\.\d|kControlRateHz\s*=(?!=)|"
                      r"kStandUpS\s*=(?!=)|kDefaultVelLimitRadS\s*=(?!=)|float ki_per_s\s*=\s*\d)")
GENERATED_FILES = {REPO_ROOT / rcg.CPP_HEADER, REPO_ROOT / rcg.PY_MODULE}
#: the one home of the study's constants (mass, configurations, COM ratios)
STUDY_HOME = REPO_ROOT / "host" / "pengu" / "study.py"
_CFG = r"""["']C[1-6]["']"""
#: Values of a robot or study constant, written as a literal in code (comments and prose strings
#: are not code: ``repo_files.python_code``). Each names its one home.
LITERAL_COPIES = {
    "the total mass 2.29 kg (pengu.study.TOTAL_MASS_KG)": re.compile(r"(?<![\w.])2\.29(?!\d)"),
    "a configuration's gait (pengu.study.CONFIGURATIONS)": re.compile(_CFG + r"""\s*[:,]\s*["'][UR]["']"""),
    "a configuration's COM ratio (pengu.study.CONFIG_COM_RATIO)": re.compile(
        _CFG + r"""\s*[:,]\s*(["'][UR]["']\s*,\s*)?1\.(05|2|20|31)\b"""),
    "a COM ratio as a key (pengu.study.COM_RATIOS)": re.compile(r"[{,]\s*1\.(05|2|20|31)\s*:"),
    "the COM ratios (pengu.study.COM_RATIOS)": re.compile(r"(?<![\w.])1\.05\b.*(?<![\w.])1\.20?\b.*(?<![\w.])1\.31\b"),
    "the default gait (pengu.constants.DEFAULT_FREQ_HZ, DEFAULT_HIP_PHASE_DEG, ...)": re.compile(
        r"(?<![\w.])1\.60?\b.*(?<![\w.])240(\.0)?\b"),
}


def hand_copies(path: Path, text: str) -> list[str]:
    """The hand copies of a robot constant in one source file ("" when none)."""
    found = []
    if JOINT_SEQ.search(text):
        found.append("the joint names, in order")
    if path.suffix == ".py":
        found += [f"{m.group(1)} = …" for m in PY_COPY.finditer(text)]
        found += [p.pattern for p in PY_SNIPPETS if p.search(text)]
        if path != STUDY_HOME:
            code = python_code(text)
            found += [name for name, p in LITERAL_COPIES.items() if p.search(code)]
    elif path.suffix in (".h", ".cpp"):
        found += [m.group(1) for m in CPP_COPY.finditer(text)]
    return found


def test_no_hand_copy_of_a_robot_constant():
    bad = {str(p.relative_to(REPO_ROOT)): c for p in code_sources(GENERATED_FILES) if (c := hand_copies(p, p.read_text(encoding="utf-8")))}
    assert not bad, f"hand copies of robot constants (import pengu.constants / robot_gen.h instead): {bad}"


@pytest.mark.parametrize("name,text", [
    ("plant.py", 'N_JOINTS = 5\n'),
    ("x.py", 'JOINTS = ("torso_roll", "hip_l", "hip_r", "leg_l", "leg_r")\n'),
    ("metrics.py", "VEL_LIMIT_DEG_S = 354.0   # XM430\n"),
    ("plant.py", "LIMIT = math.radians(354.0)\n"),
    ("configs.py", 'GAIT_CODES = {"U": 0, "R": 1}\n'),
    ("runner.py", "def _stand_up_s():\n    try:\n        pass\n    except (ImportError, AttributeError):\n        return 1.0\n"),
    ("config.h", "constexpr JointRange kJointRange[kNumJoints] = {{-0.5f, 0.5f}};\n"),
    ("gait.h", "constexpr GaitParams kDefaultGait = {kGaitU, 1.60f, 240.0f * kDegToRad};\n"),
    ("torso.h", "struct TorsoGains { float ki_per_s = 0.3f; };\n"),
])
def test_the_scan_finds_a_planted_copy(name, text):
    assert hand_copies(Path(name), text)


#: one planted copy of every literal LITERAL_COPIES knows, as the old copies were written
PLANTED_LITERALS = [
    ("massmodel.py", "TOTAL_MASS_KG = 2.29  # docs/DESIGN.md\n"),
    ("trial.py", "cot = p / (2.29 * 9.81 * v)\n"),
    ("configs.py", 'CONFIGS = {"C1": Config("C1", "U", 1.05)}\n'),
    ("configs.py", '    "C6": Config("C6", "R", 1.31),\n'),
    ("massmodel.py", 'CONFIG_GAIT = {"C1": "U", "C4": "R"}\n'),
    ("fake.py", 'COM_RATIO = {"C1": 1.05, "C2": 1.20}\n'),
    ("mocap_export.py", 'by_ratio = {1.05: "C1", 1.20: "C2", 1.31: "C3"}\n'),
    ("figures.py", 'COM_COLOURS = {1.05: "#1b9e77"}\n'),
    ("massmodel.py", "RATIOS = (1.05, 1.20, 1.31)\n"),
    ("warp_bench.py", 'WALKER_C6 = ("C6", 0.1, 1.60, 240.0, 70.0, 12.0, 30.0)\n'),
    ("make_sim_trials.py", "GAIT = dict(f_hz=1.6, hip_phase_deg=240.0, leg_amp_deg=70.0)\n"),
]


@pytest.mark.parametrize("name,text", PLANTED_LITERALS)
def test_the_scan_finds_a_planted_literal(name, text):
    assert hand_copies(Path(name), text), text


def test_every_literal_rule_is_fed_a_planted_copy():
    fed = {rule for name, text in PLANTED_LITERALS for rule in hand_copies(Path(name), text)}
    assert set(LITERAL_COPIES) <= fed, set(LITERAL_COPIES) - fed


def test_the_literal_scan_passes_prose_and_other_numbers():
    ok = ('"""m = 2.29 kg, configurations C1 (U, 1.05) .. C6 (R, 1.31)."""\n'
          "x = 2.295 + 12.29  # the mass is 2.29 kg\n"
          'help = "a COM ratio (1.05/1.20/1.31)"\nscale = 1.05 * y\nf = 1.6\n')
    assert hand_copies(Path("analysis.py"), ok) == []
    assert hand_copies(STUDY_HOME, 'TOTAL_MASS_KG = 2.29\nCONFIGURATIONS = {"C1": ("U", 1.05)}\n') == []


def test_the_scan_passes_imports_and_references():
    ok = ("from pengu.constants import JOINTS, N_JOINTS\nRAMP_S = constants.SIM_TRIAL_RAMP_S\n"
          "from pengu.constants import DEFAULT_VEL_LIMIT_DEG_S as VEL_LIMIT_DEG_S\n")
    assert hand_copies(Path("runner.py"), ok) == []
    assert hand_copies(Path("gait.h"), "constexpr GaitParams kDefaultGait = {kDefaultGaitCode, kDefaultFreqHz};\n") == []
