# generated from protocol/schema.toml — do not edit
"""The message table of the Python codec (generated; use pengu.protocol.codec).

Regenerate with `pengu protocol gen`; `pengu protocol check` fails when stale.
"""
# fmt: off
from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum, IntFlag

from pengu.protocol.spec import FieldSpec, Message, MessageSpec

SCHEMA_HASH = 0xF7322617
PROTOCOL_VERSION = 3
MAX_PAYLOAD = 200
HANDSHAKE_IDS = frozenset({0, 1})
HANDSHAKE_PREFIX_FORMAT = "<HI"  # protocol_version u16, schema_hash u32 (frozen)


class Joint(IntEnum):
    "Index of a joint in every 5-element joint array."

    TORSO_ROLL = 0
    HIP_L = 1
    HIP_R = 2
    LEG_L = 3
    LEG_R = 4


class State(IntEnum):
    "Controller state machine. FAULT is latched until clear_fault."

    IDLE = 0
    STANDING = 1
    WALKING = 2
    STOPPING = 3
    FAULT = 4


class Gait(IntEnum):
    "Torso-roll behaviour: U holds zero world roll, R rolls over the stance leg."

    U = 0
    R = 1


class Stance(IntEnum):
    "Which leg the gait phase puts in stance."

    NONE = 0
    LEFT = 1
    RIGHT = 2


class Board(IntEnum):
    "What the firmware runs on."

    UNKNOWN = 0
    MKR_WIFI_1010 = 1
    HOST_SITL = 2


class NackReason(IntEnum):
    "Why the firmware refused a command. BUSY: the command queue of this control tick is full (8 commands); send it again. IMU_SIGN: the IMU roll did not follow the torso servo at stand (value = the measured slope); fix the mounting remap (set_imu_mount)."

    NONE = 0
    OUT_OF_RANGE = 1
    BAD_STATE = 2
    UNKNOWN_MESSAGE = 3
    NOT_CONNECTED = 4
    FAULT_LATCHED = 5
    BAD_LENGTH = 6
    SCHEMA_MISMATCH = 7
    BUSY = 8
    IMU_SIGN = 9


class EventKind(IntEnum):
    "What an event frame reports. EXCITE_START: an excite was accepted; EXCITE_END: its signal is over (the goals hold the centre pose, or are back at the start pose after a stop)."

    STATE_CHANGE = 0
    FAULT = 1
    FAULT_CLEARED = 2
    WATCHDOG = 3
    FALL = 4
    ESTOP = 5
    GAIT_CHANGED = 6
    LIMITS_CHANGED = 7
    CALIBRATION_CHANGED = 8
    BOOT = 9
    EXCITE_START = 10
    EXCITE_END = 11


class ServoWatchdog(IntEnum):
    "A servo's Bus Watchdog (addr 98) as the firmware last saw it."

    UNKNOWN = 0
    OFF = 1
    ARMED = 2
    TRIPPED = 3


class ServoResult(IntEnum):
    "How a servo register access (servo_read, servo_write) went on the robot's servo bus. TIMEOUT: no status packet (the servo is missing, off, or at another baud rate). BAD_REPLY: a reply with a bad CRC, length or id. TX_FAILED: the instruction could not be sent. REFUSED: the servo answered with an error (servo_error holds its error byte). TORQUE_ON: the write was not sent: the servo's Torque Enable (64) reads 1."

    OK = 0
    TIMEOUT = 1
    BAD_REPLY = 2
    TX_FAILED = 3
    REFUSED = 4
    TORQUE_ON = 5


class TelemetryProfile(IntEnum):
    "What the firmware sends at the telemetry rate. DEFAULT: the telemetry frame. SYSID: the telemetry frame and, right after it, a telemetry_sysid frame of the same tick (what system identification needs besides)."

    DEFAULT = 0
    SYSID = 1


class ExciteSignal(IntEnum):
    "The excite message's signal. CHIRP: amp * sin(2 pi (f_start t + (f_end - f_start) t^2 / (2 duration))), frequency linear in time. MULTISINE: (amp / N) * sum over k = 1..N of sin(2 pi k f_start t + phi_k), harmonics of f_start up to f_end (N = floor(f_end / f_start), at most robot.toml [excite] multisine_max_components) with Schroeder phases phi_k = -pi k (k - 1) / N; its peak is amp at most."

    CHIRP = 0
    MULTISINE = 1


class Fault(IntFlag):
    "Fault flags (telemetry.fault_flags, event.fault_flags). SERVO_VOLTAGE (a warning, not latched): a servo reports an input-voltage alert (XM430-W350 rated 10-14.8 V). IMU_SIGN (not latched, cleared by relax): the stand check found the IMU roll not following the torso servo; start is refused."

    WATCHDOG = 1 << 0
    FALL = 1 << 1
    ESTOP = 1 << 2
    SERVO_ERROR = 1 << 3
    IMU_ERROR = 1 << 4
    LOW_BATTERY = 1 << 5
    OVERTEMP = 1 << 6
    SERVO_VOLTAGE = 1 << 7
    IMU_SIGN = 1 << 8


@dataclass(frozen=True)
class Hello(Message):
    "hello (id 0, host_to_robot): Start of a session. The firmware answers with info; it accepts other commands only after a hello whose schema_hash equals its own."

    NAME = "hello"
    ID = 0
    SIZE = 6

    protocol_version: int = 0  # Host's [protocol].version
    schema_hash: int = 0  # Host's schema hash


