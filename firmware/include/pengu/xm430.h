// The XM430-W350-T's control table as the core uses it (ROBOTIS e-manual,
// Protocol 2.0): the data-sheet facts (addresses, sizes, bits, units, rated
// supply) are generated from protocol/xm430.toml into pengu/xm430_gen.h; this
// header adds the firmware's own choices (the block it reads each tick, what
// it configures, what the host may write). Raw register units; pengu/units.h
// converts them.
#pragma once
#include <cstdint>

#include "pengu/xm430_gen.h"

namespace pengu {
namespace xm430 {

// The present-value block one sync read takes each tick: Present Current
// (126) .. Present Temperature (146).
constexpr uint16_t kAddrPresentBlock = kAddrPresentCurrent;
constexpr uint8_t kPresentBlockLen = kAddrPresentTemperature + kSizePresentTemperature - kAddrPresentBlock;  // 21
constexpr uint8_t kOffCurrent = kAddrPresentCurrent - kAddrPresentBlock;          // 2 B
constexpr uint8_t kOffVelocity = kAddrPresentVelocity - kAddrPresentBlock;        // 4 B, 0.229 rpm/unit
constexpr uint8_t kOffPosition = kAddrPresentPosition - kAddrPresentBlock;        // 4 B
constexpr uint8_t kOffVoltage = kAddrPresentInputVoltage - kAddrPresentBlock;     // 2 B, 0.1 V/unit
constexpr uint8_t kOffTemperature = kAddrPresentTemperature - kAddrPresentBlock;  // 1 B, degC

// What the host's servo_read / servo_write may address: below this, the items
// up to Present Temperature (146), the last the firmware reads.
constexpr uint16_t kServoAccessEnd = kAddrPresentTemperature + kSizePresentTemperature;  // 147

// Drive Mode the firmware needs: normal direction (the calibration's direction
// flips joints), velocity-based profile (Profile Velocity is a velocity, not a
// time), torque on only by Torque Enable.
constexpr uint8_t kDriveModeNeeded = 0;

// Supply: the XM430-W350 is rated 10.0-14.8 V. kRatedMinV / kRatedMaxV
// (pengu/xm430_gen.h) are the one place the firmware's supply thresholds come
// from (docs/DESIGN.md §1.3 and the simulation's supply decide their values):
// a Present Input Voltage outside them is Fault SERVO_VOLTAGE, a warning. The servo itself raises nothing
// unless its Shutdown (addr 63) selects Input Voltage: the factory 52 does
// not (e-Manual, Shutdown(63): only the selected errors are detected, and a
// detected one is a shutdown, torque off until REBOOT).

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
    {kAddrReturnDelayTime, kSizeReturnDelayTime, 10, 10, 0, 0xFFu},   // 20 us (ServoSupervisor::kReturnDelay2us)
    {kAddrDriveMode, kSizeDriveMode, kDriveModeNeeded, kDriveModeNeeded, 0, 0xFFu},
    {kAddrOperatingMode, kSizeOperatingMode, kOpModePosition, kOpModePosition, 0, 0xFFu},
    {kAddrTemperatureLimit, kSizeTemperatureLimit, 72, 80, 0, 0xFFu},  // Temperature Limit: above the firmware's 70 degC warning
    {kAddrMaxVoltageLimit, kSizeMaxVoltageLimit, 148, 160, 0, 0xFFFFu},  // Max Voltage Limit (0.1 V): not below the rated 14.8 V
    {kAddrMinVoltageLimit, kSizeMinVoltageLimit, 95, 100, 0, 0xFFFFu},  // Min Voltage Limit: not above the rated 10.0 V
    {kAddrVelocityLimit, kSizeVelocityLimit, 258, 1023, 0, 0xFFFFFFFFu},  // >= Profile Velocity at 354 deg/s, <= the table's max
    {kAddrMaxPositionLimit, kSizeMaxPositionLimit, 4095, 4095, 0, 0xFFFFFFFFu},  // Max Position Limit: the whole turn
    {kAddrMinPositionLimit, kSizeMinPositionLimit, 0, 0, 0, 0xFFFFFFFFu},  // Min Position Limit
    {kAddrShutdown, kSizeShutdown, 0, 0xFFu, kShutdownNeeded, kShutdownNeeded | kHwMotorEncoder},  // never Input Voltage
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
