// generated from protocol/schema.toml — do not edit
// Regenerate with `pengu protocol gen`; `pengu protocol check` fails when this is stale.
//
// Per-message structs with encode / decode (exact length) / validate, field
// ranges and enum definitions. Framing (COBS, CRC, seq) lives in pengu/link/.
// Header-only, no heap, no exceptions; all values SI, little-endian on the wire.
#pragma once
#include <cstddef>
#include <cstdint>
#include <limits>

#include "pengu/link/bytes.h"

namespace pengu {
namespace proto {

constexpr uint32_t kSchemaHash = 0xF7322617u;  // first 4 bytes (LE) of SHA-256 of the canonical schema
constexpr uint16_t kProtocolVersion = 3;
constexpr size_t kMaxPayload = 200;  // bytes of message fields
constexpr size_t kHeaderSize = 3;  // msg_id u8 + seq u16
constexpr size_t kCrcSize = 2;
constexpr size_t kMessageCount = 24;
constexpr size_t kLargestMessage = 127;  // bytes

// ---------------------------------------------------------------- enums

// Index of a joint in every 5-element joint array.
enum class Joint : uint8_t {
    kTorsoRoll = 0,  // TORSO_ROLL
    kHipL = 1,  // HIP_L
    kHipR = 2,  // HIP_R
    kLegL = 3,  // LEG_L
    kLegR = 4,  // LEG_R
};
constexpr size_t kJointCount = 5;
inline bool is_valid(Joint v) {
    switch (v) {
        case Joint::kTorsoRoll:
        case Joint::kHipL:
        case Joint::kHipR:
        case Joint::kLegL:
        case Joint::kLegR:
            return true;
    }
    return false;
}
inline const char* to_string(Joint v) {
    switch (v) {
        case Joint::kTorsoRoll: return "TORSO_ROLL";
        case Joint::kHipL: return "HIP_L";
        case Joint::kHipR: return "HIP_R";
        case Joint::kLegL: return "LEG_L";
        case Joint::kLegR: return "LEG_R";
    }
    return "?";
}

// Controller state machine. FAULT is latched until clear_fault.
enum class State : uint8_t {
    kIdle = 0,  // IDLE
    kStanding = 1,  // STANDING
    kWalking = 2,  // WALKING
    kStopping = 3,  // STOPPING
    kFault = 4,  // FAULT
};
constexpr size_t kStateCount = 5;
inline bool is_valid(State v) {
    switch (v) {
        case State::kIdle:
        case State::kStanding:
        case State::kWalking:
        case State::kStopping:
        case State::kFault:
            return true;
    }
    return false;
}
inline const char* to_string(State v) {
    switch (v) {
        case State::kIdle: return "IDLE";
        case State::kStanding: return "STANDING";
        case State::kWalking: return "WALKING";
        case State::kStopping: return "STOPPING";
        case State::kFault: return "FAULT";
    }
    return "?";
}

// Torso-roll behaviour: U holds zero world roll, R rolls over the stance leg.
enum class Gait : uint8_t {
    kU = 0,  // U
    kR = 1,  // R
};
constexpr size_t kGaitCount = 2;
inline bool is_valid(Gait v) {
    switch (v) {
        case Gait::kU:
        case Gait::kR:
            return true;
    }
    return false;
}
inline const char* to_string(Gait v) {
    switch (v) {
        case Gait::kU: return "U";
        case Gait::kR: return "R";
    }
    return "?";
}

// Which leg the gait phase puts in stance.
enum class Stance : uint8_t {
    kNone = 0,  // NONE
    kLeft = 1,  // LEFT
    kRight = 2,  // RIGHT
};
constexpr size_t kStanceCount = 3;
inline bool is_valid(Stance v) {
    switch (v) {
        case Stance::kNone:
        case Stance::kLeft:
        case Stance::kRight:
            return true;
    }
    return false;
}
inline const char* to_string(Stance v) {
    switch (v) {
        case Stance::kNone: return "NONE";
        case Stance::kLeft: return "LEFT";
        case Stance::kRight: return "RIGHT";
    }
    return "?";
}

// What the firmware runs on.
enum class Board : uint8_t {
    kUnknown = 0,  // UNKNOWN
    kMkrWifi1010 = 1,  // MKR_WIFI_1010
    kHostSitl = 2,  // HOST_SITL
};
constexpr size_t kBoardCount = 3;
inline bool is_valid(Board v) {
    switch (v) {
        case Board::kUnknown:
        case Board::kMkrWifi1010:
        case Board::kHostSitl:
            return true;
    }
    return false;
}
inline const char* to_string(Board v) {
    switch (v) {
        case Board::kUnknown: return "UNKNOWN";
        case Board::kMkrWifi1010: return "MKR_WIFI_1010";
        case Board::kHostSitl: return "HOST_SITL";
    }
    return "?";
}

// Why the firmware refused a command. BUSY: the command queue of this control tick is full (8 commands); send it again. IMU_SIGN: the IMU roll did not follow the torso servo at stand (value = the measured slope); fix the mounting remap (set_imu_mount).
enum class NackReason : uint8_t {
    kNone = 0,  // NONE
    kOutOfRange = 1,  // OUT_OF_RANGE
    kBadState = 2,  // BAD_STATE
    kUnknownMessage = 3,  // UNKNOWN_MESSAGE
    kNotConnected = 4,  // NOT_CONNECTED
    kFaultLatched = 5,  // FAULT_LATCHED
    kBadLength = 6,  // BAD_LENGTH
    kSchemaMismatch = 7,  // SCHEMA_MISMATCH
    kBusy = 8,  // BUSY
    kImuSign = 9,  // IMU_SIGN
};
constexpr size_t kNackReasonCount = 10;
inline bool is_valid(NackReason v) {
    switch (v) {
        case NackReason::kNone:
        case NackReason::kOutOfRange:
        case NackReason::kBadState:
        case NackReason::kUnknownMessage:
        case NackReason::kNotConnected:
        case NackReason::kFaultLatched:
        case NackReason::kBadLength:
        case NackReason::kSchemaMismatch:
        case NackReason::kBusy:
        case NackReason::kImuSign:
            return true;
    }
    return false;
}
inline const char* to_string(NackReason v) {
    switch (v) {
        case NackReason::kNone: return "NONE";
        case NackReason::kOutOfRange: return "OUT_OF_RANGE";
        case NackReason::kBadState: return "BAD_STATE";
        case NackReason::kUnknownMessage: return "UNKNOWN_MESSAGE";
        case NackReason::kNotConnected: return "NOT_CONNECTED";
        case NackReason::kFaultLatched: return "FAULT_LATCHED";
        case NackReason::kBadLength: return "BAD_LENGTH";
        case NackReason::kSchemaMismatch: return "SCHEMA_MISMATCH";
        case NackReason::kBusy: return "BUSY";
        case NackReason::kImuSign: return "IMU_SIGN";
    }
    return "?";
}

// What an event frame reports. EXCITE_START: an excite was accepted; EXCITE_END: its signal is over (the goals hold the centre pose, or are back at the start pose after a stop).
enum class EventKind : uint8_t {
    kStateChange = 0,  // STATE_CHANGE
    kFault = 1,  // FAULT
    kFaultCleared = 2,  // FAULT_CLEARED
    kWatchdog = 3,  // WATCHDOG
    kFall = 4,  // FALL
    kEstop = 5,  // ESTOP
    kGaitChanged = 6,  // GAIT_CHANGED
    kLimitsChanged = 7,  // LIMITS_CHANGED
    kCalibrationChanged = 8,  // CALIBRATION_CHANGED
    kBoot = 9,  // BOOT
    kExciteStart = 10,  // EXCITE_START
    kExciteEnd = 11,  // EXCITE_END
};
constexpr size_t kEventKindCount = 12;
inline bool is_valid(EventKind v) {
    switch (v) {
        case EventKind::kStateChange:
        case EventKind::kFault:
        case EventKind::kFaultCleared:
        case EventKind::kWatchdog:
        case EventKind::kFall:
        case EventKind::kEstop:
        case EventKind::kGaitChanged:
        case EventKind::kLimitsChanged:
        case EventKind::kCalibrationChanged:
        case EventKind::kBoot:
        case EventKind::kExciteStart:
        case EventKind::kExciteEnd:
            return true;
    }
    return false;
}
inline const char* to_string(EventKind v) {
    switch (v) {
        case EventKind::kStateChange: return "STATE_CHANGE";
        case EventKind::kFault: return "FAULT";
        case EventKind::kFaultCleared: return "FAULT_CLEARED";
        case EventKind::kWatchdog: return "WATCHDOG";
        case EventKind::kFall: return "FALL";
        case EventKind::kEstop: return "ESTOP";
        case EventKind::kGaitChanged: return "GAIT_CHANGED";
        case EventKind::kLimitsChanged: return "LIMITS_CHANGED";
        case EventKind::kCalibrationChanged: return "CALIBRATION_CHANGED";
        case EventKind::kBoot: return "BOOT";
        case EventKind::kExciteStart: return "EXCITE_START";
        case EventKind::kExciteEnd: return "EXCITE_END";
    }
    return "?";
}

// A servo's Bus Watchdog (addr 98) as the firmware last saw it.
enum class ServoWatchdog : uint8_t {
    kUnknown = 0,  // UNKNOWN
    kOff = 1,  // OFF
    kArmed = 2,  // ARMED
    kTripped = 3,  // TRIPPED
};
constexpr size_t kServoWatchdogCount = 4;
inline bool is_valid(ServoWatchdog v) {
    switch (v) {
        case ServoWatchdog::kUnknown:
        case ServoWatchdog::kOff:
        case ServoWatchdog::kArmed:
        case ServoWatchdog::kTripped:
            return true;
    }
    return false;
}
inline const char* to_string(ServoWatchdog v) {
    switch (v) {
        case ServoWatchdog::kUnknown: return "UNKNOWN";
        case ServoWatchdog::kOff: return "OFF";
        case ServoWatchdog::kArmed: return "ARMED";
        case ServoWatchdog::kTripped: return "TRIPPED";
    }
    return "?";
}

// How a servo register access (servo_read, servo_write) went on the robot's servo bus. TIMEOUT: no status packet (the servo is missing, off, or at another baud rate). BAD_REPLY: a reply with a bad CRC, length or id. TX_FAILED: the instruction could not be sent. REFUSED: the servo answered with an error (servo_error holds its error byte). TORQUE_ON: the write was not sent: the servo's Torque Enable (64) reads 1.
enum class ServoResult : uint8_t {
    kOk = 0,  // OK
    kTimeout = 1,  // TIMEOUT
    kBadReply = 2,  // BAD_REPLY
    kTxFailed = 3,  // TX_FAILED
    kRefused = 4,  // REFUSED
    kTorqueOn = 5,  // TORQUE_ON
};
constexpr size_t kServoResultCount = 6;
inline bool is_valid(ServoResult v) {
    switch (v) {
        case ServoResult::kOk:
        case ServoResult::kTimeout:
        case ServoResult::kBadReply:
        case ServoResult::kTxFailed:
        case ServoResult::kRefused:
        case ServoResult::kTorqueOn:
            return true;
    }
    return false;
}
inline const char* to_string(ServoResult v) {
    switch (v) {
        case ServoResult::kOk: return "OK";
        case ServoResult::kTimeout: return "TIMEOUT";
        case ServoResult::kBadReply: return "BAD_REPLY";
        case ServoResult::kTxFailed: return "TX_FAILED";
        case ServoResult::kRefused: return "REFUSED";
        case ServoResult::kTorqueOn: return "TORQUE_ON";
    }
    return "?";
}

// What the firmware sends at the telemetry rate. DEFAULT: the telemetry frame. SYSID: the telemetry frame and, right after it, a telemetry_sysid frame of the same tick (what system identification needs besides).
enum class TelemetryProfile : uint8_t {
    kDefault = 0,  // DEFAULT
    kSysid = 1,  // SYSID
};
constexpr size_t kTelemetryProfileCount = 2;
inline bool is_valid(TelemetryProfile v) {
    switch (v) {
        case TelemetryProfile::kDefault:
        case TelemetryProfile::kSysid:
            return true;
    }
    return false;
}
inline const char* to_string(TelemetryProfile v) {
    switch (v) {
        case TelemetryProfile::kDefault: return "DEFAULT";
        case TelemetryProfile::kSysid: return "SYSID";
    }
    return "?";
}

// The excite message's signal. CHIRP: amp * sin(2 pi (f_start t + (f_end - f_start) t^2 / (2 duration))), frequency linear in time. MULTISINE: (amp / N) * sum over k = 1..N of sin(2 pi k f_start t + phi_k), harmonics of f_start up to f_end (N = floor(f_end / f_start), at most robot.toml [excite] multisine_max_components) with Schroeder phases phi_k = -pi k (k - 1) / N; its peak is amp at most.
enum class ExciteSignal : uint8_t {
    kChirp = 0,  // CHIRP
    kMultisine = 1,  // MULTISINE
};
constexpr size_t kExciteSignalCount = 2;
inline bool is_valid(ExciteSignal v) {
    switch (v) {
        case ExciteSignal::kChirp:
        case ExciteSignal::kMultisine:
            return true;
    }
    return false;
}
inline const char* to_string(ExciteSignal v) {
    switch (v) {
        case ExciteSignal::kChirp: return "CHIRP";
        case ExciteSignal::kMultisine: return "MULTISINE";
    }
    return "?";
}

// ---------------------------------------------------------------- bitfields

// Fault flags (telemetry.fault_flags, event.fault_flags). SERVO_VOLTAGE (a warning, not latched): a servo reports an input-voltage alert (XM430-W350 rated 10-14.8 V). IMU_SIGN (not latched, cleared by relax): the stand check found the IMU roll not following the torso servo; start is refused.
struct Fault {
    static constexpr uint16_t kWatchdog = uint16_t(1u << 0);  // WATCHDOG
    static constexpr uint16_t kFall = uint16_t(1u << 1);  // FALL
    static constexpr uint16_t kEstop = uint16_t(1u << 2);  // ESTOP
    static constexpr uint16_t kServoError = uint16_t(1u << 3);  // SERVO_ERROR
    static constexpr uint16_t kImuError = uint16_t(1u << 4);  // IMU_ERROR
    static constexpr uint16_t kLowBattery = uint16_t(1u << 5);  // LOW_BATTERY
    static constexpr uint16_t kOvertemp = uint16_t(1u << 6);  // OVERTEMP
    static constexpr uint16_t kServoVoltage = uint16_t(1u << 7);  // SERVO_VOLTAGE
    static constexpr uint16_t kImuSign = uint16_t(1u << 8);  // IMU_SIGN
    static constexpr uint16_t kAll = 0x1FFu;
};

// ---------------------------------------------------------------- messages

// hello (id 0, host_to_robot, 6 bytes): Start of a session. The firmware answers with info; it accepts other commands only after a hello whose schema_hash equals its own.
struct Hello {
    static constexpr uint8_t kId = 0;
    static constexpr size_t kSize = 6;
    static constexpr const char* kName = "hello";
    static constexpr size_t kFieldCount = 2;
    static constexpr uint8_t kFieldProtocolVersion = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldSchemaHash = 1;  // index in validate() / nack.field
    uint16_t protocol_version{};  // Host's [protocol].version
    uint32_t schema_hash{};  // Host's schema hash
};
template <class F> inline void for_each_field(const Hello& m, F&& f) {
    f("protocol_version", m.protocol_version);
    f("schema_hash", m.schema_hash);
}
template <class F> inline void for_each_field(Hello& m, F&& f) {
    f("protocol_version", m.protocol_version);
    f("schema_hash", m.schema_hash);
}
inline size_t encode(const Hello& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u16(p, m.protocol_version);
    wire::put_u32(p, m.schema_hash);
    return Hello::kSize;
}
inline bool decode(const uint8_t* p, size_t n, Hello& out) {
    if (n != Hello::kSize) return false;
    out.protocol_version = wire::get_u16(p);
    out.schema_hash = wire::get_u32(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const Hello&) { return -1; }
inline int validate(const Hello&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// info (id 1, robot_to_host, 96 bytes): Answer to hello: who the firmware is and what it found at boot.
struct Info {
    static constexpr uint8_t kId = 1;
    static constexpr size_t kSize = 96;
    static constexpr const char* kName = "info";
    static constexpr size_t kFieldCount = 19;
    static constexpr uint8_t kFieldProtocolVersion = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldSchemaHash = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldFwVersion = 2;  // index in validate() / nack.field
    static constexpr uint8_t kFieldBoard = 3;  // index in validate() / nack.field
    static constexpr uint8_t kFieldState = 4;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoIds = 5;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServosFound = 6;  // index in validate() / nack.field
    static constexpr uint8_t kFieldImuOk = 7;  // index in validate() / nack.field
    static constexpr uint8_t kFieldImuCalibration = 8;  // index in validate() / nack.field
    static constexpr uint8_t kFieldBusVoltageV = 9;  // index in validate() / nack.field
    static constexpr uint8_t kFieldControlRateHz = 10;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoModel = 11;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoVoltageV = 12;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoTemperatureC = 13;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoHwError = 14;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoWatchdog = 15;  // index in validate() / nack.field
    static constexpr uint8_t kFieldBusErrors = 16;  // index in validate() / nack.field
    static constexpr uint8_t kFieldImuRetries = 17;  // index in validate() / nack.field
    static constexpr uint8_t kFieldTxOverflows = 18;  // index in validate() / nack.field
    static constexpr size_t kFwVersionCount = 3;
    static constexpr size_t kServoIdsCount = 5;
    static constexpr uint8_t kServosFoundMin = 0;
    static constexpr uint8_t kServosFoundMax = 31;
    static constexpr uint8_t kImuOkMin = 0;
    static constexpr uint8_t kImuOkMax = 1;
    static constexpr size_t kImuCalibrationCount = 4;
    static constexpr uint8_t kImuCalibrationMin = 0;
    static constexpr uint8_t kImuCalibrationMax = 3;
    static constexpr size_t kServoModelCount = 5;
    static constexpr size_t kServoVoltageVCount = 5;
    static constexpr size_t kServoTemperatureCCount = 5;
    static constexpr size_t kServoHwErrorCount = 5;
    static constexpr size_t kServoWatchdogCount = 5;
    uint16_t protocol_version{};  // Firmware's [protocol].version
    uint32_t schema_hash{};  // Firmware's schema hash
    uint8_t fw_version[3]{};  // major, minor, patch
    Board board{};
    State state{};
    uint8_t servo_ids[5]{};  // Dynamixel id of each joint (Joint order)
    uint8_t servos_found{};  // [0, 31]: Bit j set: joint j's servo answered a ping
    uint8_t imu_ok{};  // [0, 1]
    uint8_t imu_calibration[4]{};  // [0, 3]: BNO055 system, gyro, accel, mag calibration (0-3)
    float bus_voltage_v{};  // V
    uint16_t control_rate_hz{};  // Hz
    uint16_t servo_model[5]{};  // Model number each joint's servo reported (1020 = XM430-W350; 0 = not found)
    float servo_voltage_v[5]{};  // V: Present Input Voltage per servo (0 = unknown)
    float servo_temperature_c[5]{};  // degC: Present Temperature per servo (0 = unknown)
    uint8_t servo_hw_error[5]{};  // Hardware Error Status (addr 70) per servo: bit 0 input voltage, 2 overheating, 3 encoder, 4 electrical shock, 5 overload
    ServoWatchdog servo_watchdog[5]{};  // Bus Watchdog state per servo
    uint16_t bus_errors{};  // Servo bus calls that failed (timeout, bad reply) since boot
    uint16_t imu_retries{};  // Times the firmware tried to start a missing IMU again since boot
    uint32_t tx_overflows{};  // Frames to the host the firmware dropped since boot because its output buffer was full (a host that does not read; telemetry is dropped first)
};
template <class F> inline void for_each_field(const Info& m, F&& f) {
    f("protocol_version", m.protocol_version);
    f("schema_hash", m.schema_hash);
    f("fw_version", m.fw_version);
    f("board", m.board);
    f("state", m.state);
    f("servo_ids", m.servo_ids);
    f("servos_found", m.servos_found);
    f("imu_ok", m.imu_ok);
    f("imu_calibration", m.imu_calibration);
    f("bus_voltage_v", m.bus_voltage_v);
    f("control_rate_hz", m.control_rate_hz);
    f("servo_model", m.servo_model);
    f("servo_voltage_v", m.servo_voltage_v);
    f("servo_temperature_c", m.servo_temperature_c);
    f("servo_hw_error", m.servo_hw_error);
    f("servo_watchdog", m.servo_watchdog);
    f("bus_errors", m.bus_errors);
    f("imu_retries", m.imu_retries);
    f("tx_overflows", m.tx_overflows);
}
template <class F> inline void for_each_field(Info& m, F&& f) {
    f("protocol_version", m.protocol_version);
    f("schema_hash", m.schema_hash);
    f("fw_version", m.fw_version);
    f("board", m.board);
    f("state", m.state);
    f("servo_ids", m.servo_ids);
    f("servos_found", m.servos_found);
    f("imu_ok", m.imu_ok);
    f("imu_calibration", m.imu_calibration);
    f("bus_voltage_v", m.bus_voltage_v);
    f("control_rate_hz", m.control_rate_hz);
    f("servo_model", m.servo_model);
    f("servo_voltage_v", m.servo_voltage_v);
    f("servo_temperature_c", m.servo_temperature_c);
    f("servo_hw_error", m.servo_hw_error);
    f("servo_watchdog", m.servo_watchdog);
    f("bus_errors", m.bus_errors);
    f("imu_retries", m.imu_retries);
    f("tx_overflows", m.tx_overflows);
}
inline size_t encode(const Info& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u16(p, m.protocol_version);
    wire::put_u32(p, m.schema_hash);
    for (size_t i = 0; i < 3; ++i) wire::put_u8(p, m.fw_version[i]);
    wire::put_u8(p, static_cast<uint8_t>(m.board));
    wire::put_u8(p, static_cast<uint8_t>(m.state));
    for (size_t i = 0; i < 5; ++i) wire::put_u8(p, m.servo_ids[i]);
    wire::put_u8(p, m.servos_found);
    wire::put_u8(p, m.imu_ok);
    for (size_t i = 0; i < 4; ++i) wire::put_u8(p, m.imu_calibration[i]);
    wire::put_f32(p, m.bus_voltage_v);
    wire::put_u16(p, m.control_rate_hz);
    for (size_t i = 0; i < 5; ++i) wire::put_u16(p, m.servo_model[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.servo_voltage_v[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.servo_temperature_c[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_u8(p, m.servo_hw_error[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_u8(p, static_cast<uint8_t>(m.servo_watchdog[i]));
    wire::put_u16(p, m.bus_errors);
    wire::put_u16(p, m.imu_retries);
    wire::put_u32(p, m.tx_overflows);
    return Info::kSize;
}
inline bool decode(const uint8_t* p, size_t n, Info& out) {
    if (n != Info::kSize) return false;
    out.protocol_version = wire::get_u16(p);
    out.schema_hash = wire::get_u32(p);
    for (size_t i = 0; i < 3; ++i) out.fw_version[i] = wire::get_u8(p);
    out.board = static_cast<Board>(wire::get_u8(p));
    out.state = static_cast<State>(wire::get_u8(p));
    for (size_t i = 0; i < 5; ++i) out.servo_ids[i] = wire::get_u8(p);
    out.servos_found = wire::get_u8(p);
    out.imu_ok = wire::get_u8(p);
    for (size_t i = 0; i < 4; ++i) out.imu_calibration[i] = wire::get_u8(p);
    out.bus_voltage_v = wire::get_f32(p);
    out.control_rate_hz = wire::get_u16(p);
    for (size_t i = 0; i < 5; ++i) out.servo_model[i] = wire::get_u16(p);
    for (size_t i = 0; i < 5; ++i) out.servo_voltage_v[i] = wire::get_f32(p);
    for (size_t i = 0; i < 5; ++i) out.servo_temperature_c[i] = wire::get_f32(p);
    for (size_t i = 0; i < 5; ++i) out.servo_hw_error[i] = wire::get_u8(p);
    for (size_t i = 0; i < 5; ++i) out.servo_watchdog[i] = static_cast<ServoWatchdog>(wire::get_u8(p));
    out.bus_errors = wire::get_u16(p);
    out.imu_retries = wire::get_u16(p);
    out.tx_overflows = wire::get_u32(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const Info& m) {
    if (!is_valid(m.board)) return 3;
    if (!is_valid(m.state)) return 4;
    if (m.servos_found > Info::kServosFoundMax) return 6;
    if (m.imu_ok > Info::kImuOkMax) return 7;
    for (size_t i = 0; i < 4; ++i)
        if (m.imu_calibration[i] > Info::kImuCalibrationMax) return 8;
    for (size_t i = 0; i < 5; ++i)
        if (!is_valid(m.servo_watchdog[i])) return 15;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const Info& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!is_valid(m.board)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.board)); return 3; }
    if (!is_valid(m.state)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.state)); return 4; }
    if (m.servos_found > Info::kServosFoundMax) { bad_value = static_cast<float>(m.servos_found); return 6; }
    if (m.imu_ok > Info::kImuOkMax) { bad_value = static_cast<float>(m.imu_ok); return 7; }
    for (size_t i = 0; i < 4; ++i)
        if (m.imu_calibration[i] > Info::kImuCalibrationMax) { bad_value = static_cast<float>(m.imu_calibration[i]); return 8; }
    for (size_t i = 0; i < 5; ++i)
        if (!is_valid(m.servo_watchdog[i])) { bad_value = static_cast<float>(static_cast<uint8_t>(m.servo_watchdog[i])); return 15; }
    return -1;
}

// ack (id 2, robot_to_host, 3 bytes): A command was accepted.
struct Ack {
    static constexpr uint8_t kId = 2;
    static constexpr size_t kSize = 3;
    static constexpr const char* kName = "ack";
    static constexpr size_t kFieldCount = 2;
    static constexpr uint8_t kFieldAckSeq = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldMsgId = 1;  // index in validate() / nack.field
    uint16_t ack_seq{};  // Sequence number of the accepted frame
    uint8_t msg_id{};  // Id of the accepted message
};
template <class F> inline void for_each_field(const Ack& m, F&& f) {
    f("ack_seq", m.ack_seq);
    f("msg_id", m.msg_id);
}
template <class F> inline void for_each_field(Ack& m, F&& f) {
    f("ack_seq", m.ack_seq);
    f("msg_id", m.msg_id);
}
inline size_t encode(const Ack& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u16(p, m.ack_seq);
    wire::put_u8(p, m.msg_id);
    return Ack::kSize;
}
inline bool decode(const uint8_t* p, size_t n, Ack& out) {
    if (n != Ack::kSize) return false;
    out.ack_seq = wire::get_u16(p);
    out.msg_id = wire::get_u8(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const Ack&) { return -1; }
inline int validate(const Ack&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// nack (id 3, robot_to_host, 9 bytes): A command was refused. For OUT_OF_RANGE, field is the index of the offending field in its message and value what was received.
struct Nack {
    static constexpr uint8_t kId = 3;
    static constexpr size_t kSize = 9;
    static constexpr const char* kName = "nack";
    static constexpr size_t kFieldCount = 5;
    static constexpr uint8_t kFieldAckSeq = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldMsgId = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldReason = 2;  // index in validate() / nack.field
    static constexpr uint8_t kFieldField = 3;  // index in validate() / nack.field
    static constexpr uint8_t kFieldValue = 4;  // index in validate() / nack.field
    uint16_t ack_seq{};  // Sequence number of the refused frame
    uint8_t msg_id{};  // Id of the refused message
    NackReason reason{};
    uint8_t field{};  // Field index, 255 when no single field is at fault
    float value{};  // The offending value (NaN when none)
};
template <class F> inline void for_each_field(const Nack& m, F&& f) {
    f("ack_seq", m.ack_seq);
    f("msg_id", m.msg_id);
    f("reason", m.reason);
    f("field", m.field);
    f("value", m.value);
}
template <class F> inline void for_each_field(Nack& m, F&& f) {
    f("ack_seq", m.ack_seq);
    f("msg_id", m.msg_id);
    f("reason", m.reason);
    f("field", m.field);
    f("value", m.value);
}
inline size_t encode(const Nack& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u16(p, m.ack_seq);
    wire::put_u8(p, m.msg_id);
    wire::put_u8(p, static_cast<uint8_t>(m.reason));
    wire::put_u8(p, m.field);
    wire::put_f32(p, m.value);
    return Nack::kSize;
}
inline bool decode(const uint8_t* p, size_t n, Nack& out) {
    if (n != Nack::kSize) return false;
    out.ack_seq = wire::get_u16(p);
    out.msg_id = wire::get_u8(p);
    out.reason = static_cast<NackReason>(wire::get_u8(p));
    out.field = wire::get_u8(p);
    out.value = wire::get_f32(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const Nack& m) {
    if (!is_valid(m.reason)) return 2;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const Nack& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!is_valid(m.reason)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.reason)); return 2; }
    return -1;
}

// set_gait (id 4, host_to_robot, 33 bytes): Gait parameters (docs/DESIGN.md §2). Accepted in any state but FAULT; while walking the change is blended in without a jump in phase or position.
struct SetGait {
    static constexpr uint8_t kId = 4;
    static constexpr size_t kSize = 33;
    static constexpr const char* kName = "set_gait";
    static constexpr size_t kFieldCount = 9;
    static constexpr uint8_t kFieldGait = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldFreqHz = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldHipPhaseRad = 2;  // index in validate() / nack.field
    static constexpr uint8_t kFieldLegAmpRad = 3;  // index in validate() / nack.field
    static constexpr uint8_t kFieldHipAmpRad = 4;  // index in validate() / nack.field
    static constexpr uint8_t kFieldHipOffsetRad = 5;  // index in validate() / nack.field
    static constexpr uint8_t kFieldTorsoAmpRad = 6;  // index in validate() / nack.field
    static constexpr uint8_t kFieldTorsoPhaseRad = 7;  // index in validate() / nack.field
    static constexpr uint8_t kFieldRampS = 8;  // index in validate() / nack.field
    static constexpr float kFreqHzMin = 0.2f;
    static constexpr float kFreqHzMax = 2.5f;
    static constexpr float kHipPhaseRadMin = 0.0f;
    static constexpr float kHipPhaseRadMax = 6.2832f;
    static constexpr float kLegAmpRadMin = 0.0f;
    static constexpr float kLegAmpRadMax = 2.618f;
    static constexpr float kHipAmpRadMin = 0.0f;
    static constexpr float kHipAmpRadMax = 0.7854f;
    static constexpr float kHipOffsetRadMin = -0.7854f;
    static constexpr float kHipOffsetRadMax = 1.0472f;
    static constexpr float kTorsoAmpRadMin = 0.0f;
    static constexpr float kTorsoAmpRadMax = 0.5236f;
    static constexpr float kTorsoPhaseRadMin = -3.1416f;
    static constexpr float kTorsoPhaseRadMax = 3.1416f;
    static constexpr float kRampSMin = 0.1f;
    static constexpr float kRampSMax = 10.0f;
    Gait gait{};
    float freq_hz{};  // Hz, [0.2, 2.5]: Stride frequency f
    float hip_phase_rad{};  // rad, [0.0, 6.2832]: Hip phase relative to the legs
    float leg_amp_rad{};  // rad, [0.0, 2.618]: Crank amplitude A_leg (peak-to-peak: the crank swings +-A_leg/2)
    float hip_amp_rad{};  // rad, [0.0, 0.7854]: Hip amplitude A_hip (peak-to-peak: the hip swings +-A_hip/2 about the offset)
    float hip_offset_rad{};  // rad, [-0.7854, 1.0472]: Hip offset theta_hip
    float torso_amp_rad{};  // rad, [0.0, 0.5236]: Gait R roll-target amplitude
    float torso_phase_rad{};  // rad, [-3.1416, 3.1416]: Gait R roll-target phase lag
    float ramp_s{};  // s, [0.1, 10.0]: Amplitude ramp time into and out of the gait
};
template <class F> inline void for_each_field(const SetGait& m, F&& f) {
    f("gait", m.gait);
    f("freq_hz", m.freq_hz);
    f("hip_phase_rad", m.hip_phase_rad);
    f("leg_amp_rad", m.leg_amp_rad);
    f("hip_amp_rad", m.hip_amp_rad);
    f("hip_offset_rad", m.hip_offset_rad);
    f("torso_amp_rad", m.torso_amp_rad);
    f("torso_phase_rad", m.torso_phase_rad);
    f("ramp_s", m.ramp_s);
}
template <class F> inline void for_each_field(SetGait& m, F&& f) {
    f("gait", m.gait);
    f("freq_hz", m.freq_hz);
    f("hip_phase_rad", m.hip_phase_rad);
    f("leg_amp_rad", m.leg_amp_rad);
    f("hip_amp_rad", m.hip_amp_rad);
    f("hip_offset_rad", m.hip_offset_rad);
    f("torso_amp_rad", m.torso_amp_rad);
    f("torso_phase_rad", m.torso_phase_rad);
    f("ramp_s", m.ramp_s);
}
inline size_t encode(const SetGait& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u8(p, static_cast<uint8_t>(m.gait));
    wire::put_f32(p, m.freq_hz);
    wire::put_f32(p, m.hip_phase_rad);
    wire::put_f32(p, m.leg_amp_rad);
    wire::put_f32(p, m.hip_amp_rad);
    wire::put_f32(p, m.hip_offset_rad);
    wire::put_f32(p, m.torso_amp_rad);
    wire::put_f32(p, m.torso_phase_rad);
    wire::put_f32(p, m.ramp_s);
    return SetGait::kSize;
}
inline bool decode(const uint8_t* p, size_t n, SetGait& out) {
    if (n != SetGait::kSize) return false;
    out.gait = static_cast<Gait>(wire::get_u8(p));
    out.freq_hz = wire::get_f32(p);
    out.hip_phase_rad = wire::get_f32(p);
    out.leg_amp_rad = wire::get_f32(p);
    out.hip_amp_rad = wire::get_f32(p);
    out.hip_offset_rad = wire::get_f32(p);
    out.torso_amp_rad = wire::get_f32(p);
    out.torso_phase_rad = wire::get_f32(p);
    out.ramp_s = wire::get_f32(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const SetGait& m) {
    if (!is_valid(m.gait)) return 0;
    if (!(m.freq_hz >= SetGait::kFreqHzMin && m.freq_hz <= SetGait::kFreqHzMax)) return 1;
    if (!(m.hip_phase_rad >= SetGait::kHipPhaseRadMin && m.hip_phase_rad <= SetGait::kHipPhaseRadMax)) return 2;
    if (!(m.leg_amp_rad >= SetGait::kLegAmpRadMin && m.leg_amp_rad <= SetGait::kLegAmpRadMax)) return 3;
    if (!(m.hip_amp_rad >= SetGait::kHipAmpRadMin && m.hip_amp_rad <= SetGait::kHipAmpRadMax)) return 4;
    if (!(m.hip_offset_rad >= SetGait::kHipOffsetRadMin && m.hip_offset_rad <= SetGait::kHipOffsetRadMax)) return 5;
    if (!(m.torso_amp_rad >= SetGait::kTorsoAmpRadMin && m.torso_amp_rad <= SetGait::kTorsoAmpRadMax)) return 6;
    if (!(m.torso_phase_rad >= SetGait::kTorsoPhaseRadMin && m.torso_phase_rad <= SetGait::kTorsoPhaseRadMax)) return 7;
    if (!(m.ramp_s >= SetGait::kRampSMin && m.ramp_s <= SetGait::kRampSMax)) return 8;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const SetGait& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!is_valid(m.gait)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.gait)); return 0; }
    if (!(m.freq_hz >= SetGait::kFreqHzMin && m.freq_hz <= SetGait::kFreqHzMax)) { bad_value = static_cast<float>(m.freq_hz); return 1; }
    if (!(m.hip_phase_rad >= SetGait::kHipPhaseRadMin && m.hip_phase_rad <= SetGait::kHipPhaseRadMax)) { bad_value = static_cast<float>(m.hip_phase_rad); return 2; }
    if (!(m.leg_amp_rad >= SetGait::kLegAmpRadMin && m.leg_amp_rad <= SetGait::kLegAmpRadMax)) { bad_value = static_cast<float>(m.leg_amp_rad); return 3; }
    if (!(m.hip_amp_rad >= SetGait::kHipAmpRadMin && m.hip_amp_rad <= SetGait::kHipAmpRadMax)) { bad_value = static_cast<float>(m.hip_amp_rad); return 4; }
    if (!(m.hip_offset_rad >= SetGait::kHipOffsetRadMin && m.hip_offset_rad <= SetGait::kHipOffsetRadMax)) { bad_value = static_cast<float>(m.hip_offset_rad); return 5; }
    if (!(m.torso_amp_rad >= SetGait::kTorsoAmpRadMin && m.torso_amp_rad <= SetGait::kTorsoAmpRadMax)) { bad_value = static_cast<float>(m.torso_amp_rad); return 6; }
    if (!(m.torso_phase_rad >= SetGait::kTorsoPhaseRadMin && m.torso_phase_rad <= SetGait::kTorsoPhaseRadMax)) { bad_value = static_cast<float>(m.torso_phase_rad); return 7; }
    if (!(m.ramp_s >= SetGait::kRampSMin && m.ramp_s <= SetGait::kRampSMax)) { bad_value = static_cast<float>(m.ramp_s); return 8; }
    return -1;
}

// start (id 5, host_to_robot, 0 bytes): Start walking with the current gait (from IDLE it stands up first).
struct Start {
    static constexpr uint8_t kId = 5;
    static constexpr size_t kSize = 0;
    static constexpr const char* kName = "start";
};
template <class F> inline void for_each_field(const Start&, F&&) {}
template <class F> inline void for_each_field(Start&, F&&) {}
inline size_t encode(const Start&, uint8_t*) { return 0; }
inline bool decode(const uint8_t*, size_t n, Start&) { return n == 0; }
inline int validate(const Start&) { return -1; }
inline int validate(const Start&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// stop (id 6, host_to_robot, 0 bytes): Ramp the gait amplitude down to the standing pose.
struct Stop {
    static constexpr uint8_t kId = 6;
    static constexpr size_t kSize = 0;
    static constexpr const char* kName = "stop";
};
template <class F> inline void for_each_field(const Stop&, F&&) {}
template <class F> inline void for_each_field(Stop&, F&&) {}
inline size_t encode(const Stop&, uint8_t*) { return 0; }
inline bool decode(const uint8_t*, size_t n, Stop&) { return n == 0; }
inline int validate(const Stop&) { return -1; }
inline int validate(const Stop&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// estop (id 7, host_to_robot, 0 bytes): Emergency stop: torque off on every servo now; latches FAULT (ESTOP).
struct Estop {
    static constexpr uint8_t kId = 7;
    static constexpr size_t kSize = 0;
    static constexpr const char* kName = "estop";
};
template <class F> inline void for_each_field(const Estop&, F&&) {}
template <class F> inline void for_each_field(Estop&, F&&) {}
inline size_t encode(const Estop&, uint8_t*) { return 0; }
inline bool decode(const uint8_t*, size_t n, Estop&) { return n == 0; }
inline int validate(const Estop&) { return -1; }
inline int validate(const Estop&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// heartbeat (id 8, host_to_robot, 0 bytes): Feeds the link watchdog. Any valid frame does too; this one carries nothing else.
struct Heartbeat {
    static constexpr uint8_t kId = 8;
    static constexpr size_t kSize = 0;
    static constexpr const char* kName = "heartbeat";
};
template <class F> inline void for_each_field(const Heartbeat&, F&&) {}
template <class F> inline void for_each_field(Heartbeat&, F&&) {}
inline size_t encode(const Heartbeat&, uint8_t*) { return 0; }
inline bool decode(const uint8_t*, size_t n, Heartbeat&) { return n == 0; }
inline int validate(const Heartbeat&) { return -1; }
inline int validate(const Heartbeat&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// set_telemetry_rate (id 9, host_to_robot, 2 bytes): Telemetry frames per second (0 stops telemetry). The firmware sends at the nearest divisor of its control rate.
struct SetTelemetryRate {
    static constexpr uint8_t kId = 9;
    static constexpr size_t kSize = 2;
    static constexpr const char* kName = "set_telemetry_rate";
    static constexpr size_t kFieldCount = 1;
    static constexpr uint8_t kFieldRateHz = 0;  // index in validate() / nack.field
    static constexpr uint16_t kRateHzMin = 0;
    static constexpr uint16_t kRateHzMax = 100;
    uint16_t rate_hz{};  // Hz, [0, 100]
};
template <class F> inline void for_each_field(const SetTelemetryRate& m, F&& f) {
    f("rate_hz", m.rate_hz);
}
template <class F> inline void for_each_field(SetTelemetryRate& m, F&& f) {
    f("rate_hz", m.rate_hz);
}
inline size_t encode(const SetTelemetryRate& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u16(p, m.rate_hz);
    return SetTelemetryRate::kSize;
}
inline bool decode(const uint8_t* p, size_t n, SetTelemetryRate& out) {
    if (n != SetTelemetryRate::kSize) return false;
    out.rate_hz = wire::get_u16(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const SetTelemetryRate& m) {
    if (m.rate_hz > SetTelemetryRate::kRateHzMax) return 0;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const SetTelemetryRate& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (m.rate_hz > SetTelemetryRate::kRateHzMax) { bad_value = static_cast<float>(m.rate_hz); return 0; }
    return -1;
}

// stand (id 10, host_to_robot, 0 bytes): Torque on and move smoothly from the present pose to the neutral standing pose (IDLE -> STANDING).
struct Stand {
    static constexpr uint8_t kId = 10;
    static constexpr size_t kSize = 0;
    static constexpr const char* kName = "stand";
};
template <class F> inline void for_each_field(const Stand&, F&&) {}
template <class F> inline void for_each_field(Stand&, F&&) {}
inline size_t encode(const Stand&, uint8_t*) { return 0; }
inline bool decode(const uint8_t*, size_t n, Stand&) { return n == 0; }
inline int validate(const Stand&) { return -1; }
inline int validate(const Stand&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// relax (id 11, host_to_robot, 0 bytes): Torque off from STANDING (STANDING -> IDLE).
struct Relax {
    static constexpr uint8_t kId = 11;
    static constexpr size_t kSize = 0;
    static constexpr const char* kName = "relax";
};
template <class F> inline void for_each_field(const Relax&, F&&) {}
template <class F> inline void for_each_field(Relax&, F&&) {}
inline size_t encode(const Relax&, uint8_t*) { return 0; }
inline bool decode(const uint8_t*, size_t n, Relax&) { return n == 0; }
inline int validate(const Relax&) { return -1; }
inline int validate(const Relax&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// clear_fault (id 12, host_to_robot, 0 bytes): Clear a latched fault (FAULT -> IDLE, torque stays off).
struct ClearFault {
    static constexpr uint8_t kId = 12;
    static constexpr size_t kSize = 0;
    static constexpr const char* kName = "clear_fault";
};
template <class F> inline void for_each_field(const ClearFault&, F&&) {}
template <class F> inline void for_each_field(ClearFault&, F&&) {}
inline size_t encode(const ClearFault&, uint8_t*) { return 0; }
inline bool decode(const uint8_t*, size_t n, ClearFault&) { return n == 0; }
inline int validate(const ClearFault&) { return -1; }
inline int validate(const ClearFault&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// set_limits (id 13, host_to_robot, 12 bytes): Safety limits. Accepted only in IDLE or STANDING.
struct SetLimits {
    static constexpr uint8_t kId = 13;
    static constexpr size_t kSize = 12;
    static constexpr const char* kName = "set_limits";
    static constexpr size_t kFieldCount = 3;
    static constexpr uint8_t kFieldVelLimitRadS = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldWatchdogS = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldFallAngleRad = 2;  // index in validate() / nack.field
    static constexpr float kVelLimitRadSMin = 0.1f;
    static constexpr float kVelLimitRadSMax = 6.1785f;
    static constexpr float kWatchdogSMin = 0.1f;
    static constexpr float kWatchdogSMax = 10.0f;
    static constexpr float kFallAngleRadMin = 0.1745f;
    static constexpr float kFallAngleRadMax = 1.5708f;
    float vel_limit_rad_s{};  // rad/s, [0.1, 6.1785]: Commanded-goal velocity limit (default 354 deg/s = 6.17847 rad/s)
    float watchdog_s{};  // s, [0.1, 10.0]: Host silence before the gait ramps to a stop
    float fall_angle_rad{};  // rad, [0.1745, 1.5708]: Roll or pitch beyond this is a fall (torque off)
};
template <class F> inline void for_each_field(const SetLimits& m, F&& f) {
    f("vel_limit_rad_s", m.vel_limit_rad_s);
    f("watchdog_s", m.watchdog_s);
    f("fall_angle_rad", m.fall_angle_rad);
}
template <class F> inline void for_each_field(SetLimits& m, F&& f) {
    f("vel_limit_rad_s", m.vel_limit_rad_s);
    f("watchdog_s", m.watchdog_s);
    f("fall_angle_rad", m.fall_angle_rad);
}
inline size_t encode(const SetLimits& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_f32(p, m.vel_limit_rad_s);
    wire::put_f32(p, m.watchdog_s);
    wire::put_f32(p, m.fall_angle_rad);
    return SetLimits::kSize;
}
inline bool decode(const uint8_t* p, size_t n, SetLimits& out) {
    if (n != SetLimits::kSize) return false;
    out.vel_limit_rad_s = wire::get_f32(p);
    out.watchdog_s = wire::get_f32(p);
    out.fall_angle_rad = wire::get_f32(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const SetLimits& m) {
    if (!(m.vel_limit_rad_s >= SetLimits::kVelLimitRadSMin && m.vel_limit_rad_s <= SetLimits::kVelLimitRadSMax)) return 0;
    if (!(m.watchdog_s >= SetLimits::kWatchdogSMin && m.watchdog_s <= SetLimits::kWatchdogSMax)) return 1;
    if (!(m.fall_angle_rad >= SetLimits::kFallAngleRadMin && m.fall_angle_rad <= SetLimits::kFallAngleRadMax)) return 2;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const SetLimits& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!(m.vel_limit_rad_s >= SetLimits::kVelLimitRadSMin && m.vel_limit_rad_s <= SetLimits::kVelLimitRadSMax)) { bad_value = static_cast<float>(m.vel_limit_rad_s); return 0; }
    if (!(m.watchdog_s >= SetLimits::kWatchdogSMin && m.watchdog_s <= SetLimits::kWatchdogSMax)) { bad_value = static_cast<float>(m.watchdog_s); return 1; }
    if (!(m.fall_angle_rad >= SetLimits::kFallAngleRadMin && m.fall_angle_rad <= SetLimits::kFallAngleRadMax)) { bad_value = static_cast<float>(m.fall_angle_rad); return 2; }
    return -1;
}

// set_calibration (id 14, host_to_robot, 30 bytes): Servo id map and per-joint calibration. Accepted only in IDLE.
struct SetCalibration {
    static constexpr uint8_t kId = 14;
    static constexpr size_t kSize = 30;
    static constexpr const char* kName = "set_calibration";
    static constexpr size_t kFieldCount = 3;
    static constexpr uint8_t kFieldServoIds = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldZeroOffsetRad = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldDirection = 2;  // index in validate() / nack.field
    static constexpr size_t kServoIdsCount = 5;
    static constexpr uint8_t kServoIdsMin = 0;
    static constexpr uint8_t kServoIdsMax = 252;
    static constexpr size_t kZeroOffsetRadCount = 5;
    static constexpr float kZeroOffsetRadMin = -3.1416f;
    static constexpr float kZeroOffsetRadMax = 3.1416f;
    static constexpr size_t kDirectionCount = 5;
    static constexpr int8_t kDirectionMin = -1;
    static constexpr int8_t kDirectionMax = 1;
    uint8_t servo_ids[5]{};  // [0, 252]: Dynamixel id of each joint
    float zero_offset_rad[5]{};  // rad, [-3.1416, 3.1416]: Servo angle at the joint's zero
    int8_t direction[5]{};  // [-1, 1]: +1 or -1: servo sense relative to the joint's
};
template <class F> inline void for_each_field(const SetCalibration& m, F&& f) {
    f("servo_ids", m.servo_ids);
    f("zero_offset_rad", m.zero_offset_rad);
    f("direction", m.direction);
}
template <class F> inline void for_each_field(SetCalibration& m, F&& f) {
    f("servo_ids", m.servo_ids);
    f("zero_offset_rad", m.zero_offset_rad);
    f("direction", m.direction);
}
inline size_t encode(const SetCalibration& m, uint8_t* out) {
    uint8_t* p = out;
    for (size_t i = 0; i < 5; ++i) wire::put_u8(p, m.servo_ids[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.zero_offset_rad[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_i8(p, m.direction[i]);
    return SetCalibration::kSize;
}
inline bool decode(const uint8_t* p, size_t n, SetCalibration& out) {
    if (n != SetCalibration::kSize) return false;
    for (size_t i = 0; i < 5; ++i) out.servo_ids[i] = wire::get_u8(p);
    for (size_t i = 0; i < 5; ++i) out.zero_offset_rad[i] = wire::get_f32(p);
    for (size_t i = 0; i < 5; ++i) out.direction[i] = wire::get_i8(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const SetCalibration& m) {
    for (size_t i = 0; i < 5; ++i)
        if (m.servo_ids[i] > SetCalibration::kServoIdsMax) return 0;
    for (size_t i = 0; i < 5; ++i)
        if (!(m.zero_offset_rad[i] >= SetCalibration::kZeroOffsetRadMin && m.zero_offset_rad[i] <= SetCalibration::kZeroOffsetRadMax)) return 1;
    for (size_t i = 0; i < 5; ++i)
        if (m.direction[i] < SetCalibration::kDirectionMin || m.direction[i] > SetCalibration::kDirectionMax) return 2;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const SetCalibration& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    for (size_t i = 0; i < 5; ++i)
        if (m.servo_ids[i] > SetCalibration::kServoIdsMax) { bad_value = static_cast<float>(m.servo_ids[i]); return 0; }
    for (size_t i = 0; i < 5; ++i)
        if (!(m.zero_offset_rad[i] >= SetCalibration::kZeroOffsetRadMin && m.zero_offset_rad[i] <= SetCalibration::kZeroOffsetRadMax)) { bad_value = static_cast<float>(m.zero_offset_rad[i]); return 1; }
    for (size_t i = 0; i < 5; ++i)
        if (m.direction[i] < SetCalibration::kDirectionMin || m.direction[i] > SetCalibration::kDirectionMax) { bad_value = static_cast<float>(m.direction[i]); return 2; }
    return -1;
}

// set_imu_mount (id 17, host_to_robot, 6 bytes): How the IMU is mounted: torso axis i (x forward, y left, z up) = sign[i] * IMU axis axis[i]. Must be a rotation (a signed permutation with determinant +1). Accepted only in IDLE; kept in RAM like the calibration. Default: axis 0, 1, 2 and sign +1.
struct SetImuMount {
    static constexpr uint8_t kId = 17;
    static constexpr size_t kSize = 6;
    static constexpr const char* kName = "set_imu_mount";
    static constexpr size_t kFieldCount = 2;
    static constexpr uint8_t kFieldAxis = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldSign = 1;  // index in validate() / nack.field
    static constexpr size_t kAxisCount = 3;
    static constexpr uint8_t kAxisMin = 0;
    static constexpr uint8_t kAxisMax = 2;
    static constexpr size_t kSignCount = 3;
    static constexpr int8_t kSignMin = -1;
    static constexpr int8_t kSignMax = 1;
    uint8_t axis[3]{};  // [0, 2]: IMU axis (0 x, 1 y, 2 z) of each torso axis
    int8_t sign[3]{};  // [-1, 1]: +1 or -1 per torso axis
};
template <class F> inline void for_each_field(const SetImuMount& m, F&& f) {
    f("axis", m.axis);
    f("sign", m.sign);
}
template <class F> inline void for_each_field(SetImuMount& m, F&& f) {
    f("axis", m.axis);
    f("sign", m.sign);
}
inline size_t encode(const SetImuMount& m, uint8_t* out) {
    uint8_t* p = out;
    for (size_t i = 0; i < 3; ++i) wire::put_u8(p, m.axis[i]);
    for (size_t i = 0; i < 3; ++i) wire::put_i8(p, m.sign[i]);
    return SetImuMount::kSize;
}
inline bool decode(const uint8_t* p, size_t n, SetImuMount& out) {
    if (n != SetImuMount::kSize) return false;
    for (size_t i = 0; i < 3; ++i) out.axis[i] = wire::get_u8(p);
    for (size_t i = 0; i < 3; ++i) out.sign[i] = wire::get_i8(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const SetImuMount& m) {
    for (size_t i = 0; i < 3; ++i)
        if (m.axis[i] > SetImuMount::kAxisMax) return 0;
    for (size_t i = 0; i < 3; ++i)
        if (m.sign[i] < SetImuMount::kSignMin || m.sign[i] > SetImuMount::kSignMax) return 1;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const SetImuMount& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    for (size_t i = 0; i < 3; ++i)
        if (m.axis[i] > SetImuMount::kAxisMax) { bad_value = static_cast<float>(m.axis[i]); return 0; }
    for (size_t i = 0; i < 3; ++i)
        if (m.sign[i] < SetImuMount::kSignMin || m.sign[i] > SetImuMount::kSignMax) { bad_value = static_cast<float>(m.sign[i]); return 1; }
    return -1;
}

// set_telemetry_profile (id 21, host_to_robot, 1 bytes): What the firmware sends at the telemetry rate (enum TelemetryProfile). Accepted in any state; back to DEFAULT at boot.
struct SetTelemetryProfile {
    static constexpr uint8_t kId = 21;
    static constexpr size_t kSize = 1;
    static constexpr const char* kName = "set_telemetry_profile";
    static constexpr size_t kFieldCount = 1;
    static constexpr uint8_t kFieldProfile = 0;  // index in validate() / nack.field
    TelemetryProfile profile{};
};
template <class F> inline void for_each_field(const SetTelemetryProfile& m, F&& f) {
    f("profile", m.profile);
}
template <class F> inline void for_each_field(SetTelemetryProfile& m, F&& f) {
    f("profile", m.profile);
}
inline size_t encode(const SetTelemetryProfile& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u8(p, static_cast<uint8_t>(m.profile));
    return SetTelemetryProfile::kSize;
}
inline bool decode(const uint8_t* p, size_t n, SetTelemetryProfile& out) {
    if (n != SetTelemetryProfile::kSize) return false;
    out.profile = static_cast<TelemetryProfile>(wire::get_u8(p));
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const SetTelemetryProfile& m) {
    if (!is_valid(m.profile)) return 0;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const SetTelemetryProfile& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!is_valid(m.profile)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.profile)); return 0; }
    return -1;
}

// servo_read (id 18, host_to_robot, 4 bytes): Read size bytes at addr of the control table of joint's servo (the id of the firmware's id map) over the robot's servo bus. Accepted only with torque off (IDLE or FAULT); size 1, 2 or 4 and addr + size <= 147. The ack comes in the tick that takes it, then a servo_reg frame with the result.
struct ServoRead {
    static constexpr uint8_t kId = 18;
    static constexpr size_t kSize = 4;
    static constexpr const char* kName = "servo_read";
    static constexpr size_t kFieldCount = 3;
    static constexpr uint8_t kFieldJoint = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldAddr = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldSize = 2;  // index in validate() / nack.field
    static constexpr uint16_t kAddrMin = 0;
    static constexpr uint16_t kAddrMax = 146;
    static constexpr uint8_t kSizeMin = 1;
    static constexpr uint8_t kSizeMax = 4;
    Joint joint{};
    uint16_t addr{};  // [0, 146]: Control-table address (XM430-W350: 0-146)
    uint8_t size{};  // [1, 4]: Bytes: 1, 2 or 4
};
template <class F> inline void for_each_field(const ServoRead& m, F&& f) {
    f("joint", m.joint);
    f("addr", m.addr);
    f("size", m.size);
}
template <class F> inline void for_each_field(ServoRead& m, F&& f) {
    f("joint", m.joint);
    f("addr", m.addr);
    f("size", m.size);
}
inline size_t encode(const ServoRead& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u8(p, static_cast<uint8_t>(m.joint));
    wire::put_u16(p, m.addr);
    wire::put_u8(p, m.size);
    return ServoRead::kSize;
}
inline bool decode(const uint8_t* p, size_t n, ServoRead& out) {
    if (n != ServoRead::kSize) return false;
    out.joint = static_cast<Joint>(wire::get_u8(p));
    out.addr = wire::get_u16(p);
    out.size = wire::get_u8(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const ServoRead& m) {
    if (!is_valid(m.joint)) return 0;
    if (m.addr > ServoRead::kAddrMax) return 1;
    if (m.size < ServoRead::kSizeMin || m.size > ServoRead::kSizeMax) return 2;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const ServoRead& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!is_valid(m.joint)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.joint)); return 0; }
    if (m.addr > ServoRead::kAddrMax) { bad_value = static_cast<float>(m.addr); return 1; }
    if (m.size < ServoRead::kSizeMin || m.size > ServoRead::kSizeMax) { bad_value = static_cast<float>(m.size); return 2; }
    return -1;
}

// servo_write (id 19, host_to_robot, 8 bytes): Write value to one control-table item of joint's servo, then read it back (servo_reg). Accepted only with torque off (IDLE or FAULT), and only for the items the preflight check fixes with a value that meets the firmware's needs (nack OUT_OF_RANGE naming addr or value otherwise): Return Delay Time (9) 10, Drive Mode (10) 0, Operating Mode (11) 3, Temperature Limit (31) 72-80, Max Voltage Limit (32) 148-160, Min Voltage Limit (34) 95-100, Velocity Limit (44) 258-1023, Max Position Limit (48) 4095, Min Position Limit (52) 0, Shutdown (63) with bits 2, 4, 5 set and bit 0 clear. The firmware reads Torque Enable (64) first and does not write while it is 1; the servo is configured again afterwards.
struct ServoWrite {
    static constexpr uint8_t kId = 19;
    static constexpr size_t kSize = 8;
    static constexpr const char* kName = "servo_write";
    static constexpr size_t kFieldCount = 4;
    static constexpr uint8_t kFieldJoint = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldAddr = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldSize = 2;  // index in validate() / nack.field
    static constexpr uint8_t kFieldValue = 3;  // index in validate() / nack.field
    static constexpr uint16_t kAddrMin = 0;
    static constexpr uint16_t kAddrMax = 146;
    static constexpr uint8_t kSizeMin = 1;
    static constexpr uint8_t kSizeMax = 4;
    Joint joint{};
    uint16_t addr{};  // [0, 146]: Control-table address
    uint8_t size{};  // [1, 4]: Bytes: the item's size (1, 2 or 4)
    uint32_t value{};  // Raw register value (little-endian on the servo bus)
};
template <class F> inline void for_each_field(const ServoWrite& m, F&& f) {
    f("joint", m.joint);
    f("addr", m.addr);
    f("size", m.size);
    f("value", m.value);
}
template <class F> inline void for_each_field(ServoWrite& m, F&& f) {
    f("joint", m.joint);
    f("addr", m.addr);
    f("size", m.size);
    f("value", m.value);
}
inline size_t encode(const ServoWrite& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u8(p, static_cast<uint8_t>(m.joint));
    wire::put_u16(p, m.addr);
    wire::put_u8(p, m.size);
    wire::put_u32(p, m.value);
    return ServoWrite::kSize;
}
inline bool decode(const uint8_t* p, size_t n, ServoWrite& out) {
    if (n != ServoWrite::kSize) return false;
    out.joint = static_cast<Joint>(wire::get_u8(p));
    out.addr = wire::get_u16(p);
    out.size = wire::get_u8(p);
    out.value = wire::get_u32(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const ServoWrite& m) {
    if (!is_valid(m.joint)) return 0;
    if (m.addr > ServoWrite::kAddrMax) return 1;
    if (m.size < ServoWrite::kSizeMin || m.size > ServoWrite::kSizeMax) return 2;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const ServoWrite& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!is_valid(m.joint)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.joint)); return 0; }
    if (m.addr > ServoWrite::kAddrMax) { bad_value = static_cast<float>(m.addr); return 1; }
    if (m.size < ServoWrite::kSizeMin || m.size > ServoWrite::kSizeMax) { bad_value = static_cast<float>(m.size); return 2; }
    return -1;
}

// excite (id 23, host_to_robot, 22 bytes): Per-joint excitation for identification (robot on a stand or a joint alone): every joint in joint_mask follows centre + envelope * signal, centre = its goal when accepted + offset_rad; the other joints hold their goals, the torso roll loop is suspended. The envelope and the offset rise over robot.toml [excite] taper_s, the envelope falls over the last taper_s; then the goals hold the centre until stop (offset back over taper_s) or relax. The goals pass the joint clamps and the velocity limit like gait goals; e-stop and faults end it with torque off; stop, the link watchdog, low battery and overtemp end the signal within taper_s and bring the offset back. Accepted only in STANDING after the stand-up (BAD_STATE otherwise, and while low battery or overtemp); refused OUT_OF_RANGE when a centre +- amp leaves a joint's range (field offset_rad or amp_rad), f_end_hz < f_start_hz, or the peak speed amp * (2 pi f_end + 1.5 / taper_s) + |offset| * 1.5 / taper_s exceeds the velocity limit (field f_end_hz). While it runs or holds, start and set_gait get BAD_STATE.
struct Excite {
    static constexpr uint8_t kId = 23;
    static constexpr size_t kSize = 22;
    static constexpr const char* kName = "excite";
    static constexpr size_t kFieldCount = 7;
    static constexpr uint8_t kFieldJointMask = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldSignal = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldAmpRad = 2;  // index in validate() / nack.field
    static constexpr uint8_t kFieldOffsetRad = 3;  // index in validate() / nack.field
    static constexpr uint8_t kFieldFStartHz = 4;  // index in validate() / nack.field
    static constexpr uint8_t kFieldFEndHz = 5;  // index in validate() / nack.field
    static constexpr uint8_t kFieldDurationS = 6;  // index in validate() / nack.field
    static constexpr uint8_t kJointMaskMin = 1;
    static constexpr uint8_t kJointMaskMax = 31;
    static constexpr float kAmpRadMin = 0.0f;
    static constexpr float kAmpRadMax = 2.5f;
    static constexpr float kOffsetRadMin = -2.5f;
    static constexpr float kOffsetRadMax = 2.5f;
    static constexpr float kFStartHzMin = 0.05f;
    static constexpr float kFStartHzMax = 20.0f;
    static constexpr float kFEndHzMin = 0.05f;
    static constexpr float kFEndHzMax = 20.0f;
    static constexpr float kDurationSMin = 2.0f;
    static constexpr float kDurationSMax = 300.0f;
    uint8_t joint_mask{};  // [1, 31]: Bit j: joint j is excited (31: all)
    ExciteSignal signal{};
    float amp_rad{};  // rad, [0.0, 2.5]: Peak amplitude (the goal swings +-amp about the centre)
    float offset_rad{};  // rad, [-2.5, 2.5]: Centre relative to the joint's goal when accepted
    float f_start_hz{};  // Hz, [0.05, 20.0]: Chirp start frequency; multisine base frequency
    float f_end_hz{};  // Hz, [0.05, 20.0]: Chirp end frequency; multisine highest harmonic at most this
    float duration_s{};  // s, [2.0, 300.0]: Length of the signal, tapers included
};
template <class F> inline void for_each_field(const Excite& m, F&& f) {
    f("joint_mask", m.joint_mask);
    f("signal", m.signal);
    f("amp_rad", m.amp_rad);
    f("offset_rad", m.offset_rad);
    f("f_start_hz", m.f_start_hz);
    f("f_end_hz", m.f_end_hz);
    f("duration_s", m.duration_s);
}
template <class F> inline void for_each_field(Excite& m, F&& f) {
    f("joint_mask", m.joint_mask);
    f("signal", m.signal);
    f("amp_rad", m.amp_rad);
    f("offset_rad", m.offset_rad);
    f("f_start_hz", m.f_start_hz);
    f("f_end_hz", m.f_end_hz);
    f("duration_s", m.duration_s);
}
inline size_t encode(const Excite& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u8(p, m.joint_mask);
    wire::put_u8(p, static_cast<uint8_t>(m.signal));
    wire::put_f32(p, m.amp_rad);
    wire::put_f32(p, m.offset_rad);
    wire::put_f32(p, m.f_start_hz);
    wire::put_f32(p, m.f_end_hz);
    wire::put_f32(p, m.duration_s);
    return Excite::kSize;
}
inline bool decode(const uint8_t* p, size_t n, Excite& out) {
    if (n != Excite::kSize) return false;
    out.joint_mask = wire::get_u8(p);
    out.signal = static_cast<ExciteSignal>(wire::get_u8(p));
    out.amp_rad = wire::get_f32(p);
    out.offset_rad = wire::get_f32(p);
    out.f_start_hz = wire::get_f32(p);
    out.f_end_hz = wire::get_f32(p);
    out.duration_s = wire::get_f32(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const Excite& m) {
    if (m.joint_mask < Excite::kJointMaskMin || m.joint_mask > Excite::kJointMaskMax) return 0;
    if (!is_valid(m.signal)) return 1;
    if (!(m.amp_rad >= Excite::kAmpRadMin && m.amp_rad <= Excite::kAmpRadMax)) return 2;
    if (!(m.offset_rad >= Excite::kOffsetRadMin && m.offset_rad <= Excite::kOffsetRadMax)) return 3;
    if (!(m.f_start_hz >= Excite::kFStartHzMin && m.f_start_hz <= Excite::kFStartHzMax)) return 4;
    if (!(m.f_end_hz >= Excite::kFEndHzMin && m.f_end_hz <= Excite::kFEndHzMax)) return 5;
    if (!(m.duration_s >= Excite::kDurationSMin && m.duration_s <= Excite::kDurationSMax)) return 6;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const Excite& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (m.joint_mask < Excite::kJointMaskMin || m.joint_mask > Excite::kJointMaskMax) { bad_value = static_cast<float>(m.joint_mask); return 0; }
    if (!is_valid(m.signal)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.signal)); return 1; }
    if (!(m.amp_rad >= Excite::kAmpRadMin && m.amp_rad <= Excite::kAmpRadMax)) { bad_value = static_cast<float>(m.amp_rad); return 2; }
    if (!(m.offset_rad >= Excite::kOffsetRadMin && m.offset_rad <= Excite::kOffsetRadMax)) { bad_value = static_cast<float>(m.offset_rad); return 3; }
    if (!(m.f_start_hz >= Excite::kFStartHzMin && m.f_start_hz <= Excite::kFStartHzMax)) { bad_value = static_cast<float>(m.f_start_hz); return 4; }
    if (!(m.f_end_hz >= Excite::kFEndHzMin && m.f_end_hz <= Excite::kFEndHzMax)) { bad_value = static_cast<float>(m.f_end_hz); return 5; }
    if (!(m.duration_s >= Excite::kDurationSMin && m.duration_s <= Excite::kDurationSMax)) { bad_value = static_cast<float>(m.duration_s); return 6; }
    return -1;
}

// servo_reg (id 20, robot_to_host, 14 bytes): The result of a servo_read or servo_write, sent in the tick that ran it (after its ack).
struct ServoReg {
    static constexpr uint8_t kId = 20;
    static constexpr size_t kSize = 14;
    static constexpr const char* kName = "servo_reg";
    static constexpr size_t kFieldCount = 9;
    static constexpr uint8_t kFieldRequestSeq = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldMsgId = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldJoint = 2;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoId = 3;  // index in validate() / nack.field
    static constexpr uint8_t kFieldAddr = 4;  // index in validate() / nack.field
    static constexpr uint8_t kFieldSize = 5;  // index in validate() / nack.field
    static constexpr uint8_t kFieldResult = 6;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoError = 7;  // index in validate() / nack.field
    static constexpr uint8_t kFieldValue = 8;  // index in validate() / nack.field
    uint16_t request_seq{};  // Sequence number of the servo_read / servo_write frame
    uint8_t msg_id{};  // 18 servo_read, 19 servo_write
    Joint joint{};
    uint8_t servo_id{};  // The Dynamixel id it went to (the firmware's id map)
    uint16_t addr{};
    uint8_t size{};
    ServoResult result{};
    uint8_t servo_error{};  // The status packet's error byte (bit 7: hardware error alert; 0 when none came)
    uint32_t value{};  // The raw value read (for a write: read back after it); 0 unless result is OK
};
template <class F> inline void for_each_field(const ServoReg& m, F&& f) {
    f("request_seq", m.request_seq);
    f("msg_id", m.msg_id);
    f("joint", m.joint);
    f("servo_id", m.servo_id);
    f("addr", m.addr);
    f("size", m.size);
    f("result", m.result);
    f("servo_error", m.servo_error);
    f("value", m.value);
}
template <class F> inline void for_each_field(ServoReg& m, F&& f) {
    f("request_seq", m.request_seq);
    f("msg_id", m.msg_id);
    f("joint", m.joint);
    f("servo_id", m.servo_id);
    f("addr", m.addr);
    f("size", m.size);
    f("result", m.result);
    f("servo_error", m.servo_error);
    f("value", m.value);
}
inline size_t encode(const ServoReg& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u16(p, m.request_seq);
    wire::put_u8(p, m.msg_id);
    wire::put_u8(p, static_cast<uint8_t>(m.joint));
    wire::put_u8(p, m.servo_id);
    wire::put_u16(p, m.addr);
    wire::put_u8(p, m.size);
    wire::put_u8(p, static_cast<uint8_t>(m.result));
    wire::put_u8(p, m.servo_error);
    wire::put_u32(p, m.value);
    return ServoReg::kSize;
}
inline bool decode(const uint8_t* p, size_t n, ServoReg& out) {
    if (n != ServoReg::kSize) return false;
    out.request_seq = wire::get_u16(p);
    out.msg_id = wire::get_u8(p);
    out.joint = static_cast<Joint>(wire::get_u8(p));
    out.servo_id = wire::get_u8(p);
    out.addr = wire::get_u16(p);
    out.size = wire::get_u8(p);
    out.result = static_cast<ServoResult>(wire::get_u8(p));
    out.servo_error = wire::get_u8(p);
    out.value = wire::get_u32(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const ServoReg& m) {
    if (!is_valid(m.joint)) return 2;
    if (!is_valid(m.result)) return 6;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const ServoReg& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!is_valid(m.joint)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.joint)); return 2; }
    if (!is_valid(m.result)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.result)); return 6; }
    return -1;
}

// telemetry_sysid (id 22, robot_to_host, 94 bytes): Profile SYSID: sent right after the telemetry frame of the same tick (same time_ms), with what identification needs besides.
struct TelemetrySysid {
    static constexpr uint8_t kId = 22;
    static constexpr size_t kSize = 94;
    static constexpr const char* kName = "telemetry_sysid";
    static constexpr size_t kFieldCount = 9;
    static constexpr uint8_t kFieldTimeMs = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldTick = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldTickUs = 2;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoGoalRad = 3;  // index in validate() / nack.field
    static constexpr uint8_t kFieldVelRadS = 4;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoVoltageV = 5;  // index in validate() / nack.field
    static constexpr uint8_t kFieldServoTemperatureC = 6;  // index in validate() / nack.field
    static constexpr uint8_t kFieldTorqueMask = 7;  // index in validate() / nack.field
    static constexpr uint8_t kFieldOkMask = 8;  // index in validate() / nack.field
    static constexpr size_t kServoGoalRadCount = 5;
    static constexpr size_t kVelRadSCount = 5;
    static constexpr size_t kServoVoltageVCount = 5;
    static constexpr size_t kServoTemperatureCCount = 5;
    uint32_t time_ms{};  // ms: Firmware time since boot (the telemetry frame's)
    uint32_t tick{};  // Control ticks since boot
    uint32_t tick_us{};  // us: The board's microsecond clock at the tick (wraps after 2^32 us)
    float servo_goal_rad[5]{};  // rad: Goal Position as written to each servo this tick: after the joint clamps, the velocity limit and the calibration (servo side, 0 = tick 2048; Joint order); NaN where none was written (torque off)
    float vel_rad_s[5]{};  // rad/s: Present Velocity (joint side, Joint order)
    float servo_voltage_v[5]{};  // V: Present Input Voltage per servo (0 = unknown)
    float servo_temperature_c[5]{};  // degC: Present Temperature per servo (0 = unknown)
    uint8_t torque_mask{};  // Bit j: joint j's torque on after this tick
    uint8_t ok_mask{};  // Bit j: joint j's servo answered this tick (else its values are the last read)
};
template <class F> inline void for_each_field(const TelemetrySysid& m, F&& f) {
    f("time_ms", m.time_ms);
    f("tick", m.tick);
    f("tick_us", m.tick_us);
    f("servo_goal_rad", m.servo_goal_rad);
    f("vel_rad_s", m.vel_rad_s);
    f("servo_voltage_v", m.servo_voltage_v);
    f("servo_temperature_c", m.servo_temperature_c);
    f("torque_mask", m.torque_mask);
    f("ok_mask", m.ok_mask);
}
template <class F> inline void for_each_field(TelemetrySysid& m, F&& f) {
    f("time_ms", m.time_ms);
    f("tick", m.tick);
    f("tick_us", m.tick_us);
    f("servo_goal_rad", m.servo_goal_rad);
    f("vel_rad_s", m.vel_rad_s);
    f("servo_voltage_v", m.servo_voltage_v);
    f("servo_temperature_c", m.servo_temperature_c);
    f("torque_mask", m.torque_mask);
    f("ok_mask", m.ok_mask);
}
inline size_t encode(const TelemetrySysid& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u32(p, m.time_ms);
    wire::put_u32(p, m.tick);
    wire::put_u32(p, m.tick_us);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.servo_goal_rad[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.vel_rad_s[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.servo_voltage_v[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.servo_temperature_c[i]);
    wire::put_u8(p, m.torque_mask);
    wire::put_u8(p, m.ok_mask);
    return TelemetrySysid::kSize;
}
inline bool decode(const uint8_t* p, size_t n, TelemetrySysid& out) {
    if (n != TelemetrySysid::kSize) return false;
    out.time_ms = wire::get_u32(p);
    out.tick = wire::get_u32(p);
    out.tick_us = wire::get_u32(p);
    for (size_t i = 0; i < 5; ++i) out.servo_goal_rad[i] = wire::get_f32(p);
    for (size_t i = 0; i < 5; ++i) out.vel_rad_s[i] = wire::get_f32(p);
    for (size_t i = 0; i < 5; ++i) out.servo_voltage_v[i] = wire::get_f32(p);
    for (size_t i = 0; i < 5; ++i) out.servo_temperature_c[i] = wire::get_f32(p);
    out.torque_mask = wire::get_u8(p);
    out.ok_mask = wire::get_u8(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const TelemetrySysid&) { return -1; }
inline int validate(const TelemetrySysid&, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    return -1;
}

// telemetry (id 15, robot_to_host, 127 bytes): One control tick's state, at the telemetry rate.
struct Telemetry {
    static constexpr uint8_t kId = 15;
    static constexpr size_t kSize = 127;
    static constexpr const char* kName = "telemetry";
    static constexpr size_t kFieldCount = 18;
    static constexpr uint8_t kFieldTimeMs = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldState = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldGait = 2;  // index in validate() / nack.field
    static constexpr uint8_t kFieldStance = 3;  // index in validate() / nack.field
    static constexpr uint8_t kFieldPhaseRad = 4;  // index in validate() / nack.field
    static constexpr uint8_t kFieldAmpScale = 5;  // index in validate() / nack.field
    static constexpr uint8_t kFieldGoalRad = 6;  // index in validate() / nack.field
    static constexpr uint8_t kFieldPosRad = 7;  // index in validate() / nack.field
    static constexpr uint8_t kFieldCurrentA = 8;  // index in validate() / nack.field
    static constexpr uint8_t kFieldBusVoltageV = 9;  // index in validate() / nack.field
    static constexpr uint8_t kFieldQuat = 10;  // index in validate() / nack.field
    static constexpr uint8_t kFieldGyroRadS = 11;  // index in validate() / nack.field
    static constexpr uint8_t kFieldRollEstRad = 12;  // index in validate() / nack.field
    static constexpr uint8_t kFieldRollTargetRad = 13;  // index in validate() / nack.field
    static constexpr uint8_t kFieldFaultFlags = 14;  // index in validate() / nack.field
    static constexpr uint8_t kFieldLoopOverruns = 15;  // index in validate() / nack.field
    static constexpr uint8_t kFieldVelClipCount = 16;  // index in validate() / nack.field
    static constexpr uint8_t kFieldRxErrors = 17;  // index in validate() / nack.field
    static constexpr size_t kGoalRadCount = 5;
    static constexpr size_t kPosRadCount = 5;
    static constexpr size_t kCurrentACount = 5;
    static constexpr size_t kQuatCount = 4;
    static constexpr size_t kGyroRadSCount = 3;
    uint32_t time_ms{};  // ms: Firmware time since boot
    State state{};
    Gait gait{};
    Stance stance{};
    float phase_rad{};  // rad: Gait phase omega*t, wrapped to [0, 2pi)
    float amp_scale{};  // Ramp factor 0..1 applied to the gait amplitudes
    float goal_rad[5]{};  // rad: Commanded joint angle after all limits (Joint order)
    float pos_rad[5]{};  // rad: Present joint angle (Joint order)
    float current_a[5]{};  // A: Present current (Joint order)
    float bus_voltage_v{};  // V
    float quat[4]{};  // IMU orientation quaternion w, x, y, z (world from torso)
    float gyro_rad_s[3]{};  // rad/s: IMU angular rate x, y, z (torso frame)
    float roll_est_rad{};  // rad: Torso roll estimate in the world frame
    float roll_target_rad{};  // rad: Torso roll target of the roll controller
    uint16_t fault_flags{};  // Fault bits
    uint32_t loop_overruns{};  // Control ticks that ran past their period since boot
    uint32_t vel_clip_count{};  // Goal updates clipped by the velocity limit since boot
    uint16_t rx_errors{};  // Received frames dropped (CRC, length, schema) since boot
};
template <class F> inline void for_each_field(const Telemetry& m, F&& f) {
    f("time_ms", m.time_ms);
    f("state", m.state);
    f("gait", m.gait);
    f("stance", m.stance);
    f("phase_rad", m.phase_rad);
    f("amp_scale", m.amp_scale);
    f("goal_rad", m.goal_rad);
    f("pos_rad", m.pos_rad);
    f("current_a", m.current_a);
    f("bus_voltage_v", m.bus_voltage_v);
    f("quat", m.quat);
    f("gyro_rad_s", m.gyro_rad_s);
    f("roll_est_rad", m.roll_est_rad);
    f("roll_target_rad", m.roll_target_rad);
    f("fault_flags", m.fault_flags);
    f("loop_overruns", m.loop_overruns);
    f("vel_clip_count", m.vel_clip_count);
    f("rx_errors", m.rx_errors);
}
template <class F> inline void for_each_field(Telemetry& m, F&& f) {
    f("time_ms", m.time_ms);
    f("state", m.state);
    f("gait", m.gait);
    f("stance", m.stance);
    f("phase_rad", m.phase_rad);
    f("amp_scale", m.amp_scale);
    f("goal_rad", m.goal_rad);
    f("pos_rad", m.pos_rad);
    f("current_a", m.current_a);
    f("bus_voltage_v", m.bus_voltage_v);
    f("quat", m.quat);
    f("gyro_rad_s", m.gyro_rad_s);
    f("roll_est_rad", m.roll_est_rad);
    f("roll_target_rad", m.roll_target_rad);
    f("fault_flags", m.fault_flags);
    f("loop_overruns", m.loop_overruns);
    f("vel_clip_count", m.vel_clip_count);
    f("rx_errors", m.rx_errors);
}
inline size_t encode(const Telemetry& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u32(p, m.time_ms);
    wire::put_u8(p, static_cast<uint8_t>(m.state));
    wire::put_u8(p, static_cast<uint8_t>(m.gait));
    wire::put_u8(p, static_cast<uint8_t>(m.stance));
    wire::put_f32(p, m.phase_rad);
    wire::put_f32(p, m.amp_scale);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.goal_rad[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.pos_rad[i]);
    for (size_t i = 0; i < 5; ++i) wire::put_f32(p, m.current_a[i]);
    wire::put_f32(p, m.bus_voltage_v);
    for (size_t i = 0; i < 4; ++i) wire::put_f32(p, m.quat[i]);
    for (size_t i = 0; i < 3; ++i) wire::put_f32(p, m.gyro_rad_s[i]);
    wire::put_f32(p, m.roll_est_rad);
    wire::put_f32(p, m.roll_target_rad);
    wire::put_u16(p, m.fault_flags);
    wire::put_u32(p, m.loop_overruns);
    wire::put_u32(p, m.vel_clip_count);
    wire::put_u16(p, m.rx_errors);
    return Telemetry::kSize;
}
inline bool decode(const uint8_t* p, size_t n, Telemetry& out) {
    if (n != Telemetry::kSize) return false;
    out.time_ms = wire::get_u32(p);
    out.state = static_cast<State>(wire::get_u8(p));
    out.gait = static_cast<Gait>(wire::get_u8(p));
    out.stance = static_cast<Stance>(wire::get_u8(p));
    out.phase_rad = wire::get_f32(p);
    out.amp_scale = wire::get_f32(p);
    for (size_t i = 0; i < 5; ++i) out.goal_rad[i] = wire::get_f32(p);
    for (size_t i = 0; i < 5; ++i) out.pos_rad[i] = wire::get_f32(p);
    for (size_t i = 0; i < 5; ++i) out.current_a[i] = wire::get_f32(p);
    out.bus_voltage_v = wire::get_f32(p);
    for (size_t i = 0; i < 4; ++i) out.quat[i] = wire::get_f32(p);
    for (size_t i = 0; i < 3; ++i) out.gyro_rad_s[i] = wire::get_f32(p);
    out.roll_est_rad = wire::get_f32(p);
    out.roll_target_rad = wire::get_f32(p);
    out.fault_flags = wire::get_u16(p);
    out.loop_overruns = wire::get_u32(p);
    out.vel_clip_count = wire::get_u32(p);
    out.rx_errors = wire::get_u16(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const Telemetry& m) {
    if (!is_valid(m.state)) return 1;
    if (!is_valid(m.gait)) return 2;
    if (!is_valid(m.stance)) return 3;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const Telemetry& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!is_valid(m.state)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.state)); return 1; }
    if (!is_valid(m.gait)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.gait)); return 2; }
    if (!is_valid(m.stance)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.stance)); return 3; }
    return -1;
}

// event (id 16, robot_to_host, 9 bytes): Something happened: every state transition, fault, watchdog trip and configuration change.
struct Event {
    static constexpr uint8_t kId = 16;
    static constexpr size_t kSize = 9;
    static constexpr const char* kName = "event";
    static constexpr size_t kFieldCount = 5;
    static constexpr uint8_t kFieldTimeMs = 0;  // index in validate() / nack.field
    static constexpr uint8_t kFieldKind = 1;  // index in validate() / nack.field
    static constexpr uint8_t kFieldStateFrom = 2;  // index in validate() / nack.field
    static constexpr uint8_t kFieldStateTo = 3;  // index in validate() / nack.field
    static constexpr uint8_t kFieldFaultFlags = 4;  // index in validate() / nack.field
    uint32_t time_ms{};  // ms
    EventKind kind{};
    State state_from{};
    State state_to{};
    uint16_t fault_flags{};
};
template <class F> inline void for_each_field(const Event& m, F&& f) {
    f("time_ms", m.time_ms);
    f("kind", m.kind);
    f("state_from", m.state_from);
    f("state_to", m.state_to);
    f("fault_flags", m.fault_flags);
}
template <class F> inline void for_each_field(Event& m, F&& f) {
    f("time_ms", m.time_ms);
    f("kind", m.kind);
    f("state_from", m.state_from);
    f("state_to", m.state_to);
    f("fault_flags", m.fault_flags);
}
inline size_t encode(const Event& m, uint8_t* out) {
    uint8_t* p = out;
    wire::put_u32(p, m.time_ms);
    wire::put_u8(p, static_cast<uint8_t>(m.kind));
    wire::put_u8(p, static_cast<uint8_t>(m.state_from));
    wire::put_u8(p, static_cast<uint8_t>(m.state_to));
    wire::put_u16(p, m.fault_flags);
    return Event::kSize;
}
inline bool decode(const uint8_t* p, size_t n, Event& out) {
    if (n != Event::kSize) return false;
    out.time_ms = wire::get_u32(p);
    out.kind = static_cast<EventKind>(wire::get_u8(p));
    out.state_from = static_cast<State>(wire::get_u8(p));
    out.state_to = static_cast<State>(wire::get_u8(p));
    out.fault_flags = wire::get_u16(p);
    return true;
}
// Index of the first field out of range (or NaN where a range is given), -1 if all are valid.
inline int validate(const Event& m) {
    if (!is_valid(m.kind)) return 1;
    if (!is_valid(m.state_from)) return 2;
    if (!is_valid(m.state_to)) return 3;
    return -1;
}
// The same, and the offending element's value as a float for nack.value (NaN if none).
inline int validate(const Event& m, float& bad_value) {
    bad_value = std::numeric_limits<float>::quiet_NaN();
    if (!is_valid(m.kind)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.kind)); return 1; }
    if (!is_valid(m.state_from)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.state_from)); return 2; }
    if (!is_valid(m.state_to)) { bad_value = static_cast<float>(static_cast<uint8_t>(m.state_to)); return 3; }
    return -1;
}

