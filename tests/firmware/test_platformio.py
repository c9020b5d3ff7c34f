"""platformio.ini: `pio project config` parses it offline (`pio run` needs the network, so it
cannot run here), and what it builds is what the firmware needs: the MKR WiFi 1010 board and
framework, C++17, only the firmware's sources, a pinned library for every third-party header the
Arduino layer includes, and the very versions docs/DESIGN.md §1.2 says were built together."""
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# third-party header the Arduino layer includes -> the PlatformIO library providing it
HEADER_LIBRARY = {
    "Dynamixel2Arduino.h": "robotis-git/Dynamixel2Arduino",
    "Adafruit_BNO055.h": "adafruit/Adafruit BNO055",
    "Wire.h": "Wire",
    "SPI.h": "SPI",
}
# headers of the Arduino core itself (no library)
CORE_HEADERS = {"Arduino.h"}


def pio_cmd():
    return [sys.executable, "-m", "platformio"]  # a dependency of the package (tests/conftest.py)


@pytest.fixture(scope="module")
def config():
    env = dict(os.environ, PLATFORMIO_SETTING_ENABLE_TELEMETRY="No",
               PLATFORMIO_SETTING_CHECK_PLATFORMIO_INTERVAL="3650")
    r = subprocess.run([*pio_cmd(), "project", "config", "-d", str(ROOT), "--json-output"],
                       capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, f"pio project config failed:\n{r.stdout}\n{r.stderr}"
    # the JSON line (PlatformIO may print notices around it)
    line = next(l for l in r.stdout.splitlines() if l.startswith("[["))
    return {name: dict(items) for name, items in json.loads(line)}


def test_env_targets_the_mkr_wifi_1010(config):
    assert config["platformio"]["default_envs"] == ["mkrwifi1010"]
    env = config["env:mkrwifi1010"]
    assert env["platform"] == "atmelsam" and env["board"] == "mkrwifi1010" and env["framework"] == ["arduino"]
    assert Path(config["platformio"]["src_dir"]) == ROOT / "firmware" / "src"
    assert Path(config["platformio"]["include_dir"]) == ROOT / "firmware" / "include"


def _lib_deps(config) -> dict[str, str]:
    deps = {}
    for d in config["env:mkrwifi1010"]["lib_deps"]:
        name, _, ver = (s.strip() for s in d.partition("@"))
        deps[name] = ver
    return deps


def test_every_included_library_is_a_pinned_dependency(config):
    deps = _lib_deps(config)
    included = set()
    for src in sorted((ROOT / "firmware" / "src" / "arduino").glob("*.[ch]*")):
        included |= set(re.findall(r'^\s*#\s*include\s*<([^>]+)>', src.read_text(encoding="utf-8"), re.M))
    third_party = {h for h in included if h[:1].isupper()} - CORE_HEADERS   # <cstdint>, <string.h>: the C++ library
    assert third_party, included
    unknown = third_party - set(HEADER_LIBRARY)
    assert not unknown, f"the Arduino layer includes {sorted(unknown)}: add its library to platformio.ini"
    for h in third_party:
        assert HEADER_LIBRARY[h] in deps, f"{h}: {HEADER_LIBRARY[h]} is not in lib_deps"
    # registry libraries pinned to an exact version (x.y.z); framework libraries (Wire, SPI) come with the core
    for name, ver in deps.items():
        if "/" in name:
            assert re.fullmatch(r"\d+\.\d+\.\d+", ver), f"{name} must be pinned to an exact version (got {ver!r})"
        else:
            assert ver == "", f"{name} is a framework library: no version"


def test_pinned_versions_are_the_ones_the_design_names(config):
    """docs/DESIGN.md §1.2 names the versions checked to build together; platformio.ini must pin those."""
    design = (ROOT / "docs/DESIGN.md").read_text(encoding="utf-8")
    section = design[design.index("### 1.2"):]
    section = section[:section.index("\n#", 1)]
    text = " ".join(section.split())
    for name, ver in _lib_deps(config).items():
        if "/" not in name:
            continue
        short = name.split("/", 1)[1]
        m = re.search(re.escape(short) + r" (\d+\.\d+\.\d+)", text)
        assert m, f"docs/DESIGN.md §1.2 does not name {short}'s version"
        assert m.group(1) == ver, f"{name}: platformio.ini pins {ver}, docs/DESIGN.md §1.2 says {m.group(1)}"


def test_cpp17_and_only_firmware_sources(config):
    env = config["env:mkrwifi1010"]
    flags = " ".join(env["build_flags"]).split()
    assert "-std=gnu++17" in flags or "-std=c++17" in flags
    assert "-Wall" in flags
    assert "-std=gnu++11" in " ".join(env["build_unflags"])
    src_filter = " ".join(env["build_src_filter"])
    assert "+<core/>" in src_filter and "+<arduino/>" in src_filter
    assert "shim" not in src_filter
    for sub in ("core", "arduino"):
        assert (ROOT / "firmware" / "src" / sub).is_dir()
