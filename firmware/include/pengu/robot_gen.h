// generated from protocol/robot.toml and protocol/schema.toml — do not edit
// Regenerate with `pengu protocol gen`; `pengu protocol check` fails when this is stale.
//
// The robot constants the firmware core shares with the host and the simulation
// (protocol/README.md, "Robot constants"). SI units; degree values are
// converted with the core's float kDegToRad.
#pragma once
#include <cstdint>

#include "pengu/angles.h"

namespace pengu {

// Joints (enum Joint): the index of each in every joint array.
constexpr int kNumJoints = 5;
constexpr int kJointTorsoRoll = 0;
constexpr int kJointHipL = 1;
constexpr int kJointHipR = 2;
constexpr int kJointLegL = 3;
constexpr int kJointLegR = 4;
constexpr const char* kJointNames[kNumJoints] = {"torso_roll", "hip_l", "hip_r", "leg_l", "leg_r"};
// Dynamixel id of each joint's servo out of the box (the boot calibration).
constexpr uint8_t kDefaultServoIds[kNumJoints] = {1, 2, 3, 4, 5};

// Range of each joint (rad): goals are clamped to it and a gait whose peaks
// leave it is refused.
struct JointRange {
    float min_rad;
    float max_rad;
};
constexpr JointRange kJointRange[kNumJoints] = {
    {-0.5f, 0.5f},  // torso_roll: -28.6 .. 28.6 deg
    {-1.4f, 1.7f},  // hip_l: -80.2 .. 97.4 deg
    {-1.4f, 1.7f},  // hip_r: -80.2 .. 97.4 deg
    {-2.5f, 2.5f},  // leg_l: -143.2 .. 143.2 deg
    {-2.5f, 2.5f},  // leg_r: -143.2 .. 143.2 deg
};

constexpr uint16_t kControlRateHz = 100;
constexpr float kStandUpS = 1.0f;  // IDLE -> standing pose interpolation

// The gait the firmware boots with (set_gait fields; amplitudes peak-to-peak).
constexpr uint8_t kDefaultGaitCode = 0;  // Gait U
constexpr float kDefaultFreqHz = 1.6f;
constexpr float kDefaultHipPhaseRad = 240.0f * kDegToRad;
constexpr float kDefaultLegAmpRad = 70.0f * kDegToRad;
constexpr float kDefaultHipAmpRad = 12.0f * kDegToRad;
constexpr float kDefaultHipOffsetRad = 30.0f * kDegToRad;
constexpr float kDefaultTorsoAmpRad = 4.0f * kDegToRad;
constexpr float kDefaultTorsoPhaseRad = -50.0f * kDegToRad;
constexpr float kDefaultRampS = 2.0f;

// Default safety limits (set_limits fields); the velocity limit is also the
// largest set_limits accepts.
constexpr float kDefaultVelLimitRadS = 354.0f * kDegToRad;
constexpr float kDefaultWatchdogS = 1.0f;
constexpr float kDefaultFallAngleRad = 45.0f * kDegToRad;

// Torso-roll loop (torso.h).
constexpr float kTorsoKiPerS = 0.3f;
constexpr float kTorsoIntegralMaxRad = 0.15f;
constexpr float kTorsoFilterHz = 0.1f;

// Per-joint excitation (excite.h): envelope taper and the multisine's largest harmonic.
constexpr float kExciteTaperS = 1.0f;
constexpr int kExciteMultisineMaxComponents = 16;

}  // namespace pengu
