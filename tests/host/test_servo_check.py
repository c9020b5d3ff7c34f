"""`pengu servo check [--fix]`, the preflight, against the XM430 emulator behind a pty (as a U2D2
presents it), driven by dynamixel-sdk: servos at their factory values, servos used in another
robot, and a missing servo."""
from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from pengu.cli.main import cli
from pengu.errors import ServoError
from pengu.servo import preflight
from pengu.servo.xm430 import XM430Chain
from pengu.servo.xm430.port import PtyBridge


@pytest.fixture(autouse=True)
def patient_sdk(monkeypatch):
    import dynamixel_sdk.port_handler as ph

    monkeypatch.setattr(ph, "LATENCY_TIMER", 150)  # a Python thread on a shared machine


def _run(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def served(chain):
    bridge = PtyBridge(chain)
    bridge.__enter__()
    chain.port = bridge.port
    return bridge


def rows(res):
    return json.loads(res.output.strip().splitlines()[0])["rows"]


def bad(rs):
    return sorted((r["id"], r["item"]) for r in rs if not r["ok"] and not r["fixed"])


def test_factory_servos_need_baud_return_delay_and_velocity_limit():
    chain = XM430Chain(baud=57600)  # out of the box: 57600 baud, Return Delay 500 us, Velocity Limit 200
    bridge = served(chain)
    try:
        res = _run("servo", "check", "--port", chain.port, "-b", "57600", "--json")
        assert res.exit_code == ServoError.exit_code
        assert bad(rows(res)) == sorted((i, item) for i in range(1, 6)
                                        for item in ("Baud Rate", "Return Delay Time", "Velocity Limit"))
        assert all(s.get(44) == 200 and s.get(9) == 250 for s in chain.servos)  # nothing written without --fix
        chain.servo(3).write(64, b"\x01")  # one with torque on: EEPROM locked until it goes off
        res = _run("servo", "check", "--port", chain.port, "-b", "57600", "--fix", "--json")
        assert res.exit_code == 0, res.output
        fixed = [(r["id"], r["item"], r["fix"]) for r in rows(res) if r["fixed"]]
        assert ((1, "Velocity Limit", "wrote 258 (was 200)") in fixed
                and (4, "Return Delay Time", "wrote 10 (was 250)") in fixed and len(fixed) == 15)
        assert all(s.get(44) == preflight.NEEDED_VELOCITY_LIMIT and s.get(9) == 10 and s.baud == 1_000_000
                   for s in chain.servos)
        assert not chain.servo(3).torque
        chain.set_bus_baud(1_000_000)
        res = _run("servo", "check", "--port", chain.port, "--json")  # the firmware's rate, the default
        assert res.exit_code == 0 and bad(rows(res)) == []
    finally:
        bridge.__exit__(None, None, None)


def test_servos_used_elsewhere_are_set_back_to_what_the_firmware_needs():
    chain = XM430Chain(baud=1_000_000, return_delay=10)
    for s in chain.servos:
        s.set(44, 258)
    used = chain.servo(2)
    used.set(10, 0x05)  # reverse + time-based profile
    used.set(11, 1)  # velocity mode
    used.set(48, 3000)
    used.set(52, 1000)  # position limits of another robot's joint
    used.set(34, 110)  # Min Voltage Limit 11.0 V
    used.set(63, 0x35)  # Shutdown with Input Voltage
    used.set(31, 60)  # Temperature Limit below the firmware's 70 degC warning
    bridge = served(chain)
    try:
        res = _run("servo", "check", "--port", chain.port, "--json")
        assert res.exit_code == ServoError.exit_code
        assert bad(rows(res)) == [(2, n) for n in sorted(
            ["Drive Mode", "Operating Mode", "Max Position Limit", "Min Position Limit", "Min Voltage Limit",
             "Shutdown", "Temperature Limit"])]
        text = _run("servo", "check", "--port", chain.port)
        assert text.exit_code == ServoError.exit_code and "MISMATCH" in text.output and "servo check --fix" in text.output
        res = _run("servo", "check", "--port", chain.port, "--fix")
        assert res.exit_code == 0, res.output
        assert "changed 7 item(s)" in res.output
        assert [used.get(a) for a in (10, 11, 48, 52, 34, 63, 31)] == [0, 3, 4095, 0, 95, 0x34, 80]
        assert all(chain.servo(i).get(63) == 52 for i in (1, 3, 4, 5))  # the others untouched
    finally:
        bridge.__exit__(None, None, None)


def test_a_missing_servo_is_reported_with_what_to_do():
    chain = XM430Chain(baud=1_000_000, return_delay=10)
    for s in chain.servos:
        s.set(44, 258)
    chain.power_off(4)
    bridge = served(chain)
    try:
        res = _run("servo", "check", "--port", chain.port, "--json")
        assert res.exit_code == ServoError.exit_code
        assert bad(rows(res)) == [(4, "ID")]
        (row,) = [r for r in rows(res) if r["id"] == 4]
        assert row["value"] == "no answer" and "pengu servo scan" in row["fix"]
        res = _run("servo", "check", "--port", chain.port, "--fix")
        assert res.exit_code == ServoError.exit_code and "servo(s) [4] not found" in res.output
    finally:
        bridge.__exit__(None, None, None)


def test_the_needed_velocity_limit_is_the_firmwares_fastest_profile_velocity():
    shim = pytest.importorskip("pengu._shim")
    assert preflight.NEEDED_VELOCITY_LIMIT == shim.units.rad_s_to_profile_velocity(preflight.MAX_VEL_LIMIT_RAD_S)
    assert preflight.NEEDED_VELOCITY_LIMIT >= shim.units.rad_s_to_profile_velocity(shim.DEFAULT_VEL_LIMIT_RAD_S)


def test_the_preflights_thresholds_are_the_firmwares():
    # The supply range and the over-temperature warning live in the firmware (pengu/xm430.h,
    # pengu/config.h); the preflight's copies must not drift from them.
    shim = pytest.importorskip("pengu._shim")
    assert preflight.RATED_MIN_DV == round(shim.SERVO_RATED_MIN_V * 10)
    assert preflight.RATED_MAX_DV == round(shim.SERVO_RATED_MAX_V * 10)
    assert preflight.FIRMWARE_OVERTEMP_C == round(shim.OVERTEMP_C)


# ---------------------------------------------------------------- through the robot (its firmware's servo bus)

class RobotOnPty:
    """SITL in a thread: the board's main loop (the firmware core's supervision over its HAL)
    on the XM430 emulator chain, or the kinematic plant's ShimRobot, behind a pty."""

    def __init__(self, chain: XM430Chain | None = None, kinematic: bool = False):
        import threading

        from pengu_sim.sitl.emulated import ChainPlant, EmulatedRobot
        from pengu_sim.sitl.plant import KinematicPlant
        from pengu_sim.sitl.server import Server

        if kinematic:
            self.server = Server(KinematicPlant())
            self.chain = None
        else:
            plant = ChainPlant()
            if chain is not None:
                plant.chain = chain
            self.chain = plant.chain
            self.server = Server(plant, EmulatedRobot(plant))
        self.port = self.server.port
        self.thread = threading.Thread(target=self.server.serve, daemon=True)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.server.stop()
        self.thread.join(5)


def used_elsewhere(chain: XM430Chain) -> None:
    used = chain.servo(2)
    used.set(11, 1)  # velocity mode (the firmware's configure writes position mode back itself)
    used.set(48, 3000)
    used.set(52, 1000)  # position limits of another robot's joint
    used.set(34, 110)  # Min Voltage Limit 11.0 V
    used.set(63, 0x35)  # Shutdown with Input Voltage
    used.set(31, 60)  # Temperature Limit below the firmware's 70 degC warning


def test_through_the_robot_factory_servos_need_the_velocity_limit_only():
    """The firmware configures Return Delay Time, Drive Mode and Operating Mode itself at boot and
    talks at 1 Mbps: through the robot, factory servos (at the firmware's rate) lack only the
    Velocity Limit, which --fix raises through the firmware."""
    chain = XM430Chain(baud=1_000_000)
    with RobotOnPty(chain) as robot:
        res = _run("servo", "check", "--port", robot.port, "--json")
        assert res.exit_code == ServoError.exit_code, res.output
        d = json.loads(res.output.strip().splitlines()[0])
        assert d["via"] == "robot"
        assert bad(d["rows"]) == [(i, "Velocity Limit") for i in range(1, 6)]
        assert all(s.get(44) == 200 for s in chain.servos)
        res = _run("servo", "check", "--port", robot.port, "--via", "robot", "--fix", "--json")
        assert res.exit_code == 0, res.output
        fixed = [(r["id"], r["item"], r["fix"]) for r in rows(res) if r["fixed"]]
        assert fixed == [(i, "Velocity Limit", "wrote 258 (was 200)") for i in range(1, 6)]
        assert all(s.get(44) == preflight.NEEDED_VELOCITY_LIMIT for s in chain.servos)
        baud_rows = [r for r in rows(res) if r["item"] == "Baud Rate"]
        assert len(baud_rows) == 5 and all(r["ok"] and r["value"] == 1_000_000 for r in baud_rows)


def test_through_the_robot_servos_used_elsewhere_are_fixed():
    chain = XM430Chain(baud=1_000_000)
    for s in chain.servos:
        s.set(44, 258)
    used_elsewhere(chain)
    with RobotOnPty(chain) as robot:
        res = _run("servo", "check", "--port", robot.port, "--json")
        assert res.exit_code == ServoError.exit_code
        assert bad(rows(res)) == [(2, n) for n in sorted(
            ["Max Position Limit", "Min Position Limit", "Min Voltage Limit", "Shutdown", "Temperature Limit"])]
        text = _run("servo", "check", "--port", robot.port, "--fix")
        assert text.exit_code == 0, text.output
        assert "through the robot" in text.output and "changed 5 item(s)" in text.output
        used = chain.servo(2)
        assert [used.get(a) for a in (11, 48, 52, 34, 63, 31)] == [3, 4095, 0, 95, 0x34, 80]
        assert all(chain.servo(i).get(63) == 52 for i in (1, 3, 4, 5))  # the others untouched


def test_through_the_robot_a_missing_servo_is_reported():
    chain = XM430Chain(baud=1_000_000)
    for s in chain.servos:
        s.set(44, 258)
    chain.power_off(4)
    with RobotOnPty(chain) as robot:
        res = _run("servo", "check", "--port", robot.port, "--json")
        assert res.exit_code == ServoError.exit_code
        assert bad(rows(res)) == [(4, "ID")]
        (row,) = [r for r in rows(res) if r["id"] == 4]
        assert row["value"] == "no answer" and "not found by the firmware" in row["fix"]


def test_through_the_robot_nothing_is_written_while_it_stands():
    chain = XM430Chain(baud=1_000_000)
    with RobotOnPty(chain) as robot:
        from pengu.link.session import connect
        from pengu.protocol import generated as g

        with connect(robot.port) as client:
            client.command(g.Stand())
            from pengu.errors import Nacked

            with pytest.raises(Nacked, match="BAD_STATE"):
                client.servo_access(g.ServoWrite(joint=g.Joint.HIP_L, addr=44, size=4, value=300))
            import time

            time.sleep(0.3)
            res = _run("servo", "check", "--port", robot.port, "--fix")
            assert res.exit_code == ServoError.exit_code
            assert "not idle" in res.output and "torque off" in res.output, res.output
            client.command(g.Relax())
            # idle again: the check goes through this client's link (the hub routes each servo_reg back)
            res = _run("servo", "check", "--port", robot.port, "--json")
            assert res.exit_code == ServoError.exit_code and bad(rows(res)) == [(i, "Velocity Limit")
                                                                                for i in range(1, 6)]
        assert all(s.get(44) == 200 for s in chain.servos)


def test_through_the_robot_the_firmware_refuses_what_the_check_would_never_write():
    chain = XM430Chain(baud=1_000_000)
    with RobotOnPty(chain) as robot:
        from pengu.link.session import connect
        from pengu.protocol import generated as g

        with connect(robot.port) as client:
            for addr, size, value in ((7, 1, 9), (8, 1, 1), (44, 4, 100), (63, 1, 0x35), (116, 4, 2048)):
                from pengu.errors import Nacked

                with pytest.raises(Nacked, match="OUT_OF_RANGE"):
                    client.servo_access(g.ServoWrite(joint=g.Joint.TORSO_ROLL, addr=addr, size=size, value=value))
        s = chain.servo(1)
        assert (s.get(7), s.get(44), s.get(63)) == (1, 200, 52)


def test_through_the_robot_a_bad_value_is_one_line_naming_the_range():
    from pengu.errors import InvalidValue
    from pengu.servo.robot_bus import RobotBus

    with RobotOnPty(XM430Chain(baud=1_000_000)) as robot:
        with RobotBus(robot.port) as bus:
            with pytest.raises(InvalidValue, match=r"100 \(4 B\) is not what the firmware writes to Velocity "
                                                   r"Limit \(44\): allowed 258\.\.1023"):
                bus.write(1, 44, 4, 100, "write Velocity Limit")
            with pytest.raises(InvalidValue, match=r"address 8 is not written through the robot"):
                bus.write(1, 8, 1, 3, "write Baud Rate")


def test_through_sitl_without_a_bus_the_control_tables_answer():
    """The kinematic SITL has no servo bus: its robot answers from one emulated XM430 control
    table per joint, at the firmware's rate and Return Delay Time."""
    with RobotOnPty(kinematic=True) as robot:
        res = _run("servo", "check", "--port", robot.port, "--json")
        assert res.exit_code == ServoError.exit_code
        assert bad(rows(res)) == [(i, "Velocity Limit") for i in range(1, 6)]
        res = _run("servo", "check", "--port", robot.port, "--fix", "--json")
        assert res.exit_code == 0, res.output
        assert robot.server.robot.servo_tables[3].get(44) == preflight.NEEDED_VELOCITY_LIMIT


def test_through_the_robot_ids_must_be_its_id_map():
    with RobotOnPty(kinematic=True) as robot:
        res = CliRunner().invoke(cli, ["servo", "check", "--port", robot.port, "--ids", "1,2,3,4,6"])
        assert res.exit_code == 2 and "the robot's id map is 1,2,3,4,5" in res.output
        res = CliRunner().invoke(cli, ["servo", "check", "--port", robot.port, "--via", "robot", "-b", "57600"])
        assert res.exit_code == 2 and "--baud 57600: through the robot" in res.output


def test_the_hosts_writable_items_are_the_firmwares():
    shim = pytest.importorskip("pengu._shim")
    from pengu.servo.robot_bus import WRITABLE

    fw = {a: (size, lo, hi, req, allowed) for a, size, lo, hi, req, allowed in shim.SERVO_WRITABLE}
    host = {a: (w.size, w.lo, w.hi, w.required, (1 << 8 * w.size) - 1 if w.allowed is None else w.allowed)
            for a, w in WRITABLE.items()}
    assert host == fw
    # every fix the check makes is one the firmware takes; nothing it cannot fix is writable
    fixable = {it.addr: it for it in preflight.ITEMS if it.fix is not None}
    assert set(fixable) == set(fw)
    for addr, it in fixable.items():
        assert WRITABLE[addr].ok(it.fix(0)) and WRITABLE[addr].ok(it.fix(0xFF))
