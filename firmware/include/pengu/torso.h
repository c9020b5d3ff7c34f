// Torso-roll controller (closed loop on the IMU).
//
// The IMU sits on the torso and measures the torso's world roll; the torso
// servo sits between the hip axis and the torso, so (roll about the same
// axis adds)
//     torso_world_roll = hip_axis_world_roll + torso_servo_angle.
// The controller estimates the hip axis roll as imu_roll - present servo
// angle, low-pass filtered, and commands
//     goal = target - hip_roll_est + integral(ki · (target - imu_roll))
// The first two terms cancel the servo angle out of the loop (the goal
// depends only on the hip axis, an exogenous disturbance for the torso), so
// it cannot go unstable with servo lag; the small integral removes what the
// kinematic model misses (servo sag under load, IMU mounting offset).
// Gait U: target 0. Gait R: the gait's roll target.
//
// Bandwidth (the filter): the loop cancels only SLOW hip-axis roll (a slope,
// a lean, a drift: filter 0.1 Hz, time constant 1.6 s). At the stride
// frequencies (1.2-2.0 Hz) the torso moves with the hip axis, because the
// lateral rocking that lets a foot lift needs the torso's mass and inertia in
// it: cancelling the hip roll at 15 Hz (the first model's filter) decouples
// the 1.7 kg torso, and the lower body alone rocked up to a fall within two
// strides on every gait measured (sim/pengu_sim/model/README.md, "Torso loop").
// The rocking this leaves in the torso is 1-5 deg RMS of world roll.
#pragma once

#include "pengu/robot_gen.h"

namespace pengu {

// Defaults from protocol/robot.toml [torso].
struct TorsoGains {
    float ki_per_s = kTorsoKiPerS;                // integral gain on the world-roll error
    float integral_max_rad = kTorsoIntegralMaxRad;  // anti-windup clamp
    float filter_hz = kTorsoFilterHz;             // low-pass on the hip-axis roll estimate (see above)
};

class TorsoRollController {
public:
    void reset() {
        hip_est_ = 0.0f;
        integral_ = 0.0f;
        primed_ = false;
    }
    // One tick. imu_roll_rad: torso world roll; servo_rad: present torso
    // joint angle; target_rad: wanted world roll; integrate: false while the
    // servo is not (yet) tracking (torque off, stand-up), which freezes the
    // integral. Returns the torso joint goal (before range/velocity limits).
    float update(float dt_s, float imu_roll_rad, float servo_rad, float target_rad, bool integrate);
    float hip_roll_est_rad() const { return hip_est_; }
    float integral_rad() const { return integral_; }
    TorsoGains gains;

private:
    float hip_est_ = 0.0f;
    float integral_ = 0.0f;
    bool primed_ = false;
};

// Roll and pitch (rad) of the torso from a world-from-torso quaternion (w, x, y, z).
void quat_to_roll_pitch(const float q[4], float* roll_rad, float* pitch_rad);

}  // namespace pengu
