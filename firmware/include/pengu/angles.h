// Angle constants of the core (float, as every angle computation uses them).
#pragma once

namespace pengu {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 6.28318530717959f;
constexpr float kDegToRad = kPi / 180.0f;

}  // namespace pengu
