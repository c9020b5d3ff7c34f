// The main loop the board runs (firmware/src/arduino/main.cpp) and the host
// tests run over fake or emulated HAL parts: boot, then one cycle per
// control period. The only core code that reads hal::Clock.
//
// One cycle, in order (each bus/I2C call with its timeout budget; see
// firmware/README.md for the worst-case tick):
//   feed the MCU watchdog; a new servo id map -> supervision starts over;
//   host bytes in (up to kMaxRxChunks reads, all parsed at once: no output holds up an estop); one sync read
//   (+ fallback reads); the IMU; the tick; torque off first, goals, torque on;
//   clear_fault -> reboot servos in shutdown; with torque off: look for a
//   missing servo (one per kScanPeriodTicks) and retry a missing IMU; a host's
//   servo register access (servo_read / servo_write, torque off only); one
//   servo's watchdog / hardware-error check; host bytes out.
#pragma once
#include <cstddef>
#include <cstdint>

#include "pengu/hal/clock.h"
#include "pengu/hal/imu.h"
#include "pengu/hal/servo_bus.h"
#include "pengu/hal/transport.h"
#include "pengu/hal/watchdog.h"
#include "pengu/robot.h"
#include "pengu/servo_supervisor.h"

namespace pengu {

// The hardware one main loop runs on.
struct Hal {
    hal::Clock& clock;
    hal::Transport& link;
    hal::ServoBus& bus;
    hal::Imu& imu;
    hal::Watchdog& watchdog;
};

class MainLoop {
public:
    static constexpr uint32_t kMcuWatchdogMs = 1000;  // > the longest legitimate cycle other than an IMU start
    // An IMU start (Adafruit_BNO055::begin + setExtCrystalUse, ~0.9 s with a chip that answers;
    // its wait for the chip id after the reset has no bound): boot and each restart run under
    // this window, so a good start has 4x margin and a hung one resets the board.
    static constexpr uint32_t kMcuWatchdogImuStartMs = 4000;
    static constexpr uint16_t kScanPeriodTicks = 10;  // a missing servo is pinged every 0.1 s (one at a time)
    static constexpr uint16_t kImuRetryTicks = 200;   // a missing IMU is started again every 2 s (torque off)
    static constexpr uint8_t kImuLostTicks = 10;      // bad samples in a row: the IMU is missing
    // Host bytes per cycle: 14 x 64 = 896 B at most (~125 commands), all parsed in the cycle. The
    // parse costs ~130 Cortex-M0 instructions a byte (tests/firmware/test_tick_cost.py measures a
    // burst cycle), so 896 B keeps even that cycle inside the period at CPI 2 with the bus and
    // the IMU. More waits for the next cycle (and is parsed there, whatever the output side does).
    static constexpr int kMaxRxChunks = 14;

    MainLoop(Robot& robot, Hal& hal) : robot_(robot), hal_(hal) {}

    // Arm the MCU watchdog, find and configure every servo of the id map,
    // start the IMU (not after a watchdog reset: a hung start would loop),
    // report both in info, then the cycle's watchdog window.
    uint8_t boot();
    // One control period. Returns the tick's time (hal.clock).
    uint32_t cycle();

    const ServoSupervisor& servos() const { return servos_; }
    bool imu_ok() const { return imu_ok_; }
    uint16_t imu_retries() const { return imu_retries_; }

private:
    uint32_t profile_velocity() const;
    void take_host_bytes();
    void read_imu(ImuSample& imu);
    void supervise(uint8_t torque_after);

    Robot& robot_;
    Hal& hal_;
    ServoSupervisor servos_;
    uint32_t calib_seen_ = 0;
    uint8_t rx_buf_[64] = {};
    bool imu_ok_ = false;
    uint8_t imu_bad_ = 0;
    uint16_t imu_retries_ = 0;
    uint16_t imu_wait_ = 0;
    uint32_t cycles_ = 0;
};

}  // namespace pengu
