// Sensor samples the core consumes (SI units; filled by the HAL drivers and
// the servo supervisor), and the per-servo health the Robot reports in info.
#pragma once
#include <cstdint>

#include "pengu/config.h"

namespace pengu {

struct ImuSample {
    float quat[4];        // w, x, y, z: world from torso (from sensor, before the mounting remap)
    float gyro_rad_s[3];  // torso frame (sensor frame before the remap)
    bool ok;              // false: no valid sample this tick
};

// Servo-side present values in SI (servo angle 0 rad = tick 2048), Joint order.
struct ServoSample {
    float angle_rad[kNumJoints];
    float current_a[kNumJoints];
    float velocity_rad_s[kNumJoints];  // Present Velocity (servo side)
    float voltage_v[kNumJoints];       // Present Input Voltage per servo (0 = unknown)
    float temperature_c[kNumJoints];
    float bus_voltage_v;          // 0 = unknown
    uint8_t ok_mask;              // bit j: joint j's servo answered this tick
    uint8_t hw_error_mask;        // bit j: joint j's servo is shut down (or its bus watchdog tripped)
    uint8_t voltage_alert_mask;   // bit j: joint j's servo reports an input-voltage alert (a warning)
    // bit j: the supervision does not drive joint j's servo (not found, not configured yet, or
    // lost): it never gets torque-on or a goal, and torque on with it is a servo error at once.
    // 0 where nothing supervises the bus (SITL: every servo is driven).
    uint8_t unusable_mask;
};

// A host's servo register access (servo_read / servo_write), accepted by the
// Robot and run by whoever owns the servo bus (the main loop's supervision;
// SITL's robot) with torque off; the result goes back in a servo_reg frame.
struct ServoRequest {
    uint16_t seq;     // of the servo_read / servo_write frame
    uint8_t msg_id;   // kMsgServoRead or kMsgServoWrite
    uint8_t joint;
    uint8_t servo_id;
    uint16_t addr;
    uint8_t size;     // 1, 2 or 4
    uint32_t value;   // servo_write: the value to write (already checked against xm430::kWritable)
};
// enum ServoResult (protocol/schema.toml); kOk..kRefused are hal::Status's values.
constexpr uint8_t kServoResultOk = 0, kServoResultTimeout = 1, kServoResultBadReply = 2, kServoResultTxFailed = 3,
                  kServoResultRefused = 4, kServoResultTorqueOn = 5;
struct ServoAccessResult {
    uint8_t result;       // enum ServoResult
    uint8_t servo_error;  // the status packet's error byte
    uint32_t value;       // read (after a write: read back); 0 unless kServoResultOk
};

// What info reports per servo (Joint order).
struct ServoReport {
    uint16_t model[kNumJoints];        // 0 = not found
    float voltage_v[kNumJoints];       // 0 = unknown
    float temperature_c[kNumJoints];   // 0 = unknown
    uint8_t hw_error[kNumJoints];      // Hardware Error Status (addr 70)
    uint8_t watchdog[kNumJoints];      // enum ServoWatchdog: 0 unknown, 1 off, 2 armed, 3 tripped
    uint16_t bus_errors;               // failed bus calls since boot
};

}  // namespace pengu
