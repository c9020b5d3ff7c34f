"""Target build check: the portable core compiled for the real CPU (SAMD21, Cortex-M0+) with Debian's
arm-none-eabi-g++ and newlib-nano, linked with a minimal main (target/main.cpp) that instantiates the
Robot and runs its main loop over fake HAL parts. Reports flash and RAM; fails on heap use, on
soft-double arithmetic, on Arduino includes, or above 64 KB flash / 8 KB RAM.

Skipped when the toolchain is missing, unless CI=true (then it fails: .ci/run installs it).
"""
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CORE = sorted((ROOT / "firmware" / "src" / "core").glob("*.cpp"))
MAIN = Path(__file__).parent / "target" / "main.cpp"
CXX = "arm-none-eabi-g++"
FLASH_MAX = 64 * 1024
RAM_MAX = 8 * 1024
CFLAGS = ["-std=c++17", "-mcpu=cortex-m0plus", "-mthumb", "-Os", "-fno-exceptions", "-fno-rtti",
          "-ffunction-sections", "-fdata-sections", "-Wall", "-Wextra", "-Werror", "-Wdouble-promotion",
          f"-I{ROOT / 'firmware' / 'include'}"]
LDFLAGS = ["-mcpu=cortex-m0plus", "-mthumb", "--specs=nano.specs", "--specs=nosys.specs", "-Wl,--gc-sections"]
HEAP_SYMBOLS = re.compile(r"\b(_?malloc|_malloc_r|calloc|realloc|_Znwj|_Znaj|_Znwm|_Znam|_ZnwjRKSt9nothrow_t)\b")
ARDUINO_INCLUDE = re.compile(r'#\s*include\s*[<"](Arduino|Wire|SPI|Dynamixel|DYNAMIXEL|Adafruit|wiring|variant)',
                             re.I)


def toolchain():
    if shutil.which(CXX) and shutil.which("arm-none-eabi-size") and shutil.which("arm-none-eabi-nm"):
        return True
    if os.environ.get("CI") == "true":
        pytest.fail(f"{CXX} is missing (CI=true): install gcc-arm-none-eabi and libnewlib-arm-none-eabi")
    pytest.skip(f"{CXX} not installed: apt-get install gcc-arm-none-eabi libnewlib-arm-none-eabi")


@pytest.fixture(scope="module")
def firmware(tmp_path_factory):
    toolchain()
    out = tmp_path_factory.mktemp("target")
    objs = []
    for src in CORE + [MAIN]:
        obj = out / (src.stem + ".o")
        r = subprocess.run([CXX, *CFLAGS, "-c", str(src), "-o", str(obj)], capture_output=True, text=True)
        assert r.returncode == 0, f"{src.name} does not compile for the Cortex-M0+:\n{r.stderr}"
        objs.append(str(obj))
    elf, mapfile = out / "pengu.elf", out / "pengu.map"
    r = subprocess.run([CXX, *LDFLAGS, f"-Wl,-Map={mapfile}", "-o", str(elf), *objs, "-lm"],
                       capture_output=True, text=True)
    assert r.returncode == 0, f"link failed:\n{r.stderr}"
    return elf, mapfile


def test_core_sources_have_no_arduino_includes():
    files = CORE + sorted((ROOT / "firmware" / "include" / "pengu").rglob("*.h"))
    bad = [f"{f.relative_to(ROOT)}:{i + 1}" for f in files
           for i, line in enumerate(f.read_text().splitlines()) if ARDUINO_INCLUDE.search(line)]
    assert not bad, f"Arduino headers in the portable core: {bad}"


def test_no_heap_in_the_link(firmware):
    elf, mapfile = firmware
    syms = subprocess.run(["arm-none-eabi-nm", str(elf)], capture_output=True, text=True, check=True).stdout
    found = sorted({m.group(1) for m in HEAP_SYMBOLS.finditer(syms)})
    assert not found, f"heap symbols linked: {found}"
    in_map = sorted({m.group(1) for m in HEAP_SYMBOLS.finditer(mapfile.read_text())})
    assert not in_map, f"heap symbols in the link map: {in_map}"


def test_no_double_arithmetic(firmware):
    elf, _ = firmware
    syms = subprocess.run(["arm-none-eabi-nm", str(elf)], capture_output=True, text=True, check=True).stdout
    soft_double = sorted(set(re.findall(r"\b(__aeabi_d\w+)\b", syms)))
    assert not soft_double, f"software double arithmetic linked (use float): {soft_double}"


def test_flash_and_ram_fit(firmware, capsys):
    elf, _ = firmware
    out = subprocess.run(["arm-none-eabi-size", str(elf)], capture_output=True, text=True, check=True).stdout
    text, data, bss = (int(x) for x in out.splitlines()[1].split()[:3])
    flash, ram = text + data, data + bss
    with capsys.disabled():  # always shown, not only with -s
        print(f"\nCortex-M0+ core + minimal main: flash {flash} B ({flash / 1024:.1f} KB), "
              f"RAM {ram} B ({ram / 1024:.2f} KB) static [text {text}, data {data}, bss {bss}]")
    assert flash <= FLASH_MAX, f"flash {flash} B > {FLASH_MAX} B"
    assert ram <= RAM_MAX, f"RAM {ram} B > {RAM_MAX} B"


#: Where the docs state the measured sizes: (file, pattern with flash and RAM in KB).
DOCUMENTED_SIZES = (
    ("README.md", r"the core alone is ([0-9.]+) KB of flash and ([0-9.]+) KB of static RAM"),
    ("firmware/README.md", r"\*\*([0-9.]+) KB flash, ([0-9.]+) KB static RAM\*\*"),
)


def test_documented_sizes_are_the_measured_ones(firmware):
    """The README and firmware/README.md state this build's sizes (to 0.5 KB
    flash / 0.1 KB RAM: other compilers and small changes move them a little)."""
    elf, _ = firmware
    out = subprocess.run(["arm-none-eabi-size", str(elf)], capture_output=True, text=True, check=True).stdout
    text, data, bss = (int(x) for x in out.splitlines()[1].split()[:3])
    flash_kb, ram_kb = (text + data) / 1024, (data + bss) / 1024
    for doc, pattern in DOCUMENTED_SIZES:
        m = re.search(pattern, (ROOT / doc).read_text(encoding="utf-8").replace("\n", " "))
        assert m, f"{doc} no longer states the sizes as {pattern!r}"
        said_flash, said_ram = float(m.group(1)), float(m.group(2))
        assert abs(said_flash - flash_kb) <= 0.5, f"{doc} says {said_flash} KB flash; measured {flash_kb:.1f} KB"
        assert abs(said_ram - ram_kb) <= 0.1, f"{doc} says {said_ram} KB RAM; measured {ram_kb:.2f} KB"


def test_missing_toolchain_skips_locally_and_fails_in_ci(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception, match="gcc-arm-none-eabi"):
        toolchain()
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="CI=true"):
        toolchain()
