// Bindings of the firmware core: units, gait generator, controller (tick,
// state machine), the batch of controllers the simulation sweeps with, and
// the single-robot application (Robot) that SITL runs.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>
#include <nanobind/stl/optional.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <stdexcept>
#include <vector>

#include "shim_common.h"

#include "pengu/config.h"
#include "pengu/controller.h"
#include "pengu/gait.h"
#include "pengu/protocol_gen.h"
#include "pengu/robot.h"
#include "pengu/safety.h"
#include "pengu/units.h"
#include "pengu/wire.h"
#include "pengu/xm430.h"

namespace nb = nanobind;
using namespace nb::literals;
using namespace pengu;


namespace {

template <typename T, int... S>
using In = nb::ndarray<const T, nb::shape<S...>, nb::c_contig, nb::device::cpu>;
template <typename T, int... S>
using Out = nb::ndarray<T, nb::shape<S...>, nb::c_contig, nb::device::cpu>;

// A 1-D numpy array that owns a copy of v (returned as an object, so that
// property getters need no special return-value policy).
template <typename T>
nb::object to_numpy(std::vector<T>&& v) {
    auto* heap = new std::vector<T>(std::move(v));
    nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    nb::ndarray<nb::numpy, T, nb::ndim<1>> a(heap->data(), {heap->size()}, owner);
    return nb::cast(a, nb::rv_policy::automatic);
}

nb::dict reply_dict(const Reply& r) {
    nb::dict d;
    d["seq"] = r.seq;
    d["msg_id"] = r.msg_id;
    d["reason"] = r.reason;
    d["field"] = r.field;
    d["value"] = r.value;
    return d;
}

nb::dict event_dict(const Event& e) {
    nb::dict d;
    d["time_ms"] = e.time_ms;
    d["kind"] = e.kind;
    d["state_from"] = e.state_from;
    d["state_to"] = e.state_to;
    d["fault_flags"] = e.fault_flags;
    return d;
}

template <typename T>
nb::list list_of(const T* v, int n) {
    nb::list l;
    for (int i = 0; i < n; ++i) l.append(v[i]);
    return l;
}

nb::dict snapshot_dict(const Snapshot& s) {
    nb::dict d;
    d["time_ms"] = s.time_ms;
    d["state"] = s.state;
    d["gait"] = s.gait;
    d["stance"] = s.stance;
    d["phase_rad"] = s.phase_rad;
    d["amp_scale"] = s.amp_scale;
    d["goal_rad"] = list_of(s.goal_rad, kNumJoints);
    d["pos_rad"] = list_of(s.pos_rad, kNumJoints);
    d["current_a"] = list_of(s.current_a, kNumJoints);
    d["bus_voltage_v"] = s.bus_voltage_v;
    d["quat"] = list_of(s.quat, 4);
    d["gyro_rad_s"] = list_of(s.gyro_rad_s, 3);
    d["roll_est_rad"] = s.roll_est_rad;
    d["pitch_est_rad"] = s.pitch_est_rad;
    d["roll_target_rad"] = s.roll_target_rad;
    d["fault_flags"] = s.fault_flags;
    d["vel_clip_count"] = s.vel_clip_count;
    return d;
}

GaitParams make_gait(uint8_t gait, float freq_hz, float hip_phase_rad, float leg_amp_rad, float hip_amp_rad,
                     float hip_offset_rad, float torso_amp_rad, float torso_phase_rad, float ramp_s) {
    return GaitParams{gait,           freq_hz,       hip_phase_rad,   leg_amp_rad, hip_amp_rad,
                      hip_offset_rad, torso_amp_rad, torso_phase_rad, ramp_s};
}

// The board's microsecond clock at t_s (wrapping like the board's).
uint32_t micros_of(double t_s) {
    return t_s > 0.0 ? static_cast<uint32_t>(static_cast<uint64_t>(t_s * 1e6 + 0.5) & 0xFFFFFFFFu) : 0u;
}

// A command from the Python API goes the wire's way: the core types back to
// the message, then the one "from the wire" path the Robot uses (pengu/wire.h).
Reply command(Controller& c, uint8_t msg_id, uint16_t seq, const GaitParams* g, const Limits* l,
              const ExciteParams* e = nullptr) {
    Command cmd{};
    cmd.msg_id = msg_id;
    cmd.seq = seq;
    if (e) {
        const Refusal r = excite_from_wire(excite_to_wire(*e), &cmd.excite);
        if (r.reason != kNackNone) return Reply{seq, msg_id, r.reason, r.field, r.value};
    }
    if (g) {
        const Refusal r = gait_from_wire(gait_to_wire(*g), &cmd.gait);
        if (r.reason != kNackNone) return Reply{seq, msg_id, r.reason, r.field, r.value};
    }
    if (l) {
        const Refusal r = limits_from_wire(limits_to_wire(*l), &cmd.limits);
        if (r.reason != kNackNone) return Reply{seq, msg_id, r.reason, r.field, r.value};
    }
    return c.handle(cmd);
}

// ------------------------------------------------------------------ batch

class ControllerBatch {
public:
    explicit ControllerBatch(size_t n) : c_(n) {}
    size_t size() const { return c_.size(); }

