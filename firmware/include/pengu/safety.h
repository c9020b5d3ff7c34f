// Safety limits applied to every commanded goal, on the board.
#pragma once
#include <cstdint>

#include "pengu/config.h"
#include "pengu/excite.h"
#include "pengu/gait.h"

namespace pengu {

struct Limits {
    float vel_limit_rad_s = kDefaultVelLimitRadS;  // commanded-goal velocity limit
    float watchdog_s = kDefaultWatchdogS;          // host silence before ramp-down
    float fall_angle_rad = kDefaultFallAngleRad;   // |roll| or |pitch| beyond = fall
};

// Result of a parameter check: reason kNackNone, or the nack to send.
struct Refusal {
    uint8_t reason;
    uint8_t field;
    float value;
};

// Clamp every goal to its joint range, then move it from prev by at most
// vel_limit·dt. Returns a bit mask of the joints the velocity limit clipped
// (0 when dt_s <= 0: nothing can move, nothing is counted).
uint8_t limit_goals(const float target[kNumJoints], const float prev[kNumJoints], float vel_limit_rad_s,
                    float dt_s, float out[kNumJoints]);

// The firmware's own checks of a gait, beyond the schema ranges: finite
// values and peak goals inside the joint ranges. Field indices per schema.
Refusal check_gait(const GaitParams& p);
Refusal check_limits(const Limits& l);
// An excitation from the pose hold_rad under vel_limit_rad_s: finite values,
// f_end >= f_start, every excited joint's centre +- amp inside its range
// (field offset when the centre is out, else amp), and the peak speed bound
// (excite_peak_speed_rad_s) within the limit (field f_end).
Refusal check_excite(const ExciteParams& p, const float hold_rad[kNumJoints], float vel_limit_rad_s);

}  // namespace pengu
