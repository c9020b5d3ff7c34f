// The XM430-W350-T's control table as the core uses it (ROBOTIS e-manual,
// Protocol 2.0): addresses, sizes, bit meanings and the values the firmware
// configures. Raw register units; pengu/units.h converts them.
#pragma once
#include <cstdint>

namespace pengu {
namespace xm430 {

constexpr uint16_t kModelNumber = 1020;  // XM430-W350 (addr 0, 2 bytes)

// EEPROM (written with torque off only)
constexpr uint16_t kAddrModelNumber = 0;      // 2 B
constexpr uint16_t kAddrFirmwareVersion = 6;  // 1 B
constexpr uint16_t kAddrReturnDelayTime = 9;  // 1 B, 2 us/unit, factory 250 (500 us)
constexpr uint16_t kAddrDriveMode = 10;       // 1 B: bit 0 reverse, bit 2 time-based profile, bit 3 torque on by goal
constexpr uint16_t kAddrOperatingMode = 11;   // 1 B, position = 3
constexpr uint16_t kAddrMinVoltageLimit = 34;  // 2 B, 0.1 V/unit, >= 95 (9.5 V); Max Voltage Limit is 32
constexpr uint16_t kAddrVelocityLimit = 44;   // 4 B, 0.229 rpm/unit, factory 200
constexpr uint16_t kAddrShutdown = 63;        // 1 B: the Hardware Error Status bits the servo detects (factory 52)
// RAM
constexpr uint16_t kAddrTorqueEnable = 64;     // 1 B
constexpr uint16_t kAddrHardwareError = 70;    // 1 B, Hardware Error Status
constexpr uint16_t kAddrBusWatchdog = 98;      // 1 B, 20 ms/unit; 0 off; reads -1 (0xFF) once tripped
constexpr uint16_t kAddrProfileVelocity = 112;  // 4 B, 0.229 rpm/unit
constexpr uint16_t kAddrGoalPosition = 116;    // 4 B, ticks
// The present-value block one sync read takes each tick: Present Current
// (126) .. Present Temperature (146).
constexpr uint16_t kAddrPresentBlock = 126;
constexpr uint8_t kPresentBlockLen = 21;
constexpr uint8_t kOffCurrent = 126 - kAddrPresentBlock;      // 2 B
constexpr uint8_t kOffVelocity = 128 - kAddrPresentBlock;     // 4 B, 0.229 rpm/unit
constexpr uint8_t kOffPosition = 132 - kAddrPresentBlock;     // 4 B
constexpr uint8_t kOffVoltage = 144 - kAddrPresentBlock;      // 2 B, 0.1 V/unit
constexpr uint8_t kOffTemperature = 146 - kAddrPresentBlock;  // 1 B, degC

constexpr uint16_t kTableSize = 147;           // addresses 0..146 (Present Temperature is the last)

constexpr uint8_t kOpModePosition = 3;
// Drive Mode the firmware needs: normal direction (the calibration's direction
// flips joints), velocity-based profile (Profile Velocity is a velocity, not a
// time), torque on only by Torque Enable.
constexpr uint8_t kDriveModeNeeded = 0;
constexpr uint8_t kBusWatchdogTripped = 0xFF;  // -1 as the servo reports it

// Status packet error byte: bit 7 = a hardware error is set (see addr 70).
constexpr uint8_t kStatusAlert = 0x80;
// Hardware Error Status (addr 70) bits.
constexpr uint8_t kHwInputVoltage = 1u << 0;
constexpr uint8_t kHwOverheating = 1u << 2;
constexpr uint8_t kHwEncoder = 1u << 3;
constexpr uint8_t kHwElectricalShock = 1u << 4;
constexpr uint8_t kHwOverload = 1u << 5;

// Supply: the XM430-W350 is rated 10.0-14.8 V. These two are the one place
// the firmware's supply thresholds come from (docs/DESIGN.md §1.3 and the
// simulation's supply decide their values): a Present Input Voltage outside
// them is Fault SERVO_VOLTAGE, a warning. The servo itself raises nothing
// unless its Shutdown (addr 63) selects Input Voltage: the factory 52 does
// not (e-Manual, Shutdown(63): only the selected errors are detected, and a
// detected one is a shutdown, torque off until REBOOT).
constexpr float kRatedMinV = 10.0f;
constexpr float kRatedMaxV = 14.8f;
// The control-table items the host may write through the robot (servo_write,
// `pengu servo check --fix`): only the ones the preflight check fixes, and only
// with a value that meets the firmware's needs, so the robot's own bus can make
// a servo more fit for the firmware but never less. ID (7) and Baud Rate (8)
// are not among them: after either the firmware would lose the servo. A value
// must lie in [min, max] and, for a bit field, hold every bit of `required`
// and none outside `allowed` (host/pengu/servo/preflight.py holds the same needs;
// tests/host/test_servo_check.py checks the two agree).
struct WritableItem {
    uint16_t addr;
    uint8_t size;
    uint32_t min, max;
    uint32_t required, allowed;
};
constexpr uint8_t kShutdownNeeded = kHwOverheating | kHwElectricalShock | kHwOverload;  // 52, the factory value
constexpr WritableItem kWritable[] = {
    {kAddrReturnDelayTime, 1, 10, 10, 0, 0xFFu},   // 20 us (ServoSupervisor::kReturnDelay2us)
    {kAddrDriveMode, 1, kDriveModeNeeded, kDriveModeNeeded, 0, 0xFFu},
    {kAddrOperatingMode, 1, kOpModePosition, kOpModePosition, 0, 0xFFu},
    {31, 1, 72, 80, 0, 0xFFu},                     // Temperature Limit: above the firmware's 70 degC warning
    {32, 2, 148, 160, 0, 0xFFFFu},                 // Max Voltage Limit (0.1 V): not below the rated 14.8 V
    {kAddrMinVoltageLimit, 2, 95, 100, 0, 0xFFFFu},  // Min Voltage Limit: not above the rated 10.0 V
    {kAddrVelocityLimit, 4, 258, 1023, 0, 0xFFFFFFFFu},  // >= Profile Velocity at 354 deg/s, <= the table's max
    {48, 4, 4095, 4095, 0, 0xFFFFFFFFu},           // Max Position Limit: the whole turn
    {52, 4, 0, 0, 0, 0xFFFFFFFFu},                 // Min Position Limit
    {kAddrShutdown, 1, 0, 0xFFu, kShutdownNeeded, kShutdownNeeded | kHwEncoder},  // never Input Voltage
};
constexpr int kNumWritable = static_cast<int>(sizeof kWritable / sizeof kWritable[0]);
// The item at addr, or nullptr when the host may not write there.
inline const WritableItem* writable_item(uint16_t addr) {
    for (int i = 0; i < kNumWritable; ++i)
        if (kWritable[i].addr == addr) return &kWritable[i];
    return nullptr;
}
inline bool write_value_ok(const WritableItem& it, uint32_t v) {
    return v >= it.min && v <= it.max && (v & it.required) == it.required && (v & ~it.allowed) == 0;
}

// A Hardware Error Status bit is a shutdown when the servo's own Shutdown
// register (addr 63, factory 52: overheating, electrical shock, overload)
// selects it: read at configure, kept per servo by the supervision.

}  // namespace xm430
}  // namespace pengu
