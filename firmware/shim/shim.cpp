// The host build of the firmware core: the Python extension `pengu._shim`.
// Each part binds itself; this file only assembles the module.
#include <nanobind/nanobind.h>

namespace nb = nanobind;

void bind_protocol(nb::module_& m);  // shim_protocol.cpp
void bind_core(nb::module_& m);      // shim_core.cpp
void bind_mainloop(nb::module_& m);  // shim_mainloop.cpp
void bind_sim(nb::module_& m);       // shim_sim.cpp
void bind_bno055(nb::module_& m);    // shim_bno055.cpp

NB_MODULE(_shim, m) {
    m.doc() = "Pengu firmware core compiled for the host (protocol codec, controller, robot; a no-op clock for the simulation).";
    bind_protocol(m);
    bind_core(m);
    bind_mainloop(m);
    bind_sim(m);
    bind_bno055(m);
}
