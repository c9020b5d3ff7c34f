"""Tick cost of the portable core, counted in instructions on an emulated
Cortex-M0 (QEMU `-M microbit`, nRF51), with telemetry on while walking.

The core (firmware/src/core) and a bare-metal harness (target_qemu/: vector
table and start-up, linker script for the nRF51 memory map, semihosting
output) are built with the target build's flags for the Cortex-M0. QEMU
runs with `-icount shift=10`: its virtual clock then advances exactly 2^10 ns
per guest instruction, so the nRF51's 16 MHz TIMER0, which QEMU drives from
that clock, counts 16.384 ticks per instruction. The harness times a loop of
known length (200,001 instructions) to prove the conversion on each run.
Debian's QEMU 7.2 takes `-plugin` but ships no plugin (no libinsn.so) and no
qemu-plugin.h to build one, so an instruction-count plugin is not an option;
icount is exact for instructions (not cycles: see CPI_WORST).

Budget, from the 10 ms control tick (firmware/README.md, "Tick cost"):
  bus      one sync read (21 bytes from 5 servos) and one sync write of goals,
           timed by the XM430 emulator at 1 Mbps with the factory Return
           Delay Time (500 µs: the worst a servo can be left at);
  imu      the BNO055 reads over 400 kHz I2C, ~0.5 ms;
  the rest at 48 MHz and CPI_WORST cycles per instruction, half of it kept
  for the board layer (packet code, USB, I2C driver: not in this count) and
  for margin. A tick whose worst case exceeds that fails.

Skipped when qemu-system-arm or the ARM toolchain is missing, unless CI=true
(then it fails: .ci/run installs both).
"""
from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
from pathlib import Path

import pytest

from pengu.servo.xm430 import control_table as ct
from test_target_build import CFLAGS, CORE, CXX

HERE = Path(__file__).parent / "target_qemu"
QEMU = "qemu-system-arm"
ICOUNT_SHIFT = 10
TIMER_HZ = 16_000_000
TIMER_PER_INSN = TIMER_HZ * (1 << ICOUNT_SHIFT) / 1e9  # 16.384
M0 = [f for f in CFLAGS if not f.startswith("-mcpu=")] + ["-mcpu=cortex-m0"]
CC_FLAGS = ["-mcpu=cortex-m0", "-mthumb", "-Os", "-Wall", "-Wextra", "-Werror"]
LD_FLAGS = ["-mcpu=cortex-m0", "-mthumb", "-nostartfiles", "--specs=nano.specs", "--specs=nosys.specs",
            "-Wl,--gc-sections", f"-T{HERE / 'nrf51.ld'}"]

TICK_S = 0.010
CPU_HZ = 48e6        # SAMD21 on the MKR WiFi 1010
CPI_WORST = 2.0      # Cortex-M0+: loads, stores and taken branches take 2 cycles, flash 1 wait state
IMU_S = 0.5e-3       # BNO055 quaternion + gyro over 400 kHz I2C
BOARD_SHARE = 0.5    # of the CPU time left, kept for the board layer and margin
#: the firmware's present block (xm430::kAddrPresentBlock .. Present Temperature) and Goal Position
READ_ADDR, GOAL_ADDR = ct.PRESENT_CURRENT, ct.GOAL_POSITION
READ_LEN = ct.PRESENT_TEMPERATURE + ct.BY_ADDR[ct.PRESENT_TEMPERATURE].size - READ_ADDR


def tools():
    missing = [t for t in (QEMU, CXX, "arm-none-eabi-gcc") if not shutil.which(t)]
    if not missing:
        return
    msg = (f"{', '.join(missing)} not installed: apt-get install qemu-system-arm gcc-arm-none-eabi "
           "libnewlib-arm-none-eabi")
    if os.environ.get("CI") == "true":
        pytest.fail(f"{msg} (CI=true: .ci/run installs them)")
    pytest.skip(msg)


