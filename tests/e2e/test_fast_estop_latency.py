"""How fast `pengu estop` reaches a walking SITL robot, from the moment the
command is started (Python start-up included), on a free port and through the
shared link of a `pengu telemetry log` holding it (the target: within 150 ms
on 2 loaded cores).

Free port: from starting the process to its exit, which comes after the
robot's ack (the firmware acks an e-stop in the tick that executes it), then
`pengu info` says FAULT. Shared: from starting the process to the e-stop's
TX record in the holder's log (it went on the link) and to the first FAULT
telemetry after it. Every run and the medians are printed (-s): a figure of
a shared, noisy machine, reported, not asserted (a timed assertion fails
whenever the machine is busy). What is asserted is what makes the path
fast on any machine: the e-stop process imports neither click, numpy,
pyserial nor the command tree, and each e-stop goes on the link once (no
retry), acked, with the robot in FAULT.
"""
from __future__ import annotations

import json
import shutil
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pengu.link import shared
from pengu.protocol import codec
from pengu.protocol import generated as g
from pengu.telemetry.logfile import Kind, LogReader

from e2e_helpers import pengu

LIMIT_S = 0.150           # the target the printed figures are read against
RUNS = 5
#: what the fast path must never import (each costs tens to hundreds of ms on a loaded machine)
HEAVY = ("click", "numpy", "serial", "rich", "pengu.cli.main")


def _imported(argv: list[str]) -> tuple[subprocess.CompletedProcess, set[str]]:
    """Run the console script's entry point with -X importtime: its result and every module it imported."""
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "pengu.cli.entry", *argv], capture_output=True,
                       text=True, timeout=30)
    mods = {line.split("|")[-1].strip() for line in r.stderr.splitlines() if line.startswith("import time:")}
    return r, mods


def _pengu_script() -> list[str]:
    """The installed console script, as a person runs it (else the same entry point by -m)."""
    here = Path(sys.executable).with_name("pengu")
    found = str(here) if here.exists() else shutil.which("pengu")
    return [found] if found else [sys.executable, "-m", "pengu.cli.entry"]


@pytest.fixture
def runtime_dir(tmp_path, monkeypatch):
    d = tmp_path / "run"
    d.mkdir()
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(d))
    return d


def _walk(port: str) -> None:
    pengu("gait", "clear-fault", "--port", port, check=False)
    pengu("gait", "set", "--port", port, "--ramp", "0.5", "--start")
    time.sleep(0.6)


def test_pengu_estop_takes_the_fast_path(kinematic, runtime_dir, tmp_path):
    port = kinematic.port
    script = _pengu_script()
    _walk(port)
    r, mods = _imported(["estop", "--port", port])
    assert r.returncode == 0 and "EMERGENCY STOP" in r.stdout, r.stderr[-2000:]
    assert "pengu.link.fastestop" in mods, "the entry point did not take the fast path"
    heavy = sorted(m for m in mods if m.split(".")[0] in HEAVY or m in HEAVY)
    assert not heavy, f"the e-stop imported {heavy}"
    assert json.loads(pengu("info", "--port", port, "--json").stdout)["state"] == "FAULT"
    free = []
    for _ in range(RUNS):
        _walk(port)
        t0 = time.perf_counter()
        r = subprocess.run([*script, "estop", "--port", port], capture_output=True, text=True, timeout=30)
        free.append(time.perf_counter() - t0)
        assert r.returncode == 0 and "EMERGENCY STOP" in r.stdout, r.stderr
        assert json.loads(pengu("info", "--port", port, "--json").stdout)["state"] == "FAULT"

    log = tmp_path / "held.plog"
    logger = subprocess.Popen([*script, "telemetry", "log", "--port", port, "-o", str(log), "--rate", "100",
                               "--no-panel"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    starts = []
    try:
        deadline = time.monotonic() + 30
        while not shared.socket_path(port).exists():
            assert logger.poll() is None and time.monotonic() < deadline, "telemetry log did not share the port"
            time.sleep(0.05)
        for _ in range(RUNS):
            _walk(port)
            t_start = time.time()
            r = subprocess.run([*script, "gait", "estop", "--port", port], capture_output=True, text=True,
                               timeout=30)
            assert r.returncode == 0 and "EMERGENCY STOP" in r.stdout, r.stderr
            starts.append(t_start)
    finally:
        logger.send_signal(signal.SIGTERM)
        logger.communicate(timeout=15)
    recs = LogReader(log).records
    tx = sorted(r.host_time_s for r in recs if r.kind == Kind.TX and r.data[0] == g.Estop.ID)
    on_link, to_fault = [], []
    for t_start in starts:
        t_tx = min(t for t in tx if t > t_start)
        fault = next(r for r in recs if r.kind == Kind.RX and r.host_time_s > t_tx and r.data[0] == g.Telemetry.ID
                     and codec.decode(r.data[0], r.data[3:]).state == g.State.FAULT)
        on_link.append(t_tx - t_start)
        to_fault.append(fault.host_time_s - t_start)
    ms = lambda xs: ", ".join(f"{x * 1e3:.0f}" for x in xs)  # noqa: E731
    print(f"\npengu estop, free port: acked {ms(free)} ms after the start (median "
          f"{statistics.median(free) * 1e3:.0f})")
    print(f"pengu gait estop, shared link: on the link {ms(on_link)} ms, FAULT in telemetry {ms(to_fault)} ms "
          f"after the start (medians {statistics.median(on_link) * 1e3:.0f} / "
          f"{statistics.median(to_fault) * 1e3:.0f})")
    print(f"target {LIMIT_S * 1e3:.0f} ms: free port {'met' if statistics.median(free) < LIMIT_S else 'MISSED'}, "
          f"shared link {'met' if statistics.median(on_link) < LIMIT_S else 'MISSED'} on this machine now")
    assert len(tx) == RUNS, "each e-stop went on the link once: the fast path, no retry"
