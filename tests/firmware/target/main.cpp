// Minimal target main for the size/heap check: the board's main loop
// (pengu::MainLoop, Robot, servo supervision) over fake HAL parts.
#include "pengu/main_loop.h"
#include "pengu/xm430.h"

namespace {
struct FakeClock : pengu::hal::Clock {
    uint32_t t = 0;
    uint32_t micros() override { return t += 10000; }
};
struct FakeLink : pengu::hal::Transport {
    volatile uint8_t sink = 0;
    size_t read(uint8_t* buf, size_t cap) override {
        if (cap == 0) return 0;
        buf[0] = 0;
        return 1;
    }
    size_t write(const uint8_t* data, size_t n) override {
        for (size_t i = 0; i < n; ++i) sink = data[i];
        return n;
    }
};
// Every servo answers with zeros (an XM430-W350 to the ping).
struct FakeBus : pengu::hal::ServoBus {
    volatile uint8_t sink = 0;
    pengu::hal::Status ping(uint8_t, uint16_t* model, uint32_t) override {
        *model = pengu::xm430::kModelNumber;
        return pengu::hal::Status::kOk;
    }
    pengu::hal::Status read(uint8_t, uint16_t, uint8_t len, uint8_t* data, uint8_t* err, uint32_t) override {
        for (uint8_t i = 0; i < len; ++i) data[i] = 0;
        *err = 0;
        return pengu::hal::Status::kOk;
    }
    pengu::hal::Status write(uint8_t, uint16_t, uint8_t len, const uint8_t* data, uint32_t) override {
        for (uint8_t i = 0; i < len; ++i) sink = data[i];
        return pengu::hal::Status::kOk;
    }
    pengu::hal::Status sync_read(const uint8_t*, uint8_t n, uint16_t, uint8_t len, uint8_t* data, uint8_t* errs,
                                 uint8_t* answered, uint32_t) override {
        for (int i = 0; i < n * len; ++i) data[i] = 0;
        for (uint8_t i = 0; i < n; ++i) errs[i] = 0;
        *answered = static_cast<uint8_t>((1u << n) - 1u);
        return pengu::hal::Status::kOk;
    }
    pengu::hal::Status sync_write(const uint8_t*, uint8_t n, uint16_t, uint8_t len, const uint8_t* data) override {
        for (int i = 0; i < n * len; ++i) sink = data[i];
        return pengu::hal::Status::kOk;
    }
    pengu::hal::Status reboot(uint8_t, uint32_t) override { return pengu::hal::Status::kOk; }
};
struct FakeImu : pengu::hal::Imu {
    bool read(pengu::ImuSample& s) override {
        s = pengu::ImuSample{{1.0f, 0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, true};
        return true;
    }
};
struct FakeWatchdog : pengu::hal::Watchdog {};

FakeClock clock_;
FakeLink link_;
FakeBus bus_;
FakeImu imu_;
FakeWatchdog watchdog_;
pengu::Robot robot(pengu::kBoardMkrWifi1010);
pengu::Hal hal{clock_, link_, bus_, imu_, watchdog_};
pengu::MainLoop main_loop(robot, hal);
}  // namespace

extern "C" void __cxa_pure_virtual() {
    while (true) {
    }
}

int main() {
    main_loop.boot();
    for (;;) main_loop.cycle();
}
