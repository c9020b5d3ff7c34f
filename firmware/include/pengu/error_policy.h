// The core's one error policy for HAL return codes, chosen at build time.
//
// Every HAL call the core makes returns a code, and every failed one goes
// through ErrorLog::note(): it is counted by operation (info.bus_errors,
// pengu._shim) and the caller takes that operation's safe path (a read that
// failed is a miss for the servo; a torque-off that failed is sent again
// next cycle; a configure that failed leaves the servo "not found", so
// torque never goes on). No failure is ever ignored or retried in a loop.
//
// PENGU_ERROR_POLICY_TRAP=1 (bring-up builds under a debugger) traps at the
// first failure instead, so that it can be inspected where it happened.
// The default (the board, SITL, the tests) is the counting policy.
#pragma once
#include <cstdint>

#include "pengu/hal/servo_bus.h"

#ifndef PENGU_ERROR_POLICY_TRAP
#define PENGU_ERROR_POLICY_TRAP 0
#endif

namespace pengu {

// What failed (the index of ErrorLog::count).
enum class BusOp : uint8_t {
    kPing, kConfigure, kTorqueOff, kTorqueOn, kSyncRead, kRead, kWriteGoals, kReboot,
    kHostAccess,  // a host's servo_read / servo_write
    kCount
};

struct ErrorLog {
    uint16_t count[static_cast<int>(BusOp::kCount)] = {};
    uint16_t total = 0;
    BusOp last_op = BusOp::kPing;
    uint8_t last_id = 0;
    hal::Status last_status = hal::Status::kOk;

    // Returns true when s is kOk; otherwise records it (saturating counts).
    bool check(hal::Status s, BusOp op, uint8_t id) {
        if (s == hal::Status::kOk) return true;
#if PENGU_ERROR_POLICY_TRAP
        __builtin_trap();
#endif
        uint16_t& c = count[static_cast<int>(op)];
        if (c < 0xFFFFu) ++c;
        if (total < 0xFFFFu) ++total;
        last_op = op;
        last_id = id;
        last_status = s;
        return false;
    }
};

}  // namespace pengu
