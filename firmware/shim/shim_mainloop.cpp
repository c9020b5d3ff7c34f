// Bindings of the core's main loop (pengu/main_loop.h) over host HAL parts:
// a Protocol 2.0 packet bus whose bytes go to a Python callable (the XM430
// emulator, pengu.servo.xm430.XM430Chain.transact_timed), an IMU read from a
// Python callable, an in-memory host link, a settable clock and a recording
// watchdog. The same boot and cycle as the board's, servo supervision
// included, so the tests and SITL run the board's supervision paths.
#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "dxl_packet.h"
#include "pengu/main_loop.h"
#include "pengu/robot.h"

namespace nb = nanobind;
using namespace nb::literals;
using namespace pengu;
namespace dxl = pengu::shim::dxl;

namespace {

constexpr double kBusBaud = 1e6;  // the firmware's bus rate

// hal::ServoBus as the board's Dynamixel2Arduino does it, in bytes: a sync
// read takes the status packets in list order and stops at the first one
// that is missing (the library's behaviour; the core then reads the others
// one by one). Python errors are kept and re-raised after the cycle (the
// core is built without exceptions).
class PacketBus final : public hal::ServoBus {
public:
    explicit PacketBus(nb::object transact) : transact_(std::move(transact)) {}

    double cycle_bus_s = 0.0;  // wire time + budgets waited for missing replies, this cycle
    uint32_t packets = 0;
    std::string error;

    hal::Status ping(uint8_t id, uint16_t* model, uint32_t timeout_us) override {
        dxl::StatusPacket st;
        const hal::Status s = one(dxl::build(id, dxl::kPing, {}), id, timeout_us, &st);
        if (s == hal::Status::kOk) {
            if (st.data.size() < 3) return hal::Status::kBadReply;
            *model = static_cast<uint16_t>(st.data[0] | (st.data[1] << 8));
        }
        return s;
    }
    hal::Status read(uint8_t id, uint16_t addr, uint8_t len, uint8_t* data, uint8_t* status_error,
                     uint32_t timeout_us) override {
        dxl::StatusPacket st;
        const hal::Status s = one(dxl::build(id, dxl::kRead, {lo(addr), hi(addr), len, 0}), id, timeout_us, &st);
        if (s != hal::Status::kOk) return s;
        if (st.data.size() != len) return hal::Status::kBadReply;
        std::memcpy(data, st.data.data(), len);
        *status_error = st.error;
        return hal::Status::kOk;
    }
    hal::Status write(uint8_t id, uint16_t addr, uint8_t len, const uint8_t* data, uint32_t timeout_us) override {
        std::vector<uint8_t> p{lo(addr), hi(addr)};
        p.insert(p.end(), data, data + len);
        dxl::StatusPacket st;
        return one(dxl::build(id, dxl::kWrite, p), id, timeout_us, &st);
    }
    hal::Status sync_read(const uint8_t* ids, uint8_t n, uint16_t addr, uint8_t len, uint8_t* data,
                          uint8_t* status_errors, uint8_t* answered, uint32_t timeout_us) override {
        *answered = 0;
        std::vector<uint8_t> p{lo(addr), hi(addr), len, 0};
        p.insert(p.end(), ids, ids + n);
        std::vector<uint8_t> reply;
        if (!exchange(dxl::build(dxl::kBroadcast, dxl::kSyncRead, p), &reply)) return hal::Status::kTxFailed;
        size_t pos = 0;
        for (uint8_t i = 0; i < n; ++i) {
            dxl::StatusPacket st;
            bool bad = false;
            if (!dxl::next_status(reply, &pos, &st, &bad) || st.id != ids[i] || st.data.size() != len) {
                cycle_bus_s += missed_s(timeout_us);  // the library waits its budget, then stops
                return bad ? hal::Status::kBadReply : hal::Status::kTimeout;
            }
            std::memcpy(data + i * len, st.data.data(), len);
            status_errors[i] = st.error;
            *answered |= static_cast<uint8_t>(1u << i);
        }
        return hal::Status::kOk;
    }
    hal::Status sync_write(const uint8_t* ids, uint8_t n, uint16_t addr, uint8_t len, const uint8_t* data) override {
        std::vector<uint8_t> p{lo(addr), hi(addr), len, 0};
        for (uint8_t i = 0; i < n; ++i) {
            p.push_back(ids[i]);
            p.insert(p.end(), data + i * len, data + (i + 1) * len);
        }
        std::vector<uint8_t> reply;
        return exchange(dxl::build(dxl::kBroadcast, dxl::kSyncWrite, p), &reply) ? hal::Status::kOk
                                                                                   : hal::Status::kTxFailed;
    }
    hal::Status reboot(uint8_t id, uint32_t timeout_us) override {
        dxl::StatusPacket st;
        return one(dxl::build(id, dxl::kReboot, {}), id, timeout_us, &st);
    }

private:
    // What the board waits for a reply that never comes: the library's whole-ms budget, at worst.
    static double missed_s(uint32_t timeout_us) { return hal::library_timeout_ms(timeout_us) * 1e-3; }
    static uint8_t lo(uint16_t v) { return static_cast<uint8_t>(v); }
    static uint8_t hi(uint16_t v) { return static_cast<uint8_t>(v >> 8); }

