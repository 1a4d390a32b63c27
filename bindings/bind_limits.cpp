// hmmotion._core.limits: the library's memory limit (cpp/include/hmmotion/core/limits.hpp), and
// hmmotion._core._kernels: the process-global kernel toggles of the HMM code, for tests that run every kernel.
#include "common.hpp"
#include "hmmotion/core/limits.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/emission.hpp"

namespace py = pybind11;

void hmmotion_bind_limits(py::module_& root) {
  py::module_ m = root.def_submodule("limits", "The memory limit shared by every allocation from a user's size");
  m.def("max_bytes", &hmmotion::max_bytes, "The limit in bytes.");
  m.def("set_max_bytes", &hmmotion::set_max_bytes, py::arg("bytes"), "Set the limit (>= 1 byte).");

  py::module_ k = root.def_submodule("_kernels", "Test hooks: force the baseline HMM kernels (not thread-safe)");
  k.def("set_simd_kernels", &hmmotion::hmm::set_simd_kernels, py::arg("enabled"));
  k.def("simd_kernels", &hmmotion::hmm::simd_kernels);
  k.def("set_lockstep_e_step", &hmmotion::hmm::set_lockstep_e_step, py::arg("enabled"));
  k.def("lockstep_e_step", &hmmotion::hmm::lockstep_e_step_enabled);
}
