// Exception types and version. Registered first (CMakeLists.txt orders bind_core before the others).
#include "common.hpp"
#include "hmmotion/core/version.hpp"

namespace py = pybind11;

void hmmotion_bind_core(py::module_& m) {
  // InvalidArgumentError and ModelFileError are ValueErrors, so `except ValueError` keeps working.
  py::register_exception<hmmotion::InvalidArgument>(m, "InvalidArgumentError", PyExc_ValueError);
  py::register_exception<hmmotion::ModelFileError>(m, "ModelFileError", PyExc_ValueError);
  py::register_exception<hmmotion::NumericalError>(m, "NumericalError", PyExc_ArithmeticError);
  m.attr("__version__") = hmmotion::version();
}