    bool exchange(const std::vector<uint8_t>& pkt, std::vector<uint8_t>* reply) {
        if (!error.empty()) return false;
        ++packets;
        try {
            nb::object r = transact_(nb::bytes(reinterpret_cast<const char*>(pkt.data()), pkt.size()));
            if (r.is_none()) return false;  // the instruction could not be sent (a TX failure)
            nb::bytes b;
            double t = -1.0;
            if (nb::isinstance<nb::tuple>(r)) {  // transact_timed: (bytes, seconds)
                nb::tuple tr = nb::cast<nb::tuple>(r);
                b = nb::cast<nb::bytes>(tr[0]);
                t = nb::cast<double>(tr[1]);
            } else {
                b = nb::cast<nb::bytes>(r);
            }
            const auto* d = static_cast<const uint8_t*>(b.data());
            reply->assign(d, d + b.size());
            cycle_bus_s += t >= 0.0 ? t : (pkt.size() + reply->size()) * 10.0 / kBusBaud;
            return true;
        } catch (const std::exception& e) {
            error = e.what();
            return false;
        }
    }
    hal::Status one(const std::vector<uint8_t>& pkt, uint8_t id, uint32_t timeout_us, dxl::StatusPacket* st) {
        std::vector<uint8_t> reply;
        if (!exchange(pkt, &reply)) return hal::Status::kTxFailed;
        size_t pos = 0;
        bool bad = false;
        if (!dxl::next_status(reply, &pos, st, &bad) || st->id != id) {
            cycle_bus_s += missed_s(timeout_us);
            return bad ? hal::Status::kBadReply : hal::Status::kTimeout;
        }
        if ((st->error & 0x7F) != 0) return hal::Status::kRefused;  // result fail, access, range, ...
        return hal::Status::kOk;
    }

public:
    nb::object transact_;
};

class PyImu final : public hal::Imu {
public:
    PyImu(nb::object read_fn, nb::object begin_fn) : read_(std::move(read_fn)), begin_(std::move(begin_fn)) {}
    uint32_t begins = 0;
    std::string error;
    // read_fn() -> None (no sample) or (quat[4], gyro[3]), sensor axes.
    bool read(ImuSample& out) override {
        out.ok = false;
        try {
            nb::object r = read_();
            if (r.is_none()) return false;
            nb::tuple t = nb::cast<nb::tuple>(r);
            const auto q = nb::cast<std::vector<float>>(t[0]);
            const auto g = nb::cast<std::vector<float>>(t[1]);
            if (q.size() != 4 || g.size() != 3) throw std::invalid_argument("imu_read: (quat[4], gyro[3]) or None");
            std::memcpy(out.quat, q.data(), sizeof out.quat);
            std::memcpy(out.gyro_rad_s, g.data(), sizeof out.gyro_rad_s);
            out.ok = true;
        } catch (const std::exception& e) {
            if (error.empty()) error = e.what();
        }
        return out.ok;
    }
    bool begin() override {
        ++begins;
        try {
            if (!begin_.is_none()) return nb::cast<bool>(begin_());
            return !read_().is_none();
        } catch (const std::exception& e) {
            if (error.empty()) error = e.what();
            return false;
        }
    }
    bool calibration(uint8_t out[4]) override {
        out[0] = out[1] = out[2] = out[3] = 3;
        return true;
    }