def bus_time_s(return_delay: int) -> float:
    """One tick's bus exchanges, timed by the XM430 emulator."""
    from pengu.servo.xm430 import XM430Chain
    from pengu.servo.xm430 import packets as pk

    chain = XM430Chain(ids=(1, 2, 3, 4, 5), return_delay=return_delay)
    sread = pk.build(0xFE, pk.SYNC_READ, struct.pack("<HH", READ_ADDR, READ_LEN) + bytes(range(1, 6)))
    swrite = pk.build(0xFE, pk.SYNC_WRITE, struct.pack("<HH", GOAL_ADDR, 4) +
                      b"".join(bytes([i]) + struct.pack("<i", ct.CENTER_TICK) for i in range(1, 6)))
    return chain.reply_delay_s(sread) + chain.reply_delay_s(swrite)


def budget_insns(bus_s: float) -> int:
    left_s = TICK_S - bus_s - IMU_S
    return round(left_s * CPU_HZ / CPI_WORST * (1 - BOARD_SHARE))


def _run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"{' '.join(map(str, cmd[:2]))} failed:\n{r.stderr}{r.stdout}"
    return r


def _build(out, harness_flags=()):
    objs = []
    for src in CORE + [HERE / "harness.cpp"]:
        obj = out / (src.stem + ".o")
        _run([CXX, *M0, *(harness_flags if src.name == "harness.cpp" else ()), "-c", str(src), "-o", str(obj)])
        objs.append(str(obj))
    for src in (HERE / "startup.c", HERE / "semihost.c"):
        obj = out / (src.stem + ".o")
        _run(["arm-none-eabi-gcc", *CC_FLAGS, "-c", str(src), "-o", str(obj)])
        objs.append(str(obj))
    elf = out / "tick_cost.elf"
    _run([CXX, *LD_FLAGS, "-o", str(elf), *objs, "-lm"])
    return elf


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    tools()
    return _build(tmp_path_factory.mktemp("qemu"))


def _measure(harness):
    r = subprocess.run([QEMU, "-M", "microbit", "-kernel", str(harness), "-icount", f"shift={ICOUNT_SHIFT}",
                        "-display", "none", "-serial", "null", "-monitor", "none",
                        "-semihosting-config", "enable=on,target=native"],
                       capture_output=True, text=True, timeout=300)
    # QEMU writes semihosting console output to stderr when no chardev is named.
    line = next((ln for ln in (r.stdout + r.stderr).splitlines() if ln.startswith("tick-cost ")), None)
    assert line is not None, f"no result from the harness (exit {r.returncode}):\n{r.stdout}{r.stderr}"
    fields = {k: int(v) for k, v in re.findall(r"(\w+)=(\d+)", line)}
    fields["exit"] = r.returncode
    return fields


@pytest.fixture(scope="module")
def measured(harness):
    return _measure(harness)


def test_the_timer_counts_instructions(measured):
    # The known loop: 200,001 instructions, within the capture's few.
    insns = measured["timer_calib"] / TIMER_PER_INSN
    assert abs(insns - measured["calib_insns"]) <= 8, insns


def test_the_harness_walked_with_telemetry_on(measured):
    m = measured
    assert m["exit"] == 0 and m["walking"] == 1 and m["faults"] == 0, m
    assert m["usable"] == 0b11111, "all five servos found and configured"
    assert m["frames_out"] >= m["cycles"], "telemetry every tick (plus acks and events)"


def test_instructions_per_tick_within_budget(measured, capsys):
    m = measured
    mean = m["timer_total"] / m["cycles"] / TIMER_PER_INSN
    worst = m["timer_max"] / TIMER_PER_INSN
    worst_start = m["timer_warmup_max"] / TIMER_PER_INSN
    bus_factory, bus_fast = bus_time_s(250), bus_time_s(10)
    budget = budget_insns(bus_factory)
    with capsys.disabled():  # always shown, not only with -s
        print(f"\nCortex-M0 tick cost (QEMU microbit, icount): mean {mean:.0f} instructions/tick, "
              f"worst {worst:.0f} over {m['cycles']} walking ticks with telemetry at 100 Hz; "
              f"at 48 MHz {worst * 1.4 / CPU_HZ * 1e3:.2f}-{worst * CPI_WORST / CPU_HZ * 1e3:.2f} ms "
              f"(CPI 1.4-{CPI_WORST}); worst of the {m['warmup']} start-up ticks (configure, stand-up, "
              f"torque on) {worst_start:.0f}. Bus per tick {bus_factory * 1e3:.2f} ms (Return Delay "
              f"500 µs), {bus_fast * 1e3:.2f} ms (20 µs); budget {budget} instructions")
    assert worst <= budget, f"worst walking tick {worst:.0f} instructions > budget {budget}"
    assert worst_start <= budget, f"worst start-up tick {worst_start:.0f} instructions > budget {budget}"


