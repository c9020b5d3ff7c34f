// Values of the protocol's enums and bitfields as the core uses them
// (protocol/schema.toml). robot.cpp static_asserts them against the
// generated protocol_gen.h, so the two cannot drift apart.
#pragma once
#include <cstdint>

namespace pengu {

// enum State
constexpr uint8_t kStateIdle = 0;
constexpr uint8_t kStateStanding = 1;
constexpr uint8_t kStateWalking = 2;
constexpr uint8_t kStateStopping = 3;
constexpr uint8_t kStateFault = 4;

// enum NackReason
constexpr uint8_t kNackNone = 0;
constexpr uint8_t kNackOutOfRange = 1;
constexpr uint8_t kNackBadState = 2;
constexpr uint8_t kNackUnknownMessage = 3;
constexpr uint8_t kNackNotConnected = 4;
constexpr uint8_t kNackFaultLatched = 5;
constexpr uint8_t kNackBadLength = 6;
constexpr uint8_t kNackSchemaMismatch = 7;
constexpr uint8_t kNackBusy = 8;
constexpr uint8_t kNackImuSign = 9;
constexpr uint8_t kNoField = 255;  // nack.field when no single field is at fault

// enum ServoWatchdog
constexpr uint8_t kServoWatchdogUnknown = 0;
constexpr uint8_t kServoWatchdogOff = 1;
constexpr uint8_t kServoWatchdogArmed = 2;
constexpr uint8_t kServoWatchdogTripped = 3;

// enum EventKind
constexpr uint8_t kEventStateChange = 0;
constexpr uint8_t kEventFault = 1;
constexpr uint8_t kEventFaultCleared = 2;
constexpr uint8_t kEventWatchdog = 3;
constexpr uint8_t kEventFall = 4;
constexpr uint8_t kEventEstop = 5;
constexpr uint8_t kEventGaitChanged = 6;
constexpr uint8_t kEventLimitsChanged = 7;
constexpr uint8_t kEventCalibrationChanged = 8;
constexpr uint8_t kEventBoot = 9;
constexpr uint8_t kEventExciteStart = 10;
constexpr uint8_t kEventExciteEnd = 11;

// bitfield Fault
constexpr uint16_t kFaultWatchdog = 1u << 0;
constexpr uint16_t kFaultFall = 1u << 1;
constexpr uint16_t kFaultEstop = 1u << 2;
constexpr uint16_t kFaultServoError = 1u << 3;
constexpr uint16_t kFaultImuError = 1u << 4;
constexpr uint16_t kFaultLowBattery = 1u << 5;
constexpr uint16_t kFaultOvertemp = 1u << 6;
constexpr uint16_t kFaultServoVoltage = 1u << 7;  // warning: a servo's input-voltage alert
constexpr uint16_t kFaultImuSign = 1u << 8;       // the stand check refused the IMU's roll
// Faults that latch the FAULT state (torque off until clear_fault). The
// others report a present condition and clear themselves.
constexpr uint16_t kFaultLatchedMask = kFaultFall | kFaultEstop | kFaultServoError | kFaultImuError;

// Message ids (schema [[messages]].id) the core dispatches on.
constexpr uint8_t kMsgHello = 0;
constexpr uint8_t kMsgInfo = 1;
constexpr uint8_t kMsgAck = 2;
constexpr uint8_t kMsgNack = 3;
constexpr uint8_t kMsgSetGait = 4;
constexpr uint8_t kMsgStart = 5;
constexpr uint8_t kMsgStop = 6;
constexpr uint8_t kMsgEstop = 7;
constexpr uint8_t kMsgHeartbeat = 8;
constexpr uint8_t kMsgSetTelemetryRate = 9;
constexpr uint8_t kMsgStand = 10;
constexpr uint8_t kMsgRelax = 11;
constexpr uint8_t kMsgClearFault = 12;
constexpr uint8_t kMsgSetLimits = 13;
constexpr uint8_t kMsgSetCalibration = 14;
constexpr uint8_t kMsgTelemetry = 15;
constexpr uint8_t kMsgEvent = 16;
constexpr uint8_t kMsgSetImuMount = 17;
constexpr uint8_t kMsgServoRead = 18;
constexpr uint8_t kMsgServoWrite = 19;
constexpr uint8_t kMsgServoReg = 20;
constexpr uint8_t kMsgSetTelemetryProfile = 21;
constexpr uint8_t kMsgTelemetrySysid = 22;
constexpr uint8_t kMsgExcite = 23;

// Field indices (schema order) used in OUT_OF_RANGE nacks.
namespace field {
constexpr uint8_t kGaitGait = 0, kGaitFreq = 1, kGaitHipPhase = 2, kGaitLegAmp = 3, kGaitHipAmp = 4,
                  kGaitHipOffset = 5, kGaitTorsoAmp = 6, kGaitTorsoPhase = 7, kGaitRamp = 8;
constexpr uint8_t kLimitsVel = 0, kLimitsWatchdog = 1, kLimitsFall = 2;
constexpr uint8_t kCalibIds = 0, kCalibZero = 1, kCalibDirection = 2;
constexpr uint8_t kMountAxis = 0, kMountSign = 1;
constexpr uint8_t kExciteMask = 0, kExciteSignal = 1, kExciteAmp = 2, kExciteOffset = 3, kExciteFStart = 4,
                  kExciteFEnd = 5, kExciteDuration = 6;
}  // namespace field

}  // namespace pengu
