// The application core: the same object runs in the board's main loop
// (pengu/main_loop.h) and in SITL (pengu._shim.Robot). It owns the
// Controller and the link: bytes in -> frames -> handshake -> dispatch
// -> ack/nack, events, telemetry -> bytes out into a fixed tx buffer.
// Its parts: robot_link.cpp (framing, dispatch, replies), robot_calibration.cpp
// (servo calibration, IMU mounting), robot.cpp (the tick).
//
// Link rules
// - Until a hello with our schema hash arrives, every other frame except
//   estop and stop is answered with nack NOT_CONNECTED (so a host learns why
//   it is ignored); estop and stop are always obeyed. A hello naming another
//   schema gets info (our hash, so the host can name both) and changes
//   nothing else (a session in progress goes on).
// - Every command frame gets exactly one ack or nack (heartbeat included);
//   hello gets info. Frames of robot-to-host messages get UNKNOWN_MESSAGE.
//   Frames the parser drops (CRC, length, unknown id) get nothing: they are
//   counted in telemetry.rx_errors.
// - Up to kMaxQueued commands wait for the next tick; one more gets nack
//   BUSY at once. Estop never waits in that queue: it has its own, and runs
//   first in the next tick whatever else is queued.
// - receive() parses every byte it is given at once, whatever the tx side
//   does (a host that stops reading cannot hold up an estop): safety
//   commands are never delayed behind output. Telemetry and the replies
//   made while receiving (BUSY, OUT_OF_RANGE, info) are sent only while the
//   tx buffer keeps kRxReserve free for the tick's replies; one that still does
//   not fit (a host that has not read for seconds) is dropped. Both are
//   counted in tx_overflows().
// - Out-of-range fields (pengu/wire.h, then the firmware's own limits) get
//   nack OUT_OF_RANGE with the field index and value.
// - Any valid frame feeds the link watchdog, which is armed by the first
//   good handshake and stays armed (a host that goes away stops the gait).
// - Robot-to-host frames other than info are sent only while connected;
//   the first good handshake after boot is followed by a BOOT event.
#pragma once
#include <cstddef>
#include <cstdint>

#include "pengu/calibration.h"
#include "pengu/config.h"
#include "pengu/controller.h"
#include "pengu/imu_mount.h"
#include "pengu/link/frame.h"
#include "pengu/protocol_gen.h"
#include "pengu/samples.h"

namespace pengu {

constexpr uint8_t kBoardUnknown = 0;  // enum Board
constexpr uint8_t kBoardMkrWifi1010 = 1;
constexpr uint8_t kBoardHostSitl = 2;

class Robot {
public:
    static constexpr size_t kTxCapacity = 1024;   // bytes of frames waiting to go out
    static constexpr int kMaxQueued = 8;          // commands received between two ticks
    static constexpr int kMaxEstops = 8;          // estops received between two ticks (acked in the tick)
    static constexpr uint8_t kServoMissTicks = 5;  // unanswered reads before SERVO_ERROR

    explicit Robot(uint8_t board = kBoardUnknown);

    // What the main loop found at boot (reported in info).
    void set_boot_info(uint8_t servos_found, bool imu_ok, const uint8_t imu_calibration[4]);
    // Live updates for info: servos usable, their health, the IMU.
    void set_servo_report(uint8_t servos_found, const ServoReport& r);
    void set_imu_status(bool ok, uint16_t retries);
    // The IMU's calibration levels as they improve (the main loop: once a second).
    void set_imu_calibration(const uint8_t imu_calibration[4]);
    // Bytes from the host, all parsed now (returns n): an estop among them
    // runs first in the next tick. Replies that do not fit are dropped and
    // counted in tx_overflows().
    size_t receive(const uint8_t* data, size_t n);
    // One control tick at now_us (any monotonic microsecond clock; unsigned
    // differences, so it may wrap). imu: in the sensor's axes (the mounting
    // remap is applied here).
    void tick(uint32_t now_us, const ImuSample& imu, const ServoSample& servo);