    nb::object read_, begin_;
};

struct MemLink final : hal::Transport {
    std::vector<uint8_t> in, out;
    bool host_reading = true;  // false: the host does not read (write() takes nothing, like a full USB bank)
    size_t read(uint8_t* buf, size_t cap) override {
        const size_t n = in.size() < cap ? in.size() : cap;
        std::memcpy(buf, in.data(), n);
        in.erase(in.begin(), in.begin() + static_cast<long>(n));
        return n;
    }
    size_t write(const uint8_t* d, size_t n) override {
        if (!host_reading) return 0;
        out.insert(out.end(), d, d + n);
        return n;
    }
};

struct SetClock final : hal::Clock {
    uint32_t us = 0;
    uint32_t micros() override { return us; }
};

struct RecordingWatchdog final : hal::Watchdog {
    uint32_t armed_ms = 0;
    uint32_t feeds = 0;
    bool last_reset = false;  // the test says the last reset was the watchdog's
    void arm(uint32_t ms) override { armed_ms = ms; }
    void feed() override { ++feeds; }
    bool caused_last_reset() override { return last_reset; }
};

struct PyMainLoop {
    PyMainLoop(nb::object transact, nb::object imu_read, nb::object imu_begin, uint8_t board)
        : robot(board), bus(std::move(transact)), imu(std::move(imu_read), std::move(imu_begin)),
          hal{clock, link, bus, imu, watchdog}, loop(robot, hal) {}
    Robot robot;
    PacketBus bus;
    PyImu imu;
    MemLink link;
    SetClock clock;
    RecordingWatchdog watchdog;
    Hal hal;
    MainLoop loop;
    double max_cycle_bus_s = 0.0;

    void raise_kept() {
        std::string e = bus.error.empty() ? imu.error : bus.error;
        bus.error.clear();
        imu.error.clear();
        if (!e.empty()) throw std::runtime_error("in a HAL callback: " + e);
    }
};

nb::dict servo_report(const PyMainLoop& m) {
    ServoReport r{};
    m.loop.servos().report(r);
    nb::dict d;
    d["usable_mask"] = m.loop.servos().usable_mask();
    d["model"] = std::vector<int>(r.model, r.model + kNumJoints);
    d["voltage_v"] = std::vector<float>(r.voltage_v, r.voltage_v + kNumJoints);
    d["temperature_c"] = std::vector<float>(r.temperature_c, r.temperature_c + kNumJoints);
    d["hw_error"] = std::vector<int>(r.hw_error, r.hw_error + kNumJoints);
    d["watchdog"] = std::vector<int>(r.watchdog, r.watchdog + kNumJoints);
    d["bus_errors"] = r.bus_errors;
    const ErrorLog& e = m.loop.servos().errors();
    static const char* names[] = {"ping", "configure", "torque_off", "torque_on", "sync_read", "read",
                                  "write_goals", "reboot", "host_access"};
    nb::dict by_op;
    for (int i = 0; i < static_cast<int>(BusOp::kCount); ++i) by_op[names[i]] = e.count[i];
    d["errors"] = by_op;
    return d;
}

// The Python callables a MainLoop holds usually refer back to the object
// that owns it: take part in the cyclic garbage collection.
int mainloop_traverse(PyObject* self, visitproc visit, void* arg) {
    Py_VISIT(Py_TYPE(self));
    if (!nb::inst_ready(self)) return 0;
    PyMainLoop* p = nb::inst_ptr<PyMainLoop>(self);
    Py_VISIT(p->bus.transact_.ptr());
    Py_VISIT(p->imu.read_.ptr());
    Py_VISIT(p->imu.begin_.ptr());
    return 0;
}
int mainloop_clear(PyObject* self) {
    PyMainLoop* p = nb::inst_ptr<PyMainLoop>(self);
    p->bus.transact_ = nb::object();
    p->imu.read_ = nb::object();
    p->imu.begin_ = nb::object();
    return 0;
}
PyType_Slot mainloop_slots[] = {{Py_tp_traverse, reinterpret_cast<void*>(mainloop_traverse)},
                                {Py_tp_clear, reinterpret_cast<void*>(mainloop_clear)},
                                {0, nullptr}};

}  // namespace