@dataclass(frozen=True)
class Info(Message):
    "info (id 1, robot_to_host): Answer to hello: who the firmware is and what it found at boot."

    NAME = "info"
    ID = 1
    SIZE = 96

    protocol_version: int = 0  # Firmware's [protocol].version
    schema_hash: int = 0  # Firmware's schema hash
    fw_version: tuple[int, ...] = (0, 0, 0)  # major, minor, patch
    board: Board = Board.UNKNOWN
    state: State = State.IDLE
    servo_ids: tuple[int, ...] = (0, 0, 0, 0, 0)  # Dynamixel id of each joint (Joint order)
    servos_found: int = 0  # [0, 31]: Bit j set: joint j's servo answered a ping
    imu_ok: int = 0  # [0, 1]
    imu_calibration: tuple[int, ...] = (0, 0, 0, 0)  # [0, 3]: BNO055 system, gyro, accel, mag calibration (0-3)
    bus_voltage_v: float = 0.0  # V
    control_rate_hz: int = 0  # Hz
    servo_model: tuple[int, ...] = (0, 0, 0, 0, 0)  # Model number each joint's servo reported (1020 = XM430-W350; 0 = not found)
    servo_voltage_v: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # V: Present Input Voltage per servo (0 = unknown)
    servo_temperature_c: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # degC: Present Temperature per servo (0 = unknown)
    servo_hw_error: tuple[int, ...] = (0, 0, 0, 0, 0)  # Hardware Error Status (addr 70) per servo: bit 0 input voltage, 2 overheating, 3 encoder, 4 electrical shock, 5 overload
    servo_watchdog: tuple[ServoWatchdog, ...] = (ServoWatchdog.UNKNOWN, ServoWatchdog.UNKNOWN, ServoWatchdog.UNKNOWN, ServoWatchdog.UNKNOWN, ServoWatchdog.UNKNOWN)  # Bus Watchdog state per servo
    bus_errors: int = 0  # Servo bus calls that failed (timeout, bad reply) since boot
    imu_retries: int = 0  # Times the firmware tried to start a missing IMU again since boot
    tx_overflows: int = 0  # Frames to the host the firmware dropped since boot because its output buffer was full (a host that does not read; telemetry is dropped first)


@dataclass(frozen=True)
class Ack(Message):
    "ack (id 2, robot_to_host): A command was accepted."

    NAME = "ack"
    ID = 2
    SIZE = 3

    ack_seq: int = 0  # Sequence number of the accepted frame
    msg_id: int = 0  # Id of the accepted message


@dataclass(frozen=True)
class Nack(Message):
    "nack (id 3, robot_to_host): A command was refused. For OUT_OF_RANGE, field is the index of the offending field in its message and value what was received."

    NAME = "nack"
    ID = 3
    SIZE = 9

    ack_seq: int = 0  # Sequence number of the refused frame
    msg_id: int = 0  # Id of the refused message
    reason: NackReason = NackReason.NONE
    field: int = 0  # Field index, 255 when no single field is at fault
    value: float = 0.0  # The offending value (NaN when none)


@dataclass(frozen=True)
class SetGait(Message):
    "set_gait (id 4, host_to_robot): Gait parameters (docs/DESIGN.md §2). Accepted in any state but FAULT; while walking the change is blended in without a jump in phase or position."

    NAME = "set_gait"
    ID = 4
    SIZE = 33

    gait: Gait = Gait.U
    freq_hz: float = 0.0  # Hz, [0.2, 2.5]: Stride frequency f
    hip_phase_rad: float = 0.0  # rad, [0.0, 6.2832]: Hip phase relative to the legs
    leg_amp_rad: float = 0.0  # rad, [0.0, 2.618]: Crank amplitude A_leg (peak-to-peak: the crank swings +-A_leg/2)
    hip_amp_rad: float = 0.0  # rad, [0.0, 0.7854]: Hip amplitude A_hip (peak-to-peak: the hip swings +-A_hip/2 about the offset)
    hip_offset_rad: float = 0.0  # rad, [-0.7854, 1.0472]: Hip offset theta_hip
    torso_amp_rad: float = 0.0  # rad, [0.0, 0.5236]: Gait R roll-target amplitude
    torso_phase_rad: float = 0.0  # rad, [-3.1416, 3.1416]: Gait R roll-target phase lag
    ramp_s: float = 0.0  # s, [0.1, 10.0]: Amplitude ramp time into and out of the gait


@dataclass(frozen=True)
class Start(Message):
    "start (id 5, host_to_robot): Start walking with the current gait (from IDLE it stands up first)."

    NAME = "start"
    ID = 5
    SIZE = 0


@dataclass(frozen=True)
class Stop(Message):
    "stop (id 6, host_to_robot): Ramp the gait amplitude down to the standing pose."

    NAME = "stop"
    ID = 6
    SIZE = 0


@dataclass(frozen=True)
class Estop(Message):
    "estop (id 7, host_to_robot): Emergency stop: torque off on every servo now; latches FAULT (ESTOP)."

    NAME = "estop"
    ID = 7
    SIZE = 0


@dataclass(frozen=True)
class Heartbeat(Message):
    "heartbeat (id 8, host_to_robot): Feeds the link watchdog. Any valid frame does too; this one carries nothing else."

    NAME = "heartbeat"
    ID = 8
    SIZE = 0


@dataclass(frozen=True)
class SetTelemetryRate(Message):
    "set_telemetry_rate (id 9, host_to_robot): Telemetry frames per second (0 stops telemetry). The firmware sends at the nearest divisor of its control rate."

    NAME = "set_telemetry_rate"
    ID = 9
    SIZE = 2

    rate_hz: int = 0  # Hz, [0, 100]


@dataclass(frozen=True)
class Stand(Message):
    "stand (id 10, host_to_robot): Torque on and move smoothly from the present pose to the neutral standing pose (IDLE -> STANDING)."

    NAME = "stand"
    ID = 10
    SIZE = 0


@dataclass(frozen=True)
class Relax(Message):
    "relax (id 11, host_to_robot): Torque off from STANDING (STANDING -> IDLE)."

    NAME = "relax"
    ID = 11
    SIZE = 0


