#include "pengu/wire.h"

#include "pengu/xm430.h"

namespace pengu {

namespace {
constexpr float kNan = __builtin_nanf("");
constexpr Refusal kAccepted = {kNackNone, kNoField, kNan};
Refusal out_of_range(int field, float value) { return Refusal{kNackOutOfRange, static_cast<uint8_t>(field), value}; }
}  // namespace

Refusal gait_from_wire(const proto::SetGait& m, GaitParams* out) {
    const int bad = proto::validate(m);
    if (bad >= 0) {
        const float v[9] = {static_cast<float>(static_cast<uint8_t>(m.gait)), m.freq_hz, m.hip_phase_rad,
                            m.leg_amp_rad, m.hip_amp_rad, m.hip_offset_rad, m.torso_amp_rad,
                            m.torso_phase_rad, m.ramp_s};
        return out_of_range(bad, v[bad]);
    }
    *out = GaitParams{static_cast<uint8_t>(m.gait), m.freq_hz, m.hip_phase_rad, m.leg_amp_rad, m.hip_amp_rad,
                      m.hip_offset_rad, m.torso_amp_rad, m.torso_phase_rad, m.ramp_s};
    return kAccepted;
}

Refusal limits_from_wire(const proto::SetLimits& m, Limits* out) {
    const int bad = proto::validate(m);
    if (bad >= 0) {
        const float v[3] = {m.vel_limit_rad_s, m.watchdog_s, m.fall_angle_rad};
        return out_of_range(bad, v[bad]);
    }
    out->vel_limit_rad_s = m.vel_limit_rad_s;
    out->watchdog_s = m.watchdog_s;
    out->fall_angle_rad = m.fall_angle_rad;
    return kAccepted;
}

Refusal calibration_from_wire(const proto::SetCalibration& m, Calibration* out) {
    const int bad = proto::validate(m);
    if (bad >= 0) {
        float v = kNan;
        for (int j = 0; j < kNumJoints; ++j) {  // the first offending element
            if (bad == 0 && m.servo_ids[j] > proto::SetCalibration::kServoIdsMax) { v = m.servo_ids[j]; break; }
            if (bad == 1 && !(m.zero_offset_rad[j] >= proto::SetCalibration::kZeroOffsetRadMin &&
                              m.zero_offset_rad[j] <= proto::SetCalibration::kZeroOffsetRadMax)) {
                v = m.zero_offset_rad[j];
                break;
            }
            if (bad == 2 && (m.direction[j] < -1 || m.direction[j] > 1)) { v = m.direction[j]; break; }
        }
        return out_of_range(bad, v);
    }
    for (int j = 0; j < kNumJoints; ++j) {
        out->servo_ids[j] = m.servo_ids[j];
        out->zero_offset_rad[j] = m.zero_offset_rad[j];
        out->direction[j] = m.direction[j];
    }
    return kAccepted;
}

Refusal imu_mount_from_wire(const proto::SetImuMount& m, ImuMount* out) {
    const int bad = proto::validate(m);
    if (bad >= 0) {
        float v = kNan;
        for (int i = 0; i < 3; ++i) {
            if (bad == 0 && m.axis[i] > proto::SetImuMount::kAxisMax) { v = m.axis[i]; break; }
            if (bad == 1 && (m.sign[i] < -1 || m.sign[i] > 1)) { v = m.sign[i]; break; }
        }
        return out_of_range(bad, v);
    }
    for (int i = 0; i < 3; ++i) {
        out->axis[i] = m.axis[i];
        out->sign[i] = m.sign[i];
    }
    return kAccepted;
}

proto::SetGait gait_to_wire(const GaitParams& p) {
    proto::SetGait m;
    m.gait = static_cast<proto::Gait>(p.gait);
    m.freq_hz = p.freq_hz;
    m.hip_phase_rad = p.hip_phase_rad;
    m.leg_amp_rad = p.leg_amp_rad;
    m.hip_amp_rad = p.hip_amp_rad;
    m.hip_offset_rad = p.hip_offset_rad;
    m.torso_amp_rad = p.torso_amp_rad;
    m.torso_phase_rad = p.torso_phase_rad;
    m.ramp_s = p.ramp_s;
    return m;
}

proto::SetLimits limits_to_wire(const Limits& l) {
    proto::SetLimits m;
    m.vel_limit_rad_s = l.vel_limit_rad_s;
    m.watchdog_s = l.watchdog_s;
    m.fall_angle_rad = l.fall_angle_rad;
    return m;
}

Refusal excite_from_wire(const proto::Excite& m, ExciteParams* out) {
    const int bad = proto::validate(m);
    if (bad >= 0) {
        const float v[7] = {static_cast<float>(m.joint_mask), static_cast<float>(static_cast<uint8_t>(m.signal)),
                            m.amp_rad, m.offset_rad, m.f_start_hz, m.f_end_hz, m.duration_s};
        return out_of_range(bad, v[bad]);
    }
    *out = ExciteParams{m.joint_mask, static_cast<uint8_t>(m.signal), m.amp_rad, m.offset_rad,
                        m.f_start_hz, m.f_end_hz, m.duration_s};
    return kAccepted;
}

proto::Excite excite_to_wire(const ExciteParams& p) {
    proto::Excite m;
    m.joint_mask = p.joint_mask;
    m.signal = static_cast<proto::ExciteSignal>(p.signal);
    m.amp_rad = p.amp_rad;
    m.offset_rad = p.offset_rad;
    m.f_start_hz = p.f_start_hz;
    m.f_end_hz = p.f_end_hz;
    m.duration_s = p.duration_s;
    return m;
}

namespace {
// What a servo_read / servo_write may address (-1 ok, else the field at fault).
template <class Msg>
int servo_access_field(const Msg& m) {
    const int bad = proto::validate(m);
    if (bad >= 0) return bad;
    if (m.size != 1 && m.size != 2 && m.size != 4) return Msg::kFieldSize;
    if (m.addr + m.size > xm430::kServoAccessEnd) return Msg::kFieldAddr;
    return -1;
}
}  // namespace

Refusal servo_read_from_wire(uint16_t seq, const proto::ServoRead& m, ServoRequest* out) {
    using R = proto::ServoRead;
    const int bad = servo_access_field(m);
    if (bad >= 0) {
        const float v[3] = {static_cast<float>(static_cast<uint8_t>(m.joint)), static_cast<float>(m.addr),
                            static_cast<float>(m.size)};
        return out_of_range(bad, v[bad]);
    }
    *out = ServoRequest{seq, R::kId, static_cast<uint8_t>(m.joint), 0, m.addr, m.size, 0};
    return kAccepted;
}

Refusal servo_write_from_wire(uint16_t seq, const proto::ServoWrite& m, ServoRequest* out) {
    using W = proto::ServoWrite;
    int bad = servo_access_field(m);
    const xm430::WritableItem* it = bad < 0 ? xm430::writable_item(m.addr) : nullptr;
    if (bad < 0 && it == nullptr) bad = W::kFieldAddr;  // not an item the host may write
    if (bad < 0 && it->size != m.size) bad = W::kFieldSize;
    if (bad < 0 && !xm430::write_value_ok(*it, m.value)) bad = W::kFieldValue;
    if (bad >= 0) {
        const float v[4] = {static_cast<float>(static_cast<uint8_t>(m.joint)), static_cast<float>(m.addr),
                            static_cast<float>(m.size), static_cast<float>(m.value)};
        return out_of_range(bad, v[bad]);
    }
    *out = ServoRequest{seq, W::kId, static_cast<uint8_t>(m.joint), 0, m.addr, m.size, m.value};
    return kAccepted;
}

}  // namespace pengu
