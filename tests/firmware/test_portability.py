"""The portable core builds alone on the host with the project's flags and keeps to its rules
(no heap, no exceptions, no RTTI, float not double) — docs/ARCHITECTURE.md."""
import re
import subprocess
from pathlib import Path

import pytest
from deps import tool

ROOT = Path(__file__).resolve().parents[2]
CORE = sorted((ROOT / "firmware" / "src" / "core").glob("*.cpp"))
HEADERS = [p for p in sorted((ROOT / "firmware" / "include" / "pengu").rglob("*.h"))
           if p.name != "protocol_gen.h" and "link" not in p.parts]
OWN = [p for p in CORE if not p.name.startswith("link_")] + HEADERS
FLAGS = ["-std=c++17", "-Wall", "-Wextra", "-Werror", "-Wdouble-promotion", "-fno-exceptions", "-fno-rtti",
         f"-I{ROOT / 'firmware' / 'include'}"]


def strip_comments(src: str) -> str:
    src = re.sub(r"/\*.*?\*/", "", src, flags=re.S)
    src = re.sub(r"//[^\n]*", "", src)
    return re.sub(r'"(\\.|[^"\\])*"', '""', src)


@pytest.mark.parametrize("src", CORE, ids=lambda p: p.name)
def test_each_core_file_compiles_alone(src):
    tool("g++", "apt-get install g++ (the shim's build needs a C++17 compiler too)")
    r = subprocess.run(["g++", *FLAGS, "-c", str(src), "-o", "/dev/null"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("hdr", HEADERS, ids=lambda p: str(p.relative_to(ROOT / "firmware" / "include")))
def test_each_header_is_self_contained(hdr, tmp_path):
    tool("g++", "apt-get install g++ (the shim's build needs a C++17 compiler too)")
    src = tmp_path / "t.cpp"
    src.write_text(f'#include "{hdr.relative_to(ROOT / "firmware" / "include")}"\n')
    r = subprocess.run(["g++", *FLAGS, "-c", str(src), "-o", "/dev/null"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


FORBIDDEN = {
    "heap": re.compile(r"\bnew\b|\bdelete\b|\bmalloc\s*\(|\bfree\s*\(|std::(vector|string|map|function)\b"),
    "exceptions": re.compile(r"\bthrow\b|\btry\b|\bcatch\b"),
    "RTTI": re.compile(r"\bdynamic_cast\b|\btypeid\b"),
    "double": re.compile(r"\bdouble\b"),
    "clock": re.compile(r"\bmillis\s*\(|\bmicros\s*\(\s*\)|<chrono>|\btime\s*\("),
}


@pytest.mark.parametrize("src", OWN, ids=lambda p: p.name)
def test_core_rules(src):
    code = strip_comments(src.read_text())
    for rule, rx in FORBIDDEN.items():
        if rule == "clock" and src.name in ("clock.h", "main_loop.cpp"):
            continue  # the HAL clock interface, and the main loop that reads it
        m = rx.search(code)
        assert not m, f"{src.name}: {rule}: {m.group(0)!r}"


def test_one_wire_path_for_the_robot_and_the_shim():
    """Robot and shim take a set_gait / set_limits from the wire the same way (pengu/wire.h):
    the shim does not carry its own copy of the schema check."""
    shim_src = strip_comments((ROOT / "firmware" / "shim" / "shim_core.cpp").read_text())
    assert "validate(" not in shim_src and "gait_from_wire(" in shim_src and "limits_from_wire(" in shim_src
    robot_src = strip_comments((ROOT / "firmware" / "src" / "core" / "robot_link.cpp").read_text())
    assert "validate(m)" not in robot_src.replace("proto::validate(m) >= 0)", "")  # only set_telemetry_rate's
    assert "gait_from_wire(" in robot_src and "limits_from_wire(" in robot_src


def test_the_trap_error_policy_builds():
    """The build-time alternative of error_policy.h (trap at the first failed HAL call) compiles."""
    tool("g++", "apt-get install g++ (the shim's build needs a C++17 compiler too)")
    src = ROOT / "firmware" / "src" / "core" / "servo_supervisor.cpp"
    r = subprocess.run(["g++", *FLAGS, "-DPENGU_ERROR_POLICY_TRAP=1", "-c", str(src), "-o", "/dev/null"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
