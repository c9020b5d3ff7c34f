#include "pengu/servo_supervisor.h"

#include "pengu/types.h"
#include "pengu/units.h"
#include "pengu/xm430.h"

namespace pengu {

namespace {
// enum ServoWatchdog (protocol/schema.toml; robot.cpp checks them against protocol_gen.h)
constexpr uint8_t kWdUnknown = 0, kWdOff = 1, kWdArmed = 2, kWdTripped = 3;

inline int32_t le32(const uint8_t* p) {
    return static_cast<int32_t>(static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
                                (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24));
}
inline uint16_t le16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
inline void put32(uint8_t* p, int32_t v) {
    const uint32_t u = static_cast<uint32_t>(v);
    p[0] = static_cast<uint8_t>(u);
    p[1] = static_cast<uint8_t>(u >> 8);
    p[2] = static_cast<uint8_t>(u >> 16);
    p[3] = static_cast<uint8_t>(u >> 24);
}
inline uint8_t bit(int j) { return static_cast<uint8_t>(1u << j); }
}  // namespace

ServoSupervisor::ServoSupervisor() { set_ids(kDefaultServoIds); }

void ServoSupervisor::set_ids(const uint8_t ids[kNumJoints]) {
    for (int j = 0; j < kNumJoints; ++j) {
        servo_[j] = Servo{};
        servo_[j].id = ids[j];
    }
    scan_next_ = check_next_ = 0;
    off_pending_ = off_repeats_ = 0;
}

uint8_t ServoSupervisor::usable_mask() const {
    uint8_t m = 0;
    for (int j = 0; j < kNumJoints; ++j)
        if (servo_[j].usable) m |= bit(j);
    return m;
}

uint8_t ServoSupervisor::ids_of(uint8_t mask, uint8_t* ids) const {
    uint8_t n = 0;
    for (int j = 0; j < kNumJoints; ++j)
        if (mask & bit(j)) ids[n++] = servo_[j].id;
    return n;
}

void ServoSupervisor::lost(Servo& s) {
    // It may come back power-cycled (RAM at defaults): configure it again.
    s.usable = false;
    s.torque_on = false;
    s.watchdog = kWdUnknown;
    s.voltage_v = s.temperature_c = 0.0f;
}

// Profile Velocity for one servo: at most its Velocity Limit (a servo not
// configured yet, limit unknown, gets the value as it is: never 0, "no limit").
uint32_t ServoSupervisor::capped_pv(const Servo& s, uint32_t profile_velocity) const {
    if (s.velocity_limit == 0) return profile_velocity;
    return profile_velocity < s.velocity_limit ? profile_velocity : s.velocity_limit;
}

bool ServoSupervisor::configure(hal::ServoBus& bus, Servo& s, uint32_t profile_velocity) {
    const uint8_t id = s.id;
    const uint8_t zero = 0;
    // Torque off first: the EEPROM items below are writable only then.
    if (!errors_.check(bus.write(id, xm430::kAddrTorqueEnable, 1, &zero, kWriteTimeoutUs), BusOp::kConfigure, id))
        return false;
    s.torque_on = false;
    // Firmware Version (6) .. Operating Mode (11); EEPROM items written only when they differ.
    uint8_t eeprom[6] = {};
    uint8_t err = 0;
    if (!errors_.check(bus.read(id, xm430::kAddrFirmwareVersion, 6, eeprom, &err, kWriteTimeoutUs), BusOp::kConfigure,
                       id))
        return false;
    s.firmware = eeprom[0];
    const uint8_t return_delay = eeprom[xm430::kAddrReturnDelayTime - xm430::kAddrFirmwareVersion];
    const uint8_t drive_mode = eeprom[xm430::kAddrDriveMode - xm430::kAddrFirmwareVersion];
    const uint8_t op_mode = eeprom[xm430::kAddrOperatingMode - xm430::kAddrFirmwareVersion];
    if (return_delay != kReturnDelay2us &&
        !errors_.check(bus.write(id, xm430::kAddrReturnDelayTime, 1, &kReturnDelay2us, kWriteTimeoutUs),
                       BusOp::kConfigure, id))
        return false;
    // A reversed servo or a time-based profile would break the calibration and the velocity limit.
    if (drive_mode != xm430::kDriveModeNeeded &&
        !errors_.check(bus.write(id, xm430::kAddrDriveMode, 1, &xm430::kDriveModeNeeded, kWriteTimeoutUs),
                       BusOp::kConfigure, id))
        return false;
    if (op_mode != xm430::kOpModePosition &&
        !errors_.check(bus.write(id, xm430::kAddrOperatingMode, 1, &xm430::kOpModePosition, kWriteTimeoutUs),
                       BusOp::kConfigure, id))
        return false;
    uint8_t vl[4] = {};
    if (!errors_.check(bus.read(id, xm430::kAddrVelocityLimit, 4, vl, &err, kWriteTimeoutUs), BusOp::kConfigure, id))
        return false;
    s.velocity_limit = static_cast<uint32_t>(le32(vl));
    // Velocity Limit 0 would leave only Profile Velocity 0, which is "no limit": never driven.
    if (s.velocity_limit == 0 || s.velocity_limit > 0x7FFFu) {
        errors_.check(hal::Status::kRefused, BusOp::kConfigure, id);
        return false;
    }
    uint8_t shutdown = 0;
    if (!errors_.check(bus.read(id, xm430::kAddrShutdown, 1, &shutdown, &err, kWriteTimeoutUs), BusOp::kConfigure,
                       id))
        return false;
    s.shutdown = shutdown;
    uint8_t pv[4];
    put32(pv, static_cast<int32_t>(capped_pv(s, profile_velocity)));
    if (!errors_.check(bus.write(id, xm430::kAddrProfileVelocity, 4, pv, kWriteTimeoutUs), BusOp::kConfigure, id))
        return false;
    // Bus Watchdog off while torque is off (0 also clears a trip); armed at torque-on.
    if (!errors_.check(bus.write(id, xm430::kAddrBusWatchdog, 1, &zero, kWriteTimeoutUs), BusOp::kConfigure, id))
        return false;
    s.watchdog = kWdOff;
    uint8_t hw = 0;
    if (!errors_.check(bus.read(id, xm430::kAddrHardwareError, 1, &hw, &err, kWriteTimeoutUs), BusOp::kConfigure, id))
        return false;
    s.hw_error = hw;
    s.hw_read_due = false;
    s.hw_age = 0;
    s.miss = 0;
    s.usable = true;
    return true;
}

uint8_t ServoSupervisor::scan(hal::ServoBus& bus, uint32_t profile_velocity, uint8_t max_servos) {
    const int first = scan_next_;
    for (int k = 0; k < kNumJoints && max_servos > 0; ++k) {
        const int j = (first + k) % kNumJoints;
        Servo& s = servo_[j];
        if (s.usable) continue;
        --max_servos;
        scan_next_ = static_cast<uint8_t>((j + 1) % kNumJoints);
        uint16_t model = 0;
        // A servo that is not there is the normal case here (battery off): a
        // timeout is not an error; a garbled reply is.
        const hal::Status st = bus.ping(s.id, &model, kPingTimeoutUs);
        if (st != hal::Status::kTimeout) errors_.check(st, BusOp::kPing, s.id);
        if (st != hal::Status::kOk) continue;
        s.model = model;
        if (model != xm430::kModelNumber) continue;  // not the servo this table is for: never driven
        configure(bus, s, profile_velocity);
    }
    return usable_mask();
}

void ServoSupervisor::decode(Servo& s, int j, const uint8_t* b, uint8_t status_error, ServoSample& out) {
    s.miss = 0;
    out.ok_mask |= bit(j);
    out.angle_rad[j] = units::ticks_to_rad(le32(b + xm430::kOffPosition));
    out.current_a[j] = units::current_to_amp(static_cast<int16_t>(le16(b + xm430::kOffCurrent)));
    out.velocity_rad_s[j] = units::velocity_to_rad_s(le32(b + xm430::kOffVelocity));
    s.voltage_v = units::voltage_to_volt(le16(b + xm430::kOffVoltage));
    s.temperature_c = static_cast<float>(b[xm430::kOffTemperature]);
    out.voltage_v[j] = s.voltage_v;
    out.temperature_c[j] = s.temperature_c;
    if (out.bus_voltage_v == 0.0f) out.bus_voltage_v = s.voltage_v;
    if (status_error & xm430::kStatusAlert) {
        if (s.hw_error == 0 || s.hw_age >= kHwRecheckTicks) s.hw_read_due = true;  // what is it?
    } else {
        s.hw_error = 0;  // the alert clears with the error
        s.hw_read_due = false;
    }
}

void ServoSupervisor::read(hal::ServoBus& bus, ServoSample& out) {
    out.ok_mask = 0;
    const uint8_t usable = usable_mask();
    // The sync read leaves out servos that missed last cycle (it would stop
    // at them): those are read one by one below.
    uint8_t synced = 0;
    for (int j = 0; j < kNumJoints; ++j)
        if ((usable & bit(j)) && servo_[j].miss == 0) synced |= bit(j);
    uint8_t ids[kNumJoints];
    const uint8_t n = ids_of(synced, ids);
    uint8_t data[kNumJoints * xm430::kPresentBlockLen] = {};
    uint8_t errs[kNumJoints] = {};
    uint8_t answered = 0;
    if (n > 0)
        errors_.check(bus.sync_read(ids, n, xm430::kAddrPresentBlock, xm430::kPresentBlockLen, data, errs, &answered,
                                    kReadTimeoutUs),
                      BusOp::kSyncRead, 0xFE);
    uint8_t i = 0;
    bool timed_out_once = false;  // the first silent servo of the sync read has had its wait
    for (int j = 0; j < kNumJoints; ++j) {
        Servo& s = servo_[j];
        if (s.hw_age < 0xFFFFu) ++s.hw_age;
        if (!(usable & bit(j))) continue;
        bool read_alone = true;
        if (synced & bit(j)) {
            const uint8_t k = i++;
            if (answered & bit(k)) {
                decode(s, j, data + k * xm430::kPresentBlockLen, errs[k], out);
                continue;
            }
            read_alone = timed_out_once;
            timed_out_once = true;
        }
        // Fallback: the ones after it alone, so that a missing servo hides only itself.
        uint8_t block[xm430::kPresentBlockLen] = {};
        uint8_t err = 0;
        if (read_alone && errors_.check(bus.read(s.id, xm430::kAddrPresentBlock, xm430::kPresentBlockLen, block,
                                                 &err, kReadTimeoutUs),
                                        BusOp::kRead, s.id)) {
            decode(s, j, block, err, out);
        } else if (++s.miss >= kMissTicks) {
            lost(s);
        }
    }
    out.hw_error_mask = 0;
    out.voltage_alert_mask = 0;
    out.unusable_mask = static_cast<uint8_t>(~usable_mask() & kAllJoints);
    for (int j = 0; j < kNumJoints; ++j) {
        const Servo& s = servo_[j];
        if (s.hw_error & s.shutdown) out.hw_error_mask |= bit(j);  // in shutdown: torque off until REBOOT
        if (s.torque_on && s.watchdog == kWdTripped) out.hw_error_mask |= bit(j);
        if (s.reset_seen) out.hw_error_mask |= bit(j);
        // The supply, from Present Input Voltage (the servo alerts only if its Shutdown selects it).
        const bool supply_out = s.usable && s.voltage_v > 0.0f &&
                                (s.voltage_v < xm430::kRatedMinV || s.voltage_v > xm430::kRatedMaxV);
        if (supply_out || (s.hw_error & xm430::kHwInputVoltage & static_cast<uint8_t>(~s.shutdown)))
            out.voltage_alert_mask |= bit(j);
    }
}

void ServoSupervisor::check_one(hal::ServoBus& bus) {
    const int first = check_next_;
    for (int k = 0; k < kNumJoints; ++k) {
        const int j = (first + k) % kNumJoints;
        Servo& s = servo_[j];
        if (!s.usable || s.miss > 0) continue;  // a servo that just missed would only cost a timeout
        check_next_ = static_cast<uint8_t>((j + 1) % kNumJoints);
        uint8_t v = 0, err = 0;
        if (s.hw_read_due) {
            if (errors_.check(bus.read(s.id, xm430::kAddrHardwareError, 1, &v, &err, kReadTimeoutUs), BusOp::kRead,
                              s.id)) {
                s.hw_error = v;
                s.hw_read_due = false;
                s.hw_age = 0;
            }
        } else if (errors_.check(bus.read(s.id, xm430::kAddrBusWatchdog, 1, &v, &err, kReadTimeoutUs), BusOp::kRead,
                                 s.id)) {
            if (s.torque_on && v == 0) {
                // Armed at torque-on, 0 now: the servo reset (RAM at its defaults, torque
                // off), or the arming sync write was lost. Torque Enable tells which.
                uint8_t torque = 0;
                if (!errors_.check(bus.read(s.id, xm430::kAddrTorqueEnable, 1, &torque, &err, kReadTimeoutUs),
                                   BusOp::kRead, s.id))
                    return;
                if (torque == 0) {
                    s.reset_seen = true;
                    lost(s);  // configured again by the scan once torque is off
                } else {
                    sync_write1(bus, bit(j), xm430::kAddrBusWatchdog, kBusWatchdog20ms, BusOp::kTorqueOn);
                }
                return;
            }
            const uint8_t w = v == xm430::kBusWatchdogTripped ? kWdTripped : (v == 0 ? kWdOff : kWdArmed);
            if (s.torque_on || s.watchdog != kWdTripped) s.watchdog = w;  // a trip stays reported until torque-on
        }
        return;
    }
}

void ServoSupervisor::sync_write1(hal::ServoBus& bus, uint8_t mask, uint16_t addr, uint8_t value, BusOp op) {
    uint8_t ids[kNumJoints];
    const uint8_t n = ids_of(mask, ids);
    if (n == 0) return;
    uint8_t data[kNumJoints];
    for (uint8_t i = 0; i < n; ++i) data[i] = value;
    errors_.check(bus.sync_write(ids, n, addr, 1, data), op, 0xFE);
}

void ServoSupervisor::sync_write4(hal::ServoBus& bus, uint8_t mask, uint16_t addr, const int32_t* values, BusOp op) {
    uint8_t ids[kNumJoints];
    uint8_t data[kNumJoints * 4];
    uint8_t n = 0;
    for (int j = 0; j < kNumJoints; ++j)
        if (mask & bit(j)) {
            ids[n] = servo_[j].id;
            put32(data + 4 * n, values[j]);
            ++n;
        }
    if (n > 0) errors_.check(bus.sync_write(ids, n, addr, 4, data), op, 0xFE);
}

void ServoSupervisor::actuate(hal::ServoBus& bus, uint8_t before, uint8_t after,
                              const float goal_servo_rad[kNumJoints], uint32_t profile_velocity) {
    const uint8_t off = static_cast<uint8_t>(before & ~after);
    // Torque-on, Profile Velocity and goals go to usable servos only: one not configured (or
    // lost, or rebooted and not configured again) never gets them, whatever the tick asked
    // (the Robot makes that a servo error in the same tick). Torque-off goes to every joint.
    const uint8_t usable = usable_mask();
    after = static_cast<uint8_t>(after & usable);
    const uint8_t on = static_cast<uint8_t>(after & ~before);
    // 1. Torque off, first and short: one sync write (no reply to wait for),
    //    sent again on the next cycles in case a packet was lost.
    if (off) {
        off_pending_ |= off;
        off_repeats_ = kTorqueOffRepeats;
    }
    off_pending_ &= static_cast<uint8_t>(~after);
    if (off_pending_ && off_repeats_ > 0) {
        sync_write1(bus, off_pending_, xm430::kAddrTorqueEnable, 0, BusOp::kTorqueOff);
        sync_write1(bus, off_pending_, xm430::kAddrBusWatchdog, 0, BusOp::kTorqueOff);  // idle: no goals
        for (int j = 0; j < kNumJoints; ++j)
            if (off_pending_ & bit(j)) {
                servo_[j].torque_on = false;
                if (servo_[j].watchdog != kWdTripped) servo_[j].watchdog = kWdOff;  // a trip stays reported
            }
        if (--off_repeats_ == 0) off_pending_ = 0;
    }
    int32_t ticks[kNumJoints];
    for (int j = 0; j < kNumJoints; ++j) ticks[j] = units::rad_to_ticks(goal_servo_rad[j]);
    // 2. Torque-on preparation: clear a Bus Watchdog trip (goals are refused
    //    while tripped) and rewrite Profile Velocity (a trip zeroes it).
    const bool pv_changed = after && profile_velocity != profile_written_;
    if (on) sync_write1(bus, on, xm430::kAddrBusWatchdog, 0, BusOp::kTorqueOn);
    if (on || pv_changed) {
        int32_t pv[kNumJoints];
        for (int j = 0; j < kNumJoints; ++j) pv[j] = static_cast<int32_t>(capped_pv(servo_[j], profile_velocity));
        sync_write4(bus, pv_changed ? after : on, xm430::kAddrProfileVelocity, pv, BusOp::kTorqueOn);
        profile_written_ = profile_velocity;
    }
    // 3. Goals (a servo turning on holds the goal it is given now: the present pose).
    if (after) sync_write4(bus, after, xm430::kAddrGoalPosition, ticks, BusOp::kWriteGoals);
    // 4. Torque on, then arm the Bus Watchdog.
    if (on) {
        sync_write1(bus, on, xm430::kAddrTorqueEnable, 1, BusOp::kTorqueOn);
        sync_write1(bus, on, xm430::kAddrBusWatchdog, kBusWatchdog20ms, BusOp::kTorqueOn);
        for (int j = 0; j < kNumJoints; ++j)
            if (on & bit(j)) {
                servo_[j].torque_on = true;
                servo_[j].watchdog = kWdArmed;  // read back by check_one
            }
    }
}

uint8_t ServoSupervisor::reboot_shutdown(hal::ServoBus& bus) {
    uint8_t rebooted = 0;
    for (int j = 0; j < kNumJoints; ++j) {
        Servo& s = servo_[j];
        s.reset_seen = false;  // it has reset already: the scan configured it again
        if (!(s.hw_error & s.shutdown)) continue;  // a watchdog trip clears without one
        if (errors_.check(bus.reboot(s.id, kRebootTimeoutUs), BusOp::kReboot, s.id)) {
            rebooted |= bit(j);
            lost(s);  // back at its RAM defaults: the scan configures it again
            s.hw_error = 0;
        }
    }
    return rebooted;
}

// A host's register access, with torque off (the main loop's supervise()). The
// Robot has checked the item and the value (xm430::kWritable); here the servo's
// own Torque Enable is read first and a write is not sent while it is 1. A
// written servo is configured again by the scan: its EEPROM may now differ from
// what configure read (Velocity Limit, Shutdown).
void ServoSupervisor::access(hal::ServoBus& bus, const ServoRequest& q, ServoAccessResult& r) {
    static_assert(static_cast<uint8_t>(hal::Status::kTimeout) == kServoResultTimeout &&
                      static_cast<uint8_t>(hal::Status::kBadReply) == kServoResultBadReply &&
                      static_cast<uint8_t>(hal::Status::kTxFailed) == kServoResultTxFailed &&
                      static_cast<uint8_t>(hal::Status::kRefused) == kServoResultRefused,
                  "enum ServoResult follows hal::Status");
    r = ServoAccessResult{};
    if (q.joint >= kNumJoints || (q.size != 1 && q.size != 2 && q.size != 4) ||
        q.addr + q.size > xm430::kServoAccessEnd) {
        r.result = kServoResultRefused;
        return;
    }
    Servo& s = servo_[q.joint];
    uint8_t data[4] = {};
    hal::Status st = hal::Status::kOk;
    if (q.msg_id == kMsgServoWrite) {
        const xm430::WritableItem* it = xm430::writable_item(q.addr);
        if (it == nullptr || it->size != q.size || !xm430::write_value_ok(*it, q.value)) {
            r.result = kServoResultRefused;  // the Robot refused it already: never sent
            return;
        }
        uint8_t torque = 0;
        st = bus.read(s.id, xm430::kAddrTorqueEnable, 1, &torque, &r.servo_error, kWriteTimeoutUs);
        if (st == hal::Status::kOk && torque != 0) {
            r.result = kServoResultTorqueOn;
            return;
        }
        if (st == hal::Status::kOk) {
            put32(data, static_cast<int32_t>(q.value));
            st = bus.write(s.id, q.addr, q.size, data, kWriteTimeoutUs);
            if (s.usable) lost(s);
        }
    }
    if (st == hal::Status::kOk) {
        data[0] = data[1] = data[2] = data[3] = 0;
        st = bus.read(s.id, q.addr, q.size, data, &r.servo_error, kWriteTimeoutUs);
    }
    errors_.check(st, BusOp::kHostAccess, s.id);
    r.result = static_cast<uint8_t>(st);
    if (st == hal::Status::kOk) r.value = static_cast<uint32_t>(le32(data));
}

void ServoSupervisor::report(ServoReport& r) const {
    for (int j = 0; j < kNumJoints; ++j) {
        const Servo& s = servo_[j];
        r.model[j] = s.model;
        r.voltage_v[j] = s.voltage_v;
        r.temperature_c[j] = s.temperature_c;
        r.hw_error[j] = s.hw_error;
        r.watchdog[j] = s.watchdog;
    }
    r.bus_errors = errors_.total;
}

}  // namespace pengu