def test_budget_arithmetic():
    # 10 ms - 4.68 ms bus (factory return delay) - 0.5 ms IMU = 4.82 ms; x 48 MHz / 2 / 2.
    assert bus_time_s(250) == pytest.approx(4.68e-3)
    assert budget_insns(bus_time_s(250)) == 57840


def test_missing_tools_skip_locally_and_fail_in_ci(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception, match="qemu-system-arm"):
        tools()
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="CI=true"):
        tools()


def test_a_burst_in_front_of_an_estop_costs_less_than_a_period(measured, capsys):
    """Issue 21, finding 3: every byte the main loop reads (up to kMaxRxChunks x 64 = 896 B a
    cycle) is parsed in that cycle, so an estop behind 120 commands (847 B) runs in it. What that
    cycle costs the core: it must fit the period with the bus (20 us Return Delay) and the IMU."""
    m = measured
    assert m["burst_estopped"] == 1, m
    insns = m["timer_burst"] / TIMER_PER_INSN
    per_byte = insns / m["burst_bytes"]
    with capsys.disabled():
        print(f"\nburst cycle: {m['burst_bytes']} bytes (120 heartbeats + estop) parsed and obeyed in one "
              f"cycle: {insns:.0f} instructions ({per_byte:.0f} per byte), at 48 MHz "
              f"{insns * 1.4 / CPU_HZ * 1e3:.2f}-{insns * CPI_WORST / CPU_HZ * 1e3:.2f} ms")
    assert insns * CPI_WORST / CPU_HZ < 10e-3 - bus_time_s(10) - 0.5e-3  # inside one period with the bus and IMU


def test_the_sysid_telemetry_profile_stays_within_budget(tmp_path_factory, measured, capsys):
    """Telemetry profile SYSID (a telemetry_sysid frame after every telemetry frame, 100 Hz):
    the walking tick with both frames, against the default profile's and the budget."""
    tools()
    m = _measure(_build(tmp_path_factory.mktemp("qemu_sysid"), ["-DPENGU_HARNESS_SYSID=1"]))
    assert m["exit"] == 0 and m["walking"] == 1 and m["faults"] == 0, m
    assert m["frames_out"] >= 2 * m["cycles"], "telemetry and telemetry_sysid every tick"
    mean, worst = m["timer_total"] / m["cycles"] / TIMER_PER_INSN, m["timer_max"] / TIMER_PER_INSN
    base = measured["timer_total"] / measured["cycles"] / TIMER_PER_INSN
    budget = budget_insns(bus_time_s(250))
    with capsys.disabled():
        print(f"\nSYSID profile tick cost: mean {mean:.0f} instructions/tick (default profile {base:.0f}), "
              f"worst {worst:.0f}; budget {budget}")
    assert worst <= budget, f"worst walking tick with the SYSID profile {worst:.0f} > budget {budget}"


def test_the_excitation_stays_within_budget(tmp_path_factory, measured, capsys):
    """A standing tick running the costliest excitation (a multisine of the most harmonics on
    every joint) with the SYSID profile: what a bench identification run costs the board."""
    tools()
    m = _measure(_build(tmp_path_factory.mktemp("qemu_excite"), ["-DPENGU_HARNESS_SYSID=1", "-DPENGU_HARNESS_EXCITE=1"]))
    assert m["exit"] == 0 and m["walking"] == 1 and m["faults"] == 0, m  # "walking": the excitation still runs
    mean, worst = m["timer_total"] / m["cycles"] / TIMER_PER_INSN, m["timer_max"] / TIMER_PER_INSN
    base = measured["timer_total"] / measured["cycles"] / TIMER_PER_INSN
    budget = budget_insns(bus_time_s(250))
    with capsys.disabled():
        print(f"\nexcitation tick cost (multisine, all joints, SYSID profile): mean {mean:.0f} instructions/tick "
              f"(walking, default profile {base:.0f}), worst {worst:.0f}; budget {budget}")
    assert worst <= budget, f"worst excitation tick {worst:.0f} > budget {budget}"