    // Results of the last tick, servo side (calibration applied).
    const float* goal_servo_rad() const { return goal_servo_rad_; }
    uint8_t torque_mask() const { return out_.torque_mask; }
    const ControlOutput& last_output() const { return out_; }
    // The last tick accepted a clear_fault (the main loop reboots shut-down servos).
    bool fault_cleared() const { return fault_cleared_; }

    // Bytes for the host.
    const uint8_t* tx_data() const { return tx_; }
    size_t tx_size() const { return tx_len_; }
    void tx_consume(size_t n);

    void note_overrun() { ++loop_overruns_; }

    // A servo_read / servo_write the last tick acked, waiting for whoever owns
    // the servo bus to run it (torque off: the main loop's supervise(), SITL's
    // robot): true and *q filled while one waits. servo_request_done() sends
    // its servo_reg frame; a request is never left unanswered (one with torque
    // on is answered TORQUE_ON without touching the bus).
    bool servo_request(ServoRequest* q) const {
        if (!servo_req_pending_) return false;
        *q = servo_req_;
        return true;
    }
    void servo_request_done(const ServoAccessResult& r);
    uint8_t telemetry_profile() const { return telem_profile_; }

    bool connected() const { return connected_; }
    const Calibration& calibration() const { return calib_; }
    uint32_t calibration_generation() const { return calib_gen_; }
    const ImuMount& imu_mount() const { return imu_.mount(); }
    uint16_t telemetry_divisor() const { return telem_div_; }
    const Controller& controller() const { return ctrl_; }
    const link::LinkCounters& link_counters() const { return rx_.counters(); }
    uint32_t loop_overruns() const { return loop_overruns_; }
    uint32_t tx_overflows() const { return tx_overflows_; }
    uint32_t queue_overflows() const { return queue_overflows_; }
    uint32_t time_ms() const { return time_ms_; }
    uint32_t tick_count() const { return tick_count_; }

    // Dispatch of decoded messages (public for proto::visit; not an API).
    void on_message(uint16_t seq, const proto::Hello& m);
    void on_message(uint16_t seq, const proto::SetGait& m);
    void on_message(uint16_t seq, const proto::SetLimits& m);
    void on_message(uint16_t seq, const proto::SetCalibration& m);
    void on_message(uint16_t seq, const proto::SetImuMount& m);
    void on_message(uint16_t seq, const proto::Excite& m);
    void on_message(uint16_t seq, const proto::SetTelemetryRate& m);
    void on_message(uint16_t seq, const proto::SetTelemetryProfile& m);
    void on_message(uint16_t seq, const proto::ServoRead& m);
    void on_message(uint16_t seq, const proto::ServoWrite& m);
    void on_message(uint16_t seq, const proto::Estop&);
    void on_message(uint16_t seq, const proto::Start&) { enqueue(seq, kMsgStart); }
    void on_message(uint16_t seq, const proto::Stop&) { enqueue(seq, kMsgStop); }
    void on_message(uint16_t seq, const proto::Heartbeat&) { enqueue(seq, kMsgHeartbeat); }
    void on_message(uint16_t seq, const proto::Stand&) { enqueue(seq, kMsgStand); }
    void on_message(uint16_t seq, const proto::Relax&) { enqueue(seq, kMsgRelax); }
    void on_message(uint16_t seq, const proto::ClearFault&) { enqueue(seq, kMsgClearFault); }
    template <class RobotToHost>
    void on_message(uint16_t seq, const RobotToHost&) {
        send_nack(seq, RobotToHost::kId, kNackUnknownMessage, kNoField);
    }

private:
    struct Queued {
        Command cmd;
        Calibration calib;       // kMsgSetCalibration
        ImuMount mount;          // kMsgSetImuMount
        uint16_t telemetry_hz;   // kMsgSetTelemetryRate
        uint8_t telemetry_profile;  // kMsgSetTelemetryProfile
        ServoRequest servo;      // kMsgServoRead, kMsgServoWrite
    };
    // The largest frame one received frame can cause at once (info), and
    // what one tick may send: replies to every queued command and estop,
    // events, telemetry. Telemetry is sent only with this much room left.
    static constexpr size_t kMaxReplyFrame = 16;
    static constexpr size_t kRxReserve =
        link::cobs_max_encoded(proto::kHeaderSize + proto::Info::kSize + proto::kCrcSize) + 1 +
        (kMaxQueued + kMaxEstops + kMaxEventsPerTick + 2) * kMaxReplyFrame +
        link::cobs_max_encoded(proto::kHeaderSize + proto::Telemetry::kSize + proto::kCrcSize) + 1 +
        link::cobs_max_encoded(proto::kHeaderSize + proto::TelemetrySysid::kSize + proto::kCrcSize) + 1 +
        link::cobs_max_encoded(proto::kHeaderSize + proto::ServoReg::kSize + proto::kCrcSize) + 1;
    static_assert(kRxReserve < kTxCapacity, "the tx buffer must hold a tick's replies");

