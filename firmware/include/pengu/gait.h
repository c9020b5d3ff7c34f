// Gait generator (docs/DESIGN.md §2, docs/ARCHITECTURE.md "Joint conventions").
//
//   leg_l = s·(A_leg/2) sin(phase)          leg_r = s·(A_leg/2) sin(phase + pi)
//   hip_l = s·(A_hip/2) sin(phase + phi) + theta_hip
//   hip_r = s·(A_hip/2) sin(phase + phi + pi) + theta_hip
//
// A_leg and A_hip are PEAK-TO-PEAK amplitudes: the reading under which the
// study's velocity criterion (commanded speeds below 354 deg/s for >= 3/4 of
// the cycle) passes part of its grid, and so the one the generator executes
// too; the criterion and the motion use one meaning of the amplitude.
//
// phase is an integrated state (phase += 2 pi f dt), so a change of f never
// jumps the phase. s = amp_scale is a C1-smooth ramp (smoothstep of a linear
// ramp of duration ramp_s), so starting and stopping put no step in any goal
// or its velocity. A parameter change while running is blended from the
// present (blended) values to the new ones over ramp_s with a smoothstep, the
// hip phase the short way round the circle, so no goal jumps either.
// The hip offset theta_hip is not scaled by s: it is part of the standing
// pose (hips at theta_hip, legs at mid-stroke, torso upright).
#pragma once
#include <cstdint>

#include "pengu/config.h"

namespace pengu {

constexpr uint8_t kGaitU = 0;  // enum Gait
constexpr uint8_t kGaitR = 1;
constexpr uint8_t kStanceNone = 0;  // enum Stance
constexpr uint8_t kStanceLeft = 1;
constexpr uint8_t kStanceRight = 2;

struct GaitParams {
    uint8_t gait;            // kGaitU or kGaitR
    float freq_hz;           // stride frequency f
    float hip_phase_rad;     // phi, hip relative to the legs
    float leg_amp_rad;       // A_leg, crank peak-to-peak
    float hip_amp_rad;       // A_hip, peak-to-peak
    float hip_offset_rad;    // theta_hip
    float torso_amp_rad;     // Gait R roll-target amplitude
    float torso_phase_rad;   // Gait R roll-target lag behind the stance leg (< 0: leads it)
    float ramp_s;            // ramp into/out of the gait, and blend time of changes
};

// The gait the firmware boots with: protocol/robot.toml [default_gait] (a
// robust walker of the simulated robot; that file says where it comes from).
constexpr GaitParams kDefaultGait = {
    kDefaultGaitCode, kDefaultFreqHz,      kDefaultHipPhaseRad,   kDefaultLegAmpRad, kDefaultHipAmpRad,
    kDefaultHipOffsetRad, kDefaultTorsoAmpRad, kDefaultTorsoPhaseRad, kDefaultRampS};

// C1 smoothstep on [0, 1].
inline float smoothstep(float x) {
    x = x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x);
    return x * x * (3.0f - 2.0f * x);
}
// Wrap to [-pi, pi).
float wrap_pi(float a);

class GaitGenerator {
public:
    GaitGenerator() { reset(kDefaultGait); }

    // Jump to p at once: phase 0, amplitude 0, no blend (used while torque is off).
    void reset(const GaitParams& p);
    // Blend from the present values to p over p.ramp_s (continuous goals).
    void set_params(const GaitParams& p);
    // Ramp the amplitude toward 1 (running) or 0.
    void set_running(bool running) { running_ = running; }
    // Advance phase, ramp and blend by dt_s (>= 0).
    void step(float dt_s);

    // Goals for hips and legs (out[kJointTorsoRoll] is set to 0).
    void joint_goals(float out[kNumJoints]) const;
    // Gait R roll target (0 for Gait U), already scaled by amp_scale.
    float roll_target_rad() const;

    float phase_rad() const { return phase_; }
    float amp_scale() const { return smoothstep(ramp_); }
    bool running() const { return running_; }
    bool fully_up() const { return ramp_ >= 1.0f; }
    bool fully_down() const { return ramp_ <= 0.0f; }
    bool blending() const { return blend_t_ < blend_s_; }
    uint8_t stance() const;
    // The parameters last set (target of any blend).
    const GaitParams& target() const { return to_; }
    // The present blended values.
    float freq_hz() const { return cur_.freq_hz; }
    float hip_offset_rad() const { return cur_.hip_offset_rad; }
    float r_weight() const { return cur_.r_weight; }

private:
    struct Blended {  // the continuous quantities
        float freq_hz, hip_phase_rad, leg_amp_rad, hip_amp_rad, hip_offset_rad;
        float torso_amp_rad, torso_phase_rad, r_weight;
    };
    static Blended from_params(const GaitParams& p);
    void update_blend();

    GaitParams to_{};
    Blended from_{}, target_{}, cur_{};
    float blend_t_ = 0.0f, blend_s_ = 0.0f;
    float phase_ = 0.0f;
    float ramp_ = 0.0f;  // linear ramp 0..1; amp_scale = smoothstep(ramp_)
    bool running_ = false;
};

}  // namespace pengu
