// The servo calibration (set_calibration, IDLE only, kept in RAM):
// servo = zero_offset + direction * joint, per joint; the host sends it at
// the start of each session (pengu's calibration file). Default: the ids of
// protocol/robot.toml (1..5 in Joint order), zero 0, direction +1 (servo
// angle 0 = tick 2048 = joint 0).
#pragma once
#include <cstdint>

#include "pengu/config.h"
#include "pengu/safety.h"
#include "pengu/types.h"

namespace pengu {

struct Calibration {
    uint8_t servo_ids[kNumJoints];
    float zero_offset_rad[kNumJoints];
    int8_t direction[kNumJoints];
};
constexpr Calibration default_calibration() {
    Calibration c{};
    for (int j = 0; j < kNumJoints; ++j) {
        c.servo_ids[j] = kDefaultServoIds[j];  // protocol/robot.toml
        c.zero_offset_rad[j] = 0.0f;
        c.direction[j] = 1;
    }
    return c;
}
constexpr Calibration kDefaultCalibration = default_calibration();

// The firmware's own checks beyond the schema ranges: direction +-1, finite
// offsets, no two joints on one servo. reason kNackNone when accepted.
Refusal check_calibration(const Calibration& c);

}  // namespace pengu
