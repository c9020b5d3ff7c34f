// The BNO055 model's register read for the batched runner (pengu_sim.bno055.Bno055Batch.read),
// with the servo positions of the same tick: what the firmware reads at one control tick.
//
// The runner reads the IMU at every tick for its live rollouts, and in numpy a read is some
// forty small array calls whatever the number of rollouts: most of a tick's Python. This is
// the same arithmetic, operation for operation in numpy's order (products, sums left to right,
// sqrt, division, rint, then the cast to float32), so every reading is bit-identical to
// Bno055Batch.read's (tests/sim/test_bno055.py compares them). The file is compiled with
// -ffp-contract=off (CMakeLists.txt): a fused multiply-add would round differently.
//
// The noise is drawn in Python (pengu_sim.seeded, by blocks of output samples per robot); a
// read whose block does not hold its sample returns the number of such rows and writes
// nothing, and the caller draws their blocks and reads again.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace nb = nanobind;
using namespace nb::literals;

namespace {

template <typename T, int... S>
using In = nb::ndarray<const T, nb::shape<S...>, nb::c_contig, nb::device::cpu>;
template <typename T, int... S>
using Out = nb::ndarray<T, nb::shape<S...>, nb::c_contig, nb::device::cpu>;

int64_t floor_div(int64_t a, int64_t b) {  // numpy's floor_divide (b > 0)
    const int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

int64_t floor_mod(int64_t a, int64_t b) {  // numpy's % (b > 0)
    const int64_t r = a % b;
    return r < 0 ? r + b : r;
}

void need(bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("bno055_read: ") + what);
}

// Returns 0 with the readings of ids written into their rows of quat_out, gyro_out, pos_out, or
// the number of ids whose noise block misses their output sample (nothing written).
size_t bno055_read(int64_t step_now, In<int64_t, -1> ids, In<int64_t, -1> phase, In<int64_t, -1> first,
                   In<double, -1, -1, 7> buf, int64_t period, int64_t delay, In<double, -1, -1, 6> noise,
                   In<int64_t, -1> noise_j0, double quat_sigma, double gyro_sigma, double quat_lsb,
                   double gyro_lsb_rad, In<double, -1, -1> sd, In<int64_t, -1> pos_cols, double pos_lsb_rad,
                   Out<float, -1, 4> quat_out, Out<float, -1, 3> gyro_out, Out<float, -1, 5> pos_out) {
    const size_t n = phase.shape(0), m = ids.shape(0), size = buf.shape(1), block = noise.shape(1);
    const size_t ns = sd.shape(1);
    need(period > 0 && size > 0, "period and the ring's size must be > 0");
    need(first.shape(0) == n && buf.shape(0) == n && noise.shape(0) == n && noise_j0.shape(0) == n &&
             sd.shape(0) == n && quat_out.shape(0) == n && gyro_out.shape(0) == n && pos_out.shape(0) == n,
         "every per-robot array must have n rows");
    need(pos_cols.shape(0) == 5, "pos_cols must hold 5 columns");
    for (size_t k = 0; k < 5; ++k) need(pos_cols(k) >= 0 && static_cast<size_t>(pos_cols(k)) < ns, "pos_cols");
    const bool noisy = quat_sigma != 0.0 || gyro_sigma != 0.0;
    size_t missing = 0;
    for (size_t r = 0; r < m; ++r) {
        const int64_t i = ids(r);
        if (i < 0 || static_cast<size_t>(i) >= n)
            throw std::invalid_argument("bno055_read: id " + std::to_string(i) + " outside 0.." +
                                        std::to_string(n - 1));
        if (noisy) {
            const int64_t j = std::max<int64_t>(floor_div(step_now - phase(i), period), 0);
            const int64_t j0 = noise_j0(i), off = j - j0;
            missing += (j0 < 0 || off < 0 || off >= static_cast<int64_t>(block)) ? 1 : 0;
        }
    }
    if (missing) return missing;
    const double hs = 0.5 * quat_sigma;
    for (size_t r = 0; r < m; ++r) {
        const int64_t i = ids(r);
        const int64_t j = floor_div(step_now - phase(i), period);       // the latest output sample
        const int64_t src = std::max(phase(i) + j * period - delay, first(i));
        const double* raw = &buf(i, static_cast<size_t>(floor_mod(src, static_cast<int64_t>(size))), 0);
        double q[4] = {raw[0], raw[1], raw[2], raw[3]};
        double w[3] = {raw[4], raw[5], raw[6]};
        if (noisy) {
            const double* g = &noise(i, static_cast<size_t>(std::max<int64_t>(j, 0) - noise_j0(i)), 0);
            if (quat_sigma != 0.0) {
                const double h[3] = {hs * g[0], hs * g[1], hs * g[2]};
                const double mh[3] = {-h[0], -h[1], -h[2]};
                const double c = 1.0 / std::sqrt(1.0 + ((h[0] * h[0] + h[1] * h[1]) + h[2] * h[2]));
                // quat ⊗ (1, h): each component's three terms added left to right, a - p as a + (-p)
                // (Bno055Batch.read's _QUAT_TERMS)
                const double ww = ((q[0] + q[1] * mh[0]) + q[2] * mh[1]) + q[3] * mh[2];
                const double x = ((q[1] + q[0] * h[0]) + q[2] * h[2]) + q[3] * mh[1];
                const double y = ((q[2] + q[0] * h[1]) + q[1] * mh[2]) + q[3] * h[0];
                const double z = ((q[3] + q[0] * h[2]) + q[1] * h[1]) + q[2] * mh[0];
                q[0] = c * ww;
                q[1] = c * x;
                q[2] = c * y;
                q[3] = c * z;
            }
            if (gyro_sigma != 0.0)
                for (int k = 0; k < 3; ++k) w[k] = w[k] + gyro_sigma * g[3 + k];
        }
        if (quat_lsb != 0.0)
            for (double& v : q) v = std::nearbyint(v / quat_lsb) * quat_lsb;
        if (gyro_lsb_rad != 0.0)
            for (double& v : w) v = std::nearbyint(v / gyro_lsb_rad) * gyro_lsb_rad;
        for (int k = 0; k < 4; ++k) quat_out(i, k) = static_cast<float>(q[k]);
        for (int k = 0; k < 3; ++k) gyro_out(i, k) = static_cast<float>(w[k]);
        for (size_t k = 0; k < 5; ++k) {
            double p = sd(i, static_cast<size_t>(pos_cols(k)));
            if (pos_lsb_rad != 0.0) p = std::nearbyint(p / pos_lsb_rad) * pos_lsb_rad;
            pos_out(i, k) = static_cast<float>(p);
        }
    }
    return 0;
}

// Bno055Batch.push of samples rec[:, :, col0:col0 + 7] (physics steps step0, step0 + 1, ...) for the
// robots ids: copies only, so exact whatever the order.
void bno055_push(In<double, -1, -1, -1> rec, int64_t step0, In<int64_t, -1> ids, int64_t col0,
                 Out<double, -1, -1, 7> buf, Out<int64_t, -1> first) {
    const size_t n = buf.shape(0), size = buf.shape(1), na = ids.shape(0);
    need(rec.shape(0) == na, "rec must have a row per id");
    need(first.shape(0) == n, "first must have n rows");
    need(col0 >= 0 && static_cast<size_t>(col0) + 7 <= rec.shape(2), "col0 outside the record's columns");
    size_t m = rec.shape(1), skip = 0;
    if (m > size) {                 // only the ring's worth of the latest samples stays
        skip = m - size;
        step0 += static_cast<int64_t>(skip);
        m = size;
    }
    if (m == 0) return;
    const size_t ns = rec.shape(2), steps = rec.shape(1);
    const double* src = rec.data() + col0;
    double* ring = buf.data();
    for (size_t r = 0; r < na; ++r) {
        const int64_t i = ids(r);
        if (i < 0 || static_cast<size_t>(i) >= n)
            throw std::invalid_argument("bno055_push: id " + std::to_string(i) + " outside 0.." +
                                        std::to_string(n - 1));
        const double* row = src + (r * steps + skip) * ns;
        double* robot = ring + static_cast<size_t>(i) * size * 7;
        if (first(i) < 0) {         // a robot's first sample also stands for its past
            for (size_t slot = 0; slot < size; ++slot) std::memcpy(robot + 7 * slot, row, 7 * sizeof(double));
            first(i) = step0;
        }
        size_t slot = static_cast<size_t>(floor_mod(step0, static_cast<int64_t>(size)));
        for (size_t s = 0; s < m; ++s, slot = slot + 1 == size ? 0 : slot + 1)
            std::memcpy(robot + 7 * slot, row + s * ns, 7 * sizeof(double));
    }
}

}  // namespace

void bind_bno055(nb::module_& m) {
    m.def("bno055_push", &bno055_push, "rec"_a, "step0"_a, "ids"_a, "col0"_a, "buf"_a.noconvert(),
          "first"_a.noconvert(),
          "Bno055Batch.push of the samples rec[:, :, col0:col0 + 7] (float64, C-contiguous) for the robots ids.");
    m.def("bno055_read", &bno055_read, "step_now"_a, "ids"_a, "phase"_a, "first"_a, "buf"_a, "period"_a, "delay"_a,
          "noise"_a, "noise_j0"_a, "quat_sigma"_a, "gyro_sigma"_a, "quat_lsb"_a, "gyro_lsb_rad"_a, "sd"_a,
          "pos_cols"_a, "pos_lsb_rad"_a, "quat_out"_a.noconvert(), "gyro_out"_a.noconvert(),
          "pos_out"_a.noconvert(),
          "The BNO055 registers and the servo positions the firmware reads at physics step step_now, for the "
          "robots ids, written into their rows of the float32 outputs; returns 0, or the number of ids whose "
          "noise block misses its output sample (then nothing is written). pengu_sim.bno055 calls it.");
}
