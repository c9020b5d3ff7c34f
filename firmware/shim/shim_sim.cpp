// What the simulation needs from native code that is not the firmware: a
// no-op clock for MuJoCo's profiler timers.
//
// MuJoCo 4's Python bindings time every stage of every mj_step with a
// steady clock (mjData.timer); that is ~30 clock reads per 1 ms step, about
// 4 % of a rollout's CPU. The sweep never reads the timers, so it installs
// this clock (pengu_sim.mujoco_timers): the timers then read 0 and the
// physics is untouched (a timer only ever writes mjData.timer).
#include <cstdint>

#include <nanobind/nanobind.h>

namespace nb = nanobind;

extern "C" double pengu_sim_no_clock(void) { return 0.0; }

void bind_sim(nb::module_& m) {
    m.def("no_clock_address",
          [] { return reinterpret_cast<std::uintptr_t>(&pengu_sim_no_clock); },
          "Address of a C `double (*)(void)` that returns 0: a no-op clock for mujoco.set_mjcb_time.");
}
