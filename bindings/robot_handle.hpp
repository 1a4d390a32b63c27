// The Python Robot handle (a Robot and the workspace its single-state calls use) and the fast 1-D array view,
// shared by the binding files that take a robot (bind_robot.cpp defines the class, bind_ik.cpp accepts it).
#pragma once

#include <memory>

#include "common.hpp"
#include "hmmotion/robot/robot.hpp"

namespace hmmotion::bind {

using VecArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using ConstMap = Eigen::Map<const Vector>;

// a 1-D float64 vector from any array-like, or InvalidArgument naming `arg`. A C-contiguous float64 ndarray is
// viewed in place (no copy, ~0.1 us); anything else goes through numpy's conversion into `holder`.
struct VecArg {
  VecArray holder;
  const double* data = nullptr;
  Index n = 0;
  ConstMap map() const { return ConstMap(data, n); }
};

inline VecArg as_1d(const py::handle& obj, const char* arg) {
  VecArg out;
  if (py::isinstance<py::array_t<double>>(obj)) {
    const auto a = py::reinterpret_borrow<py::array>(obj);
    if (a.ndim() == 1 && (a.strides(0) == sizeof(double) || a.shape(0) <= 1)) {
      out.data = static_cast<const double*>(a.data());
      out.n = a.shape(0);
      return out;
    }
  }
  refuse_complex(obj, arg);
  try {
    out.holder = VecArray::ensure(obj);
  } catch (const py::error_already_set&) {
    out.holder = VecArray();
  }
  if (!out.holder) throw InvalidArgument(arg, "expected a 1-D array of numbers");
  if (out.holder.ndim() != 1)
    throw InvalidArgument(arg, detail::concat("expected a 1-D array, got ", out.holder.ndim(), " dimensions"));
  out.data = out.holder.data();
  out.n = out.holder.shape(0);
  return out;
}
inline ConstMap map(const VecArg& a) { return a.map(); }

// Robot + the workspace its single-state calls use
struct PyRobot {
  std::shared_ptr<const robot::Robot> robot;
  std::unique_ptr<robot::RobotWorkspace> ws;

  Index frame(const py::handle& f) const {
    if (py::isinstance<py::str>(f)) return robot->frame_id(f.cast<std::string>());
    if (py::isinstance<py::int_>(f)) {
      const Index i = f.cast<Index>();
      robot->check_frame(i);
      return i;
    }
    throw InvalidArgument("frame", "expected a frame name (str) or index (int)");
  }
};

}  // namespace hmmotion::bind