    nb::object set_gait(
        In<uint8_t, -1> gait, In<float, -1> freq_hz, In<float, -1> hip_phase_rad, In<float, -1> leg_amp_rad,
        In<float, -1> hip_amp_rad, In<float, -1> hip_offset_rad, In<float, -1> torso_amp_rad,
        In<float, -1> torso_phase_rad, In<float, -1> ramp_s) {
        const size_t n = c_.size();
        for (auto* a : {&freq_hz, &hip_phase_rad, &leg_amp_rad, &hip_amp_rad, &hip_offset_rad, &torso_amp_rad,
                        &torso_phase_rad, &ramp_s})
            if (a->shape(0) != n) throw std::invalid_argument("set_gait: every array must have n entries");
        if (gait.shape(0) != n) throw std::invalid_argument("set_gait: every array must have n entries");
        std::vector<uint8_t> reasons(n);
        for (size_t i = 0; i < n; ++i) {
            const GaitParams g = make_gait(gait(i), freq_hz(i), hip_phase_rad(i), leg_amp_rad(i), hip_amp_rad(i),
                                           hip_offset_rad(i), torso_amp_rad(i), torso_phase_rad(i), ramp_s(i));
            reasons[i] = command(c_[i], kMsgSetGait, 0, &g, nullptr).reason;
        }
        return to_numpy(std::move(reasons));
    }

    void send(uint8_t msg_id) {
        Command cmd{};
        cmd.msg_id = msg_id;
        for (auto& c : c_) c.handle(cmd);
    }

    // ids: the instances to tick (None: all); the others keep their state and their goal_out rows.
    // The runner ticks its live rollouts only (an ended rollout's goals are not used).
    void tick(double t_s, In<float, -1, 4> quat, In<float, -1, 3> gyro, In<float, -1, 5> pos_rad,
              Out<float, -1, 5> goal_out, std::optional<In<int64_t, -1>> ids) {
        const size_t n = c_.size();
        if (quat.shape(0) != n || gyro.shape(0) != n || pos_rad.shape(0) != n || goal_out.shape(0) != n)
            throw std::invalid_argument("tick: every array must have n rows");
        const size_t m = ids ? ids->shape(0) : n;
        const int64_t* idx = ids ? ids->data() : nullptr;
        for (size_t r = 0; idx && r < m; ++r)
            if (idx[r] < 0 || static_cast<size_t>(idx[r]) >= n)
                throw std::invalid_argument("tick: id " + std::to_string(idx[r]) + " outside 0.." +
                                            std::to_string(n - 1));
        const float* q = quat.data();
        const float* w = gyro.data();
        const float* p = pos_rad.data();
        float* g = goal_out.data();
        {
            nb::gil_scoped_release release;
            ControlInput in{};
            in.dt_s = have_t_ ? static_cast<float>(static_cast<double>(t_s) - last_t_) : 0.0f;
            in.time_ms = t_s > 0.0 ? static_cast<uint32_t>(t_s * 1000.0 + 0.5) : 0u;
            in.time_us = micros_of(t_s);
            have_t_ = true;
            last_t_ = t_s;
            in.imu.ok = true;
            in.joints.bus_voltage_v = 0.0f;  // unknown: no battery model in the sweep
            ControlOutput out;
            for (size_t r = 0; r < m; ++r) {
                const size_t i = idx ? static_cast<size_t>(idx[r]) : r;
                std::memcpy(in.imu.quat, q + 4 * i, sizeof in.imu.quat);
                std::memcpy(in.imu.gyro_rad_s, w + 3 * i, sizeof in.imu.gyro_rad_s);
                std::memcpy(in.joints.pos_rad, p + kNumJoints * i, sizeof in.joints.pos_rad);
                c_[i].tick(in, out);
                std::memcpy(g + kNumJoints * i, out.goal_rad, sizeof out.goal_rad);
            }
        }
    }

