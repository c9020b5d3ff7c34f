// generated from protocol/xm430.toml — do not edit
// Regenerate with `pengu protocol gen`; `pengu protocol check` fails when this is stale.
//
// The XM430-W350's control table, bits and units (ROBOTIS e-Manual, XM430-W350,
// "Control Table"; Protocol 2.0, "Status Packet"), in raw register units.
// pengu/xm430.h adds what the firmware does with them; pengu/units.h converts units.
#pragma once
#include <cstdint>

namespace pengu {
namespace xm430 {

constexpr uint16_t kModelNumber = 1020;  // XM430-W350 (Model Number, addr 0)
constexpr uint16_t kEepromEnd = 64;  // below: EEPROM, written with torque off only
constexpr uint16_t kTableSize = 662;  // one past the last address

// Every item: address and size (bytes).
// EEPROM
constexpr uint16_t kAddrModelNumber = 0;  // Model Number: 2 B, R, initial 1020
constexpr uint8_t kSizeModelNumber = 2;
constexpr uint16_t kAddrModelInformation = 2;  // Model Information: 4 B, R
constexpr uint8_t kSizeModelInformation = 4;
constexpr uint16_t kAddrFirmwareVersion = 6;  // Firmware Version: 1 B, R
constexpr uint8_t kSizeFirmwareVersion = 1;
constexpr uint16_t kAddrId = 7;  // ID: 1 B, RW, 0 ~ 252, initial 1
constexpr uint8_t kSizeId = 1;
constexpr uint16_t kAddrBaudRate = 8;  // Baud Rate: 1 B, RW, 0 ~ 7, initial 1; a code of the baud-rate list
constexpr uint8_t kSizeBaudRate = 1;
constexpr uint16_t kAddrReturnDelayTime = 9;  // Return Delay Time: 1 B, RW, 0 ~ 254, initial 250; 2 us per unit, factory 500 us
constexpr uint8_t kSizeReturnDelayTime = 1;
constexpr uint16_t kAddrDriveMode = 10;  // Drive Mode: 1 B, RW, 0 ~ 13, initial 0; bit 0 reverse, bit 2 time-based profile, bit 3 torque on by goal
constexpr uint8_t kSizeDriveMode = 1;
constexpr uint16_t kAddrOperatingMode = 11;  // Operating Mode: 1 B, RW, 0 ~ 16, initial 3; one of the operating modes
constexpr uint8_t kSizeOperatingMode = 1;
constexpr uint16_t kAddrSecondaryId = 12;  // Secondary(Shadow) ID: 1 B, RW, 0 ~ 255, initial 255
constexpr uint8_t kSizeSecondaryId = 1;
constexpr uint16_t kAddrProtocolType = 13;  // Protocol Type: 1 B, RW, 1 ~ 2, initial 2
constexpr uint8_t kSizeProtocolType = 1;
constexpr uint16_t kAddrHomingOffset = 20;  // Homing Offset: 4 B, RW, signed, -1044479 ~ 1044479, initial 0
constexpr uint8_t kSizeHomingOffset = 4;
constexpr uint16_t kAddrMovingThreshold = 24;  // Moving Threshold: 4 B, RW, 0 ~ 1023, initial 10
constexpr uint8_t kSizeMovingThreshold = 4;
constexpr uint16_t kAddrTemperatureLimit = 31;  // Temperature Limit: 1 B, RW, 0 ~ 100, initial 80; 1 degC per unit
constexpr uint8_t kSizeTemperatureLimit = 1;
constexpr uint16_t kAddrMaxVoltageLimit = 32;  // Max Voltage Limit: 2 B, RW, 95 ~ 160, initial 160; 0.1 V per unit
constexpr uint8_t kSizeMaxVoltageLimit = 2;
constexpr uint16_t kAddrMinVoltageLimit = 34;  // Min Voltage Limit: 2 B, RW, 95 ~ 160, initial 95; 0.1 V per unit
constexpr uint8_t kSizeMinVoltageLimit = 2;
constexpr uint16_t kAddrPwmLimit = 36;  // PWM Limit: 2 B, RW, 0 ~ 885, initial 885
constexpr uint8_t kSizePwmLimit = 2;
constexpr uint16_t kAddrCurrentLimit = 38;  // Current Limit: 2 B, RW, 0 ~ 1193, initial 1193; 2.69 mA per unit
constexpr uint8_t kSizeCurrentLimit = 2;
constexpr uint16_t kAddrVelocityLimit = 44;  // Velocity Limit: 4 B, RW, 0 ~ 1023, initial 200; 0.229 rev/min per unit
constexpr uint8_t kSizeVelocityLimit = 4;
constexpr uint16_t kAddrMaxPositionLimit = 48;  // Max Position Limit: 4 B, RW, 0 ~ 4095, initial 4095; pulses
constexpr uint8_t kSizeMaxPositionLimit = 4;
constexpr uint16_t kAddrMinPositionLimit = 52;  // Min Position Limit: 4 B, RW, 0 ~ 4095, initial 0; pulses
constexpr uint8_t kSizeMinPositionLimit = 4;
constexpr uint16_t kAddrStartupConfiguration = 60;  // Startup Configuration: 1 B, RW, 0 ~ 3, initial 0; from firmware v45: bit 0 torque on at boot, bit 1 RAM restore
constexpr uint8_t kSizeStartupConfiguration = 1;
constexpr uint16_t kAddrShutdown = 63;  // Shutdown: 1 B, RW, 0 ~ 255, initial 52; the hardware-error bits the servo detects; factory 0x34: overload, electrical shock, overheating
constexpr uint8_t kSizeShutdown = 1;
// RAM
constexpr uint16_t kAddrTorqueEnable = 64;  // Torque Enable: 1 B, RW, 0 ~ 1, initial 0
constexpr uint8_t kSizeTorqueEnable = 1;
constexpr uint16_t kAddrLed = 65;  // LED: 1 B, RW, 0 ~ 1, initial 0
constexpr uint8_t kSizeLed = 1;
constexpr uint16_t kAddrStatusReturnLevel = 68;  // Status Return Level: 1 B, RW, 0 ~ 2, initial 2
constexpr uint8_t kSizeStatusReturnLevel = 1;
constexpr uint16_t kAddrRegisteredInstruction = 69;  // Registered Instruction: 1 B, R, initial 0
constexpr uint8_t kSizeRegisteredInstruction = 1;
constexpr uint16_t kAddrHardwareError = 70;  // Hardware Error Status: 1 B, R, initial 0; the hardware-error bits
constexpr uint8_t kSizeHardwareError = 1;
constexpr uint16_t kAddrVelocityIGain = 76;  // Velocity I Gain: 2 B, RW, 0 ~ 16383, initial 1920
constexpr uint8_t kSizeVelocityIGain = 2;
constexpr uint16_t kAddrVelocityPGain = 78;  // Velocity P Gain: 2 B, RW, 0 ~ 16383, initial 100
constexpr uint8_t kSizeVelocityPGain = 2;
constexpr uint16_t kAddrPositionDGain = 80;  // Position D Gain: 2 B, RW, 0 ~ 16383, initial 0
constexpr uint8_t kSizePositionDGain = 2;
constexpr uint16_t kAddrPositionIGain = 82;  // Position I Gain: 2 B, RW, 0 ~ 16383, initial 0
constexpr uint8_t kSizePositionIGain = 2;
constexpr uint16_t kAddrPositionPGain = 84;  // Position P Gain: 2 B, RW, 0 ~ 16383, initial 800
constexpr uint8_t kSizePositionPGain = 2;
constexpr uint16_t kAddrFeedforward2ndGain = 88;  // Feedforward 2nd Gain: 2 B, RW, 0 ~ 16383, initial 0
constexpr uint8_t kSizeFeedforward2ndGain = 2;
constexpr uint16_t kAddrFeedforward1stGain = 90;  // Feedforward 1st Gain: 2 B, RW, 0 ~ 16383, initial 0
constexpr uint8_t kSizeFeedforward1stGain = 2;
constexpr uint16_t kAddrBusWatchdog = 98;  // Bus Watchdog: 1 B, RW, 0 ~ 127, initial 0; 0 off / clears the error, 1 ~ 127 on (20 ms per unit); reads -1 (0xFF) once tripped
constexpr uint8_t kSizeBusWatchdog = 1;
constexpr uint16_t kAddrGoalPwm = 100;  // Goal PWM: 2 B, RW, signed, -885 ~ 885, initial 0
constexpr uint8_t kSizeGoalPwm = 2;
constexpr uint16_t kAddrGoalCurrent = 102;  // Goal Current: 2 B, RW, signed, -1193 ~ 1193, initial 0; 2.69 mA per unit
constexpr uint8_t kSizeGoalCurrent = 2;
constexpr uint16_t kAddrGoalVelocity = 104;  // Goal Velocity: 4 B, RW, signed, -1023 ~ 1023, initial 0; 0.229 rev/min per unit
constexpr uint8_t kSizeGoalVelocity = 4;
constexpr uint16_t kAddrProfileAcceleration = 108;  // Profile Acceleration: 4 B, RW, 0 ~ 32767, initial 0; 214.577 rev/min^2 per unit
constexpr uint8_t kSizeProfileAcceleration = 4;
constexpr uint16_t kAddrProfileVelocity = 112;  // Profile Velocity: 4 B, RW, 0 ~ 32767, initial 0; 0.229 rev/min per unit
constexpr uint8_t kSizeProfileVelocity = 4;
constexpr uint16_t kAddrGoalPosition = 116;  // Goal Position: 4 B, RW, signed, -1048575 ~ 1048575, initial 0; pulses
constexpr uint8_t kSizeGoalPosition = 4;
constexpr uint16_t kAddrRealtimeTick = 120;  // Realtime Tick: 2 B, R, initial 0; ms, wraps at 32767
constexpr uint8_t kSizeRealtimeTick = 2;
constexpr uint16_t kAddrMoving = 122;  // Moving: 1 B, R, initial 0
constexpr uint8_t kSizeMoving = 1;
constexpr uint16_t kAddrMovingStatus = 123;  // Moving Status: 1 B, R, initial 0
constexpr uint8_t kSizeMovingStatus = 1;
constexpr uint16_t kAddrPresentPwm = 124;  // Present PWM: 2 B, R, signed
constexpr uint8_t kSizePresentPwm = 2;
constexpr uint16_t kAddrPresentCurrent = 126;  // Present Current: 2 B, R, signed; 2.69 mA per unit
constexpr uint8_t kSizePresentCurrent = 2;
constexpr uint16_t kAddrPresentVelocity = 128;  // Present Velocity: 4 B, R, signed; 0.229 rev/min per unit
constexpr uint8_t kSizePresentVelocity = 4;
constexpr uint16_t kAddrPresentPosition = 132;  // Present Position: 4 B, R, signed; pulses
constexpr uint8_t kSizePresentPosition = 4;
constexpr uint16_t kAddrVelocityTrajectory = 136;  // Velocity Trajectory: 4 B, R, signed
constexpr uint8_t kSizeVelocityTrajectory = 4;
constexpr uint16_t kAddrPositionTrajectory = 140;  // Position Trajectory: 4 B, R, signed
constexpr uint8_t kSizePositionTrajectory = 4;
constexpr uint16_t kAddrPresentInputVoltage = 144;  // Present Input Voltage: 2 B, R; 0.1 V per unit
constexpr uint8_t kSizePresentInputVoltage = 2;
constexpr uint16_t kAddrPresentTemperature = 146;  // Present Temperature: 1 B, R; 1 degC per unit
constexpr uint8_t kSizePresentTemperature = 1;
constexpr uint16_t kAddrBackupReady = 147;  // Backup Ready: 1 B, R; from firmware v45
constexpr uint8_t kSizeBackupReady = 1;

// Indirect Address n (2 B) and Indirect Data n (1 B): blocks of kIndirectPerBlock.
constexpr uint8_t kIndirectPerBlock = 28;
constexpr uint16_t kAddrIndirectAddress1 = 168;
constexpr uint16_t kAddrIndirectData1 = 224;
constexpr uint16_t kAddrIndirectAddress29 = 578;
constexpr uint16_t kAddrIndirectData29 = 634;

// Hardware Error Status (addr 70) and Shutdown (addr 63) bits.
constexpr uint8_t kHwInputVoltage = 1u << 0;
constexpr uint8_t kHwOverheating = 1u << 2;
constexpr uint8_t kHwMotorEncoder = 1u << 3;
constexpr uint8_t kHwElectricalShock = 1u << 4;
constexpr uint8_t kHwOverload = 1u << 5;
// Status packet Error field: the Alert bit, set while Hardware Error Status is not 0.
constexpr uint8_t kStatusAlert = 1u << 7;
constexpr uint8_t kBusWatchdogTripped = 0xFF;  // Bus Watchdog once tripped (-1)

// Baud Rate (addr 8): bits per second of each code.
constexpr int kNumBaudRates = 8;
constexpr uint32_t kBaudRateBps[kNumBaudRates] = {9600u, 57600u, 115200u, 1000000u, 2000000u, 3000000u, 4000000u, 4500000u};
// Operating Mode (addr 11) values.
constexpr uint8_t kOpModeCurrent = 0;
constexpr uint8_t kOpModeVelocity = 1;
constexpr uint8_t kOpModePosition = 3;
constexpr uint8_t kOpModeExtendedPosition = 4;
constexpr uint8_t kOpModeCurrentBasedPosition = 5;
constexpr uint8_t kOpModePwm = 16;

// Rated input voltage (V).
constexpr float kRatedMinV = 10.0f;
constexpr float kRatedMaxV = 14.8f;

}  // namespace xm430

namespace units {

// The register units; pengu/units.h converts with them.
constexpr int32_t kTicksPerRev = 4096;  // Present / Goal Position pulses per revolution
constexpr int32_t kCenterTick = 2048;  // half a turn: servo angle 0 rad (horn centred)
constexpr int32_t kMaxTick = 4095;  // position mode range 0 .. Max Position Limit's max
constexpr float kRpmPerVelocityUnit = 0.229f;  // [units] velocity_unit_rpm
constexpr float kRpm2PerAccelerationUnit = 214.577f;  // [units] acceleration_unit_rpm2
constexpr float kAmpPerCurrentUnit = 0.00269f;  // [units] current_unit_a
constexpr float kVoltPerVoltageUnit = 0.1f;  // [units] voltage_unit_v
constexpr float kSecondsPerReturnDelayUnit = 2e-06f;  // [units] return_delay_unit_s
constexpr float kSecondsPerBusWatchdogUnit = 0.02f;  // [units] bus_watchdog_unit_s

}  // namespace units
}  // namespace pengu