// ---------------------------------------------------------------- tables

// Payload size of message `id`, or -1 for an id this schema does not define.
inline int payload_size(uint8_t id) {
    switch (id) {
        case Hello::kId: return static_cast<int>(Hello::kSize);
        case Info::kId: return static_cast<int>(Info::kSize);
        case Ack::kId: return static_cast<int>(Ack::kSize);
        case Nack::kId: return static_cast<int>(Nack::kSize);
        case SetGait::kId: return static_cast<int>(SetGait::kSize);
        case Start::kId: return static_cast<int>(Start::kSize);
        case Stop::kId: return static_cast<int>(Stop::kSize);
        case Estop::kId: return static_cast<int>(Estop::kSize);
        case Heartbeat::kId: return static_cast<int>(Heartbeat::kSize);
        case SetTelemetryRate::kId: return static_cast<int>(SetTelemetryRate::kSize);
        case Stand::kId: return static_cast<int>(Stand::kSize);
        case Relax::kId: return static_cast<int>(Relax::kSize);
        case ClearFault::kId: return static_cast<int>(ClearFault::kSize);
        case SetLimits::kId: return static_cast<int>(SetLimits::kSize);
        case SetCalibration::kId: return static_cast<int>(SetCalibration::kSize);
        case SetImuMount::kId: return static_cast<int>(SetImuMount::kSize);
        case SetTelemetryProfile::kId: return static_cast<int>(SetTelemetryProfile::kSize);
        case ServoRead::kId: return static_cast<int>(ServoRead::kSize);
        case ServoWrite::kId: return static_cast<int>(ServoWrite::kSize);
        case Excite::kId: return static_cast<int>(Excite::kSize);
        case ServoReg::kId: return static_cast<int>(ServoReg::kSize);
        case TelemetrySysid::kId: return static_cast<int>(TelemetrySysid::kSize);
        case Telemetry::kId: return static_cast<int>(Telemetry::kSize);
        case Event::kId: return static_cast<int>(Event::kSize);
        default: return -1;
    }
}

