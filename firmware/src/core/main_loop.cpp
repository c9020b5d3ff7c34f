#include "pengu/main_loop.h"

#include "pengu/units.h"

namespace pengu {

uint32_t MainLoop::profile_velocity() const {
    return units::rad_s_to_profile_velocity(robot_.controller().limits().vel_limit_rad_s);
}

uint8_t MainLoop::boot() {
    // First: nothing below may hang the board for ever (the IMU start's wait is unbounded).
    const bool after_hang = hal_.watchdog.caused_last_reset();
    hal_.watchdog.arm(kMcuWatchdogImuStartMs);
    servos_.set_ids(robot_.calibration().servo_ids);
    calib_seen_ = robot_.calibration_generation();
    const uint8_t found = servos_.scan(hal_.bus, profile_velocity(), kNumJoints);
    hal_.watchdog.feed();
    // After a watchdog reset the IMU is started later, from the loop (torque off), so the host
    // can connect and see it missing.
    imu_ok_ = !after_hang && hal_.imu.begin();
    hal_.watchdog.feed();
    uint8_t cal[4] = {0, 0, 0, 0};
    hal_.imu.calibration(cal);
    robot_.set_boot_info(found, imu_ok_, cal);
    ServoReport r{};
    servos_.report(r);
    robot_.set_servo_report(found, r);
    hal_.watchdog.arm(kMcuWatchdogMs);
    hal_.watchdog.feed();
    return found;
}

// Every byte the host sent, up to kMaxRxChunks reads, is parsed in this
// cycle (Robot::receive takes them all): an estop runs in the tick that
// read it, whatever waits in front of it or on the output side.
void MainLoop::take_host_bytes() {
    for (int k = 0; k < kMaxRxChunks; ++k) {
        const size_t n = hal_.link.read(rx_buf_, sizeof rx_buf_);
        if (n == 0) return;
        robot_.receive(rx_buf_, n);
    }
}

void MainLoop::read_imu(ImuSample& imu) {
    imu = ImuSample{};
    imu.ok = hal_.imu.read(imu);
    if (imu.ok) {
        imu_ok_ = true;
        imu_bad_ = 0;
    } else if (imu_bad_ < kImuLostTicks && ++imu_bad_ >= kImuLostTicks) {
        imu_ok_ = false;
        imu_wait_ = 0;
    }
}

// Supervision that may take a few ms, only where it is safe.
void MainLoop::supervise(uint8_t torque_after) {
    if (robot_.fault_cleared()) servos_.reboot_shutdown(hal_.bus);
    if (torque_after == 0) {
        if (cycles_ % kScanPeriodTicks == 0) servos_.scan(hal_.bus, profile_velocity(), 1);
        if (!imu_ok_ && ++imu_wait_ >= kImuRetryTicks) {
            imu_wait_ = 0;
            if (imu_retries_ < 0xFFFFu) ++imu_retries_;
            hal_.watchdog.arm(kMcuWatchdogImuStartMs);  // a restart takes ~0.9 s
            hal_.watchdog.feed();
            if (hal_.imu.recover_bus()) {
                imu_ok_ = true;
                imu_bad_ = 0;
            }
            hal_.watchdog.arm(kMcuWatchdogMs);
            hal_.watchdog.feed();
        }
    }
    // A host's servo register access (the tick acked it in IDLE or FAULT): run with
    // torque off, else answered TORQUE_ON without touching the bus.
    ServoRequest q;
    if (robot_.servo_request(&q)) {
        ServoAccessResult res{};
        if (torque_after == 0)
            servos_.access(hal_.bus, q, res);
        else
            res.result = kServoResultTorqueOn;
        robot_.servo_request_done(res);
    }
    servos_.check_one(hal_.bus);
}

uint32_t MainLoop::cycle() {
    hal_.watchdog.feed();
    ++cycles_;
    // A new servo id map (set_calibration, IDLE only): supervision starts over.
    if (robot_.calibration_generation() != calib_seen_) {
        calib_seen_ = robot_.calibration_generation();
        servos_.set_ids(robot_.calibration().servo_ids);
    }
    take_host_bytes();
    // Sensors.
    ServoSample s{};
    servos_.read(hal_.bus, s);
    ImuSample imu;
    read_imu(imu);
    // Tick.
    const uint8_t before = robot_.torque_mask();
    const uint32_t now = hal_.clock.micros();
    robot_.tick(now, imu, s);
    const uint8_t after = robot_.torque_mask();
    // Actuators: torque off first, goals, torque on.
    servos_.actuate(hal_.bus, before, after, robot_.goal_servo_rad(), profile_velocity());
    supervise(after);
    // What info reports.
    ServoReport r{};
    servos_.report(r);
    robot_.set_servo_report(servos_.usable_mask(), r);
    robot_.set_imu_status(imu_ok_, imu_retries_);
    if (robot_.tick_count() % kControlRateHz == 0) {  // the BNO055's calibration levels, once a second
        uint8_t cal[4];
        if (hal_.imu.calibration(cal)) robot_.set_imu_calibration(cal);
    }
    // Host bytes out (the transport never blocks: what it does not take waits).
    if (robot_.tx_size() > 0) robot_.tx_consume(hal_.link.write(robot_.tx_data(), robot_.tx_size()));
    return now;
}

}  // namespace pengu
