// Per-joint excitation for identification (the excite message; schema.toml
// documents the signals, docs/sim-to-real.md the bench procedure).
//
//   goal_j = hold_j + offset * r(t) + e(t) * s(t)     for the excited joints j
//   goal_j = hold_j                                   for the others
//
// hold: the goals when the excitation was accepted (the standing pose).
// s(t): CHIRP  amp sin(2 pi (f0 t + (f1 - f0) t^2 / (2 D)))
//       MULTISINE (amp / N) sum_{k=1..N} sin(2 pi k f0 t + phi_k),
//                 phi_k = -pi k (k - 1) / N (Schroeder: a low crest factor),
//                 N = floor(f1 / f0) <= kExciteMultisineMaxComponents;
//                 the harmonics come from one sin/cos by angle addition (Q15
//                 integers), so a tick costs one sinf and one cosf whatever N.
// e(t) = smoothstep(t / T) * smoothstep((end - t) / T), T = kExciteTaperS,
//        end = D (or earlier after a stop): no goal jumps at either end.
// r(t): smoothstep(t / T) while running, then 1 (holding the centre), and
//        1 - smoothstep(t' / T) while returning after a stop.
// Time is the board's microsecond clock (unsigned differences: it may wrap).
// The controller owns the safety: these are raw goals, clamped and rate
// limited after, like the gait's.
#pragma once
#include <cstdint>

#include "pengu/config.h"

namespace pengu {

constexpr uint8_t kExciteChirp = 0;  // enum ExciteSignal
constexpr uint8_t kExciteMultisine = 1;
// The envelope's and the offset ramp's largest slope, times T: max of
// d/dx smoothstep(x) = 1.5.
constexpr float kSmoothstepMaxSlope = 1.5f;

struct ExciteParams {
    uint8_t joint_mask;  // bit j: joint j excited
    uint8_t signal;      // kExciteChirp or kExciteMultisine
    float amp_rad;
    float offset_rad;
    float f_start_hz;
    float f_end_hz;
    float duration_s;
};

// Harmonics of a multisine (0 when f_end < f_start).
int multisine_components(const ExciteParams& p);
// The bound on |d goal / dt| of an excitation: amp (2 pi f_end + 1.5 / T) + |offset| 1.5 / T.
float excite_peak_speed_rad_s(const ExciteParams& p);

class Excitation {
public:
    enum Phase : uint8_t { kOff = 0, kRun = 1, kHold = 2, kReturn = 3 };

    void start(const ExciteParams& p, const float hold_rad[kNumJoints], uint32_t now_us);
    // End the signal within T, then bring the offset back (stop, watchdog, low battery).
    void stop(uint32_t now_us);
    // Off at once (torque off: fault, relax).
    void cancel() { phase_ = kOff; }
    // The raw goals at now_us (all joints); true in the tick the signal ended.
    bool goals(uint32_t now_us, float out_rad[kNumJoints]);

    bool active() const { return phase_ != kOff; }
    uint8_t phase() const { return phase_; }
    const ExciteParams& params() const { return p_; }
    // s(t), the signal without envelope, t_s from the start.
    float signal_rad(float t_s) const;
    float envelope(float t_s) const;

private:
    float elapsed_s(uint32_t now_us) const { return static_cast<float>(now_us - start_us_) * 1e-6f; }

    ExciteParams p_{};
    float hold_[kNumJoints] = {};
    uint32_t start_us_ = 0;
    float end_s_ = 0.0f;     // the signal's end (D, or earlier after a stop)
    float return_s_ = 0.0f;  // when the offset started back
    bool return_after_ = false;
    uint8_t phase_ = kOff;
    uint8_t n_ = 0;  // multisine harmonics
    int32_t cos_phi_[kExciteMultisineMaxComponents] = {};  // Q15
    int32_t sin_phi_[kExciteMultisineMaxComponents] = {};
};

}  // namespace pengu