    template <typename T, typename F>
    nb::object gather(F f) const {
        std::vector<T> v(c_.size());
        for (size_t i = 0; i < c_.size(); ++i) v[i] = static_cast<T>(f(c_[i]));
        return to_numpy(std::move(v));
    }

private:
    std::vector<Controller> c_;
    double last_t_ = 0.0;
    bool have_t_ = false;
};

// One controller with its own clock bookkeeping (the tick takes t_s).
struct PyController {
    Controller c;
    double last_t = 0.0;
    bool have_t = false;
};

// The Robot with the host's side of receive(): bytes it cannot take yet
// (their replies would not fit) wait here and go in before the next tick.
struct PyRobot {
    explicit PyRobot(uint8_t board) : r(board) {}
    Robot r;
    std::vector<uint8_t> pending;
    void feed() {
        if (pending.empty()) return;
        const size_t took = r.receive(pending.data(), pending.size());
        pending.erase(pending.begin(), pending.begin() + static_cast<long>(took));
    }
};

}  // namespace

// The firmware's constants (robot_gen.h, config.h, xm430.h): rates, joint ranges, limits, the default gait.
static void bind_constants(nb::module_& m) {
    m.attr("CONTROL_RATE_HZ") = kControlRateHz;
    m.attr("NUM_JOINTS") = kNumJoints;
    {
        nb::list w;  // the control-table items the host may write through the robot (xm430::kWritable)
        for (const xm430::WritableItem& it : xm430::kWritable)
            w.append(nb::make_tuple(it.addr, it.size, it.min, it.max, it.required, it.allowed));
        m.attr("SERVO_WRITABLE") = nb::tuple(w);
    }
    {
        nb::list names, lo, hi;
        for (int j = 0; j < kNumJoints; ++j) {
            names.append(kJointNames[j]);
            lo.append(kJointRange[j].min_rad);
            hi.append(kJointRange[j].max_rad);
        }
        m.attr("JOINT_NAMES") = nb::tuple(names);
        m.attr("JOINT_MIN_RAD") = nb::tuple(lo);
        m.attr("JOINT_MAX_RAD") = nb::tuple(hi);
    }
    m.attr("DEFAULT_VEL_LIMIT_RAD_S") = kDefaultVelLimitRadS;
    m.attr("SERVO_RATED_MIN_V") = xm430::kRatedMinV;  // the supply thresholds' one place (pengu/xm430_gen.h)
    m.attr("SERVO_RATED_MAX_V") = xm430::kRatedMaxV;
    m.attr("OVERTEMP_C") = kOverTempC;
    m.attr("DEFAULT_WATCHDOG_S") = kDefaultWatchdogS;
    m.attr("DEFAULT_FALL_ANGLE_RAD") = kDefaultFallAngleRad;
    m.attr("STAND_UP_S") = kStandUpS;
    m.attr("FALL_CONFIRM_TICKS") = kFallConfirmTicks;
    m.attr("IMU_FAIL_TICKS") = kImuFailTicks;
    m.attr("LOW_BATTERY_V") = kLowBatteryV;
    m.attr("LOW_BATTERY_HYSTERESIS_V") = kLowBatteryHysteresisV;
    m.attr("HEALTH_CONFIRM_S") = kHealthConfirmS;
    m.attr("EXCITE_TAPER_S") = kExciteTaperS;
    m.attr("EXCITE_MULTISINE_MAX_COMPONENTS") = kExciteMultisineMaxComponents;
    {
        const GaitParams& d = kDefaultGait;
        nb::dict g;
        g["gait"] = d.gait;
        g["freq_hz"] = d.freq_hz;
        g["hip_phase_rad"] = d.hip_phase_rad;
        g["leg_amp_rad"] = d.leg_amp_rad;
        g["hip_amp_rad"] = d.hip_amp_rad;
        g["hip_offset_rad"] = d.hip_offset_rad;
        g["torso_amp_rad"] = d.torso_amp_rad;
        g["torso_phase_rad"] = d.torso_phase_rad;
        g["ramp_s"] = d.ramp_s;
        m.attr("DEFAULT_GAIT") = g;
    }
}

