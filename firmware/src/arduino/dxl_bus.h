// The Dynamixel bus behind pengu::hal::ServoBus, with ROBOTIS Dynamixel2Arduino
// (0.8.0): its Protocol 2.0 instructions (ping, read, write, sync read, sync
// write, reboot) with the core's timeout budgets; a single READ goes out as
// a sync read of one id, the library's only read that checks the reply's id. Everything the servos are
// told and when is the core's (pengu/servo_supervisor.h).
//
// Timeouts: the library counts whole millis() ticks, so a budget of B us is
// passed as B/1000 + 1 ms (it waits between B us and B us + 1 ms; a 1 ms
// timeout could end at once on a tick edge).
#pragma once
#include <Dynamixel2Arduino.h>

#include "pengu/config.h"
#include "pengu/hal/servo_bus.h"
#include "pengu/xm430.h"

namespace pengu {
namespace arduino {

class DxlBus : public hal::ServoBus {
public:
    static constexpr uint8_t kMaxSyncLen = xm430::kPresentBlockLen;  // the present block (Present Current .. Temperature)
    static constexpr uint8_t kMaxWriteLen = 4;

    explicit DxlBus(Dynamixel2Arduino& dxl) : dxl_(dxl) {}

    hal::Status ping(uint8_t id, uint16_t* model, uint32_t timeout_us) override;
    hal::Status read(uint8_t id, uint16_t addr, uint8_t len, uint8_t* data, uint8_t* status_error,
                     uint32_t timeout_us) override;
    hal::Status write(uint8_t id, uint16_t addr, uint8_t len, const uint8_t* data, uint32_t timeout_us) override;
    hal::Status sync_read(const uint8_t* ids, uint8_t n, uint16_t addr, uint8_t len, uint8_t* data,
                          uint8_t* status_errors, uint8_t* answered, uint32_t timeout_us) override;
    hal::Status sync_write(const uint8_t* ids, uint8_t n, uint16_t addr, uint8_t len, const uint8_t* data) override;
    hal::Status reboot(uint8_t id, uint32_t timeout_us) override;

private:
    hal::Status status_of_failure() const;
    hal::Status sync_failure() const;
    void drain_rx();

    Dynamixel2Arduino& dxl_;

    uint8_t recv_[kNumJoints][kMaxSyncLen] = {};
    DYNAMIXEL::XELInfoSyncRead_t read_xels_[kNumJoints] = {};
    DYNAMIXEL::InfoSyncReadInst_t read_ = {};

    // read(): a sync read of one id, with its own packet buffer (15 bytes + stuffing).
    uint8_t one_recv_[kMaxSyncLen] = {};
    uint8_t one_packet_[32] = {};
    DYNAMIXEL::XELInfoSyncRead_t one_xel_ = {};
    DYNAMIXEL::InfoSyncReadInst_t one_ = {};

    uint8_t send_[kNumJoints][kMaxWriteLen] = {};
    DYNAMIXEL::XELInfoSyncWrite_t write_xels_[kNumJoints] = {};
    DYNAMIXEL::InfoSyncWriteInst_t write_ = {};
};

}  // namespace arduino
}  // namespace pengu
