"""The core's main loop (pengu::MainLoop: boot, cycle) as the board runs it, through the shim over
the XM430 emulator: boot configures the servos, one sync read and one goal sync write per cycle,
goals before torque-on, replies in the same cycle, the clock may wrap, info carries what boot found."""
import pytest

from emu_board import SYNC_READ, SYNC_WRITE, Board, sync_writes, tick_to_rad
from fw_helpers import IDLE, STANDING, shim
from pengu.servo.xm430 import XM430Chain

from pengu.servo.xm430 import control_table as ct

GOAL, TORQUE = ct.GOAL_POSITION, ct.TORQUE_ENABLE


@pytest.fixture
def board():
    chain = XM430Chain(positions=[2048 + 100 * i for i in range(1, 6)])  # not at the standing pose
    return Board(chain)


def kinds(packets):
    return [p[7] for p in packets]


def test_boot_finds_and_configures_every_servo(board):
    assert board.found == 0x1F
    assert all(board.reg(i, 11) == 3 for i in range(1, 6))  # position mode


def test_idle_cycles_read_once_and_write_nothing(board):
    for _ in range(5):
        board.cycle()
        assert kinds(board.packets).count(SYNC_READ) == 1 and SYNC_WRITE not in kinds(board.packets)


def test_stand_writes_the_present_pose_before_torque_on_and_replies_at_once(board):
    s = board.send("stand")
    board.cycle()
    assert board.reply(s)[0] == "ack" and board.m.state == STANDING
    assert board.m.last_cycle_bus_s < 4e-3  # the torque-on cycle: sync writes, no replies to wait for
    order = [a for a, _ in sync_writes(board.packets)]
    assert order.index(GOAL) < order.index(TORQUE)
    assert [board.reg(i, GOAL) for i in range(1, 6)] == [2048 + 100 * i for i in range(1, 6)]
    board.cycle()
    k = kinds(board.packets)
    assert k.count(SYNC_READ) == 1 and [a for a, _ in sync_writes(board.packets)] == [GOAL]


def test_stand_up_reaches_the_standing_pose_across_a_clock_wrap(board):
    board.t = 4294.967296 - 0.5  # the microsecond clock wraps half a second in
    board.send("stand")
    board.cycle(150)
    hip = shim.DEFAULT_GAIT["hip_offset_rad"]
    assert tick_to_rad(board.chain.servo(2).position) == pytest.approx(hip, abs=0.01)
    assert tick_to_rad(board.chain.servo(4).position) == pytest.approx(0.0, abs=0.01)
    assert board.m.state == STANDING


def test_info_carries_what_the_loop_knows(board):
    board.cycle(100)
    info = board.info()
    assert info["state"] == IDLE and info["servos_found"] == 0x1F and info["board"] == 2
    assert info["imu_ok"] == 1 and info["imu_calibration"] == [3, 3, 3, 3]
    assert info["servo_watchdog"] == [1] * 5 and info["servo_temperature_c"] == [30.0] * 5


# ---------------------------------------------------------------- first power-on: the MCU watchdog and the IMU start

def test_the_mcu_watchdog_is_armed_before_the_imu_start_with_a_window_that_holds_it():
    """Finding 7: the watchdog was armed only after imu.begin() (whose wait for the chip id has no
    bound: a bad IMU hung the boot for ever), and an IMU restart (~0.9 s) ran in a 1.0 s window."""
    from emu_board import Board
    seen = []
    b = Board(boot=False, connect=False)
    begin = b._imu_begin

    def imu_begin():
        seen.append(b.m.watchdog_armed_ms)
        return begin()
    b.m = shim.MainLoop(b._transact, b._imu_read, imu_begin)
    b.found = b.m.boot()
    assert seen == [shim.MAIN_LOOP_WATCHDOG_IMU_START_MS] and seen[0] >= 4 * 900
    assert b.m.watchdog_armed_ms == shim.MAIN_LOOP_WATCHDOG_MS  # the cycle's window after boot
    # an IMU restart from the loop (torque off): the long window around it, then the short again
    b.imu_present = False
    b.imu_begun = False
    b.cycle(250)
    assert len(seen) >= 2 and all(ms == shim.MAIN_LOOP_WATCHDOG_IMU_START_MS for ms in seen)
    assert b.m.watchdog_armed_ms == shim.MAIN_LOOP_WATCHDOG_MS


def test_after_a_watchdog_reset_the_boot_does_not_start_the_imu():
    """A start that hung once would hang every boot: after a watchdog reset the IMU is started
    from the loop instead, so the host can connect and see it missing."""
    from emu_board import Board
    b = Board(boot=False, connect=False)
    b.m.watchdog_caused_last_reset = True
    b.found = b.m.boot()
    assert b.found == 0x1F and b.m.imu_begins == 0 and not b.m.imu_ok
    b.cycle(250)
    assert b.m.imu_begins >= 1 and b.m.imu_ok