// XM430 register units <-> SI.
static void bind_units(nb::module_& m) {
    nb::module_ u = m.def_submodule("units", "XM430 register units <-> SI (firmware/include/pengu/units.h)");
    u.attr("TICKS_PER_REV") = units::kTicksPerRev;
    u.attr("CENTER_TICK") = units::kCenterTick;
    u.def("rad_to_ticks", &units::rad_to_ticks, "servo_rad"_a);
    u.def("ticks_to_rad", &units::ticks_to_rad, "ticks"_a);
    u.def("current_to_amp", &units::current_to_amp, "raw"_a);
    u.def("voltage_to_volt", &units::voltage_to_volt, "raw"_a);
    u.def("rad_s_to_profile_velocity", &units::rad_s_to_profile_velocity, "rad_s"_a);
}

// Free functions of the core the tests call directly: the goal limiter, quaternion to roll/pitch.
static void bind_helpers(nb::module_& m) {
    m.def("limit_goals",
          [](std::vector<float> target, std::vector<float> prev, float vel, float dt) {
              if (target.size() != kNumJoints || prev.size() != kNumJoints)
                  throw std::invalid_argument("limit_goals: 5 joints");
              std::vector<float> out(kNumJoints);
              const uint8_t mask = limit_goals(target.data(), prev.data(), vel, dt, out.data());
              return nb::make_tuple(out, mask);
          },
          "target"_a, "prev"_a, "vel_limit_rad_s"_a, "dt_s"_a);
    m.def("quat_to_roll_pitch", [](std::vector<float> q) {
        if (q.size() != 4) throw std::invalid_argument("quat: 4 values");
        float r, p;
        quat_to_roll_pitch(q.data(), &r, &p);
        return nb::make_tuple(r, p);
    });
}

// GaitGenerator: the gait sinusoids.
static void bind_gait_generator(nb::module_& m) {
    nb::class_<GaitGenerator>(m, "GaitGenerator", "The gait sinusoids with ramp and blended parameter changes.")
        .def(nb::init<>())
        .def("reset",
             [](GaitGenerator& g, uint8_t gait, float f, float ph, float la, float ha, float ho, float ta, float tp,
                float rs) { g.reset(make_gait(gait, f, ph, la, ha, ho, ta, tp, rs)); },
             "gait"_a, "freq_hz"_a, "hip_phase_rad"_a, "leg_amp_rad"_a, "hip_amp_rad"_a, "hip_offset_rad"_a,
             "torso_amp_rad"_a, "torso_phase_rad"_a, "ramp_s"_a)
        .def("set_params",
             [](GaitGenerator& g, uint8_t gait, float f, float ph, float la, float ha, float ho, float ta, float tp,
                float rs) { g.set_params(make_gait(gait, f, ph, la, ha, ho, ta, tp, rs)); },
             "gait"_a, "freq_hz"_a, "hip_phase_rad"_a, "leg_amp_rad"_a, "hip_amp_rad"_a, "hip_offset_rad"_a,
             "torso_amp_rad"_a, "torso_phase_rad"_a, "ramp_s"_a)
        .def("set_running", &GaitGenerator::set_running)
        .def("step", &GaitGenerator::step, "dt_s"_a)
        .def("joint_goals",
             [](const GaitGenerator& g) {
                 std::vector<float> v(kNumJoints);
                 g.joint_goals(v.data());
                 return v;
             })
        .def("roll_target_rad", &GaitGenerator::roll_target_rad)
        .def_prop_ro("phase_rad", &GaitGenerator::phase_rad)
        .def_prop_ro("amp_scale", &GaitGenerator::amp_scale)
        .def_prop_ro("stance", &GaitGenerator::stance)
        .def_prop_ro("freq_hz", &GaitGenerator::freq_hz)
        .def_prop_ro("hip_offset_rad", &GaitGenerator::hip_offset_rad)
        .def_prop_ro("blending", &GaitGenerator::blending);
}

