// Robot, link side: framing, handshake, dispatch of decoded messages into
// the command queues, and every frame the robot sends.
#include "pengu/robot.h"
#include "pengu/version.h"
#include "pengu/wire.h"

namespace pengu {

// ------------------------------------------------------------------ tx

template <class Msg>
void Robot::send(const Msg& m) {
    // Replies made while receiving (nacks, info) leave the tick's room alone:
    // the estop acks and the tick's replies are sent from there.
    if (receiving_ && kTxCapacity - tx_len_ < kRxReserve) {
        ++tx_overflows_;
        return;
    }
    const size_t n = tx_writer_.write(m, tx_ + tx_len_, kTxCapacity - tx_len_);
    if (n == 0)
        ++tx_overflows_;
    else
        tx_len_ += n;
}

void Robot::tx_consume(size_t n) {
    if (n >= tx_len_) {
        tx_len_ = 0;
        return;
    }
    for (size_t i = n; i < tx_len_; ++i) tx_[i - n] = tx_[i];
    tx_len_ -= n;
}

void Robot::send_info() {
    proto::Info m;
    m.protocol_version = proto::kProtocolVersion;
    m.schema_hash = proto::kSchemaHash;
    m.fw_version[0] = kFirmwareVersionMajor;
    m.fw_version[1] = kFirmwareVersionMinor;
    m.fw_version[2] = kFirmwareVersionPatch;
    m.board = static_cast<proto::Board>(board_);
    m.state = static_cast<proto::State>(ctrl_.state());
    for (int j = 0; j < kNumJoints; ++j) m.servo_ids[j] = calib_.servo_ids[j];
    m.servos_found = servos_found_;
    m.imu_ok = imu_ok_ ? 1 : 0;
    for (int i = 0; i < 4; ++i) m.imu_calibration[i] = imu_calibration_[i] > 3 ? 3 : imu_calibration_[i];
    m.bus_voltage_v = bus_voltage_v_;
    m.control_rate_hz = kControlRateHz;
    const ServoReport& r = servo_report_;
    for (int j = 0; j < kNumJoints; ++j) {
        m.servo_model[j] = r.model[j];
        m.servo_voltage_v[j] = r.voltage_v[j];
        m.servo_temperature_c[j] = r.temperature_c[j];
        m.servo_hw_error[j] = r.hw_error[j];
        m.servo_watchdog[j] = static_cast<proto::ServoWatchdog>(r.watchdog[j]);
    }
    m.bus_errors = r.bus_errors;
    m.imu_retries = imu_retries_;
    m.tx_overflows = tx_overflows_;
    send(m);
}

void Robot::send_reply(const Reply& r) {
    if (r.reason == kNackNone) {
        proto::Ack a;
        a.ack_seq = r.seq;
        a.msg_id = r.msg_id;
        send(a);
    } else {
        send_nack(r.seq, r.msg_id, r.reason, r.field, r.value);
    }
}

void Robot::send_nack(uint16_t seq, uint8_t msg_id, uint8_t reason, uint8_t field, float value) {
    proto::Nack n;
    n.ack_seq = seq;
    n.msg_id = msg_id;
    n.reason = static_cast<proto::NackReason>(reason);
    n.field = field;
    n.value = value;
    send(n);
}

void Robot::send_event(const Event& e) {
    if (!connected_) return;
    proto::Event m;
    m.time_ms = e.time_ms;
    m.kind = static_cast<proto::EventKind>(e.kind);
    m.state_from = static_cast<proto::State>(e.state_from);
    m.state_to = static_cast<proto::State>(e.state_to);
    m.fault_flags = e.fault_flags;
    send(m);
}

void Robot::send_telemetry() {
    if (kTxCapacity - tx_len_ < kRxReserve) {  // the reserve holds the sysid frame too
        ++tx_overflows_;  // a host that does not read: telemetry waits for nobody
        return;
    }
    const Snapshot& s = out_.snapshot;
    proto::Telemetry m;
    m.time_ms = s.time_ms;
    m.state = static_cast<proto::State>(s.state);
    m.gait = static_cast<proto::Gait>(s.gait);
    m.stance = static_cast<proto::Stance>(s.stance);
    m.phase_rad = s.phase_rad;
    m.amp_scale = s.amp_scale;
    for (int j = 0; j < kNumJoints; ++j) {
        m.goal_rad[j] = s.goal_rad[j];
        m.pos_rad[j] = s.pos_rad[j];
        m.current_a[j] = s.current_a[j];
    }
    m.bus_voltage_v = s.bus_voltage_v;
    for (int k = 0; k < 4; ++k) m.quat[k] = s.quat[k];
    for (int k = 0; k < 3; ++k) m.gyro_rad_s[k] = s.gyro_rad_s[k];
    m.roll_est_rad = s.roll_est_rad;
    m.roll_target_rad = s.roll_target_rad;
    m.fault_flags = s.fault_flags;
    m.loop_overruns = loop_overruns_;
    m.vel_clip_count = s.vel_clip_count;
    const uint32_t e = rx_.counters().rx_errors();
    m.rx_errors = static_cast<uint16_t>(e > 0xFFFFu ? 0xFFFFu : e);
    send(m);
    if (telem_profile_ == static_cast<uint8_t>(proto::TelemetryProfile::kSysid)) send_telemetry_sysid();
}

// Profile SYSID: right after the telemetry frame of the same tick (the room for
// both was checked there), what identification needs besides.
void Robot::send_telemetry_sysid() {
    proto::TelemetrySysid m;
    m.time_ms = out_.snapshot.time_ms;
    m.tick = tick_count_;
    m.tick_us = last_us_;
    for (int j = 0; j < kNumJoints; ++j) {
        const bool on = (out_.torque_mask >> j) & 1u;
        m.servo_goal_rad[j] = on ? goal_servo_rad_[j] : NAN_F;
        m.vel_rad_s[j] = static_cast<float>(calib_.direction[j]) * vel_servo_rad_s_[j];
        m.servo_voltage_v[j] = servo_voltage_v_[j];
        m.servo_temperature_c[j] = servo_temperature_c_[j];
    }
    m.torque_mask = out_.torque_mask;
    m.ok_mask = servo_ok_mask_;
    send(m);
}

void Robot::servo_request_done(const ServoAccessResult& r) {
    if (!servo_req_pending_) return;
    servo_req_pending_ = false;
    proto::ServoReg m;
    m.request_seq = servo_req_.seq;
    m.msg_id = servo_req_.msg_id;
    m.joint = static_cast<proto::Joint>(servo_req_.joint);
    m.servo_id = servo_req_.servo_id;
    m.addr = servo_req_.addr;
    m.size = servo_req_.size;
    m.result = static_cast<proto::ServoResult>(r.result <= kServoResultTorqueOn ? r.result : kServoResultRefused);
    m.servo_error = r.servo_error;
    m.value = r.result == kServoResultOk ? r.value : 0;
    send(m);
}

// ------------------------------------------------------------------ rx

namespace {
struct Dispatch {
    Robot* robot;
    uint16_t seq;
    template <class Msg>
    void operator()(const Msg& m) const {
        robot->on_message(seq, m);
    }
};
}  // namespace

// Every byte is parsed now, whatever the tx side does: an estop behind any
// number of other frames is seen in this call and runs in the next tick. A
// reply that does not fit the tx buffer is dropped and counted
// (tx_overflows); telemetry and the replies made here never take the room
// kept for the tick's replies (kRxReserve), so the estop's ack gets out
// unless the host has not read for seconds.
size_t Robot::receive(const uint8_t* data, size_t n) {
    receiving_ = true;
    for (size_t i = 0; i < n; ++i)
        if (rx_.feed(data[i])) on_frame(rx_.frame());
    receiving_ = false;
    return n;
}

void Robot::on_frame(const link::Frame& f) {
    link_rx_ = true;
    if (f.msg_id == proto::Hello::kId && f.foreign_schema) {
        send_info();  // another schema: tell it ours; a session in progress goes on
        return;
    }
    // Before the handshake only hello and the two safety commands get through.
    const bool safety = f.msg_id == proto::Estop::kId || f.msg_id == proto::Stop::kId;
    if (!connected_ && f.msg_id != proto::Hello::kId && !safety) {
        send_nack(f.seq, f.msg_id, kNackNotConnected, kNoField);
        return;
    }
    // The parser delivers only known ids of the right length (it counts the
    // others in rx_errors), so visit always decodes.
    proto::visit(f.msg_id, f.payload, f.len, Dispatch{this, f.seq});
}

void Robot::on_message(uint16_t, const proto::Hello&) {
    // Only a hello of this schema gets here: on_frame answered a foreign one.
    connected_ = true;
    ctrl_.set_watchdog_enabled(true);
    send_info();
    if (!boot_reported_) {
        boot_reported_ = true;
        send_event(Event{time_ms_, kEventBoot, ctrl_.state(), ctrl_.state(), ctrl_.fault_flags()});
    }
}

// Estop has its own queue, so a full command queue cannot hold it up: it
// runs first in the next tick. Past kMaxEstops in one tick, the ack goes out
// now (the estop itself still runs in the next tick).
void Robot::on_message(uint16_t seq, const proto::Estop&) {
    estop_now_ = true;
    if (n_estops_ < kMaxEstops) {
        estop_seq_[n_estops_++] = seq;
        return;
    }
    send_reply(Reply{seq, kMsgEstop, kNackNone, kNoField, NAN_F});
}

Robot::Queued* Robot::enqueue(uint16_t seq, uint8_t msg_id) {
    if (n_queued_ >= kMaxQueued) {
        ++queue_overflows_;
        send_nack(seq, msg_id, kNackBusy, kNoField);  // one reply, now: send it again later
        return nullptr;
    }
    Queued& q = queue_[n_queued_++];
    q = Queued{};
    q.cmd.msg_id = msg_id;
    q.cmd.seq = seq;
    return &q;
}

void Robot::on_message(uint16_t seq, const proto::SetGait& m) {
    GaitParams g{};
    const Refusal r = gait_from_wire(m, &g);
    if (r.reason != kNackNone) return send_nack(seq, proto::SetGait::kId, r.reason, r.field, r.value);
    if (Queued* q = enqueue(seq, kMsgSetGait)) q->cmd.gait = g;
}

void Robot::on_message(uint16_t seq, const proto::SetLimits& m) {
    Limits l{};
    const Refusal r = limits_from_wire(m, &l);
    if (r.reason != kNackNone) return send_nack(seq, proto::SetLimits::kId, r.reason, r.field, r.value);
    if (Queued* q = enqueue(seq, kMsgSetLimits)) q->cmd.limits = l;
}

void Robot::on_message(uint16_t seq, const proto::Excite& m) {
    ExciteParams p{};
    const Refusal r = excite_from_wire(m, &p);
    if (r.reason != kNackNone) return send_nack(seq, proto::Excite::kId, r.reason, r.field, r.value);
    if (Queued* q = enqueue(seq, kMsgExcite)) q->cmd.excite = p;
}

void Robot::on_message(uint16_t seq, const proto::SetTelemetryRate& m) {
    if (proto::validate(m) >= 0)
        return send_nack(seq, proto::SetTelemetryRate::kId, kNackOutOfRange, 0, static_cast<float>(m.rate_hz));
    if (Queued* q = enqueue(seq, kMsgSetTelemetryRate)) q->telemetry_hz = m.rate_hz;
}

void Robot::on_message(uint16_t seq, const proto::SetTelemetryProfile& m) {
    if (proto::validate(m) >= 0)
        return send_nack(seq, proto::SetTelemetryProfile::kId, kNackOutOfRange, 0, static_cast<float>(m.profile));
    if (Queued* q = enqueue(seq, kMsgSetTelemetryProfile)) q->telemetry_profile = static_cast<uint8_t>(m.profile);
}

// Servo register access: the fields, and for a write the item and its value
// against xm430::kWritable, are checked here (pengu/wire.h), so an unsafe write
// never reaches the queue; the state when the tick takes it (accept_servo_request).
void Robot::on_message(uint16_t seq, const proto::ServoRead& m) {
    ServoRequest req{};
    const Refusal r = servo_read_from_wire(seq, m, &req);
    if (r.reason != kNackNone) return send_nack(seq, proto::ServoRead::kId, r.reason, r.field, r.value);
    if (Queued* q = enqueue(seq, kMsgServoRead)) q->servo = req;
}

void Robot::on_message(uint16_t seq, const proto::ServoWrite& m) {
    ServoRequest req{};
    const Refusal r = servo_write_from_wire(seq, m, &req);
    if (r.reason != kNackNone) return send_nack(seq, proto::ServoWrite::kId, r.reason, r.field, r.value);
    if (Queued* q = enqueue(seq, kMsgServoWrite)) q->servo = req;
}

void Robot::on_message(uint16_t seq, const proto::SetCalibration& m) {
    Calibration c{};
    const Refusal r = calibration_from_wire(m, &c);
    if (r.reason != kNackNone) return send_nack(seq, proto::SetCalibration::kId, r.reason, r.field, r.value);
    if (Queued* q = enqueue(seq, kMsgSetCalibration)) q->calib = c;
}

void Robot::on_message(uint16_t seq, const proto::SetImuMount& m) {
    ImuMount mount{};
    const Refusal r = imu_mount_from_wire(m, &mount);
    if (r.reason != kNackNone) return send_nack(seq, proto::SetImuMount::kId, r.reason, r.field, r.value);
    if (Queued* q = enqueue(seq, kMsgSetImuMount)) q->mount = mount;
}

}  // namespace pengu