// Schema name of message `id` ("set_gait"), or nullptr if unknown.
inline const char* message_name(uint8_t id) {
    switch (id) {
        case Hello::kId: return Hello::kName;
        case Info::kId: return Info::kName;
        case Ack::kId: return Ack::kName;
        case Nack::kId: return Nack::kName;
        case SetGait::kId: return SetGait::kName;
        case Start::kId: return Start::kName;
        case Stop::kId: return Stop::kName;
        case Estop::kId: return Estop::kName;
        case Heartbeat::kId: return Heartbeat::kName;
        case SetTelemetryRate::kId: return SetTelemetryRate::kName;
        case Stand::kId: return Stand::kName;
        case Relax::kId: return Relax::kName;
        case ClearFault::kId: return ClearFault::kName;
        case SetLimits::kId: return SetLimits::kName;
        case SetCalibration::kId: return SetCalibration::kName;
        case SetImuMount::kId: return SetImuMount::kName;
        case SetTelemetryProfile::kId: return SetTelemetryProfile::kName;
        case ServoRead::kId: return ServoRead::kName;
        case ServoWrite::kId: return ServoWrite::kName;
        case Excite::kId: return Excite::kName;
        case ServoReg::kId: return ServoReg::kName;
        case TelemetrySysid::kId: return TelemetrySysid::kName;
        case Telemetry::kId: return Telemetry::kName;
        case Event::kId: return Event::kName;
        default: return nullptr;
    }
}

