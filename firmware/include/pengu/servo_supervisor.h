// Servo supervision: what the core knows about each XM430 on the bus and
// every bus transaction of the main loop, behind hal::ServoBus.
//
// - Presence and model: ping; a servo is usable once it answered with the
//   XM430-W350's model number and was configured (torque off; Firmware
//   Version, Velocity Limit and Shutdown read; Return Delay Time, Drive Mode,
//   position mode, Profile Velocity, Bus Watchdog off written, each write's
//   status checked). Profile Velocity is never written above the servo's
//   Velocity Limit: older servo firmware refuses that write (e-Manual, older
//   X-series text), newer firmware takes it but moves no faster than the
//   limit, so the capped value behaves the same under both rules (`pengu
//   servo check --fix` raises the limit to what the gait needs). Servos not yet
//   usable are pinged again while torque is off (one per cycle: servos
//   powered after the board, or back after a brown-out or a reboot).
// - Each cycle: one sync read of the present block from the usable servos;
//   those that did not answer (Dynamixel2Arduino's sync read stops at the
//   first missing one) are read one by one, so one missing servo does not
//   blind the joints after it. kMissTicks unanswered cycles: not usable.
// - Alerts: a status packet with the alert bit makes it read Hardware Error
//   Status (addr 70). A bit the servo's own Shutdown (addr 63, read at
//   configure) selects is a shutdown (torque off until REBOOT): a servo error
//   (hw_error_mask); clear_fault reboots servos in shutdown. The supply is
//   checked here from Present Input Voltage against xm430::kRatedMinV/MaxV
//   (a warning, voltage_alert_mask): the factory Shutdown does not select
//   Input Voltage, so the servo raises nothing for it.
// - A servo that resets while torque is on (a brown-out) comes back with
//   torque off and its Bus Watchdog 0: check_one sees that and it is a servo
//   error until clear_fault (the scan configures it again meanwhile).
// - Bus Watchdog (addr 98, 1 byte, 20 ms/unit): 0 while torque is off, armed
//   at torque-on; one servo per cycle is read back, and a trip (0xFF) with
//   torque on is a servo error. Torque-on clears a trip and rewrites Profile
//   Velocity (a trip zeroes it) before the goals, then turns torque on.
// - Actuators: torque off first, as a sync write (no reply to wait for),
//   repeated on the next cycles; goals as one sync write. Torque-on, Profile
//   Velocity and goals go to usable servos only; read() reports the others in
//   ServoSample::unusable_mask, which the Robot takes as a servo error in the
//   same tick (torque on never waits kMissTicks for a servo that is not there).
// Every call has a timeout budget (the constants below) and its return code
// goes through the error policy (pengu/error_policy.h).
#pragma once
#include <cstdint>

#include "pengu/config.h"
#include "pengu/error_policy.h"
#include "pengu/hal/servo_bus.h"
#include "pengu/samples.h"

namespace pengu {

class ServoSupervisor {
public:
    static constexpr uint8_t kMissTicks = 5;              // unanswered cycles before "not usable"
    static constexpr uint32_t kPingTimeoutUs = 2000;      // budget of one ping
    static constexpr uint32_t kWriteTimeoutUs = 2000;     // one configure write (torque off)
    static constexpr uint32_t kReadTimeoutUs = 1000;      // one status packet in the loop
    static constexpr uint32_t kRebootTimeoutUs = 2000;
    static constexpr uint8_t kReturnDelay2us = 10;        // Return Delay Time: 20 us (factory 500 us), as `pengu servo set-return-delay`
    static constexpr uint8_t kBusWatchdog20ms = 5;        // 100 ms without a goal write stops the servo
    static constexpr uint16_t kHwRecheckTicks = kControlRateHz;  // a standing alert is read again once a second
    static constexpr uint8_t kTorqueOffRepeats = 3;       // torque-off sync writes sent again on the next cycles

    ServoSupervisor();

    // A new id map (Joint order): every servo unknown again.
    void set_ids(const uint8_t ids[kNumJoints]);
    // Ping and configure servos that are not usable, at most max_servos of
    // them (boot: all; the loop: one per cycle). Only call with torque off.
    // Returns the mask of usable joints.
    uint8_t scan(hal::ServoBus& bus, uint32_t profile_velocity, uint8_t max_servos);
    // The cycle's reads: present values of the usable servos (+ fallbacks).
    void read(hal::ServoBus& bus, ServoSample& out);
    // One servo per cycle: Hardware Error Status when an alert asks for it,
    // else the Bus Watchdog.
    void check_one(hal::ServoBus& bus);
    // Torque changes and goals, in the safe order (see above).
    void actuate(hal::ServoBus& bus, uint8_t torque_before, uint8_t torque_after,
                 const float goal_servo_rad[kNumJoints], uint32_t profile_velocity);
    // clear_fault: REBOOT every servo in shutdown; the scan configures it again.
    uint8_t reboot_shutdown(hal::ServoBus& bus);
    // A host's servo_read / servo_write (torque off only; see servo_supervisor.cpp).
    void access(hal::ServoBus& bus, const ServoRequest& q, ServoAccessResult& r);

    uint8_t usable_mask() const;
    // What configure read from a servo (0 before): Firmware Version, Velocity Limit, Shutdown.
    uint8_t firmware_version(int joint) const { return servo_[joint].firmware; }
    uint32_t velocity_limit(int joint) const { return servo_[joint].velocity_limit; }
    uint8_t shutdown_bits(int joint) const { return servo_[joint].shutdown; }
    void report(ServoReport& r) const;
    const ErrorLog& errors() const { return errors_; }

private:
    struct Servo {
        uint8_t id;
        uint16_t model;        // 0 = never answered a ping
        bool usable;           // answered a ping and configured
        uint8_t miss;          // consecutive unanswered cycles
        uint8_t hw_error;      // last Hardware Error Status read
        bool hw_read_due;      // an alert asks for a read of addr 70
        uint16_t hw_age;       // cycles since that read
        uint8_t watchdog;      // enum ServoWatchdog
        bool torque_on;        // as last written
        bool reset_seen;       // it reset while torque was on: a servo error until clear_fault
        uint8_t firmware;      // Firmware Version (addr 6)
        uint8_t shutdown;      // Shutdown (addr 63): the bits that are a shutdown on this servo
        uint32_t velocity_limit;  // Velocity Limit (addr 44): Profile Velocity is capped at it
        float voltage_v, temperature_c;
    };
    bool configure(hal::ServoBus& bus, Servo& s, uint32_t profile_velocity);
    void decode(Servo& s, int j, const uint8_t* block, uint8_t status_error, ServoSample& out);
    void lost(Servo& s);
    uint8_t ids_of(uint8_t mask, uint8_t* ids) const;
    uint32_t capped_pv(const Servo& s, uint32_t profile_velocity) const;
    void sync_write1(hal::ServoBus& bus, uint8_t mask, uint16_t addr, uint8_t value, BusOp op);
    void sync_write4(hal::ServoBus& bus, uint8_t mask, uint16_t addr, const int32_t* values, BusOp op);

    Servo servo_[kNumJoints];
    ErrorLog errors_;
    uint8_t scan_next_ = 0;
    uint8_t check_next_ = 0;
    uint8_t off_pending_ = 0;   // joints whose torque-off is sent again
    uint8_t off_repeats_ = 0;
    uint32_t profile_written_ = 0;
};

}  // namespace pengu
