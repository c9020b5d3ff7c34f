// The host link behind pengu::hal::Transport: native USB CDC (SerialUSB),
// and the board's microsecond clock behind pengu::hal::Clock.
#pragma once
#include <Arduino.h>

#include "pengu/hal/clock.h"
#include "pengu/hal/transport.h"

namespace pengu {
namespace arduino {

class UsbLink : public hal::Transport {
public:
    static constexpr size_t kMaxBytesPerCycle = 256;  // 4 USB packets: 25.6 kB/s at 100 Hz

    size_t read(uint8_t* buf, size_t cap) override {
        size_t n = 0;
        while (n < cap && SerialUSB.available() > 0) {
            const int c = SerialUSB.read();
            if (c < 0) break;
            buf[n++] = static_cast<uint8_t>(c);
        }
        return n;
    }
    // Never waits long for the host. No host with the port open (DTR low):
    // the bytes are dropped (nobody would read them). Otherwise a chunk of at
    // most one USB packet goes out only into an empty IN bank: on this core
    // availableForWrite() always returns 63 (CDC.cpp), and SerialUSB.write()
    // busy-waits up to 70 ms (USBCore.cpp, TX_TIMEOUT_MS) for the previous
    // packet while the bank is still full, which four chunks in a cycle would
    // make longer than the servos' 100 ms Bus Watchdog. A reading host takes
    // a packet within tens of microseconds (full speed, bulk), so the bank is
    // waited for, kBankWaitUs per cycle at most in all; a host that does not
    // read costs that once per cycle. What is not taken stays in the Robot's
    // buffer for the next cycle (telemetry first gives way).
    static constexpr uint32_t kBankWaitUs = 500;

    size_t write(const uint8_t* data, size_t n) override {
        if (!SerialUSB.dtr()) return n;
        size_t sent = 0;
        const uint32_t t0 = static_cast<uint32_t>(::micros());
        while (sent < n && sent < kMaxBytesPerCycle) {
            while (in_bank_full())  // the host has not taken the last packet yet
                if (static_cast<uint32_t>(::micros()) - t0 >= kBankWaitUs) return sent;
            const int room = SerialUSB.availableForWrite();
            if (room <= 0) break;
            const size_t chunk = n - sent < static_cast<size_t>(room) ? n - sent : static_cast<size_t>(room);
            const size_t w = SerialUSB.write(data + sent, chunk);
            if (w == 0 || w > chunk) break;
            sent += w;
        }
        return sent;
    }

private:
    // The CDC data IN endpoint: CDC is the only USB module, so it plugs first
    // (PluggableUSB's lastEp starts at 1: ACM 1, data OUT 2, data IN 3 =
    // CDC_ENDPOINT_IN). BK1RDY: the bank holds a packet the host has not read
    // (SAMD21 datasheet, USB EPSTATUS; SAMD21_USBDevice.h epBank1IsReady).
    static constexpr uint8_t kCdcEndpointIn = 3;
    static bool in_bank_full() { return USB->DEVICE.DeviceEndpoint[kCdcEndpointIn].EPSTATUS.bit.BK1RDY != 0; }
};

class ArduinoClock : public hal::Clock {
public:
    uint32_t micros() override { return static_cast<uint32_t>(::micros()); }
};

}  // namespace arduino
}  // namespace pengu
