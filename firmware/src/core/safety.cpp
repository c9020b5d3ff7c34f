#include "pengu/safety.h"

#include <cmath>

#include "pengu/types.h"

namespace pengu {

uint8_t limit_goals(const float target[kNumJoints], const float prev[kNumJoints], float vel_limit_rad_s,
                    float dt_s, float out[kNumJoints]) {
    uint8_t clipped = 0;
    const float max_step = dt_s > 0.0f ? vel_limit_rad_s * dt_s : 0.0f;
    for (int j = 0; j < kNumJoints; ++j) {
        float g = target[j];
        if (g < kJointRange[j].min_rad) g = kJointRange[j].min_rad;
        if (g > kJointRange[j].max_rad) g = kJointRange[j].max_rad;
        const float d = g - prev[j];
        if (d > max_step) {
            g = prev[j] + max_step;
            if (dt_s > 0.0f) clipped |= static_cast<uint8_t>(1u << j);
        } else if (d < -max_step) {
            g = prev[j] - max_step;
            if (dt_s > 0.0f) clipped |= static_cast<uint8_t>(1u << j);
        }
        out[j] = g;
    }
    return clipped;
}

namespace {
constexpr Refusal kOk = {kNackNone, kNoField, 0.0f};
inline bool bad(float v) { return !std::isfinite(v); }
}  // namespace

Refusal check_gait(const GaitParams& p) {
    if (p.gait != kGaitU && p.gait != kGaitR)
        return {kNackOutOfRange, field::kGaitGait, static_cast<float>(p.gait)};
    const float* v[] = {&p.freq_hz, &p.hip_phase_rad, &p.leg_amp_rad, &p.hip_amp_rad,
                        &p.hip_offset_rad, &p.torso_amp_rad, &p.torso_phase_rad, &p.ramp_s};
    for (uint8_t i = 0; i < 8; ++i)
        if (bad(*v[i])) return {kNackOutOfRange, static_cast<uint8_t>(i + 1), *v[i]};
    if (!(p.freq_hz > 0.0f)) return {kNackOutOfRange, field::kGaitFreq, p.freq_hz};
    if (!(p.ramp_s > 0.0f)) return {kNackOutOfRange, field::kGaitRamp, p.ramp_s};
    // Amplitudes are peak-to-peak (gait.h): the peaks sit A/2 from the centre.
    if (p.leg_amp_rad < 0.0f || 0.5f * p.leg_amp_rad > kJointRange[kJointLegL].max_rad ||
        -0.5f * p.leg_amp_rad < kJointRange[kJointLegL].min_rad)
        return {kNackOutOfRange, field::kGaitLegAmp, p.leg_amp_rad};
    const JointRange& h = kJointRange[kJointHipL];
    if (p.hip_offset_rad < h.min_rad || p.hip_offset_rad > h.max_rad)
        return {kNackOutOfRange, field::kGaitHipOffset, p.hip_offset_rad};
    if (p.hip_amp_rad < 0.0f || p.hip_offset_rad + 0.5f * p.hip_amp_rad > h.max_rad ||
        p.hip_offset_rad - 0.5f * p.hip_amp_rad < h.min_rad)
        return {kNackOutOfRange, field::kGaitHipAmp, p.hip_amp_rad};
    if (p.torso_amp_rad < 0.0f || p.torso_amp_rad > kJointRange[kJointTorsoRoll].max_rad)
        return {kNackOutOfRange, field::kGaitTorsoAmp, p.torso_amp_rad};
    return kOk;
}

Refusal check_excite(const ExciteParams& p, const float hold_rad[kNumJoints], float vel_limit_rad_s) {
    if (p.joint_mask == 0 || (p.joint_mask & ~kAllJoints)) 
        return {kNackOutOfRange, field::kExciteMask, static_cast<float>(p.joint_mask)};
    if (p.signal != kExciteChirp && p.signal != kExciteMultisine)
        return {kNackOutOfRange, field::kExciteSignal, static_cast<float>(p.signal)};
    if (bad(p.amp_rad) || p.amp_rad < 0.0f) return {kNackOutOfRange, field::kExciteAmp, p.amp_rad};
    if (bad(p.offset_rad)) return {kNackOutOfRange, field::kExciteOffset, p.offset_rad};
    if (bad(p.f_start_hz) || !(p.f_start_hz > 0.0f)) return {kNackOutOfRange, field::kExciteFStart, p.f_start_hz};
    if (bad(p.f_end_hz) || p.f_end_hz < p.f_start_hz) return {kNackOutOfRange, field::kExciteFEnd, p.f_end_hz};
    if (bad(p.duration_s) || !(p.duration_s > 0.0f)) return {kNackOutOfRange, field::kExciteDuration, p.duration_s};
    for (int j = 0; j < kNumJoints; ++j) {
        if (!((p.joint_mask >> j) & 1u)) continue;
        const float c = hold_rad[j] + p.offset_rad;
        if (c < kJointRange[j].min_rad || c > kJointRange[j].max_rad)
            return {kNackOutOfRange, field::kExciteOffset, p.offset_rad};
        if (c - p.amp_rad < kJointRange[j].min_rad || c + p.amp_rad > kJointRange[j].max_rad)
            return {kNackOutOfRange, field::kExciteAmp, p.amp_rad};
    }
    if (excite_peak_speed_rad_s(p) > vel_limit_rad_s) return {kNackOutOfRange, field::kExciteFEnd, p.f_end_hz};
    return kOk;
}

Refusal check_limits(const Limits& l) {
    if (bad(l.vel_limit_rad_s) || !(l.vel_limit_rad_s > 0.0f) || l.vel_limit_rad_s > kDefaultVelLimitRadS * 1.0001f)
        return {kNackOutOfRange, field::kLimitsVel, l.vel_limit_rad_s};
    if (bad(l.watchdog_s) || !(l.watchdog_s > 0.0f)) return {kNackOutOfRange, field::kLimitsWatchdog, l.watchdog_s};
    if (bad(l.fall_angle_rad) || !(l.fall_angle_rad > 0.0f) || l.fall_angle_rad > kPi * 0.5f + 1e-4f)
        return {kNackOutOfRange, field::kLimitsFall, l.fall_angle_rad};
    return kOk;
}

}  // namespace pengu
