// Unit conversion between SI and the XM430-W350-T's raw register units
// (docs/DESIGN.md §1). The only place where ticks and raw counts appear in the core.
// The units themselves (kTicksPerRev 4096, kCenterTick 2048, kMaxTick 4095,
// kAmpPerCurrentUnit 2.69 mA, kVoltPerVoltageUnit 0.1 V, kRpmPerVelocityUnit
// 0.229 rev/min) are generated from protocol/xm430.toml (pengu/xm430_gen.h).
#pragma once
#include <cstdint>

#include "pengu/xm430_gen.h"

namespace pengu {
namespace units {

constexpr float kRadPerTick = 6.28318530717959f / static_cast<float>(kTicksPerRev);  // 0.088 deg per tick
constexpr float kRadSPerVelocityUnit = kRpmPerVelocityUnit * 6.28318530717959f / 60.0f;

// Servo angle (0 rad at tick 2048) to the nearest Goal Position tick, clamped
// to the position-mode range.
constexpr int32_t rad_to_ticks(float servo_rad) {
    const float t = servo_rad / kRadPerTick;
    const int32_t r = static_cast<int32_t>(t >= 0.0f ? t + 0.5f : t - 0.5f) + kCenterTick;
    return r < 0 ? 0 : (r > kMaxTick ? kMaxTick : r);
}
// Present Position tick to servo angle (multi-turn values are kept as read).
constexpr float ticks_to_rad(int32_t ticks) {
    return static_cast<float>(ticks - kCenterTick) * kRadPerTick;
}
constexpr float current_to_amp(int16_t raw) { return static_cast<float>(raw) * kAmpPerCurrentUnit; }
constexpr float voltage_to_volt(uint16_t raw) { return static_cast<float>(raw) * kVoltPerVoltageUnit; }
constexpr float velocity_to_rad_s(int32_t raw) { return static_cast<float>(raw) * kRadSPerVelocityUnit; }
// rad/s to Profile Velocity units (rounded, at least 1: 0 would mean "unlimited").
constexpr uint32_t rad_s_to_profile_velocity(float rad_s) {
    const float rpm = rad_s * 60.0f / 6.28318530717959f;
    const float u = rpm / kRpmPerVelocityUnit + 0.5f;
    return u < 1.0f ? 1u : static_cast<uint32_t>(u);
}

}  // namespace units
}  // namespace pengu
