// Python bindings of cpp/include/hmmotion/ik/ as the submodule hmmotion._core.ik. Thin: poses as a position (3)
// and a rotation matrix (3 x 3), joint vectors as 1-D float64 arrays viewed in place, statuses as strings
// ("solved", "budget_exhausted", "infeasible"), the GIL released in the batch and trajectory calls. Every solver
// keeps a reference to its Python Robot. The user API is python/hmmotion/ik.py.
#include <memory>
#include <mutex>

#include "common.hpp"
#include "concurrency.hpp"
#include "hmmotion/ik/differential_ik.hpp"
#include "hmmotion/ik/pose_ik.hpp"
#include "robot_handle.hpp"

namespace py = pybind11;
using namespace hmmotion;
using namespace hmmotion::bind;
using namespace hmmotion::ik;

namespace {

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

FramePose as_pose(const py::handle& position, const py::handle& rotation, const char* arg) {
  const VecArg p = as_1d(position, arg);
  HMMOTION_CHECK_ARG(p.n == 3, arg, "expected a position of 3 values, got ", p.n);
  const Array r = as_2d(rotation, arg, 3);
  HMMOTION_CHECK_ARG(r.shape(0) == 3, arg, "expected a 3 x 3 rotation matrix, got ", r.shape(0), " rows");
  FramePose out;
  out.position = map(p);
  out.rotation = Eigen::Map<const RowMat3>(r.data());
  return out;
}

std::vector<FramePose> as_path(const py::handle& positions, const py::handle& rotations) {
  const Array P = as_2d(positions, "positions", 3);
  refuse_complex(rotations, "rotations");
  Array R;
  try {
    R = Array::ensure(rotations);
  } catch (const py::error_already_set&) {}
  HMMOTION_CHECK_ARG(R && R.ndim() == 3 && R.shape(1) == 3 && R.shape(2) == 3, "rotations",
                     "expected an array of shape (T, 3, 3)");
  HMMOTION_CHECK_ARG(R.shape(0) == P.shape(0), "rotations", "expected ", P.shape(0), " rotations like positions, got ",
                     R.shape(0));
  std::vector<FramePose> path(static_cast<std::size_t>(P.shape(0)));
  for (std::size_t t = 0; t < path.size(); ++t) {
    path[t].position = Eigen::Map<const Vector3>(P.data() + 3 * t);
    path[t].rotation = Eigen::Map<const RowMat3>(R.data() + 9 * t);
  }
  return path;
}

Vector6 as_vec6(const py::handle& obj, const char* arg) {
  const VecArg a = as_1d(obj, arg);
  HMMOTION_CHECK_ARG(a.n == 6, arg, "expected 6 values (position x y z, rotation x y z), got ", a.n);
  return Vector6(map(a));
}

// PoseIK is read-only once built: each concurrent call borrows its own workspace (bindings/concurrency.hpp)
struct PyPoseIK {
  py::object robot_obj;  // keeps the Python Robot (and its C++ model) alive
  std::shared_ptr<const robot::Robot> robot;
  std::unique_ptr<PoseIK> ik;
  std::unique_ptr<WorkspacePool<PoseIKWorkspace>> pool;
  WorkspacePool<PoseIKWorkspace>::Lease workspace() {
    return pool->borrow([this] { return PoseIKWorkspace(*ik); });
  }
};

// DifferentialIK holds its tasks' targets and QP state: every call that reads or changes them takes `mtx`
// (with the GIL released), so calls from several threads serialise
struct PyDifferentialIK {
  py::object robot_obj;
  std::shared_ptr<const robot::Robot> robot;
  std::unique_ptr<DifferentialIK> ik;
  std::unique_ptr<std::mutex> mtx = std::make_unique<std::mutex>();
  template <typename F>
  auto locked(F&& f) -> decltype(f()) {
    return write_locked(*mtx, std::forward<F>(f));
  }
};

py::dict track_to_dict(const TrackResult& r) {
  py::dict d;
  d["q"] = to_numpy(r.q);
  d["position_error"] = to_numpy(r.position_error);
  d["rotation_error"] = to_numpy(r.rotation_error);
  d["constraint_error"] = to_numpy(r.constraint_error);
  d["com_margin"] = to_numpy(r.com_margin);
  py::array_t<long long> steps(r.steps.size()), status(r.status.size());
  for (Index t = 0; t < r.steps.size(); ++t) {
    steps.mutable_data()[t] = r.steps[t];
    status.mutable_data()[t] = r.status[t];
  }
  d["steps"] = steps;
  d["status"] = status;
  d["max_joint_jump"] = r.max_joint_jump;
  d["time_s"] = r.time_s;
  return d;
}

Vector weights_or_empty(const py::object& w, const char* arg) {
  if (w.is_none()) return Vector();
  return Vector(map(as_1d(w, arg)));
}

}  // namespace

