// Robot: construction, what the main loop reports, and the tick. The link
// is robot_link.cpp, the calibration robot_calibration.cpp.
#include "pengu/robot.h"

#include <cmath>

namespace pengu {

// The core's enum values are the schema's (types.h mirrors protocol_gen.h).
#define PENGU_SAME(core, gen) static_assert((core) == static_cast<uint8_t>(gen), #core)
PENGU_SAME(kStateIdle, proto::State::kIdle);
PENGU_SAME(kStateStanding, proto::State::kStanding);
PENGU_SAME(kStateWalking, proto::State::kWalking);
PENGU_SAME(kStateStopping, proto::State::kStopping);
PENGU_SAME(kStateFault, proto::State::kFault);
PENGU_SAME(kNackNone, proto::NackReason::kNone);
PENGU_SAME(kNackOutOfRange, proto::NackReason::kOutOfRange);
PENGU_SAME(kNackBadState, proto::NackReason::kBadState);
PENGU_SAME(kNackUnknownMessage, proto::NackReason::kUnknownMessage);
PENGU_SAME(kNackNotConnected, proto::NackReason::kNotConnected);
PENGU_SAME(kNackFaultLatched, proto::NackReason::kFaultLatched);
PENGU_SAME(kNackBadLength, proto::NackReason::kBadLength);
PENGU_SAME(kNackSchemaMismatch, proto::NackReason::kSchemaMismatch);
PENGU_SAME(kNackBusy, proto::NackReason::kBusy);
PENGU_SAME(kNackImuSign, proto::NackReason::kImuSign);
PENGU_SAME(kServoWatchdogUnknown, proto::ServoWatchdog::kUnknown);
PENGU_SAME(kServoWatchdogOff, proto::ServoWatchdog::kOff);
PENGU_SAME(kServoWatchdogArmed, proto::ServoWatchdog::kArmed);
PENGU_SAME(kServoWatchdogTripped, proto::ServoWatchdog::kTripped);
PENGU_SAME(kEventStateChange, proto::EventKind::kStateChange);
PENGU_SAME(kEventFault, proto::EventKind::kFault);
PENGU_SAME(kEventFaultCleared, proto::EventKind::kFaultCleared);
PENGU_SAME(kEventWatchdog, proto::EventKind::kWatchdog);
PENGU_SAME(kEventFall, proto::EventKind::kFall);
PENGU_SAME(kEventEstop, proto::EventKind::kEstop);
PENGU_SAME(kEventGaitChanged, proto::EventKind::kGaitChanged);
PENGU_SAME(kEventLimitsChanged, proto::EventKind::kLimitsChanged);
PENGU_SAME(kEventCalibrationChanged, proto::EventKind::kCalibrationChanged);
PENGU_SAME(kEventBoot, proto::EventKind::kBoot);
PENGU_SAME(kEventExciteStart, proto::EventKind::kExciteStart);
PENGU_SAME(kEventExciteEnd, proto::EventKind::kExciteEnd);
PENGU_SAME(kExciteChirp, proto::ExciteSignal::kChirp);
PENGU_SAME(kExciteMultisine, proto::ExciteSignal::kMultisine);
PENGU_SAME(kGaitU, proto::Gait::kU);
PENGU_SAME(kGaitR, proto::Gait::kR);
PENGU_SAME(kStanceNone, proto::Stance::kNone);
PENGU_SAME(kStanceLeft, proto::Stance::kLeft);
PENGU_SAME(kStanceRight, proto::Stance::kRight);
PENGU_SAME(kBoardUnknown, proto::Board::kUnknown);
PENGU_SAME(kBoardMkrWifi1010, proto::Board::kMkrWifi1010);
PENGU_SAME(kBoardHostSitl, proto::Board::kHostSitl);
#undef PENGU_SAME
static_assert(kFaultWatchdog == proto::Fault::kWatchdog && kFaultFall == proto::Fault::kFall &&
                  kFaultEstop == proto::Fault::kEstop && kFaultServoError == proto::Fault::kServoError &&
                  kFaultImuError == proto::Fault::kImuError && kFaultLowBattery == proto::Fault::kLowBattery &&
                  kFaultOvertemp == proto::Fault::kOvertemp && kFaultServoVoltage == proto::Fault::kServoVoltage &&
                  kFaultImuSign == proto::Fault::kImuSign,
              "Fault bits");
static_assert(kMsgHello == proto::Hello::kId && kMsgInfo == proto::Info::kId && kMsgAck == proto::Ack::kId &&
                  kMsgNack == proto::Nack::kId && kMsgSetGait == proto::SetGait::kId &&
                  kMsgStart == proto::Start::kId && kMsgStop == proto::Stop::kId && kMsgEstop == proto::Estop::kId &&
                  kMsgHeartbeat == proto::Heartbeat::kId && kMsgSetTelemetryRate == proto::SetTelemetryRate::kId &&
                  kMsgStand == proto::Stand::kId && kMsgRelax == proto::Relax::kId &&
                  kMsgClearFault == proto::ClearFault::kId && kMsgSetLimits == proto::SetLimits::kId &&
                  kMsgSetCalibration == proto::SetCalibration::kId && kMsgTelemetry == proto::Telemetry::kId &&
                  kMsgEvent == proto::Event::kId && kMsgSetImuMount == proto::SetImuMount::kId &&
                  kMsgServoRead == proto::ServoRead::kId && kMsgServoWrite == proto::ServoWrite::kId &&
                  kMsgServoReg == proto::ServoReg::kId &&
                  kMsgSetTelemetryProfile == proto::SetTelemetryProfile::kId &&
                  kMsgTelemetrySysid == proto::TelemetrySysid::kId && kMsgExcite == proto::Excite::kId,
              "message ids");
static_assert(field::kGaitGait == proto::SetGait::kFieldGait && field::kGaitFreq == proto::SetGait::kFieldFreqHz &&
                  field::kGaitHipPhase == proto::SetGait::kFieldHipPhaseRad &&
                  field::kGaitLegAmp == proto::SetGait::kFieldLegAmpRad &&
                  field::kGaitHipAmp == proto::SetGait::kFieldHipAmpRad &&
                  field::kGaitHipOffset == proto::SetGait::kFieldHipOffsetRad &&
                  field::kGaitTorsoAmp == proto::SetGait::kFieldTorsoAmpRad &&
                  field::kGaitTorsoPhase == proto::SetGait::kFieldTorsoPhaseRad &&
                  field::kGaitRamp == proto::SetGait::kFieldRampS,
              "set_gait fields");
static_assert(field::kLimitsVel == proto::SetLimits::kFieldVelLimitRadS &&
                  field::kLimitsWatchdog == proto::SetLimits::kFieldWatchdogS &&
                  field::kLimitsFall == proto::SetLimits::kFieldFallAngleRad,
              "set_limits fields");
static_assert(field::kCalibIds == proto::SetCalibration::kFieldServoIds &&
                  field::kCalibZero == proto::SetCalibration::kFieldZeroOffsetRad &&
                  field::kCalibDirection == proto::SetCalibration::kFieldDirection,
              "set_calibration fields");
static_assert(field::kMountAxis == proto::SetImuMount::kFieldAxis &&
                  field::kMountSign == proto::SetImuMount::kFieldSign,
              "set_imu_mount fields");
static_assert(field::kExciteMask == proto::Excite::kFieldJointMask &&
                  field::kExciteSignal == proto::Excite::kFieldSignal &&
                  field::kExciteAmp == proto::Excite::kFieldAmpRad &&
                  field::kExciteOffset == proto::Excite::kFieldOffsetRad &&
                  field::kExciteFStart == proto::Excite::kFieldFStartHz &&
                  field::kExciteFEnd == proto::Excite::kFieldFEndHz &&
                  field::kExciteDuration == proto::Excite::kFieldDurationS,
              "excite fields");
static_assert(kAllJoints == proto::Excite::kJointMaskMax, "excite.joint_mask: every joint");
static_assert(kNumJoints == static_cast<int>(proto::kJointCount), "joints");
static_assert(kServoResultOk == static_cast<uint8_t>(proto::ServoResult::kOk) &&
                  kServoResultTimeout == static_cast<uint8_t>(proto::ServoResult::kTimeout) &&
                  kServoResultBadReply == static_cast<uint8_t>(proto::ServoResult::kBadReply) &&
                  kServoResultTxFailed == static_cast<uint8_t>(proto::ServoResult::kTxFailed) &&
                  kServoResultRefused == static_cast<uint8_t>(proto::ServoResult::kRefused) &&
                  kServoResultTorqueOn == static_cast<uint8_t>(proto::ServoResult::kTorqueOn),
              "enum ServoResult");

Robot::Robot(uint8_t board) : board_(board) {}

void Robot::set_boot_info(uint8_t servos_found, bool imu_ok, const uint8_t imu_calibration[4]) {
    servos_found_ = servos_found;
    imu_ok_ = imu_ok;
    for (int i = 0; i < 4; ++i) imu_calibration_[i] = imu_calibration ? imu_calibration[i] : 0;
}

void Robot::set_servo_report(uint8_t servos_found, const ServoReport& r) {
    servos_found_ = servos_found;
    servo_report_ = r;
}

void Robot::set_imu_status(bool ok, uint16_t retries) {
    imu_ok_ = ok;
    imu_retries_ = retries;
}

void Robot::set_imu_calibration(const uint8_t imu_calibration[4]) {
    for (int i = 0; i < 4; ++i) imu_calibration_[i] = imu_calibration[i];
}

// ------------------------------------------------------------------ tick

void Robot::set_telemetry_rate(uint16_t hz) {
    if (hz == 0) {
        telem_div_ = 0;
        return;
    }
    uint16_t best = 1;  // the divisor of the control rate whose rate is nearest
    float best_err = 1e9f;
    for (uint16_t k = 1; k <= kControlRateHz; ++k) {
        if (kControlRateHz % k) continue;
        const float err = std::fabs(static_cast<float>(kControlRateHz) / k - static_cast<float>(hz));
        if (err < best_err) {
            best_err = err;
            best = k;
        }
    }
    telem_div_ = best;
}

// Estops first (whatever else is queued), then the link-level commands;
// the rest goes to the controller in arrival order.
void Robot::run_link_commands(Reply* early, uint8_t* n_early, Command* cmds, uint8_t* n_cmds) {
    for (uint8_t i = 0; i < n_estops_; ++i) {
        Command c{};
        c.msg_id = kMsgEstop;
        c.seq = estop_seq_[i];
        early[(*n_early)++] = ctrl_.handle(c);
    }
    if (estop_now_ && n_estops_ == 0) {  // every estop of this tick was acked at once
        Command c{};
        c.msg_id = kMsgEstop;
        ctrl_.handle(c);
    }
    n_estops_ = 0;
    estop_now_ = false;
    for (uint8_t i = 0; i < n_queued_; ++i) {
        const Queued& q = queue_[i];
        if (q.cmd.msg_id == kMsgSetTelemetryRate) {
            set_telemetry_rate(q.telemetry_hz);
            early[(*n_early)++] = Reply{q.cmd.seq, kMsgSetTelemetryRate, kNackNone, kNoField, NAN_F};
        } else if (q.cmd.msg_id == kMsgSetCalibration) {
            early[(*n_early)++] = apply_calibration(q);
        } else if (q.cmd.msg_id == kMsgSetImuMount) {
            early[(*n_early)++] = apply_imu_mount(q);
        } else if (q.cmd.msg_id == kMsgSetTelemetryProfile) {
            telem_profile_ = q.telemetry_profile;
            early[(*n_early)++] = Reply{q.cmd.seq, kMsgSetTelemetryProfile, kNackNone, kNoField, NAN_F};
        } else if (q.cmd.msg_id == kMsgServoRead || q.cmd.msg_id == kMsgServoWrite) {
            early[(*n_early)++] = accept_servo_request(q);
        } else {
            cmds[(*n_cmds)++] = q.cmd;
        }
    }
    n_queued_ = 0;
}

// Servo register access only with torque off (IDLE, FAULT: the bus belongs to the
// control loop otherwise), one at a time; the tick's owner of the bus runs it.
Reply Robot::accept_servo_request(const Queued& q) {
    const uint8_t st = ctrl_.state();
    if (st != kStateIdle && st != kStateFault)
        return Reply{q.cmd.seq, q.cmd.msg_id, kNackBadState, kNoField, static_cast<float>(st)};
    if (servo_req_pending_) return Reply{q.cmd.seq, q.cmd.msg_id, kNackBusy, kNoField, NAN_F};
    servo_req_ = q.servo;
    servo_req_.servo_id = calib_.servo_ids[q.servo.joint];
    servo_req_pending_ = true;
    return Reply{q.cmd.seq, q.cmd.msg_id, kNackNone, kNoField, NAN_F};
}

void Robot::tick(uint32_t now_us, const ImuSample& imu, const ServoSample& servo) {
    float dt = 0.0f;
    if (have_time_) {
        const uint32_t d_us = now_us - last_us_;
        dt = static_cast<float>(d_us) * 1e-6f;
        us_rem_ += d_us;
        time_ms_ += us_rem_ / 1000u;
        us_rem_ %= 1000u;
    }
    have_time_ = true;
    last_us_ = now_us;

    // Servo side -> joint side; sensor axes -> torso axes.
    ControlInput in{};
    in.time_ms = time_ms_;
    in.time_us = now_us;
    in.dt_s = dt;
    imu_.apply(imu, in.imu);
    // A servo the supervision does not drive is a servo error at once (not after
    // kServoMissTicks): torque on with it would leave that joint limp.
    uint8_t hw = static_cast<uint8_t>(servo.hw_error_mask | servo.unusable_mask);
    for (int j = 0; j < kNumJoints; ++j) {
        const bool ok = (servo.ok_mask >> j) & 1u;
        if (ok) {
            last_servo_rad_[j] = servo.angle_rad[j];
            miss_[j] = 0;
        } else if (miss_[j] < 255) {
            ++miss_[j];
        }
        if (miss_[j] >= kServoMissTicks) hw |= static_cast<uint8_t>(1u << j);
        const float d = static_cast<float>(calib_.direction[j]);
        in.joints.pos_rad[j] = d * (last_servo_rad_[j] - calib_.zero_offset_rad[j]);
        in.joints.current_a[j] = d * servo.current_a[j];
        in.joints.temperature_c[j] = servo.temperature_c[j];
        if (ok) {
            vel_servo_rad_s_[j] = servo.velocity_rad_s[j];
            servo_voltage_v_[j] = servo.voltage_v[j];
            servo_temperature_c_[j] = servo.temperature_c[j];
        }
    }
    servo_ok_mask_ = servo.ok_mask;
    in.joints.bus_voltage_v = servo.bus_voltage_v;
    in.joints.hw_error_mask = hw;
    in.joints.voltage_alert_mask = servo.voltage_alert_mask;
    if (servo.bus_voltage_v > 0.0f) bus_voltage_v_ = servo.bus_voltage_v;
    in.link_rx = link_rx_;
    link_rx_ = false;

    Reply early[kMaxQueued + kMaxEstops];
    uint8_t n_early = 0;
    Command cmds[kMaxQueued];
    uint8_t n_cmds = 0;
    run_link_commands(early, &n_early, cmds, &n_cmds);
    in.commands = cmds;
    in.n_commands = n_cmds;

    ctrl_.tick(in, out_);
    ++tick_count_;

    for (int j = 0; j < kNumJoints; ++j)
        goal_servo_rad_[j] = calib_.zero_offset_rad[j] + static_cast<float>(calib_.direction[j]) * out_.goal_rad[j];

    fault_cleared_ = false;
    for (uint8_t i = 0; i < out_.n_events; ++i)
        if (out_.events[i].kind == kEventFaultCleared) fault_cleared_ = true;
    for (uint8_t i = 0; i < n_early; ++i) send_reply(early[i]);
    for (uint8_t i = 0; i < out_.n_replies; ++i) send_reply(out_.replies[i]);
    for (uint8_t i = 0; i < out_.n_events; ++i) send_event(out_.events[i]);
    if (connected_ && telem_div_ > 0 && tick_count_ % telem_div_ == 0) send_telemetry();
}

}  // namespace pengu