void bind_mainloop(nb::module_& m) {
    m.attr("MAIN_LOOP_WATCHDOG_MS") = MainLoop::kMcuWatchdogMs;
    m.attr("MAIN_LOOP_WATCHDOG_IMU_START_MS") = MainLoop::kMcuWatchdogImuStartMs;
    nb::class_<PyMainLoop>(m, "MainLoop", nb::type_slots(mainloop_slots),
                           "The board's main loop (pengu::MainLoop: boot, one cycle per period, servo "
                           "supervision) over host HAL parts. transact(packet: bytes) -> bytes or (bytes, "
                           "seconds), or None when the packet could not be sent: the Protocol 2.0 bus (e.g. "
                           "XM430Chain.transact_timed). imu_read() -> None "
                           "or (quat[4], gyro[3]) in the IMU's axes; imu_begin() -> bool (optional).")
        .def(nb::init<nb::object, nb::object, nb::object, uint8_t>(), "transact"_a, "imu_read"_a,
             "imu_begin"_a = nb::none(), "board"_a = kBoardHostSitl)
        .def("boot",
             [](PyMainLoop& p) {
                 const uint8_t found = p.loop.boot();
                 p.raise_kept();
                 return found;
             },
             "Find and configure the servos, start the IMU, arm the watchdog; returns the usable-joint mask.")
        .def("cycle",
             [](PyMainLoop& p, double t_s) {
                 const double us = std::fmod(std::floor(t_s * 1e6 + 0.5), 4294967296.0);
                 p.clock.us = static_cast<uint32_t>(us < 0 ? us + 4294967296.0 : us);
                 p.bus.cycle_bus_s = 0.0;
                 p.loop.cycle();
                 if (p.bus.cycle_bus_s > p.max_cycle_bus_s) p.max_cycle_bus_s = p.bus.cycle_bus_s;
                 p.raise_kept();
             },
             "t_s"_a, "One control period at time t_s (s).")
        .def("send",
             [](PyMainLoop& p, nb::bytes data) {
                 const auto* d = static_cast<const uint8_t*>(data.data());
                 p.link.in.insert(p.link.in.end(), d, d + data.size());
             },
             "data"_a, "Bytes from the host (read by the next cycles).")
        .def("take_tx",
             [](PyMainLoop& p) {
                 nb::bytes b(reinterpret_cast<const char*>(p.link.out.data()), p.link.out.size());
                 p.link.out.clear();
                 return b;
             },
             "Bytes the robot sent to the host.")
        .def_prop_ro("host_bytes_waiting", [](const PyMainLoop& p) { return p.link.in.size(); })
        .def_prop_rw("host_reading", [](const PyMainLoop& p) { return p.link.host_reading; },
                     [](PyMainLoop& p, bool on) { p.link.host_reading = on; },
                     "False: the host stops reading (the transport takes no byte; the robot's tx buffer fills).")
        .def_prop_ro("tx_overflows", [](const PyMainLoop& p) { return p.robot.tx_overflows(); },
                     "Frames dropped because the tx buffer was full (telemetry first).")
        .def_prop_ro("state", [](const PyMainLoop& p) { return p.robot.controller().state(); })
        .def_prop_ro("fault_flags", [](const PyMainLoop& p) { return p.robot.controller().fault_flags(); })
        .def_prop_ro("torque_mask", [](const PyMainLoop& p) { return p.robot.torque_mask(); })
        .def_prop_ro("connected", [](const PyMainLoop& p) { return p.robot.connected(); })
        .def_prop_ro("goals", [](const PyMainLoop& p) {
            return std::vector<float>(p.robot.goal_servo_rad(), p.robot.goal_servo_rad() + kNumJoints);
        })
        .def_prop_ro("servo_report", &servo_report)
        .def_prop_ro("servo_firmware", [](const PyMainLoop& p) {
            std::vector<int> v;
            for (int j = 0; j < kNumJoints; ++j) v.push_back(p.loop.servos().firmware_version(j));
            return v;
        }, "Firmware Version (addr 6) of each joint's servo as configure read it (0: not configured).")
        .def_prop_ro("servo_velocity_limit", [](const PyMainLoop& p) {
            std::vector<uint32_t> v;
            for (int j = 0; j < kNumJoints; ++j) v.push_back(p.loop.servos().velocity_limit(j));
            return v;
        }, "Velocity Limit (addr 44) as configure read it: Profile Velocity is capped at it.")
        .def_prop_ro("servo_shutdown", [](const PyMainLoop& p) {
            std::vector<int> v;
            for (int j = 0; j < kNumJoints; ++j) v.push_back(p.loop.servos().shutdown_bits(j));
            return v;
        }, "Shutdown (addr 63) as configure read it: the Hardware Error bits that are a shutdown.")
        .def_prop_ro("imu_ok", [](const PyMainLoop& p) { return p.loop.imu_ok(); })
        .def_prop_ro("imu_retries", [](const PyMainLoop& p) { return p.loop.imu_retries(); })
        .def_prop_ro("imu_begins", [](const PyMainLoop& p) { return p.imu.begins; })
        .def_prop_ro("watchdog_armed_ms", [](const PyMainLoop& p) { return p.watchdog.armed_ms; },
                     "The MCU watchdog's period now (0: not armed).")
        .def_prop_rw("watchdog_caused_last_reset", [](const PyMainLoop& p) { return p.watchdog.last_reset; },
                     [](PyMainLoop& p, bool on) { p.watchdog.last_reset = on; },
                     "What the watchdog says of the last reset (set before boot()).")
        .def_prop_ro("watchdog_feeds", [](const PyMainLoop& p) { return p.watchdog.feeds; })
        .def_prop_ro("bus_packets", [](const PyMainLoop& p) { return p.bus.packets; })
        .def_prop_ro("last_cycle_bus_s", [](const PyMainLoop& p) { return p.bus.cycle_bus_s; },
                     "Bus time of the last cycle: wire bytes at 1 Mbps, return delays, budgets waited.")
        .def_prop_ro("max_cycle_bus_s", [](const PyMainLoop& p) { return p.max_cycle_bus_s; })
        .def_prop_ro("tick_count", [](const PyMainLoop& p) { return p.robot.tick_count(); })
        .def_prop_ro("pos_rad", [](const PyMainLoop& p) {
            const Snapshot& s = p.robot.last_output().snapshot;
            return std::vector<float>(s.pos_rad, s.pos_rad + kNumJoints);
        }, "Present joint angles the last tick used (a missing servo: its last value).")
        .def_prop_ro("roll_est_rad", [](const PyMainLoop& p) { return p.robot.last_output().snapshot.roll_est_rad; });
}
