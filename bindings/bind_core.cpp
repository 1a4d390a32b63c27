// Exception types and version. Registered first (CMakeLists.txt orders bind_core before the others).
#include "common.hpp"
#include "hmmotion/core/interrupt.hpp"
#include "hmmotion/core/version.hpp"

namespace py = pybind11;

void hmmotion_bind_core(py::module_& m) {
  // InvalidArgumentError and ModelFileError are ValueErrors, so `except ValueError` keeps working.
  py::register_exception<hmmotion::InvalidArgument>(m, "InvalidArgumentError", PyExc_ValueError);
  py::register_exception<hmmotion::ModelFileError>(m, "ModelFileError", PyExc_ValueError);
  py::register_exception<hmmotion::NumericalError>(m, "NumericalError", PyExc_ArithmeticError);
  // a compiled loop stopped by poll_interrupt(): the Python exception that stopped it (KeyboardInterrupt, or what
  // a signal handler raised) is already set by PyErr_CheckSignals; keep it
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const hmmotion::Interrupted&) {
      if (!PyErr_Occurred()) PyErr_SetString(PyExc_KeyboardInterrupt, "interrupted");
    }
  });
  m.attr("__version__") = hmmotion::version();
}