@dataclass(frozen=True)
class ClearFault(Message):
    "clear_fault (id 12, host_to_robot): Clear a latched fault (FAULT -> IDLE, torque stays off)."

    NAME = "clear_fault"
    ID = 12
    SIZE = 0


@dataclass(frozen=True)
class SetLimits(Message):
    "set_limits (id 13, host_to_robot): Safety limits. Accepted only in IDLE or STANDING."

    NAME = "set_limits"
    ID = 13
    SIZE = 12

    vel_limit_rad_s: float = 0.0  # rad/s, [0.1, 6.1785]: Commanded-goal velocity limit (default 354 deg/s = 6.17847 rad/s)
    watchdog_s: float = 0.0  # s, [0.1, 10.0]: Host silence before the gait ramps to a stop
    fall_angle_rad: float = 0.0  # rad, [0.1745, 1.5708]: Roll or pitch beyond this is a fall (torque off)


@dataclass(frozen=True)
class SetCalibration(Message):
    "set_calibration (id 14, host_to_robot): Servo id map and per-joint calibration. Accepted only in IDLE."

    NAME = "set_calibration"
    ID = 14
    SIZE = 30

    servo_ids: tuple[int, ...] = (0, 0, 0, 0, 0)  # [0, 252]: Dynamixel id of each joint
    zero_offset_rad: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # rad, [-3.1416, 3.1416]: Servo angle at the joint's zero
    direction: tuple[int, ...] = (0, 0, 0, 0, 0)  # [-1, 1]: +1 or -1: servo sense relative to the joint's


@dataclass(frozen=True)
class SetImuMount(Message):
    "set_imu_mount (id 17, host_to_robot): How the IMU is mounted: torso axis i (x forward, y left, z up) = sign[i] * IMU axis axis[i]. Must be a rotation (a signed permutation with determinant +1). Accepted only in IDLE; kept in RAM like the calibration. Default: axis 0, 1, 2 and sign +1."

    NAME = "set_imu_mount"
    ID = 17
    SIZE = 6

    axis: tuple[int, ...] = (0, 0, 0)  # [0, 2]: IMU axis (0 x, 1 y, 2 z) of each torso axis
    sign: tuple[int, ...] = (0, 0, 0)  # [-1, 1]: +1 or -1 per torso axis


@dataclass(frozen=True)
class SetTelemetryProfile(Message):
    "set_telemetry_profile (id 21, host_to_robot): What the firmware sends at the telemetry rate (enum TelemetryProfile). Accepted in any state; back to DEFAULT at boot."

    NAME = "set_telemetry_profile"
    ID = 21
    SIZE = 1

    profile: TelemetryProfile = TelemetryProfile.DEFAULT


@dataclass(frozen=True)
class ServoRead(Message):
    "servo_read (id 18, host_to_robot): Read size bytes at addr of the control table of joint's servo (the id of the firmware's id map) over the robot's servo bus. Accepted only with torque off (IDLE or FAULT); size 1, 2 or 4 and addr + size <= 147. The ack comes in the tick that takes it, then a servo_reg frame with the result."

    NAME = "servo_read"
    ID = 18
    SIZE = 4

    joint: Joint = Joint.TORSO_ROLL
    addr: int = 0  # [0, 146]: Control-table address (XM430-W350: 0-146)
    size: int = 0  # [1, 4]: Bytes: 1, 2 or 4


@dataclass(frozen=True)
class ServoWrite(Message):
    "servo_write (id 19, host_to_robot): Write value to one control-table item of joint's servo, then read it back (servo_reg). Accepted only with torque off (IDLE or FAULT), and only for the items the preflight check fixes with a value that meets the firmware's needs (nack OUT_OF_RANGE naming addr or value otherwise): Return Delay Time (9) 10, Drive Mode (10) 0, Operating Mode (11) 3, Temperature Limit (31) 72-80, Max Voltage Limit (32) 148-160, Min Voltage Limit (34) 95-100, Velocity Limit (44) 258-1023, Max Position Limit (48) 4095, Min Position Limit (52) 0, Shutdown (63) with bits 2, 4, 5 set and bit 0 clear. The firmware reads Torque Enable (64) first and does not write while it is 1; the servo is configured again afterwards."

    NAME = "servo_write"
    ID = 19
    SIZE = 8

    joint: Joint = Joint.TORSO_ROLL
    addr: int = 0  # [0, 146]: Control-table address
    size: int = 0  # [1, 4]: Bytes: the item's size (1, 2 or 4)
    value: int = 0  # Raw register value (little-endian on the servo bus)


@dataclass(frozen=True)
class Excite(Message):
    "excite (id 23, host_to_robot): Per-joint excitation for identification (robot on a stand or a joint alone): every joint in joint_mask follows centre + envelope * signal, centre = its goal when accepted + offset_rad; the other joints hold their goals, the torso roll loop is suspended. The envelope and the offset rise over robot.toml [excite] taper_s, the envelope falls over the last taper_s; then the goals hold the centre until stop (offset back over taper_s) or relax. The goals pass the joint clamps and the velocity limit like gait goals; e-stop and faults end it with torque off; stop, the link watchdog, low battery and overtemp end the signal within taper_s and bring the offset back. Accepted only in STANDING after the stand-up (BAD_STATE otherwise, and while low battery or overtemp); refused OUT_OF_RANGE when a centre +- amp leaves a joint's range (field offset_rad or amp_rad), f_end_hz < f_start_hz, or the peak speed amp * (2 pi f_end + 1.5 / taper_s) + |offset| * 1.5 / taper_s exceeds the velocity limit (field f_end_hz). While it runs or holds, start and set_gait get BAD_STATE."

    NAME = "excite"
    ID = 23
    SIZE = 22

    joint_mask: int = 0  # [1, 31]: Bit j: joint j is excited (31: all)
    signal: ExciteSignal = ExciteSignal.CHIRP
    amp_rad: float = 0.0  # rad, [0.0, 2.5]: Peak amplitude (the goal swings +-amp about the centre)
    offset_rad: float = 0.0  # rad, [-2.5, 2.5]: Centre relative to the joint's goal when accepted
    f_start_hz: float = 0.0  # Hz, [0.05, 20.0]: Chirp start frequency; multisine base frequency
    f_end_hz: float = 0.0  # Hz, [0.05, 20.0]: Chirp end frequency; multisine highest harmonic at most this
    duration_s: float = 0.0  # s, [2.0, 300.0]: Length of the signal, tapers included


