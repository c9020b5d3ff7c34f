// The controller: state machine + gait + torso roll + safety, one tick at a
// time. It reads no clock and no pin: tick() takes the time, the sensor
// samples and the decoded commands, and returns goals, torque flags,
// replies, events and a telemetry snapshot. Joint space throughout (the
// Robot applies the servo calibration).
//
// State machine (enum State):
//   IDLE (torque off) --stand/start--> STANDING (torque on; first moves from
//   the present pose to the standing pose in kStandUpS) --start--> WALKING
//   (amplitude ramps up) --stop/watchdog/low battery/overtemp--> STOPPING
//   (ramps down) --amplitude 0--> STANDING --relax--> IDLE.
//   Any state --estop--> FAULT; torque-on states --fall/servo error/IMU
//   error--> FAULT. FAULT (torque off) is latched until clear_fault -> IDLE.
//   excite (STANDING, stood up) runs a per-joint excitation in STANDING
//   (pengu/excite.h): its goals take the same clamps and velocity limit;
//   stop, watchdog, low battery and overtemp end it smoothly, e-stop, faults
//   and relax at once.
//   Every stand-up starts with the IMU sign check (pengu/imu_check.h); when
//   it fails the robot stays STANDING, torso held, and start is refused
//   (IMU_SIGN) until relax.
//
// One tick is a fixed sequence of named steps (tick() in controller.cpp):
// take the time, feed the link watchdog, run the commands, check the link
// watchdog, the attitude (fall, IMU loss), the servos, power and heat, then
// compute the goals and fill the report.
#pragma once
#include <cstdint>

#include "pengu/config.h"
#include "pengu/excite.h"
#include "pengu/gait.h"
#include "pengu/imu_check.h"
#include "pengu/safety.h"
#include "pengu/samples.h"
#include "pengu/torso.h"
#include "pengu/types.h"

namespace pengu {

struct JointSample {
    float pos_rad[kNumJoints];        // present joint angle
    float current_a[kNumJoints];      // present current
    float temperature_c[kNumJoints];  // present temperature (0 = unknown)
    float bus_voltage_v;              // 0 = unknown
    uint8_t hw_error_mask;            // bit j: joint j's servo is shut down (servo error)
    uint8_t voltage_alert_mask;       // bit j: joint j's servo reports an input-voltage alert (warning)
};

// A decoded, schema-validated command for the controller.
struct Command {
    uint8_t msg_id;  // kMsg*
    uint16_t seq;
    GaitParams gait;  // kMsgSetGait
    Limits limits;    // kMsgSetLimits
    ExciteParams excite;  // kMsgExcite
};

struct Reply {
    uint16_t seq;
    uint8_t msg_id;
    uint8_t reason;  // kNackNone = ack
    uint8_t field;
    float value;
};

struct Event {
    uint32_t time_ms;
    uint8_t kind;
    uint8_t state_from;
    uint8_t state_to;
    uint16_t fault_flags;
};

// What one tick reports (the controller's part of the telemetry message).
struct Snapshot {
    uint32_t time_ms;
    uint8_t state, gait, stance;
    float phase_rad, amp_scale;
    float goal_rad[kNumJoints];
    float pos_rad[kNumJoints];
    float current_a[kNumJoints];
    float bus_voltage_v;
    float quat[4];
    float gyro_rad_s[3];
    float roll_est_rad, pitch_est_rad, roll_target_rad;
    uint16_t fault_flags;
    uint32_t vel_clip_count;
};

constexpr int kMaxCommandsPerTick = 8;
constexpr int kMaxEventsPerTick = 8;

struct ControlInput {
    uint32_t time_ms;  // time since boot (reports only)
    uint32_t time_us;  // the board's microsecond clock (the excitation's time; may wrap)
    float dt_s;        // time since the previous tick (clamped to [0, kMaxDtS]; 0 on the first)
    ImuSample imu;
    JointSample joints;
    const Command* commands;  // may be null when n_commands == 0
    uint8_t n_commands;
    bool link_rx;  // a valid frame arrived since the last tick (feeds the watchdog)
};

struct ControlOutput {
    float goal_rad[kNumJoints];
    uint8_t torque_mask;  // bit j: joint j's torque on
    Reply replies[kMaxCommandsPerTick];
    uint8_t n_replies;
    Event events[kMaxEventsPerTick];
    uint8_t n_events;
    Snapshot snapshot;
};

class Controller {
public:
    Controller() = default;
    void reset() { *this = Controller(); }

    void tick(const ControlInput& in, ControlOutput& out);

    // Apply one command now (tick() calls this for each of in.commands).
    // Events it causes go to the next tick's output. Returns the reply.
    Reply handle(const Command& cmd);

    // The link watchdog runs only while enabled (the Robot enables it at
    // the handshake; the batch simulation never does).
    void set_watchdog_enabled(bool on) {
        watchdog_enabled_ = on;
        silence_s_ = 0.0f;
    }

    uint8_t state() const { return state_; }
    uint16_t fault_flags() const { return fault_flags_; }
    uint32_t vel_clip_count() const { return vel_clip_count_; }
    const Limits& limits() const { return limits_; }
    const GaitGenerator& gait() const { return gait_; }
    const TorsoRollController& torso() const { return torso_; }
    const Excitation& excitation() const { return excite_; }
    bool standing_up() const { return standing_up_; }
    const ImuSignCheck& imu_check() const { return imu_check_; }
    uint8_t torque_mask() const { return torque_on() ? 0x1F : 0x00; }

private:
    bool torque_on() const {
        return state_ == kStateStanding || state_ == kStateWalking || state_ == kStateStopping;
    }
    void transition(uint8_t to);
    void enter_fault(uint16_t flag, uint8_t cause_event);
    void push_event(uint8_t kind, uint8_t from, uint8_t to);
    void begin_stand();
    // The steps of one tick, in order.
    float begin_tick(const ControlInput& in);
    void feed_link_watchdog(bool link_rx, float dt);
    void run_commands(const ControlInput& in, ControlOutput& out);
    void check_link_watchdog();
    void check_attitude(const ImuSample& imu, float* roll, float* pitch);
    void check_servos(const JointSample& j);
    void check_power_and_heat(const JointSample& j, float dt);
    float compute_goals(const ControlInput& in, float roll, float dt, ControlOutput& out);
    void stand_up_torso(const ControlInput& in, float roll, float dt, float target, float* torso_goal);
    void fill_report(const ControlInput& in, float roll, float pitch, float roll_target, ControlOutput& out);
    void raise_flag(uint16_t flag);

    uint8_t state_ = kStateIdle;
    uint16_t fault_flags_ = 0;
    Limits limits_{};
    GaitGenerator gait_{};
    TorsoRollController torso_{};
    Excitation excite_{};

    uint32_t time_ms_ = 0;
    uint32_t time_us_ = 0;
    float silence_s_ = 0.0f;  // since the last valid frame
    bool watchdog_enabled_ = false;

    float prev_goal_[kNumJoints] = {};
    float pos_[kNumJoints] = {};
    float stand_from_[kNumJoints] = {};
    float stand_t_ = 0.0f;
    bool standing_up_ = false;
    bool walk_after_stand_ = false;
    bool capture_pending_ = false;
    ImuSignCheck imu_check_{};

    int fall_ticks_ = 0;
    int imu_bad_ticks_ = 0;
    float low_batt_s_ = 0.0f;
    float overtemp_s_ = 0.0f;
    uint32_t vel_clip_count_ = 0;

    Event pending_[kMaxEventsPerTick] = {};
    uint8_t n_pending_ = 0;
};

}  // namespace pengu