// Handshake ids: their CRC leaves out the schema hash, and their first fields
// are frozen (protocol_version u16, schema_hash u32) in every schema.
inline bool is_handshake(uint8_t id) {
    return id == 0 || id == 1;
}
constexpr size_t kHandshakePrefixSize = 6;

// Decode payload `p[0..n)` of message `id` and call `v(msg)` with the typed
// message. Returns false (and calls nothing) for an unknown id or a payload
// of the wrong length. Values are not validated: call validate(msg) in `v`.
template <class Visitor>
inline bool visit(uint8_t id, const uint8_t* p, size_t n, Visitor&& v) {
    switch (id) {
        case Hello::kId: {
            Hello msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Info::kId: {
            Info msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Ack::kId: {
            Ack msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Nack::kId: {
            Nack msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case SetGait::kId: {
            SetGait msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Start::kId: {
            Start msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Stop::kId: {
            Stop msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Estop::kId: {
            Estop msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Heartbeat::kId: {
            Heartbeat msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case SetTelemetryRate::kId: {
            SetTelemetryRate msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Stand::kId: {
            Stand msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Relax::kId: {
            Relax msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case ClearFault::kId: {
            ClearFault msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case SetLimits::kId: {
            SetLimits msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case SetCalibration::kId: {
            SetCalibration msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case SetImuMount::kId: {
            SetImuMount msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case SetTelemetryProfile::kId: {
            SetTelemetryProfile msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case ServoRead::kId: {
            ServoRead msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case ServoWrite::kId: {
            ServoWrite msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Excite::kId: {
            Excite msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case ServoReg::kId: {
            ServoReg msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case TelemetrySysid::kId: {
            TelemetrySysid msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Telemetry::kId: {
            Telemetry msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        case Event::kId: {
            Event msg;
            if (!decode(p, n, msg)) return false;
            v(msg);
            return true;
        }
        default: return false;
    }
}

// Call `f(msg)` with a default-constructed (all-zero) message of type `id`;
// false for an unknown id. Pairs with for_each_field to build a message.
template <class F>
inline bool visit_type(uint8_t id, F&& f) {
    switch (id) {
        case Hello::kId: {
            Hello msg;
            f(msg);
            return true;
        }
        case Info::kId: {
            Info msg;
            f(msg);
            return true;
        }
        case Ack::kId: {
            Ack msg;
            f(msg);
            return true;
        }
        case Nack::kId: {
            Nack msg;
            f(msg);
            return true;
        }
        case SetGait::kId: {
            SetGait msg;
            f(msg);
            return true;
        }
        case Start::kId: {
            Start msg;
            f(msg);
            return true;
        }
        case Stop::kId: {
            Stop msg;
            f(msg);
            return true;
        }
        case Estop::kId: {
            Estop msg;
            f(msg);
            return true;
        }
        case Heartbeat::kId: {
            Heartbeat msg;
            f(msg);
            return true;
        }
        case SetTelemetryRate::kId: {
            SetTelemetryRate msg;
            f(msg);
            return true;
        }
        case Stand::kId: {
            Stand msg;
            f(msg);
            return true;
        }
        case Relax::kId: {
            Relax msg;
            f(msg);
            return true;
        }
        case ClearFault::kId: {
            ClearFault msg;
            f(msg);
            return true;
        }
        case SetLimits::kId: {
            SetLimits msg;
            f(msg);
            return true;
        }
        case SetCalibration::kId: {
            SetCalibration msg;
            f(msg);
            return true;
        }
        case SetImuMount::kId: {
            SetImuMount msg;
            f(msg);
            return true;
        }
        case SetTelemetryProfile::kId: {
            SetTelemetryProfile msg;
            f(msg);
            return true;
        }
        case ServoRead::kId: {
            ServoRead msg;
            f(msg);
            return true;
        }
        case ServoWrite::kId: {
            ServoWrite msg;
            f(msg);
            return true;
        }
        case Excite::kId: {
            Excite msg;
            f(msg);
            return true;
        }
        case ServoReg::kId: {
            ServoReg msg;
            f(msg);
            return true;
        }
        case TelemetrySysid::kId: {
            TelemetrySysid msg;
            f(msg);
            return true;
        }
        case Telemetry::kId: {
            Telemetry msg;
            f(msg);
            return true;
        }
        case Event::kId: {
            Event msg;
            f(msg);
            return true;
        }
        default: return false;
    }
}

}  // namespace proto
}  // namespace pengu
