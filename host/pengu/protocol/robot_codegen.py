"""The robot constants (protocol/robot.toml) -> C++ header, Python module, MJCF ctrlrange and hip ref.

Called by :func:`pengu.protocol.codegen.generate`, so ``pengu protocol gen``
writes these files and ``pengu protocol check`` names each one that is stale,
exactly like the wire code. Deterministic: the same inputs give the same bytes.

Generated:
    firmware/include/pengu/robot_gen.h   constexpr constants of the firmware core
    host/pengu/constants.py              the same for the host and the simulation
    sim/pengu_sim/model/pengu.xml        only each servo actuator's ctrlrange = the joint range, and
                                         the hips' ref = [model] hip_vertical_deg (6 decimals)

A degree value is emitted to C++ as ``value_f * kDegToRad`` (float arithmetic,
as the firmware always computed it) and to Python as ``math.radians(value)``
written out as a literal, so no number changes by going through the generator.
"""
from __future__ import annotations

import math
import re

from pengu.errors import StaleMjcf
from pengu.protocol.robot import RobotConstants, si_name, to_si
from pengu.protocol.schema import Schema, const_camel

HEADER_LINE = "generated from protocol/robot.toml and protocol/schema.toml — do not edit"
CPP_HEADER = "firmware/include/pengu/robot_gen.h"
PY_MODULE = "host/pengu/constants.py"
MJCF = "sim/pengu_sim/model/pengu.xml"
#: The comment the MJCF must carry beside its actuators (so a reader knows not to edit them).
MJCF_MARK = "ctrlrange generated from protocol/robot.toml — do not edit"
#: the joints whose ref is the model's hip zero ([model] hip_vertical_deg)
HIP_JOINTS = ("hip_l", "hip_r")


def _f(v: float) -> str:
    r = repr(float(v))
    return (r if ("." in r or "e" in r) else r + ".0") + "f"


def _cpp_value(key: str, v: float) -> str:
    """C++ float expression of a declared value in SI (a degree value times kDegToRad)."""
    return f"{_f(v)} * kDegToRad" if si_name(key) != key else _f(v)


# ---------------------------------------------------------------- C++


def gen_cpp(rc: RobotConstants, s: Schema) -> str:
    o: list[str] = []
    w = o.append
    w(f"// {HEADER_LINE}")
    w("// Regenerate with `pengu protocol gen`; `pengu protocol check` fails when this is stale.")
    w("//")
    w("// The robot constants the firmware core shares with the host and the simulation")
    w("// (protocol/README.md, \"Robot constants\"). SI units; degree values are")
    w("// converted with the core's float kDegToRad.")
    w("#pragma once")
    w("#include <cstdint>")
    w("")
    w('#include "pengu/angles.h"')
    w("")
    w("namespace pengu {")
    w("")
    w("// Joints (enum Joint): the index of each in every joint array.")
    w(f"constexpr int kNumJoints = {len(rc.joints)};")
    for i, j in enumerate(rc.joints):
        w(f"constexpr int kJoint{const_camel(j.name)[1:]} = {i};")
    w("constexpr const char* kJointNames[kNumJoints] = {" + ", ".join(f'"{j.name}"' for j in rc.joints) + "};")
    w("// Dynamixel id of each joint's servo out of the box (the boot calibration).")
    w("constexpr uint8_t kDefaultServoIds[kNumJoints] = {" + ", ".join(str(j.servo_id) for j in rc.joints) + "};")
    w("")
    w("// Range of each joint (rad): goals are clamped to it and a gait whose peaks")
    w("// leave it is refused.")
    w("struct JointRange {")
    w("    float min_rad;")
    w("    float max_rad;")
    w("};")
    w("constexpr JointRange kJointRange[kNumJoints] = {")
    for j in rc.joints:
        w(f"    {{{_f(j.min_rad)}, {_f(j.max_rad)}}},  // {j.name}: "
          f"{math.degrees(j.min_rad):.1f} .. {math.degrees(j.max_rad):.1f} deg")
    w("};")
    w("")
    w(f"constexpr uint16_t kControlRateHz = {rc.control['rate_hz']};")
    w(f"constexpr float kStandUpS = {_f(rc.control['stand_up_s'])};  // IDLE -> standing pose interpolation")
    w("")
    w("// The gait the firmware boots with (set_gait fields; amplitudes peak-to-peak).")
    code = dict(rc.gait_codes)[rc.default_gait["gait"]]
    w(f"constexpr uint8_t kDefaultGaitCode = {code};  // Gait {rc.default_gait['gait']}")
    for k, v in rc.default_gait.items():
        if k == "gait":
            continue
        w(f"constexpr float kDefault{const_camel(si_name(k))[1:]} = {_cpp_value(k, v)};")
    w("")
    w("// Default safety limits (set_limits fields); the velocity limit is also the")
    w("// largest set_limits accepts.")
    for k, v in rc.default_limits.items():
        w(f"constexpr float kDefault{const_camel(si_name(k))[1:]} = {_cpp_value(k, v)};")
    w("")
    w("// Torso-roll loop (torso.h).")
    for k, v in rc.torso.items():
        w(f"constexpr float kTorso{const_camel(k)[1:]} = {_f(v)};")
    w("")
    w("// Per-joint excitation (excite.h): envelope taper and the multisine's largest harmonic.")
    w(f"constexpr float kExciteTaperS = {_f(rc.excite['taper_s'])};")
    w(f"constexpr int kExciteMultisineMaxComponents = {rc.excite['multisine_max_components']};")
    w("")
    w("}  // namespace pengu")
    return "\n".join(o) + "\n"