// Controller: one controller, a tick at a time, with its replies, events and snapshot.
static void bind_controller(nb::module_& m) {
    nb::class_<PyController>(m, "Controller",
                           "One controller: state machine, gait, torso roll, safety. Joint space, SI units.")
        .def(nb::init<>())
        .def("tick",
             [](PyController& pc, double t_s, std::vector<float> quat, std::vector<float> gyro, std::vector<float> pos,
                std::vector<float> current, std::vector<float> temperature, float bus_voltage_v,
                uint8_t hw_error_mask, bool imu_ok, bool link_rx) {
                 if (quat.size() != 4 || gyro.size() != 3 || pos.size() != kNumJoints)
                     throw std::invalid_argument("tick: quat[4], gyro[3], pos_rad[5]");
                 ControlInput in{};
                 in.dt_s = pc.have_t ? static_cast<float>(t_s - pc.last_t) : 0.0f;
                 in.time_ms = t_s > 0.0 ? static_cast<uint32_t>(t_s * 1000.0 + 0.5) : 0u;
                 in.time_us = micros_of(t_s);
                 pc.have_t = true;
                 pc.last_t = t_s;
                 std::memcpy(in.imu.quat, quat.data(), sizeof in.imu.quat);
                 std::memcpy(in.imu.gyro_rad_s, gyro.data(), sizeof in.imu.gyro_rad_s);
                 in.imu.ok = imu_ok;
                 std::memcpy(in.joints.pos_rad, pos.data(), sizeof in.joints.pos_rad);
                 for (int j = 0; j < kNumJoints; ++j) {
                     in.joints.current_a[j] = j < static_cast<int>(current.size()) ? current[j] : 0.0f;
                     in.joints.temperature_c[j] = j < static_cast<int>(temperature.size()) ? temperature[j] : 0.0f;
                 }
                 in.joints.bus_voltage_v = bus_voltage_v;
                 in.joints.hw_error_mask = hw_error_mask;
                 in.link_rx = link_rx;
                 ControlOutput out;
                 pc.c.tick(in, out);
                 nb::dict d;
                 d["goal_rad"] = std::vector<float>(out.goal_rad, out.goal_rad + kNumJoints);
                 d["torque_mask"] = out.torque_mask;
                 nb::list ev;
                 for (int i = 0; i < out.n_events; ++i) ev.append(event_dict(out.events[i]));
                 d["events"] = ev;
                 nb::list rp;
                 for (int i = 0; i < out.n_replies; ++i) rp.append(reply_dict(out.replies[i]));
                 d["replies"] = rp;
                 d["snapshot"] = snapshot_dict(out.snapshot);
                 return d;
             },
             "t_s"_a, "quat"_a, "gyro"_a, "pos_rad"_a, "current_a"_a = std::vector<float>(),
             "temperature_c"_a = std::vector<float>(), "bus_voltage_v"_a = 0.0f, "hw_error_mask"_a = 0,
             "imu_ok"_a = true, "link_rx"_a = false,
             "Tick once; commands sent with command()/set_gait()/set_limits() since the last tick take effect now.")
        .def("command",
             [](PyController& pc, uint8_t msg_id, uint16_t seq) {
                 return reply_dict(command(pc.c, msg_id, seq, nullptr, nullptr));
             },
             "msg_id"_a, "seq"_a = 0, "A command without fields (start, stop, estop, stand, relax, ...).")
        .def("set_gait",
             [](PyController& pc, uint8_t gait, float f, float ph, float la, float ha, float ho, float ta, float tp,
                float rs, uint16_t seq) {
                 const GaitParams g = make_gait(gait, f, ph, la, ha, ho, ta, tp, rs);
                 return reply_dict(command(pc.c, kMsgSetGait, seq, &g, nullptr));
             },
             "gait"_a, "freq_hz"_a, "hip_phase_rad"_a, "leg_amp_rad"_a, "hip_amp_rad"_a, "hip_offset_rad"_a,
             "torso_amp_rad"_a, "torso_phase_rad"_a, "ramp_s"_a, "seq"_a = 0)
        .def("set_limits",
             [](PyController& pc, float vel, float wd, float fall, uint16_t seq) {
                 Limits l;
                 l.vel_limit_rad_s = vel;
                 l.watchdog_s = wd;
                 l.fall_angle_rad = fall;
                 return reply_dict(command(pc.c, kMsgSetLimits, seq, nullptr, &l));
             },
             "vel_limit_rad_s"_a, "watchdog_s"_a, "fall_angle_rad"_a, "seq"_a = 0)
        .def("excite",
             [](PyController& pc, uint8_t joint_mask, uint8_t signal, float amp, float offset, float f_start,
                float f_end, float duration, uint16_t seq) {
                 const ExciteParams e{joint_mask, signal, amp, offset, f_start, f_end, duration};
                 return reply_dict(command(pc.c, kMsgExcite, seq, nullptr, nullptr, &e));
             },
             "joint_mask"_a, "signal"_a, "amp_rad"_a, "offset_rad"_a, "f_start_hz"_a, "f_end_hz"_a, "duration_s"_a,
             "seq"_a = 0, "Start a per-joint excitation (the excite message's fields).")
        .def_prop_ro("excite_phase", [](const PyController& pc) { return pc.c.excitation().phase(); },
                     "0 off, 1 running, 2 holding the centre, 3 returning after a stop")
        .def("set_watchdog_enabled", [](PyController& pc, bool on) { pc.c.set_watchdog_enabled(on); })
        .def_prop_ro("state", [](const PyController& pc) { return pc.c.state(); })
        .def_prop_ro("fault_flags", [](const PyController& pc) { return pc.c.fault_flags(); })
        .def_prop_ro("vel_clip_count", [](const PyController& pc) { return pc.c.vel_clip_count(); })
        .def_prop_ro("torque_mask", [](const PyController& pc) { return pc.c.torque_mask(); })
        .def_prop_ro("standing_up", [](const PyController& pc) { return pc.c.standing_up(); })
        .def_prop_ro("phase_rad", [](const PyController& pc) { return pc.c.gait().phase_rad(); })
        .def_prop_ro("amp_scale", [](const PyController& pc) { return pc.c.gait().amp_scale(); })
        .def_prop_ro("torso_integral_rad", [](const PyController& pc) { return pc.c.torso().integral_rad(); })
        .def_prop_ro("limits", [](const PyController& pc) {
            const Controller& c = pc.c;
            return nb::make_tuple(c.limits().vel_limit_rad_s, c.limits().watchdog_s, c.limits().fall_angle_rad);
        });
}

