#include "pengu/gait.h"

#include <cmath>

namespace pengu {

float wrap_pi(float a) {
    while (a >= kPi) a -= kTwoPi;
    while (a < -kPi) a += kTwoPi;
    return a;
}

GaitGenerator::Blended GaitGenerator::from_params(const GaitParams& p) {
    return Blended{p.freq_hz,        p.hip_phase_rad, p.leg_amp_rad,
                   p.hip_amp_rad,    p.hip_offset_rad, p.torso_amp_rad,
                   p.torso_phase_rad, p.gait == kGaitR ? 1.0f : 0.0f};
}

void GaitGenerator::reset(const GaitParams& p) {
    to_ = p;
    from_ = target_ = cur_ = from_params(p);
    blend_t_ = blend_s_ = 0.0f;
    phase_ = 0.0f;
    ramp_ = 0.0f;
    running_ = false;
}

void GaitGenerator::set_params(const GaitParams& p) {
    to_ = p;
    from_ = cur_;
    target_ = from_params(p);
    // Angles on the circle: go the short way from the present value.
    target_.hip_phase_rad = from_.hip_phase_rad + wrap_pi(target_.hip_phase_rad - from_.hip_phase_rad);
    target_.torso_phase_rad =
        from_.torso_phase_rad + wrap_pi(target_.torso_phase_rad - from_.torso_phase_rad);
    blend_t_ = 0.0f;
    blend_s_ = p.ramp_s > 0.0f ? p.ramp_s : 0.0f;
    update_blend();
}

void GaitGenerator::update_blend() {
    const float w = blend_s_ > 0.0f ? smoothstep(blend_t_ / blend_s_) : 1.0f;
    auto mix = [w](float a, float b) { return a + (b - a) * w; };
    cur_.freq_hz = mix(from_.freq_hz, target_.freq_hz);
    cur_.hip_phase_rad = mix(from_.hip_phase_rad, target_.hip_phase_rad);
    cur_.leg_amp_rad = mix(from_.leg_amp_rad, target_.leg_amp_rad);
    cur_.hip_amp_rad = mix(from_.hip_amp_rad, target_.hip_amp_rad);
    cur_.hip_offset_rad = mix(from_.hip_offset_rad, target_.hip_offset_rad);
    cur_.torso_amp_rad = mix(from_.torso_amp_rad, target_.torso_amp_rad);
    cur_.torso_phase_rad = mix(from_.torso_phase_rad, target_.torso_phase_rad);
    cur_.r_weight = mix(from_.r_weight, target_.r_weight);
    if (w >= 1.0f) {  // settle exactly, keep the stored angles wrapped
        cur_ = target_;
        cur_.hip_phase_rad = to_.hip_phase_rad;
        cur_.torso_phase_rad = to_.torso_phase_rad;
    }
}

void GaitGenerator::step(float dt_s) {
    if (!(dt_s > 0.0f)) return;
    // Phase first with the present frequency, then the blend: the phase is
    // the integral of omega, whatever omega does.
    // The phase stands still while the gait is fully ramped down, so every
    // walk starts at phase 0.
    if (running_ || ramp_ > 0.0f) {
        phase_ += kTwoPi * cur_.freq_hz * dt_s;
        while (phase_ >= kTwoPi) phase_ -= kTwoPi;
    }
    const float ramp_rate = to_.ramp_s > 0.0f ? dt_s / to_.ramp_s : 1.0f;
    if (running_) {
        ramp_ += ramp_rate;
        if (ramp_ > 1.0f) ramp_ = 1.0f;
    } else {
        ramp_ -= ramp_rate;
        if (ramp_ < 0.0f) ramp_ = 0.0f;
    }
    if (blend_t_ < blend_s_) {
        blend_t_ += dt_s;
        update_blend();
    }
}

void GaitGenerator::joint_goals(float out[kNumJoints]) const {
    // Amplitudes are peak-to-peak (the study's reading, and the velocity
    // criterion's): each sinusoid swings +-A/2 about its centre.
    const float s = 0.5f * amp_scale();
    const float leg = s * cur_.leg_amp_rad * std::sin(phase_);
    const float hip = s * cur_.hip_amp_rad * std::sin(phase_ + cur_.hip_phase_rad);
    out[kJointTorsoRoll] = 0.0f;
    out[kJointLegL] = leg;    // sin(x + pi) = -sin(x)
    out[kJointLegR] = -leg;
    out[kJointHipL] = hip + cur_.hip_offset_rad;
    out[kJointHipR] = -hip + cur_.hip_offset_rad;
}

float GaitGenerator::roll_target_rad() const {
    // Left leg longest (stance) at phase pi/2: roll toward it is negative
    // (positive roll leans right), lagging the stance by torso_phase.
    const float amp = amp_scale() * cur_.r_weight * cur_.torso_amp_rad;
    return -amp * std::sin(phase_ - cur_.torso_phase_rad);
}

uint8_t GaitGenerator::stance() const {
    if (amp_scale() * cur_.leg_amp_rad < 1e-3f) return kStanceNone;
    return phase_ < kPi ? kStanceLeft : kStanceRight;  // leg_l extended on (0, pi)
}

}  // namespace pengu