# ---------------------------------------------------------------- Python


def gen_py(rc: RobotConstants, s: Schema) -> str:
    o: list[str] = []
    w = o.append
    w(f"# {HEADER_LINE}")
    w('"""The robot constants for the host and the simulation (generated; protocol/README.md,')
    w('"Robot constants"). The firmware core has the same values in pengu/robot_gen.h.')
    w("")
    w("Regenerate with `pengu protocol gen`; `pengu protocol check` fails when stale.")
    w('"""')
    w("# fmt: off")
    w("from __future__ import annotations")
    w("")
    w("#: Joint names in enum Joint order: the order of every joint array.")
    w(f"JOINTS: tuple[str, ...] = ({', '.join(repr(j.name) for j in rc.joints)})")
    w(f"N_JOINTS = {len(rc.joints)}")
    w("#: Dynamixel id of each joint's servo out of the box (JOINTS order).")
    w(f"DEFAULT_SERVO_IDS: tuple[int, ...] = ({', '.join(str(j.servo_id) for j in rc.joints)})")
    w("#: Range of each joint (rad, JOINTS order).")
    w(f"JOINT_MIN_RAD: tuple[float, ...] = ({', '.join(repr(j.min_rad) for j in rc.joints)})")
    w(f"JOINT_MAX_RAD: tuple[float, ...] = ({', '.join(repr(j.max_rad) for j in rc.joints)})")
    w("#: enum Gait: gait letter -> code.")
    w(f"GAIT_CODES: dict[str, int] = {{{', '.join(f'{n!r}: {v}' for n, v in rc.gait_codes)}}}")
    w("")
    w(f"CONTROL_RATE_HZ = {rc.control['rate_hz']}")
    w(f"STAND_UP_S = {rc.control['stand_up_s']!r}")
    w("")
    w("#: The gait the firmware boots with, as declared (CLI units: Hz, deg, s) ...")
    w(f"DEFAULT_GAIT = {rc.default_gait['gait']!r}")
    for k, v in rc.default_gait.items():
        if k != "gait":
            w(f"DEFAULT_{k.upper()} = {v!r}")
    w("#: ... and as its set_gait fields (SI) but `gait`.")
    w("DEFAULT_GAIT_SI: dict[str, float] = {")
    for k, v in rc.default_gait_si().items():
        w(f"    {k!r}: {v!r},")
    w("}")
    w("")
    w("#: Default safety limits, as declared (deg, deg/s, s) and as set_limits fields (SI).")
    for k, v in rc.default_limits.items():
        w(f"DEFAULT_{k.upper()} = {v!r}")
    for k, v in rc.default_limits.items():
        if si_name(k) != k:
            w(f"DEFAULT_{si_name(k).upper()} = {to_si(k, v)!r}")
    w("")
    w("#: Torso-roll loop.")
    for k, v in rc.torso.items():
        w(f"TORSO_{k.upper()} = {v!r}")
    w("")
    w("#: The simulated trial's amplitude ramp into the gait (s).")
    w(f"SIM_TRIAL_RAMP_S = {rc.sim_trial['ramp_s']!r}")
    w("")
    w("#: The model's hip zero: the hip angle with the legs vertical under an upright torso.")
    w(f"HIP_VERTICAL_DEG = {rc.model['hip_vertical_deg']!r}")
    w(f"HIP_VERTICAL_RAD = {math.radians(rc.model['hip_vertical_deg'])!r}")
    w("")
    w("#: Per-joint excitation: envelope taper (s) and the multisine's largest harmonic.")
    w(f"EXCITE_TAPER_S = {rc.excite['taper_s']!r}")
    w(f"EXCITE_MULTISINE_MAX_COMPONENTS = {rc.excite['multisine_max_components']!r}")
    return "\n".join(o) + "\n"


# ---------------------------------------------------------------- MJCF


def _ctrlrange(j) -> str:
    return f"{j.min_rad!r} {j.max_rad!r}"


def splice_mjcf(text: str, rc: RobotConstants) -> str:
    """The MJCF with each servo's <position joint="J" ... ctrlrange="..."/> set to J's range.

    Only the attribute's value changes (the rest of the file is kept byte for
    byte); a joint without exactly one such actuator is an error."""
    if MJCF_MARK not in text:
        raise StaleMjcf(f"{MJCF}: lacks the comment {MJCF_MARK!r} beside the actuators")
    out = text
    for j in rc.joints:
        pat = re.compile(r'(<position\b[^>]*\bjoint="' + re.escape(j.name) + r'"[^>]*\bctrlrange=")([^"]*)(")')
        hits = pat.findall(out)
        if len(hits) != 1:
            raise StaleMjcf(f"{MJCF}: expected one <position joint=\"{j.name}\" … ctrlrange=…> actuator, "
                            f"found {len(hits)}")
        out = pat.sub(lambda m: m.group(1) + _ctrlrange(j) + m.group(3), out)
    ref = f"{math.radians(rc.model['hip_vertical_deg']):.6f}"
    for name in HIP_JOINTS:
        pat = re.compile(r'(<joint\b[^>]*\bname="' + re.escape(name) + r'"[^>]*\bref=")([^"]*)(")')
        if len(pat.findall(out)) != 1:
            raise StaleMjcf(f"{MJCF}: expected one <joint name=\"{name}\" … ref=…>")
        out = pat.sub(lambda m: m.group(1) + ref + m.group(3), out)
    return out
