// "From the wire": the one path from a decoded message to the core's
// parameters, shared by the Robot and the shim. First the schema's ranges
// (the generated validate(), with the offending value), then the copy into
// the core's type. The firmware's own checks (check_gait, check_limits,
// check_calibration, check_imu_mount) come after, where the state is known.
#pragma once

#include "pengu/calibration.h"
#include "pengu/gait.h"
#include "pengu/imu_mount.h"
#include "pengu/protocol_gen.h"
#include "pengu/safety.h"
#include "pengu/samples.h"
#include "pengu/types.h"

namespace pengu {

Refusal gait_from_wire(const proto::SetGait& m, GaitParams* out);
Refusal limits_from_wire(const proto::SetLimits& m, Limits* out);
Refusal calibration_from_wire(const proto::SetCalibration& m, Calibration* out);
Refusal imu_mount_from_wire(const proto::SetImuMount& m, ImuMount* out);
Refusal excite_from_wire(const proto::Excite& m, ExciteParams* out);
// Servo register access: size 1, 2 or 4 inside the control table; for a write,
// only an item of xm430::kWritable, at its size, with a value it allows.
Refusal servo_read_from_wire(uint16_t seq, const proto::ServoRead& m, ServoRequest* out);
Refusal servo_write_from_wire(uint16_t seq, const proto::ServoWrite& m, ServoRequest* out);

// The reverse, for callers that hold the core's types (the shim's Python API).
proto::SetGait gait_to_wire(const GaitParams& p);
proto::SetLimits limits_to_wire(const Limits& l);
proto::Excite excite_to_wire(const ExciteParams& p);

}  // namespace pengu