void hmmotion_bind_ik(py::module_& root) {
  py::module_ m = root.def_submodule("ik", "Constrained inverse kinematics (cpp/include/hmmotion/ik)");

  py::class_<PoseIKSettings>(m, "PoseIKSettings",
                             "Settings of PoseIK (C++ ik::PoseIKSettings); checked when a PoseIK is built.")
      .def(py::init<>())
      .def_readwrite("tolerance", &PoseIKSettings::tolerance, "largest accepted |error| per component (m, rad)")
      .def_readwrite("budget_s", &PoseIKSettings::budget_s, "wall-clock budget per solve (s); <= 0: none")
      .def_readwrite("max_iterations", &PoseIKSettings::max_iterations, "iteration cap over all attempts; 0: none")
      .def_property(
          "weights", [](const PoseIKSettings& s) { return to_numpy(Vector(s.weights)); },
          [](PoseIKSettings& s, const py::handle& w) { s.weights = as_vec6(w, "weights"); },
          "(6) position x y z, rotation x y z; 0 drops a component")
      .def_readwrite("error_damping", &PoseIKSettings::error_damping, "Sugihara's error-dependent damping factor")
      .def_readwrite("damping", &PoseIKSettings::damping, "the constant damping")
      .def_readwrite("attempt_iterations", &PoseIKSettings::attempt_iterations, "iterations before a restart")
      .def_readwrite("stall_iterations", &PoseIKSettings::stall_iterations,
                     "iterations in a row with < 1 % progress before a restart")
      .def_readwrite("seed", &PoseIKSettings::seed, "seeds the restarts' random joint vectors (reseeded every solve)")
      .def("__repr__", [](const PoseIKSettings& s) {
        return detail::concat("PoseIKSettings(tolerance=", s.tolerance, ", budget_s=", s.budget_s,
                              ", max_iterations=", s.max_iterations, ", weights=[", s.weights[0], ", ", s.weights[1],
                              ", ", s.weights[2], ", ", s.weights[3], ", ", s.weights[4], ", ", s.weights[5],
                              "], error_damping=", s.error_damping, ", damping=", s.damping,
                              ", attempt_iterations=", s.attempt_iterations, ", stall_iterations=", s.stall_iterations,
                              ", seed=", s.seed, ")");
      });

  py::class_<DifferentialIKSettings>(
      m, "DifferentialIKSettings",
      "Settings of DifferentialIK (C++ ik::DifferentialIKSettings); checked when a DifferentialIK is built.")
      .def(py::init<>())
      .def_readwrite("dt", &DifferentialIKSettings::dt, "s per step, for the velocity limits")
      .def_readwrite("position_limits", &DifferentialIKSettings::position_limits, "keep q inside the URDF limits")
      .def_readwrite("velocity_limits", &DifferentialIKSettings::velocity_limits,
                     "|dq_j| <= velocity_scale * v_max,j * dt")
      .def_readwrite("velocity_scale", &DifferentialIKSettings::velocity_scale)
      .def_readwrite("base_linear_velocity", &DifferentialIKSettings::base_linear_velocity,
                     "a floating base's step bound (m/s per axis)")
      .def_readwrite("base_angular_velocity", &DifferentialIKSettings::base_angular_velocity,
                     "a floating base's step bound (rad/s per axis)")
      .def_readwrite("damping", &DifferentialIKSettings::damping, "mu: the Tikhonov term of every level's QP")
      .def_readwrite("qp_eps", &DifferentialIKSettings::qp_eps, "ProxQP's absolute tolerance")
      .def_readwrite("qp_max_iter", &DifferentialIKSettings::qp_max_iter, "ProxQP's iteration cap")
      .def("__repr__", [](const DifferentialIKSettings& s) {
        return detail::concat("DifferentialIKSettings(dt=", s.dt,
                              ", position_limits=", s.position_limits ? "True" : "False",
                              ", velocity_limits=", s.velocity_limits ? "True" : "False",
                              ", velocity_scale=", s.velocity_scale, ", base_linear_velocity=", s.base_linear_velocity,
                              ", base_angular_velocity=", s.base_angular_velocity, ", damping=", s.damping,
                              ", qp_eps=", s.qp_eps, ", qp_max_iter=", s.qp_max_iter, ")");
      });

  py::class_<PoseIKResult>(m, "PoseIKResult", "The outcome of PoseIK.solve.")
      .def_property_readonly(
          "q", [](const PoseIKResult& r) { return to_numpy(r.q); }, "(nq) the solution or the best q found")
      .def_property_readonly(
          "status", [](const PoseIKResult& r) { return std::string(to_string(r.status)); },
          "'solved', 'budget_exhausted' or 'infeasible'")
      .def_property_readonly("solved", [](const PoseIKResult& r) { return r.status == IKStatus::solved; })
      .def_readonly("residual", &PoseIKResult::residual, "max |error component| (m, rad) over the weighted ones")
      .def_property_readonly(
          "error", [](const PoseIKResult& r) { return to_numpy(Vector(r.error)); },
          "(6) position error (m), rotation vector error (rad), world axes")
      .def_readonly("iterations", &PoseIKResult::iterations)
      .def_readonly("restarts", &PoseIKResult::restarts)
      .def_readonly("time_s", &PoseIKResult::time_s)
      .def("__repr__", [](const PoseIKResult& r) {
        return detail::concat("PoseIKResult(status='", to_string(r.status), "', residual=", r.residual,
                              ", iterations=", r.iterations, ", restarts=", r.restarts, ", time_s=", r.time_s, ")");
      });

  py::class_<PyPoseIK>(
      m, "PoseIK",
      "Pose IK for one frame with joint limits as hard bounds: Levenberg-Marquardt with a box active set "
      "and random restarts inside a time budget (cpp/include/hmmotion/ik/pose_ik.hpp).")
      .def(py::init([](const py::object& robot_obj, const py::handle& frame, const PoseIKSettings& settings) {
             const PyRobot& r = robot_obj.cast<const PyRobot&>();
             auto out = std::make_unique<PyPoseIK>();
             out->robot_obj = robot_obj;
             out->robot = r.robot;
             out->ik = std::make_unique<PoseIK>(*r.robot, r.frame(frame), settings);
             out->pool = std::make_unique<WorkspacePool<PoseIKWorkspace>>();
             return out;
           }),
           py::arg("robot"), py::arg("frame"), py::arg("settings") = PoseIKSettings(),
           "robot: an hmmotion.robots.Robot with revolute, prismatic or continuous joints (a continuous joint is "
           "(cos, sin) in q); frame: name or index; settings: PoseIKSettings (checked here).")
      .def_property_readonly("nq", [](const PyPoseIK& p) { return p.robot->nq(); })
      .def_property_readonly("nv", [](const PyPoseIK& p) { return p.robot->nv(); })
      .def_property_readonly("frame", [](const PyPoseIK& p) { return p.ik->frame(); })
      .def_property_readonly("lower", [](const PyPoseIK& p) { return to_numpy(p.ik->lower()); })
      .def_property_readonly("upper", [](const PyPoseIK& p) { return to_numpy(p.ik->upper()); })
      .def_property_readonly(
          "sample_lower", [](const PyPoseIK& p) { return to_numpy(p.ik->sample_lower()); },
          "(nv) the box restarts draw each joint's coordinate from (a continuous joint's angle in [-pi, pi])")
      .def_property_readonly(
          "sample_upper", [](const PyPoseIK& p) { return to_numpy(p.ik->sample_upper()); },
          "(nv) the upper side of the restarts' box")
      .def_property_readonly(
          "midpoint", [](const PyPoseIK& p) { return to_numpy(p.ik->midpoint()); },
          "(nq) the middle of the joint ranges (TRAC-IK's benchmark seed)")
      .def_property_readonly(
          "reach",
          [](const PyPoseIK& p) {
            return py::make_tuple(to_numpy(Vector(p.ik->reach().center)), p.ik->reach().radius);
          },
          "(centre (3), radius): a ball holding every reachable position of the frame")
      .def_property_readonly(
          "settings", [](const PyPoseIK& p) { return p.ik->settings(); }, "A copy of the PoseIKSettings in use.")
      .def_property_readonly("tolerance", [](const PyPoseIK& p) { return p.ik->settings().tolerance; })
      .def_property_readonly("budget_s", [](const PyPoseIK& p) { return p.ik->settings().budget_s; })
      .def(
          "solve",
          [](PyPoseIK& p, const py::handle& position, const py::handle& rotation, const py::object& q0) {
            const FramePose target = as_pose(position, rotation, "target");
            auto ws = p.workspace();  // returned to the pool after the result is copied out
            if (q0.is_none()) return PoseIKResult(solve(*p.ik, ws->ws, target, p.ik->midpoint()));
            const VecArg s = as_1d(q0, "q0");
            return PoseIKResult(solve(*p.ik, ws->ws, target, map(s)));
          },
          py::arg("position"), py::arg("rotation"), py::arg("q0") = py::none(), py::return_value_policy::copy,
          "Solve for the frame at (position (3), rotation (3 x 3)) from q0 (nq; default the range midpoint).")
      .def(
          "solve_batch",
          [](PyPoseIK& p, const py::handle& positions, const py::handle& rotations, const py::object& q0) {
            const std::vector<FramePose> path = as_path(positions, rotations);
            const Index n = p.robot->nq(), T = static_cast<Index>(path.size());
            Vector s0 = p.ik->midpoint();
            if (!q0.is_none()) {
              const VecArg s = as_1d(q0, "q0");
              p.robot->check_size(map(s), n, "q0");
              s0 = map(s);
            }
            MatrixR Q(T, n);
            Vector residual(T), time_s(T);
            std::vector<std::string> status(static_cast<std::size_t>(T));
            {
              py::gil_scoped_release release;
              InterruptScope interrupt;
              auto ws = p.workspace();
              for (Index t = 0; t < T; ++t) {
                poll_interrupt();
                const PoseIKResult& r = solve(*p.ik, ws->ws, path[static_cast<std::size_t>(t)], s0);
                Q.row(t) = r.q.transpose();
                residual[t] = r.residual;
                time_s[t] = r.time_s;
                status[static_cast<std::size_t>(t)] = to_string(r.status);
              }
            }
            py::dict d;
            d["q"] = to_numpy(Q);
            d["residual"] = to_numpy(residual);
            d["time_s"] = to_numpy(time_s);
            d["status"] = status;
            return d;
          },
          py::arg("positions"), py::arg("rotations"), py::arg("q0") = py::none(),
          "Solve T independent targets (positions (T x 3), rotations (T x 3 x 3)) from one start q0; returns a dict of "
          "q (T x nq), residual (T), time_s (T), status (T strings). Releases the GIL.")
      .def(
          "track_path",
          [](PyPoseIK& p, const py::handle& positions, const py::handle& rotations, const py::handle& q0) {
            const std::vector<FramePose> path = as_path(positions, rotations);
            const VecArg q = as_1d(q0, "q0");
            p.robot->check_size(map(q), p.robot->nq(), "q0");
            const Vector qv = map(q);
            TrackResult r;
            {
              py::gil_scoped_release release;
              InterruptScope interrupt;
              auto ws = p.workspace();
              r = track_path(*p.ik, ws->ws, path, qv);
            }
            return track_to_dict(r);
          },
          py::arg("positions"), py::arg("rotations"), py::arg("q0"),
          "Trajectory IK: each frame of the path seeded with the previous solution (continuous in joint space).");

  py::class_<StepResult>(m, "StepResult", "The outcome of DifferentialIK.step.")
      .def_property_readonly("status", [](const StepResult& r) { return std::string(to_string(r.status)); })
      .def_property_readonly(
          "dq", [](const StepResult& r) { return to_numpy(r.dq); }, "(nv) the step")
      .def_property_readonly(
          "q", [](const StepResult& r) { return to_numpy(r.q); }, "(nq) q integrated by dq")
      .def_readonly("equality_residual", &StepResult::equality_residual)
      .def_readonly("inequality_violation", &StepResult::inequality_violation)
      .def_readonly("task_errors", &StepResult::task_errors)
      .def_readonly("constraint_errors", &StepResult::constraint_errors)
      .def_readonly("qp_iterations", &StepResult::qp_iterations)
      .def_readonly("qp_status", &StepResult::qp_status,
                    "ProxQP's status of the last level (0 solved, 1 max iter, 2 primal infeasible, 3 closest feasible, "
                    "4 dual infeasible)")
      .def_readonly("time_s", &StepResult::time_s)
      .def("__repr__", [](const StepResult& r) {
        return detail::concat("StepResult(status='", to_string(r.status), "', equality_residual=", r.equality_residual,
                              ", inequality_violation=", r.inequality_violation, ", qp_iterations=", r.qp_iterations,
                              ")");
      });

  py::class_<PyDifferentialIK>(
      m, "DifferentialIK",
      "Differential IK: one prioritised QP per step (ProxQP) with tasks, hard equalities, joint "
      "position and velocity limits and the CoM over a support polygon "
      "(cpp/include/hmmotion/ik/differential_ik.hpp).")
      .def(py::init([](const py::object& robot_obj, const DifferentialIKSettings& settings) {
             const PyRobot& r = robot_obj.cast<const PyRobot&>();
             auto out = std::make_unique<PyDifferentialIK>();
             out->robot_obj = robot_obj;
             out->robot = r.robot;
             out->ik = std::make_unique<DifferentialIK>(*r.robot, settings);
             return out;
           }),
           py::arg("robot"), py::arg("settings") = DifferentialIKSettings(),
           "robot: an hmmotion.robots.Robot; settings: DifferentialIKSettings (checked here).")
      .def_property_readonly(
          "settings", [](PyDifferentialIK& d) { return d.locked([&] { return d.ik->settings(); }); },
          "A copy of the DifferentialIKSettings in use.")
      .def_property_readonly("num_tasks",
                             [](PyDifferentialIK& d) { return d.locked([&] { return d.ik->num_tasks(); }); })
      .def_property_readonly("num_constraints",
                             [](PyDifferentialIK& d) { return d.locked([&] { return d.ik->num_constraints(); }); })
      .def(
          "add_frame_task",
          [](PyDifferentialIK& d, const py::handle& frame, const py::handle& position, const py::handle& rotation,
             const py::object& weights, double gain, int priority) {
            Task t;
            t.type = TaskType::frame;
            t.frame = d.robot_obj.cast<const PyRobot&>().frame(frame);
            t.target = as_pose(position, rotation, "target");
            t.weights = weights_or_empty(weights, "weights");
            t.gain = gain;
            t.priority = priority;
            return d.locked([&] { return d.ik->add_task(t); });
          },
          py::arg("frame"), py::arg("position"), py::arg("rotation"), py::arg("weights") = py::none(),
          py::arg("gain") = 1.0, py::arg("priority") = 0)
      .def(
          "add_relative_frame_task",
          [](PyDifferentialIK& d, const py::handle& frame, const py::handle& reference, const py::handle& position,
             const py::handle& rotation, const py::object& weights, double gain, int priority) {
            Task t;
            t.type = TaskType::relative_frame;
            const PyRobot& r = d.robot_obj.cast<const PyRobot&>();
            t.frame = r.frame(frame);
            t.reference = r.frame(reference);
            t.target = as_pose(position, rotation, "target");
            t.weights = weights_or_empty(weights, "weights");
            t.gain = gain;
            t.priority = priority;
            return d.locked([&] { return d.ik->add_task(t); });
          },
          py::arg("frame"), py::arg("reference"), py::arg("position"), py::arg("rotation"),
          py::arg("weights") = py::none(), py::arg("gain") = 1.0, py::arg("priority") = 0)
      .def(
          "add_com_task",
          [](PyDifferentialIK& d, const py::handle& target, const py::object& weights, double gain, int priority) {
            Task t;
            t.type = TaskType::com;
            const VecArg c = as_1d(target, "target");
            HMMOTION_CHECK_ARG(c.n == 3, "target", "expected 3 values, got ", c.n);
            t.com_target = map(c);
            t.weights = weights_or_empty(weights, "weights");
            t.gain = gain;
            t.priority = priority;
            return d.locked([&] { return d.ik->add_task(t); });
          },
          py::arg("target"), py::arg("weights") = py::none(), py::arg("gain") = 1.0, py::arg("priority") = 0)
      .def(
          "add_posture_task",
          [](PyDifferentialIK& d, const py::handle& target, const py::object& weights, double gain, int priority) {
            Task t;
            t.type = TaskType::posture;
            t.posture_target = map(as_1d(target, "target"));
            t.weights = weights_or_empty(weights, "weights");
            t.gain = gain;
            t.priority = priority;
            return d.locked([&] { return d.ik->add_task(t); });
          },
          py::arg("target"), py::arg("weights") = py::none(), py::arg("gain") = 1.0, py::arg("priority") = 0)
      .def(
          "set_frame_target",
          [](PyDifferentialIK& d, Index i, const py::handle& position, const py::handle& rotation) {
            const FramePose target = as_pose(position, rotation, "target");
            d.locked([&] { d.ik->set_frame_target(i, target); });
          },
          py::arg("task"), py::arg("position"), py::arg("rotation"))
      .def(
          "set_com_target",
          [](PyDifferentialIK& d, Index i, const py::handle& target) {
            const VecArg c = as_1d(target, "target");
            HMMOTION_CHECK_ARG(c.n == 3, "target", "expected 3 values, got ", c.n);
            const Vector3 com(map(c));
            d.locked([&] { d.ik->set_com_target(i, com); });
          },
          py::arg("task"), py::arg("target"))
      .def(
          "set_posture_target",
          [](PyDifferentialIK& d, Index i, const py::handle& target) {
            const Vector t = map(as_1d(target, "target"));
            d.locked([&] { d.ik->set_posture_target(i, t); });
          },
          py::arg("task"), py::arg("target"))
      .def(
          "set_weights",
          [](PyDifferentialIK& d, Index i, const py::handle& w) {
            const Vector wv = map(as_1d(w, "weights"));
            d.locked([&] { d.ik->set_weights(i, wv); });
          },
          py::arg("task"), py::arg("weights"))
      .def(
          "add_frame_constraint",
          [](PyDifferentialIK& d, const py::handle& frame, const py::handle& position, const py::handle& rotation,
             const py::object& mask, double gain) {
            FrameConstraint c;
            c.frame = d.robot_obj.cast<const PyRobot&>().frame(frame);
            c.target = as_pose(position, rotation, "target");
            if (!mask.is_none()) c.mask = as_vec6(mask, "mask");
            c.gain = gain;
            return d.locked([&] { return d.ik->add_constraint(c); });
          },
          py::arg("frame"), py::arg("position"), py::arg("rotation"), py::arg("mask") = py::none(),
          py::arg("gain") = 1.0)
      .def(
          "set_constraint_target",
          [](PyDifferentialIK& d, Index i, const py::handle& position, const py::handle& rotation) {
            const FramePose target = as_pose(position, rotation, "target");
            d.locked([&] { d.ik->set_constraint_target(i, target); });
          },
          py::arg("constraint"), py::arg("position"), py::arg("rotation"))
      .def(
          "set_support_polygon",
          [](PyDifferentialIK& d, const py::handle& vertices, double margin) {
            const Array v = as_2d(vertices, "vertices", 2);
            const Eigen::MatrixX2d V =
                Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(v.data(), v.shape(0), 2);
            d.locked([&] { d.ik->set_support_polygon(V, margin); });
          },
          py::arg("vertices"), py::arg("margin") = 0.0)
      .def_property_readonly("support_polygon",
                             [](PyDifferentialIK& d) {
                               return to_numpy(d.locked([&] { return MatrixR(d.ik->support_polygon()); }));
                             })
      .def(
          "step",
          [](PyDifferentialIK& d, const py::handle& q) {
            const Vector qv = map(as_1d(q, "q"));
            return d.locked([&] { return StepResult(d.ik->step(qv)); });
          },
          py::arg("q"), py::return_value_policy::copy, "One QP step from q (nq).")
      .def(
          "track_path",
          [](PyDifferentialIK& d, Index task, const py::handle& positions, const py::handle& rotations,
             const py::handle& q0, int max_steps, double tol, const py::object& postures, Index posture_task) {
            const std::vector<FramePose> path = as_path(positions, rotations);
            const Vector qv = map(as_1d(q0, "q0"));
            MatrixR P;
            if (!postures.is_none()) {
              const Array a = as_2d(postures, "postures");
              P = Eigen::Map<const MatrixR>(a.data(), a.shape(0), a.shape(1));
            }
            TrackResult r;
            {
              py::gil_scoped_release release;
              InterruptScope interrupt;
              std::lock_guard<std::mutex> lk(*d.mtx);
              r = track_path(*d.ik, task, path, qv, max_steps, tol, postures.is_none() ? nullptr : &P, posture_task);
            }
            return track_to_dict(r);
          },
          py::arg("task"), py::arg("positions"), py::arg("rotations"), py::arg("q0"), py::arg("max_steps") = 20,
          py::arg("tol") = 1e-6, py::arg("postures") = py::none(), py::arg("posture_task") = -1,
          "Trajectory IK, whole body: moves frame task `task` along the path (positions T x 3, rotations T x 3 x 3) "
          "from q0, up to max_steps QP steps per frame; returns q (T x nq) and per-frame errors.");

  m.def(
      "convex_hull",
      [](const py::handle& points) {
        const Array v = as_2d(points, "points", 2);
        const Eigen::MatrixX2d P =
            Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>(v.data(), v.shape(0), 2);
        return to_numpy(MatrixR(convex_hull(P)));
      },
      py::arg("points"), "Convex hull (counter-clockwise, k x 2) of 2-D points (n x 2).");
}