// ControllerBatch: N controllers in one call (the simulation's).
static void bind_controller_batch(nb::module_& m) {
    nb::class_<ControllerBatch>(m, "ControllerBatch",
                                "N independent controllers ticked in one call (docs/ARCHITECTURE.md).")
        .def(nb::init<size_t>(), "n"_a)
        .def("__len__", &ControllerBatch::size)
        .def("set_gait", &ControllerBatch::set_gait, "gait"_a, "freq_hz"_a, "hip_phase_rad"_a, "leg_amp_rad"_a,
             "hip_amp_rad"_a, "hip_offset_rad"_a, "torso_amp_rad"_a, "torso_phase_rad"_a, "ramp_s"_a,
             "Set every instance's gait; returns the nack reason per instance (0 = accepted).")
        .def("start", [](ControllerBatch& b) { b.send(kMsgStart); }, "Every instance: stand up, then walk.")
        .def("stop", [](ControllerBatch& b) { b.send(kMsgStop); })
        .def("tick", &ControllerBatch::tick, "t_s"_a, "quat"_a, "gyro"_a, "pos_rad"_a,
             "goal_out"_a.noconvert(), "ids"_a.noconvert() = nb::none(),
             "Tick every instance, or those of ids (int64; the others are left as they are); writes their "
             "rows of goal_out[n, 5] (rad).")
        .def_prop_ro("state", [](const ControllerBatch& b) { return b.gather<uint8_t>([](const Controller& c) { return c.state(); }); })
        .def_prop_ro("vel_clip_count", [](const ControllerBatch& b) { return b.gather<uint32_t>([](const Controller& c) { return c.vel_clip_count(); }); })
        .def_prop_ro("fault_flags", [](const ControllerBatch& b) { return b.gather<uint16_t>([](const Controller& c) { return c.fault_flags(); }); })
        .def_prop_ro("torque_mask", [](const ControllerBatch& b) { return b.gather<uint8_t>([](const Controller& c) { return c.torque_mask(); }); })
        .def_prop_ro("phase_rad", [](const ControllerBatch& b) { return b.gather<float>([](const Controller& c) { return c.gait().phase_rad(); }); })
        .def_prop_ro("amp_scale", [](const ControllerBatch& b) { return b.gather<float>([](const Controller& c) { return c.gait().amp_scale(); }); })
        ;
}