@dataclass(frozen=True)
class ServoReg(Message):
    "servo_reg (id 20, robot_to_host): The result of a servo_read or servo_write, sent in the tick that ran it (after its ack)."

    NAME = "servo_reg"
    ID = 20
    SIZE = 14

    request_seq: int = 0  # Sequence number of the servo_read / servo_write frame
    msg_id: int = 0  # 18 servo_read, 19 servo_write
    joint: Joint = Joint.TORSO_ROLL
    servo_id: int = 0  # The Dynamixel id it went to (the firmware's id map)
    addr: int = 0
    size: int = 0
    result: ServoResult = ServoResult.OK
    servo_error: int = 0  # The status packet's error byte (bit 7: hardware error alert; 0 when none came)
    value: int = 0  # The raw value read (for a write: read back after it); 0 unless result is OK


@dataclass(frozen=True)
class TelemetrySysid(Message):
    "telemetry_sysid (id 22, robot_to_host): Profile SYSID: sent right after the telemetry frame of the same tick (same time_ms), with what identification needs besides."

    NAME = "telemetry_sysid"
    ID = 22
    SIZE = 94

    time_ms: int = 0  # ms: Firmware time since boot (the telemetry frame's)
    tick: int = 0  # Control ticks since boot
    tick_us: int = 0  # us: The board's microsecond clock at the tick (wraps after 2^32 us)
    servo_goal_rad: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # rad: Goal Position as written to each servo this tick: after the joint clamps, the velocity limit and the calibration (servo side, 0 = tick 2048; Joint order); NaN where none was written (torque off)
    vel_rad_s: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # rad/s: Present Velocity (joint side, Joint order)
    servo_voltage_v: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # V: Present Input Voltage per servo (0 = unknown)
    servo_temperature_c: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # degC: Present Temperature per servo (0 = unknown)
    torque_mask: int = 0  # Bit j: joint j's torque on after this tick
    ok_mask: int = 0  # Bit j: joint j's servo answered this tick (else its values are the last read)


@dataclass(frozen=True)
class Telemetry(Message):
    "telemetry (id 15, robot_to_host): One control tick's state, at the telemetry rate."

    NAME = "telemetry"
    ID = 15
    SIZE = 127

    time_ms: int = 0  # ms: Firmware time since boot
    state: State = State.IDLE
    gait: Gait = Gait.U
    stance: Stance = Stance.NONE
    phase_rad: float = 0.0  # rad: Gait phase omega*t, wrapped to [0, 2pi)
    amp_scale: float = 0.0  # Ramp factor 0..1 applied to the gait amplitudes
    goal_rad: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # rad: Commanded joint angle after all limits (Joint order)
    pos_rad: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # rad: Present joint angle (Joint order)
    current_a: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)  # A: Present current (Joint order)
    bus_voltage_v: float = 0.0  # V
    quat: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)  # IMU orientation quaternion w, x, y, z (world from torso)
    gyro_rad_s: tuple[float, ...] = (0.0, 0.0, 0.0)  # rad/s: IMU angular rate x, y, z (torso frame)
    roll_est_rad: float = 0.0  # rad: Torso roll estimate in the world frame
    roll_target_rad: float = 0.0  # rad: Torso roll target of the roll controller
    fault_flags: int = 0  # Fault bits
    loop_overruns: int = 0  # Control ticks that ran past their period since boot
    vel_clip_count: int = 0  # Goal updates clipped by the velocity limit since boot
    rx_errors: int = 0  # Received frames dropped (CRC, length, schema) since boot


@dataclass(frozen=True)
class Event(Message):
    "event (id 16, robot_to_host): Something happened: every state transition, fault, watchdog trip and configuration change."

    NAME = "event"
    ID = 16
    SIZE = 9

    time_ms: int = 0  # ms
    kind: EventKind = EventKind.STATE_CHANGE
    state_from: State = State.IDLE
    state_to: State = State.IDLE
    fault_flags: int = 0


