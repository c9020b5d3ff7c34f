#include "pengu/excite.h"

#include <cmath>

#include "pengu/gait.h"

namespace pengu {

namespace {
// The fractional part of x >= 0: keeps the sine's argument small, so float
// keeps its resolution over long signals.
inline float frac(float x) { return x - std::floor(x); }
inline float fabs_f(float x) { return x < 0.0f ? -x : x; }
// [-1, 1] -> Q15 (rounded).
inline int32_t q15(float x) { return static_cast<int32_t>(x * 32768.0f + (x < 0.0f ? -0.5f : 0.5f)); }
}  // namespace

int multisine_components(const ExciteParams& p) {
    if (!(p.f_start_hz > 0.0f) || !(p.f_end_hz >= p.f_start_hz)) return 0;
    // A small tolerance so f_end = N f_start given in decimal still counts N.
    int n = static_cast<int>(std::floor(p.f_end_hz / p.f_start_hz + 1e-4f));
    return n > kExciteMultisineMaxComponents ? kExciteMultisineMaxComponents : n;
}

float excite_peak_speed_rad_s(const ExciteParams& p) {
    const float ramp = kSmoothstepMaxSlope / kExciteTaperS;
    return p.amp_rad * (kTwoPi * p.f_end_hz + ramp) + fabs_f(p.offset_rad) * ramp;
}

void Excitation::start(const ExciteParams& p, const float hold_rad[kNumJoints], uint32_t now_us) {
    p_ = p;
    for (int j = 0; j < kNumJoints; ++j) hold_[j] = hold_rad[j];
    start_us_ = now_us;
    end_s_ = p.duration_s;
    return_after_ = false;
    phase_ = kRun;
    n_ = static_cast<uint8_t>(p.signal == kExciteMultisine ? multisine_components(p) : 0);
    for (int k = 1; k <= n_; ++k) {  // Schroeder phases, once per excitation
        const float phi = -kPi * static_cast<float>(k * (k - 1)) / static_cast<float>(n_);
        cos_phi_[k - 1] = q15(std::cos(phi));
        sin_phi_[k - 1] = q15(std::sin(phi));
    }
}

void Excitation::stop(uint32_t now_us) {
    const float t = elapsed_s(now_us);
    if (phase_ == kRun) {
        if (t + kExciteTaperS < end_s_) end_s_ = t + kExciteTaperS;
        return_after_ = true;
    } else if (phase_ == kHold) {
        phase_ = kReturn;
        return_s_ = t;
    }
}

float Excitation::signal_rad(float t_s) const {
    if (p_.signal == kExciteChirp) {
        const float k = (p_.f_end_hz - p_.f_start_hz) / p_.duration_s;
        return p_.amp_rad * std::sin(kTwoPi * frac(t_s * (p_.f_start_hz + 0.5f * k * t_s)));
    }
    if (n_ == 0) return 0.0f;
    // Angle addition in Q15 integers: the Cortex-M0 has no FPU, and 16 harmonics
    // in soft float cost more than the tick's budget leaves (tests/firmware/
    // test_tick_cost.py); Q15 is 3e-5 per step, far below the servo's 1.5e-3 rad.
    const float th = kTwoPi * frac(p_.f_start_hz * t_s);
    const int32_t s1 = q15(std::sin(th)), c1 = q15(std::cos(th));
    int32_t s = s1, c = c1, sum = 0;
    for (int k = 0; k < n_; ++k) {
        sum += (s * cos_phi_[k] + c * sin_phi_[k]) >> 15;  // sin(k th + phi_k)
        const int32_t s_next = (s * c1 + c * s1) >> 15;     // sin((k + 1) th), cos((k + 1) th)
        c = (c * c1 - s * s1) >> 15;
        s = s_next;
    }
    return p_.amp_rad * static_cast<float>(sum) * (1.0f / 32768.0f) / static_cast<float>(n_);
}

float Excitation::envelope(float t_s) const {
    return smoothstep(t_s / kExciteTaperS) * smoothstep((end_s_ - t_s) / kExciteTaperS);
}

bool Excitation::goals(uint32_t now_us, float out_rad[kNumJoints]) {
    for (int j = 0; j < kNumJoints; ++j) out_rad[j] = hold_[j];
    if (phase_ == kOff) return false;
    const float t = elapsed_s(now_us);
    bool ended = false;
    if (phase_ == kRun && t >= end_s_) {
        ended = true;
        if (return_after_) {
            phase_ = kReturn;
            return_s_ = end_s_;
        } else {
            phase_ = kHold;
        }
    }
    float r = 1.0f, v = 0.0f;
    if (phase_ == kRun) {
        r = smoothstep(t / kExciteTaperS);
        v = envelope(t) * signal_rad(t);
    } else if (phase_ == kReturn) {
        r = 1.0f - smoothstep((t - return_s_) / kExciteTaperS);
        if (t - return_s_ >= kExciteTaperS) {
            phase_ = kOff;
            r = 0.0f;
        }
    }
    for (int j = 0; j < kNumJoints; ++j)
        if ((p_.joint_mask >> j) & 1u) out_rad[j] = hold_[j] + p_.offset_rad * r + v;
    return ended;
}

}  // namespace pengu