// Robot: the board's application core, for SITL.
static void bind_robot(nb::module_& m) {
    nb::class_<PyRobot>(m, "Robot",
                      "The board's application core (firmware/include/pengu/robot.h), for SITL: feed bytes, "
                      "tick with time + sensors, take goals, torque flags and bytes to send. Servo side: "
                      "angles are servo radians (0 = tick 2048); the calibration maps them to joints.")
        .def(nb::init<uint8_t>(), "board"_a = kBoardHostSitl)
        .def("set_boot_info",
             [](PyRobot& p, uint8_t servos_found, bool imu_ok, std::vector<uint8_t> cal) {
                 uint8_t c[4] = {0, 0, 0, 0};
                 for (size_t i = 0; i < 4 && i < cal.size(); ++i) c[i] = cal[i];
                 p.r.set_boot_info(servos_found, imu_ok, c);
             },
             "servos_found"_a = 0x1F, "imu_ok"_a = true, "imu_calibration"_a = std::vector<uint8_t>{3, 3, 3, 3})
        .def("set_servo_report",
             [](PyRobot& p, uint8_t servos_found, std::vector<int> model, std::vector<float> voltage_v,
                std::vector<float> temperature_c, std::vector<int> hw_error, std::vector<int> watchdog,
                uint16_t bus_errors) {
                 if (model.size() != kNumJoints || voltage_v.size() != kNumJoints ||
                     temperature_c.size() != kNumJoints || hw_error.size() != kNumJoints ||
                     watchdog.size() != kNumJoints)
                     throw std::invalid_argument("set_servo_report: 5 values per field");
                 ServoReport r{};
                 for (int j = 0; j < kNumJoints; ++j) {
                     r.model[j] = static_cast<uint16_t>(model[j]);
                     r.voltage_v[j] = voltage_v[j];
                     r.temperature_c[j] = temperature_c[j];
                     r.hw_error[j] = static_cast<uint8_t>(hw_error[j]);
                     r.watchdog[j] = static_cast<uint8_t>(watchdog[j]);
                 }
                 r.bus_errors = bus_errors;
                 p.r.set_servo_report(servos_found, r);
             },
             "servos_found"_a, "model"_a, "voltage_v"_a, "temperature_c"_a, "hw_error"_a, "watchdog"_a,
             "bus_errors"_a = 0, "Per-servo health for info (SITL: what its servos report).")
        .def("receive",
             [](PyRobot& p, nb::bytes data) {
                 const auto* d = static_cast<const uint8_t*>(data.data());
                 p.pending.insert(p.pending.end(), d, d + data.size());
                 p.feed();
             },
             "data"_a, "Bytes from the host (what the tx buffer cannot answer yet goes in before the next tick).")
        .def_prop_ro("rx_pending", [](const PyRobot& p) { return p.pending.size(); },
                     "Host bytes waiting for room in the tx buffer.")
        .def("tick",
             [](PyRobot& p, double t_s, std::vector<float> quat, std::vector<float> gyro, std::vector<float> servo_rad,
                std::vector<float> current, std::vector<float> temperature, float bus_voltage_v, uint8_t ok_mask,
                uint8_t hw_error_mask, bool imu_ok, uint8_t voltage_alert_mask, std::vector<float> velocity,
                std::vector<float> servo_voltage) {
                 if (quat.size() != 4 || gyro.size() != 3 || servo_rad.size() != kNumJoints)
                     throw std::invalid_argument("tick: quat[4], gyro[3], servo_rad[5]");
                 ImuSample imu{};
                 std::memcpy(imu.quat, quat.data(), sizeof imu.quat);
                 std::memcpy(imu.gyro_rad_s, gyro.data(), sizeof imu.gyro_rad_s);
                 imu.ok = imu_ok;
                 ServoSample sv{};
                 for (int j = 0; j < kNumJoints; ++j) {
                     sv.angle_rad[j] = servo_rad[j];
                     sv.current_a[j] = j < static_cast<int>(current.size()) ? current[j] : 0.0f;
                     sv.temperature_c[j] = j < static_cast<int>(temperature.size()) ? temperature[j] : 0.0f;
                     sv.velocity_rad_s[j] = j < static_cast<int>(velocity.size()) ? velocity[j] : 0.0f;
                     sv.voltage_v[j] = j < static_cast<int>(servo_voltage.size()) ? servo_voltage[j] : 0.0f;
                 }
                 sv.bus_voltage_v = bus_voltage_v;
                 sv.ok_mask = ok_mask;
                 sv.hw_error_mask = hw_error_mask;
                 sv.voltage_alert_mask = voltage_alert_mask;
                 p.feed();
                 const double us = std::fmod(std::floor(t_s * 1e6 + 0.5), 4294967296.0);
                 p.r.tick(static_cast<uint32_t>(us < 0 ? us + 4294967296.0 : us), imu, sv);
             },
             "t_s"_a, "quat"_a, "gyro"_a, "servo_rad"_a, "current_a"_a = std::vector<float>(),
             "temperature_c"_a = std::vector<float>(), "bus_voltage_v"_a = 14.8f, "ok_mask"_a = 0x1F,
             "hw_error_mask"_a = 0, "imu_ok"_a = true, "voltage_alert_mask"_a = 0,
             "velocity_rad_s"_a = std::vector<float>(), "servo_voltage_v"_a = std::vector<float>())
        .def_prop_ro("servo_request", [](const PyRobot& p) -> nb::object {
            ServoRequest q{};
            if (!p.r.servo_request(&q)) return nb::none();
            nb::dict d;
            d["seq"] = q.seq;
            d["msg_id"] = q.msg_id;
            d["write"] = q.msg_id == kMsgServoWrite;
            d["joint"] = q.joint;
            d["servo_id"] = q.servo_id;
            d["addr"] = q.addr;
            d["size"] = q.size;
            d["value"] = q.value;
            return d;
        }, "The servo_read / servo_write the last tick accepted, waiting to run on the servo bus (None when none).")
        .def("servo_request_done",
             [](PyRobot& p, uint8_t result, uint8_t servo_error, uint32_t value) {
                 p.r.servo_request_done(ServoAccessResult{result, servo_error, value});
             },
             "result"_a, "servo_error"_a = 0, "value"_a = 0,
             "Answer the waiting servo request (enum ServoResult); sends its servo_reg frame.")
        .def_prop_ro("telemetry_profile", [](const PyRobot& p) { return p.r.telemetry_profile(); })
        .def_prop_ro("goals", [](const PyRobot& p) {
            return to_numpy(std::vector<float>(p.r.goal_servo_rad(), p.r.goal_servo_rad() + kNumJoints));
        }, "Servo goals of the last tick (rad, servo side).")
        .def_prop_ro("joint_goals", [](const PyRobot& p) {
            return to_numpy(std::vector<float>(p.r.last_output().goal_rad, p.r.last_output().goal_rad + kNumJoints));
        }, "Joint goals of the last tick (rad).")
        .def_prop_ro("torque_mask", [](const PyRobot& p) { return p.r.torque_mask(); })
        .def("take_tx",
             [](PyRobot& p) {
                 nb::bytes b(reinterpret_cast<const char*>(p.r.tx_data()), p.r.tx_size());
                 p.r.tx_consume(p.r.tx_size());
                 return b;
             },
             "The bytes to send to the host (and forget them).")
        .def("note_overrun", [](PyRobot& p) { return p.r.note_overrun(); })
        .def_prop_ro("connected", [](const PyRobot& p) { return p.r.connected(); })
        .def_prop_ro("state", [](const PyRobot& p) { return p.r.controller().state(); })
        .def_prop_ro("fault_flags", [](const PyRobot& p) { return p.r.controller().fault_flags(); })
        .def_prop_ro("vel_clip_count", [](const PyRobot& p) { return p.r.controller().vel_clip_count(); })
        .def_prop_ro("telemetry_divisor", [](const PyRobot& p) { return p.r.telemetry_divisor(); })
        .def_prop_ro("time_ms", [](const PyRobot& p) { return p.r.time_ms(); })
        .def_prop_ro("tx_overflows", [](const PyRobot& p) { return p.r.tx_overflows(); })
        .def_prop_ro("queue_overflows", [](const PyRobot& p) { return p.r.queue_overflows(); })
        .def_prop_ro("calibration_generation", [](const PyRobot& p) { return p.r.calibration_generation(); })
        .def_prop_ro("calibration", [](const PyRobot& p) {
            const Calibration& c = p.r.calibration();
            nb::dict d;
            d["servo_ids"] = std::vector<int>(c.servo_ids, c.servo_ids + kNumJoints);
            d["zero_offset_rad"] = std::vector<float>(c.zero_offset_rad, c.zero_offset_rad + kNumJoints);
            d["direction"] = std::vector<int>(c.direction, c.direction + kNumJoints);
            return d;
        })
        .def_prop_ro("link_counters", [](const PyRobot& p) {
            const link::LinkCounters& c = p.r.link_counters();
            nb::dict d = shim::counters_dict(c);
            d["rx_errors"] = c.rx_errors();
            return d;
        })
        .def_prop_ro("snapshot", [](const PyRobot& p) { return snapshot_dict(p.r.last_output().snapshot); });
}

// Each bound class (and the constants, units and helpers) binds itself, in this order.
void bind_core(nb::module_& m) {
    bind_constants(m);
    bind_units(m);
    bind_helpers(m);
    bind_gait_generator(m);
    bind_controller(m);
    bind_controller_batch(m);
    bind_robot(m);
}