MESSAGES: tuple[MessageSpec, ...] = (
    MessageSpec(
        id=0, name='hello', cls=Hello, format='<HI', size=6,
        direction='host_to_robot',
        doc="Start of a session. The firmware answers with info; it accepts other commands only after a hello whose schema_hash equals its own.",
        fields=(
            FieldSpec(0, 'protocol_version', 'u16', 'u16', 1, False, '', None, None, None, "Host's [protocol].version"),
            FieldSpec(1, 'schema_hash', 'u32', 'u32', 1, False, '', None, None, None, "Host's schema hash"),
        ),
    ),
    MessageSpec(
        id=1, name='info', cls=Info, format='<HI3BBB5BBB4BfH5H5f5f5B5BHHI', size=96,
        direction='robot_to_host',
        doc="Answer to hello: who the firmware is and what it found at boot.",
        fields=(
            FieldSpec(0, 'protocol_version', 'u16', 'u16', 1, False, '', None, None, None, "Firmware's [protocol].version"),
            FieldSpec(1, 'schema_hash', 'u32', 'u32', 1, False, '', None, None, None, "Firmware's schema hash"),
            FieldSpec(2, 'fw_version', 'u8', 'u8', 3, True, '', None, None, None, "major, minor, patch"),
            FieldSpec(3, 'board', 'Board', 'u8', 1, False, '', None, None, Board, ""),
            FieldSpec(4, 'state', 'State', 'u8', 1, False, '', None, None, State, ""),
            FieldSpec(5, 'servo_ids', 'u8', 'u8', 5, True, '', None, None, None, "Dynamixel id of each joint (Joint order)"),
            FieldSpec(6, 'servos_found', 'u8', 'u8', 1, False, '', 0, 31, None, "Bit j set: joint j's servo answered a ping"),
            FieldSpec(7, 'imu_ok', 'u8', 'u8', 1, False, '', 0, 1, None, ""),
            FieldSpec(8, 'imu_calibration', 'u8', 'u8', 4, True, '', 0, 3, None, "BNO055 system, gyro, accel, mag calibration (0-3)"),
            FieldSpec(9, 'bus_voltage_v', 'f32', 'f32', 1, False, 'V', None, None, None, ""),
            FieldSpec(10, 'control_rate_hz', 'u16', 'u16', 1, False, 'Hz', None, None, None, ""),
            FieldSpec(11, 'servo_model', 'u16', 'u16', 5, True, '', None, None, None, "Model number each joint's servo reported (1020 = XM430-W350; 0 = not found)"),
            FieldSpec(12, 'servo_voltage_v', 'f32', 'f32', 5, True, 'V', None, None, None, "Present Input Voltage per servo (0 = unknown)"),
            FieldSpec(13, 'servo_temperature_c', 'f32', 'f32', 5, True, 'degC', None, None, None, "Present Temperature per servo (0 = unknown)"),
            FieldSpec(14, 'servo_hw_error', 'u8', 'u8', 5, True, '', None, None, None, "Hardware Error Status (addr 70) per servo: bit 0 input voltage, 2 overheating, 3 encoder, 4 electrical shock, 5 overload"),
            FieldSpec(15, 'servo_watchdog', 'ServoWatchdog', 'u8', 5, True, '', None, None, ServoWatchdog, "Bus Watchdog state per servo"),
            FieldSpec(16, 'bus_errors', 'u16', 'u16', 1, False, '', None, None, None, "Servo bus calls that failed (timeout, bad reply) since boot"),
            FieldSpec(17, 'imu_retries', 'u16', 'u16', 1, False, '', None, None, None, "Times the firmware tried to start a missing IMU again since boot"),
            FieldSpec(18, 'tx_overflows', 'u32', 'u32', 1, False, '', None, None, None, "Frames to the host the firmware dropped since boot because its output buffer was full (a host that does not read; telemetry is dropped first)"),
        ),
    ),
    MessageSpec(
        id=2, name='ack', cls=Ack, format='<HB', size=3,
        direction='robot_to_host',
        doc="A command was accepted.",
        fields=(
            FieldSpec(0, 'ack_seq', 'u16', 'u16', 1, False, '', None, None, None, "Sequence number of the accepted frame"),
            FieldSpec(1, 'msg_id', 'u8', 'u8', 1, False, '', None, None, None, "Id of the accepted message"),
        ),
    ),
    MessageSpec(
        id=3, name='nack', cls=Nack, format='<HBBBf', size=9,
        direction='robot_to_host',
        doc="A command was refused. For OUT_OF_RANGE, field is the index of the offending field in its message and value what was received.",
        fields=(
            FieldSpec(0, 'ack_seq', 'u16', 'u16', 1, False, '', None, None, None, "Sequence number of the refused frame"),
            FieldSpec(1, 'msg_id', 'u8', 'u8', 1, False, '', None, None, None, "Id of the refused message"),
            FieldSpec(2, 'reason', 'NackReason', 'u8', 1, False, '', None, None, NackReason, ""),
            FieldSpec(3, 'field', 'u8', 'u8', 1, False, '', None, None, None, "Field index, 255 when no single field is at fault"),
            FieldSpec(4, 'value', 'f32', 'f32', 1, False, '', None, None, None, "The offending value (NaN when none)"),
        ),
    ),
    MessageSpec(
        id=4, name='set_gait', cls=SetGait, format='<Bffffffff', size=33,
        direction='host_to_robot',
        doc="Gait parameters (docs/DESIGN.md §2). Accepted in any state but FAULT; while walking the change is blended in without a jump in phase or position.",
        fields=(
            FieldSpec(0, 'gait', 'Gait', 'u8', 1, False, '', None, None, Gait, ""),
            FieldSpec(1, 'freq_hz', 'f32', 'f32', 1, False, 'Hz', 0.2, 2.5, None, "Stride frequency f"),
            FieldSpec(2, 'hip_phase_rad', 'f32', 'f32', 1, False, 'rad', 0.0, 6.2832, None, "Hip phase relative to the legs"),
            FieldSpec(3, 'leg_amp_rad', 'f32', 'f32', 1, False, 'rad', 0.0, 2.618, None, "Crank amplitude A_leg (peak-to-peak: the crank swings +-A_leg/2)"),
            FieldSpec(4, 'hip_amp_rad', 'f32', 'f32', 1, False, 'rad', 0.0, 0.7854, None, "Hip amplitude A_hip (peak-to-peak: the hip swings +-A_hip/2 about the offset)"),
            FieldSpec(5, 'hip_offset_rad', 'f32', 'f32', 1, False, 'rad', -0.7854, 1.0472, None, "Hip offset theta_hip"),
            FieldSpec(6, 'torso_amp_rad', 'f32', 'f32', 1, False, 'rad', 0.0, 0.5236, None, "Gait R roll-target amplitude"),
            FieldSpec(7, 'torso_phase_rad', 'f32', 'f32', 1, False, 'rad', -3.1416, 3.1416, None, "Gait R roll-target phase lag"),
            FieldSpec(8, 'ramp_s', 'f32', 'f32', 1, False, 's', 0.1, 10.0, None, "Amplitude ramp time into and out of the gait"),
        ),
    ),
    MessageSpec(
        id=5, name='start', cls=Start, format='<', size=0,
        direction='host_to_robot',
        doc="Start walking with the current gait (from IDLE it stands up first).",
        fields=(),
    ),
    MessageSpec(
        id=6, name='stop', cls=Stop, format='<', size=0,
        direction='host_to_robot',
        doc="Ramp the gait amplitude down to the standing pose.",
        fields=(),
    ),
    MessageSpec(
        id=7, name='estop', cls=Estop, format='<', size=0,
        direction='host_to_robot',
        doc="Emergency stop: torque off on every servo now; latches FAULT (ESTOP).",
        fields=(),
    ),
    MessageSpec(
        id=8, name='heartbeat', cls=Heartbeat, format='<', size=0,
        direction='host_to_robot',
        doc="Feeds the link watchdog. Any valid frame does too; this one carries nothing else.",
        fields=(),
    ),
    MessageSpec(
        id=9, name='set_telemetry_rate', cls=SetTelemetryRate, format='<H', size=2,
        direction='host_to_robot',
        doc="Telemetry frames per second (0 stops telemetry). The firmware sends at the nearest divisor of its control rate.",
        fields=(
            FieldSpec(0, 'rate_hz', 'u16', 'u16', 1, False, 'Hz', 0, 100, None, ""),
        ),
    ),
    MessageSpec(
        id=10, name='stand', cls=Stand, format='<', size=0,
        direction='host_to_robot',
        doc="Torque on and move smoothly from the present pose to the neutral standing pose (IDLE -> STANDING).",
        fields=(),
    ),
    MessageSpec(
        id=11, name='relax', cls=Relax, format='<', size=0,
        direction='host_to_robot',
        doc="Torque off from STANDING (STANDING -> IDLE).",
        fields=(),
    ),
    MessageSpec(
        id=12, name='clear_fault', cls=ClearFault, format='<', size=0,
        direction='host_to_robot',
        doc="Clear a latched fault (FAULT -> IDLE, torque stays off).",
        fields=(),
    ),
    MessageSpec(
        id=13, name='set_limits', cls=SetLimits, format='<fff', size=12,
        direction='host_to_robot',
        doc="Safety limits. Accepted only in IDLE or STANDING.",
        fields=(
            FieldSpec(0, 'vel_limit_rad_s', 'f32', 'f32', 1, False, 'rad/s', 0.1, 6.1785, None, "Commanded-goal velocity limit (default 354 deg/s = 6.17847 rad/s)"),
            FieldSpec(1, 'watchdog_s', 'f32', 'f32', 1, False, 's', 0.1, 10.0, None, "Host silence before the gait ramps to a stop"),
            FieldSpec(2, 'fall_angle_rad', 'f32', 'f32', 1, False, 'rad', 0.1745, 1.5708, None, "Roll or pitch beyond this is a fall (torque off)"),
        ),
    ),
    MessageSpec(
        id=14, name='set_calibration', cls=SetCalibration, format='<5B5f5b', size=30,
        direction='host_to_robot',
        doc="Servo id map and per-joint calibration. Accepted only in IDLE.",
        fields=(
            FieldSpec(0, 'servo_ids', 'u8', 'u8', 5, True, '', 0, 252, None, "Dynamixel id of each joint"),
            FieldSpec(1, 'zero_offset_rad', 'f32', 'f32', 5, True, 'rad', -3.1416, 3.1416, None, "Servo angle at the joint's zero"),
            FieldSpec(2, 'direction', 'i8', 'i8', 5, True, '', -1, 1, None, "+1 or -1: servo sense relative to the joint's"),
        ),
    ),
    MessageSpec(
        id=17, name='set_imu_mount', cls=SetImuMount, format='<3B3b', size=6,
        direction='host_to_robot',
        doc="How the IMU is mounted: torso axis i (x forward, y left, z up) = sign[i] * IMU axis axis[i]. Must be a rotation (a signed permutation with determinant +1). Accepted only in IDLE; kept in RAM like the calibration. Default: axis 0, 1, 2 and sign +1.",
        fields=(
            FieldSpec(0, 'axis', 'u8', 'u8', 3, True, '', 0, 2, None, "IMU axis (0 x, 1 y, 2 z) of each torso axis"),
            FieldSpec(1, 'sign', 'i8', 'i8', 3, True, '', -1, 1, None, "+1 or -1 per torso axis"),
        ),
    ),
    MessageSpec(
        id=21, name='set_telemetry_profile', cls=SetTelemetryProfile, format='<B', size=1,
        direction='host_to_robot',
        doc="What the firmware sends at the telemetry rate (enum TelemetryProfile). Accepted in any state; back to DEFAULT at boot.",
        fields=(
            FieldSpec(0, 'profile', 'TelemetryProfile', 'u8', 1, False, '', None, None, TelemetryProfile, ""),
        ),
    ),
    MessageSpec(
        id=18, name='servo_read', cls=ServoRead, format='<BHB', size=4,
        direction='host_to_robot',
        doc="Read size bytes at addr of the control table of joint's servo (the id of the firmware's id map) over the robot's servo bus. Accepted only with torque off (IDLE or FAULT); size 1, 2 or 4 and addr + size <= 147. The ack comes in the tick that takes it, then a servo_reg frame with the result.",
        fields=(
            FieldSpec(0, 'joint', 'Joint', 'u8', 1, False, '', None, None, Joint, ""),
            FieldSpec(1, 'addr', 'u16', 'u16', 1, False, '', 0, 146, None, "Control-table address (XM430-W350: 0-146)"),
            FieldSpec(2, 'size', 'u8', 'u8', 1, False, '', 1, 4, None, "Bytes: 1, 2 or 4"),
        ),
    ),
    MessageSpec(
        id=19, name='servo_write', cls=ServoWrite, format='<BHBI', size=8,
        direction='host_to_robot',
        doc="Write value to one control-table item of joint's servo, then read it back (servo_reg). Accepted only with torque off (IDLE or FAULT), and only for the items the preflight check fixes with a value that meets the firmware's needs (nack OUT_OF_RANGE naming addr or value otherwise): Return Delay Time (9) 10, Drive Mode (10) 0, Operating Mode (11) 3, Temperature Limit (31) 72-80, Max Voltage Limit (32) 148-160, Min Voltage Limit (34) 95-100, Velocity Limit (44) 258-1023, Max Position Limit (48) 4095, Min Position Limit (52) 0, Shutdown (63) with bits 2, 4, 5 set and bit 0 clear. The firmware reads Torque Enable (64) first and does not write while it is 1; the servo is configured again afterwards.",
        fields=(
            FieldSpec(0, 'joint', 'Joint', 'u8', 1, False, '', None, None, Joint, ""),
            FieldSpec(1, 'addr', 'u16', 'u16', 1, False, '', 0, 146, None, "Control-table address"),
            FieldSpec(2, 'size', 'u8', 'u8', 1, False, '', 1, 4, None, "Bytes: the item's size (1, 2 or 4)"),
            FieldSpec(3, 'value', 'u32', 'u32', 1, False, '', None, None, None, "Raw register value (little-endian on the servo bus)"),
        ),
    ),
    MessageSpec(
        id=23, name='excite', cls=Excite, format='<BBfffff', size=22,
        direction='host_to_robot',
        doc="Per-joint excitation for identification (robot on a stand or a joint alone): every joint in joint_mask follows centre + envelope * signal, centre = its goal when accepted + offset_rad; the other joints hold their goals, the torso roll loop is suspended. The envelope and the offset rise over robot.toml [excite] taper_s, the envelope falls over the last taper_s; then the goals hold the centre until stop (offset back over taper_s) or relax. The goals pass the joint clamps and the velocity limit like gait goals; e-stop and faults end it with torque off; stop, the link watchdog, low battery and overtemp end the signal within taper_s and bring the offset back. Accepted only in STANDING after the stand-up (BAD_STATE otherwise, and while low battery or overtemp); refused OUT_OF_RANGE when a centre +- amp leaves a joint's range (field offset_rad or amp_rad), f_end_hz < f_start_hz, or the peak speed amp * (2 pi f_end + 1.5 / taper_s) + |offset| * 1.5 / taper_s exceeds the velocity limit (field f_end_hz). While it runs or holds, start and set_gait get BAD_STATE.",
        fields=(
            FieldSpec(0, 'joint_mask', 'u8', 'u8', 1, False, '', 1, 31, None, "Bit j: joint j is excited (31: all)"),
            FieldSpec(1, 'signal', 'ExciteSignal', 'u8', 1, False, '', None, None, ExciteSignal, ""),
            FieldSpec(2, 'amp_rad', 'f32', 'f32', 1, False, 'rad', 0.0, 2.5, None, "Peak amplitude (the goal swings +-amp about the centre)"),
            FieldSpec(3, 'offset_rad', 'f32', 'f32', 1, False, 'rad', -2.5, 2.5, None, "Centre relative to the joint's goal when accepted"),
            FieldSpec(4, 'f_start_hz', 'f32', 'f32', 1, False, 'Hz', 0.05, 20.0, None, "Chirp start frequency; multisine base frequency"),
            FieldSpec(5, 'f_end_hz', 'f32', 'f32', 1, False, 'Hz', 0.05, 20.0, None, "Chirp end frequency; multisine highest harmonic at most this"),
            FieldSpec(6, 'duration_s', 'f32', 'f32', 1, False, 's', 2.0, 300.0, None, "Length of the signal, tapers included"),
        ),
    ),
    MessageSpec(
        id=20, name='servo_reg', cls=ServoReg, format='<HBBBHBBBI', size=14,
        direction='robot_to_host',
        doc="The result of a servo_read or servo_write, sent in the tick that ran it (after its ack).",
        fields=(
            FieldSpec(0, 'request_seq', 'u16', 'u16', 1, False, '', None, None, None, "Sequence number of the servo_read / servo_write frame"),
            FieldSpec(1, 'msg_id', 'u8', 'u8', 1, False, '', None, None, None, "18 servo_read, 19 servo_write"),
            FieldSpec(2, 'joint', 'Joint', 'u8', 1, False, '', None, None, Joint, ""),
            FieldSpec(3, 'servo_id', 'u8', 'u8', 1, False, '', None, None, None, "The Dynamixel id it went to (the firmware's id map)"),
            FieldSpec(4, 'addr', 'u16', 'u16', 1, False, '', None, None, None, ""),
            FieldSpec(5, 'size', 'u8', 'u8', 1, False, '', None, None, None, ""),
            FieldSpec(6, 'result', 'ServoResult', 'u8', 1, False, '', None, None, ServoResult, ""),
            FieldSpec(7, 'servo_error', 'u8', 'u8', 1, False, '', None, None, None, "The status packet's error byte (bit 7: hardware error alert; 0 when none came)"),
            FieldSpec(8, 'value', 'u32', 'u32', 1, False, '', None, None, None, "The raw value read (for a write: read back after it); 0 unless result is OK"),
        ),
    ),
    MessageSpec(
        id=22, name='telemetry_sysid', cls=TelemetrySysid, format='<III5f5f5f5fBB', size=94,
        direction='robot_to_host',
        doc="Profile SYSID: sent right after the telemetry frame of the same tick (same time_ms), with what identification needs besides.",
        fields=(
            FieldSpec(0, 'time_ms', 'u32', 'u32', 1, False, 'ms', None, None, None, "Firmware time since boot (the telemetry frame's)"),
            FieldSpec(1, 'tick', 'u32', 'u32', 1, False, '', None, None, None, "Control ticks since boot"),
            FieldSpec(2, 'tick_us', 'u32', 'u32', 1, False, 'us', None, None, None, "The board's microsecond clock at the tick (wraps after 2^32 us)"),
            FieldSpec(3, 'servo_goal_rad', 'f32', 'f32', 5, True, 'rad', None, None, None, "Goal Position as written to each servo this tick: after the joint clamps, the velocity limit and the calibration (servo side, 0 = tick 2048; Joint order); NaN where none was written (torque off)"),
            FieldSpec(4, 'vel_rad_s', 'f32', 'f32', 5, True, 'rad/s', None, None, None, "Present Velocity (joint side, Joint order)"),
            FieldSpec(5, 'servo_voltage_v', 'f32', 'f32', 5, True, 'V', None, None, None, "Present Input Voltage per servo (0 = unknown)"),
            FieldSpec(6, 'servo_temperature_c', 'f32', 'f32', 5, True, 'degC', None, None, None, "Present Temperature per servo (0 = unknown)"),
            FieldSpec(7, 'torque_mask', 'u8', 'u8', 1, False, '', None, None, None, "Bit j: joint j's torque on after this tick"),
            FieldSpec(8, 'ok_mask', 'u8', 'u8', 1, False, '', None, None, None, "Bit j: joint j's servo answered this tick (else its values are the last read)"),
        ),
    ),
    MessageSpec(
        id=15, name='telemetry', cls=Telemetry, format='<IBBBff5f5f5ff4f3fffHIIH', size=127,
        direction='robot_to_host',
        doc="One control tick's state, at the telemetry rate.",
        fields=(
            FieldSpec(0, 'time_ms', 'u32', 'u32', 1, False, 'ms', None, None, None, "Firmware time since boot"),
            FieldSpec(1, 'state', 'State', 'u8', 1, False, '', None, None, State, ""),
            FieldSpec(2, 'gait', 'Gait', 'u8', 1, False, '', None, None, Gait, ""),
            FieldSpec(3, 'stance', 'Stance', 'u8', 1, False, '', None, None, Stance, ""),
            FieldSpec(4, 'phase_rad', 'f32', 'f32', 1, False, 'rad', None, None, None, "Gait phase omega*t, wrapped to [0, 2pi)"),
            FieldSpec(5, 'amp_scale', 'f32', 'f32', 1, False, '', None, None, None, "Ramp factor 0..1 applied to the gait amplitudes"),
            FieldSpec(6, 'goal_rad', 'f32', 'f32', 5, True, 'rad', None, None, None, "Commanded joint angle after all limits (Joint order)"),
            FieldSpec(7, 'pos_rad', 'f32', 'f32', 5, True, 'rad', None, None, None, "Present joint angle (Joint order)"),
            FieldSpec(8, 'current_a', 'f32', 'f32', 5, True, 'A', None, None, None, "Present current (Joint order)"),
            FieldSpec(9, 'bus_voltage_v', 'f32', 'f32', 1, False, 'V', None, None, None, ""),
            FieldSpec(10, 'quat', 'f32', 'f32', 4, True, '', None, None, None, "IMU orientation quaternion w, x, y, z (world from torso)"),
            FieldSpec(11, 'gyro_rad_s', 'f32', 'f32', 3, True, 'rad/s', None, None, None, "IMU angular rate x, y, z (torso frame)"),
            FieldSpec(12, 'roll_est_rad', 'f32', 'f32', 1, False, 'rad', None, None, None, "Torso roll estimate in the world frame"),
            FieldSpec(13, 'roll_target_rad', 'f32', 'f32', 1, False, 'rad', None, None, None, "Torso roll target of the roll controller"),
            FieldSpec(14, 'fault_flags', 'u16', 'u16', 1, False, '', None, None, None, "Fault bits"),
            FieldSpec(15, 'loop_overruns', 'u32', 'u32', 1, False, '', None, None, None, "Control ticks that ran past their period since boot"),
            FieldSpec(16, 'vel_clip_count', 'u32', 'u32', 1, False, '', None, None, None, "Goal updates clipped by the velocity limit since boot"),
            FieldSpec(17, 'rx_errors', 'u16', 'u16', 1, False, '', None, None, None, "Received frames dropped (CRC, length, schema) since boot"),
        ),
    ),
    MessageSpec(
        id=16, name='event', cls=Event, format='<IBBBH', size=9,
        direction='robot_to_host',
        doc="Something happened: every state transition, fault, watchdog trip and configuration change.",
        fields=(
            FieldSpec(0, 'time_ms', 'u32', 'u32', 1, False, 'ms', None, None, None, ""),
            FieldSpec(1, 'kind', 'EventKind', 'u8', 1, False, '', None, None, EventKind, ""),
            FieldSpec(2, 'state_from', 'State', 'u8', 1, False, '', None, None, State, ""),
            FieldSpec(3, 'state_to', 'State', 'u8', 1, False, '', None, None, State, ""),
            FieldSpec(4, 'fault_flags', 'u16', 'u16', 1, False, '', None, None, None, ""),
        ),
    ),
)
BY_ID: dict[int, MessageSpec] = {m.id: m for m in MESSAGES}
BY_NAME: dict[str, MessageSpec] = {m.name: m for m in MESSAGES}
for _m in MESSAGES:
    _m.cls.SPEC = _m
del _m