    void on_frame(const link::Frame& f);
    Queued* enqueue(uint16_t seq, uint8_t msg_id);
    void run_link_commands(Reply* early, uint8_t* n_early, Command* cmds, uint8_t* n_cmds);
    Reply apply_calibration(const Queued& q);
    Reply apply_imu_mount(const Queued& q);
    void set_telemetry_rate(uint16_t hz);
    template <class Msg>
    void send(const Msg& m);
    void send_info();
    void send_event(const Event& e);
    void send_reply(const Reply& r);
    void send_nack(uint16_t seq, uint8_t msg_id, uint8_t reason, uint8_t field, float value = NAN_F);
    void send_telemetry();
    void send_telemetry_sysid();
    Reply accept_servo_request(const Queued& q);

    static constexpr float NAN_F = __builtin_nanf("");

    uint8_t board_;
    Controller ctrl_;
    link::FrameParser rx_;
    link::FrameWriter tx_writer_;
    Calibration calib_ = kDefaultCalibration;
    uint32_t calib_gen_ = 0;
    ImuRemap imu_;

    Queued queue_[kMaxQueued] = {};
    uint8_t n_queued_ = 0;
    uint16_t estop_seq_[kMaxEstops] = {};
    uint8_t n_estops_ = 0;
    bool estop_now_ = false;  // also set by an estop whose ack went out at once

    uint8_t tx_[kTxCapacity] = {};
    size_t tx_len_ = 0;

    ControlOutput out_ = {};
    float goal_servo_rad_[kNumJoints] = {};
    float last_servo_rad_[kNumJoints] = {};
    uint8_t miss_[kNumJoints] = {};
    float bus_voltage_v_ = 0.0f;
    bool fault_cleared_ = false;

    uint8_t servos_found_ = 0;
    ServoReport servo_report_ = {};
    bool imu_ok_ = false;
    uint16_t imu_retries_ = 0;
    uint8_t imu_calibration_[4] = {};

    bool connected_ = false;
    bool receiving_ = false;  // in receive(): replies made now keep kRxReserve free
    bool link_rx_ = false;
    bool boot_reported_ = false;
    uint16_t telem_div_ = 0;  // 0 = off
    uint8_t telem_profile_ = 0;  // enum TelemetryProfile
    ServoRequest servo_req_ = {};
    bool servo_req_pending_ = false;
    // The tick's servo readings the sysid frame reports (servo side as read).
    float vel_servo_rad_s_[kNumJoints] = {};
    float servo_voltage_v_[kNumJoints] = {};
    float servo_temperature_c_[kNumJoints] = {};
    uint8_t servo_ok_mask_ = 0;
    uint32_t tick_count_ = 0;
    bool have_time_ = false;
    uint32_t last_us_ = 0;
    uint32_t us_rem_ = 0;
    uint32_t time_ms_ = 0;

    uint32_t loop_overruns_ = 0;
    uint32_t tx_overflows_ = 0;
    uint32_t queue_overflows_ = 0;
};

}  // namespace pengu
