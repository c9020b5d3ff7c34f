"""Host-side e-stop guarantees, through the board's main loop (pengu._shim.MainLoop) against the
XM430 emulator: whatever the host does with its side of the link, an estop turns every servo's
torque off in the cycle that reads it.

"Torque off" is read from the emulated servos themselves (Torque Enable(64) = 0), not from the
firmware's state."""
import pytest

from emu_board import Board, sync_writes
from fw_helpers import DT, FAULT, STANDING, WALKING, shim

from pengu.servo.xm430.control_table import TORQUE_ENABLE as TORQUE
GAIT = dict(gait=0, freq_hz=1.2, hip_phase_rad=4.19, leg_amp_rad=1.0, hip_amp_rad=0.2, hip_offset_rad=0.5,
            torso_amp_rad=0.0, torso_phase_rad=0.0, ramp_s=1.0)


def torque_off_everywhere(b: Board) -> bool:
    return all(not b.chain.servo(i).torque for i in range(1, 6))


def estop_cycle(b: Board, frame: bytes | None = None) -> None:
    """Send an estop (or ``frame``), run exactly one cycle, and check it took effect in it."""
    if frame is None:
        b.send("estop")
    else:
        b.m.send(frame)
    b.cycle(1)
    assert b.m.state == FAULT and b.m.torque_mask == 0
    assert torque_off_everywhere(b)
    assert sync_writes(b.packets)[0] == (TORQUE, b"\x00")  # the cycle's first write


def walking_board() -> Board:
    b = Board()
    b.send("set_telemetry_rate", rate_hz=100)
    b.stand()
    s = b.send("start")
    b.cycle(150)
    assert b.reply(s)[0] == "ack" and b.m.state == WALKING
    return b


def test_estop_with_the_host_not_reading_for_10_s():
    b = walking_board()
    b.m.host_reading = False  # the host's process hangs: nothing is read from the board for 10 s
    b.cycle(1000)  # (heartbeats keep arriving: the link watchdog does not act)
    assert b.m.state == WALKING and b.m.tx_overflows > 0  # telemetry dropped, counted
    estop_cycle(b)


def test_estop_behind_a_full_input_queue():
    b = walking_board()
    b.m.host_reading = False
    b.cycle(200)
    burst = b"".join(shim.encode_frame("heartbeat", 2000 + k, shim.encode_message("heartbeat", {}))
                     for k in range(120))  # 840 B of commands in front of it (the loop reads 896 B a cycle)
    estop_cycle(b, burst + shim.encode_frame("estop", 9000, shim.encode_message("estop", {})))
    assert b.m.host_bytes_waiting == 0


def test_estop_behind_more_than_a_cycle_reads_waits_only_for_the_bytes_in_front():
    """The loop reads at most 896 B a cycle (the parse must fit the period): an estop behind 300
    commands (2.1 KB) runs in the third cycle, not never (before: never, with a host not reading)."""
    b = walking_board()
    b.m.host_reading = False
    b.cycle(200)
    burst = b"".join(shim.encode_frame("heartbeat", 2000 + k, shim.encode_message("heartbeat", {}))
                     for k in range(300))
    b.m.send(burst + shim.encode_frame("estop", 9000, shim.encode_message("estop", {})))
    b.cycle(2)
    assert b.m.state == WALKING and b.m.host_bytes_waiting > 0
    b.cycle(1)
    assert b.m.state == FAULT and torque_off_everywhere(b) and b.m.host_bytes_waiting == 0


def test_estop_while_a_parameter_write_is_in_flight():
    b = walking_board()
    frame = shim.encode_frame("set_gait", 500, shim.encode_message("set_gait", GAIT))
    b.m.send(frame[:17])  # the first half arrives in this cycle ...
    b.cycle(1)
    assert b.m.state == WALKING
    # ... the rest, then the estop, in the next one: both parsed in order, the estop obeyed
    estop_cycle(b, frame[17:] + shim.encode_frame("estop", 501, shim.encode_message("estop", {})))
    assert b.reply(501)[0] == "ack" and b.reply(500)[0] in ("ack", "nack")


def test_estop_after_a_truncated_frame_needs_the_leading_delimiter():
    """A host killed mid-frame leaves half a frame on the line: the next frame's bytes join it (the
    CRC fails, counted). An estop sent with a leading 0x00 delimiter ends that garbage first and is
    obeyed in its cycle; a host must send estop so."""
    b = walking_board()
    frame = shim.encode_frame("set_gait", 600, shim.encode_message("set_gait", GAIT))
    b.m.send(frame[:20])
    b.cycle(1)
    estop_cycle(b, b"\x00" + shim.encode_frame("estop", 601, shim.encode_message("estop", {})))


@pytest.mark.parametrize("after_s", [0.05, 0.4, 0.9])
def test_estop_during_the_stand_up_ramp(after_s):
    b = Board()
    b.send("stand")
    b.cycle(int(round(after_s / DT)))
    assert b.m.torque_mask == 0x1F and b.m.state == STANDING
    estop_cycle(b)
