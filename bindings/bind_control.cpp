// Python bindings of cpp/include/hmmotion/control/ as hmmotion._core.control: the particle controller of seed 001
// (section 3.2 and eq. 11). Thin: the HMM comes in as its JSON document (GaussianHMM.to_json()), the robot as a URDF
// path (Pinocchio objects cannot cross into pybind11); numpy in and out; the GIL released during a filter step. The
// user API is python/hmmotion/control.py.
#include <memory>
#include <mutex>

#include "common.hpp"
#include "concurrency.hpp"
#include "hmmotion/control/smc_controller.hpp"
#include "hmmotion/io/json.hpp"
#include "hmmotion/robot/robot.hpp"

namespace py = pybind11;
using namespace hmmotion;
using namespace hmmotion::bind;
using namespace hmmotion::control;

namespace {

Vector as_vec(const py::handle& obj, const char* arg, Index n) {
  refuse_complex(obj, arg);
  Array a;  // common.hpp's C-contiguous float64 array
  try {
    a = Array::ensure(obj);
  } catch (const py::error_already_set&) {
    a = Array();
  }
  if (!a || a.ndim() != 1) throw InvalidArgument(arg, "expected a 1-D array of numbers");
  HMMOTION_CHECK_ARG(n < 0 || a.shape(0) == n, arg, "expected ", n, " values, got ", a.shape(0));
  Vector v = Eigen::Map<const Vector>(a.data(), a.shape(0));
  check_finite(v, arg);
  return v;
}

// a per-joint gain: a scalar broadcast to nv values, or nv values
Vector gain(const py::handle& obj, const char* arg, Index n) {
  if (py::isinstance<py::float_>(obj) || py::isinstance<py::int_>(obj)) {
    const double g = obj.cast<double>();
    HMMOTION_CHECK_ARG(std::isfinite(g), arg, "expected a finite value");
    return Vector::Constant(n, g);
  }
  return as_vec(obj, arg, n);
}

py::array_t<double> rows_to_numpy(const MatrixR& m) { return to_numpy(m); }

// A controller is a state machine (its particles, the time, the references): every call that reads or changes
// that state takes `mtx` with the GIL released (bindings/concurrency.hpp), so calls from several threads
// serialise instead of racing.
struct PyController {
  std::shared_ptr<const robot::Robot> robot;
  hmm::GaussianHMM hmm;
  std::unique_ptr<SmcController> ctl;
  std::unique_ptr<std::mutex> mtx = std::make_unique<std::mutex>();
  template <typename F>
  auto locked(F&& f) -> decltype(f()) {
    return write_locked(*mtx, std::forward<F>(f));
  }
};

struct PySelection {
  std::shared_ptr<const robot::Robot> robot;
  std::unique_ptr<ContactSelection> sel;
  std::unique_ptr<std::mutex> mtx = std::make_unique<std::mutex>();
  template <typename F>
  auto locked(F&& f) -> decltype(f()) {
    return write_locked(*mtx, std::forward<F>(f));
  }
};

}  // namespace

void hmmotion_bind_control(py::module_& root) {
  py::module_ m = root.def_submodule(
      "control", "Seed 001's sequential Monte Carlo controller and eq. 11 (cpp/include/hmmotion/control)");

  py::class_<PyController>(
      m, "ParticleController",
      "The particle filter of seed 001 section 3.2 at the reference period dt and eq. 11 at every call. "
      "Sizes: angles, velocities, torques (nv); wrench (6, world axes, what the environment applies to the robot).")
      .def(py::init([](const std::string& hmm_json, const std::string& urdf_path,
                       const std::vector<std::string>& locked_joints, const std::string& frame,
                       const py::handle& wrench, Index n_particles, double dt, const py::handle& kp_acc,
                       const py::handle& kd_acc, const py::handle& kp, const py::handle& kd,
                       const py::handle& w_theta, int n_threads, std::uint64_t seed,
                       const py::object& wrench_profile, const py::handle& torque_noise,
                       const std::string& weighting, bool ramp_references, bool contact_selection,
                       double normal_damping, double switch_time, bool pd_gravity, double release_time) {
             robot::RobotOptions o;
             o.locked_joints = locked_joints;
             auto r = std::make_shared<const robot::Robot>(urdf_path, o);
             const Index n = r->nv();
             auto out = std::make_unique<PyController>();
             out->robot = r;
             out->hmm = io::hmm_file_from_string(hmm_json, "hmm_json").model;
             ParticleSettings s;
             s.n_particles = n_particles;
             s.dt = dt;
             s.kp = gain(kp_acc, "kp_acc", n);
             s.kd = gain(kd_acc, "kd_acc", n);
             s.frame = r->frame_id(frame);
             const Vector w = as_vec(wrench, "wrench", 6);
             s.wrench = w;
             s.n_threads = n_threads;
             s.seed = seed;
             if (!wrench_profile.is_none())
               s.wrench_profile = as_vec(wrench_profile, "wrench_profile", out->hmm.n_states());
             s.torque_noise = gain(torque_noise, "torque_noise", n);
             if (weighting == "joint")
               s.weighting = Weighting::Joint;
             else if (weighting == "conditional")
               s.weighting = Weighting::Conditional;
             else
               throw InvalidArgument("weighting", "expected \"joint\" (eq. 5) or \"conditional\", got \"" + weighting + "\"");
             CommandGains g;
             g.kp = gain(kp, "kp", n);
             g.kd = gain(kd, "kd", n);
             g.w_theta = gain(w_theta, "w_theta", n);
             g.dt = dt;
             out->ctl = std::make_unique<SmcController>(out->hmm, *r, s, g, ramp_references);
             out->ctl->set_pd_gravity(pd_gravity);
             if (contact_selection) {
               ContactSelectionSettings cs;
               cs.damping = normal_damping;
               cs.switch_time = switch_time;
               cs.release_time = release_time;
               out->ctl->enable_contact_selection(cs);
             }
             return out;
           }),
           py::arg("hmm_json"), py::arg("urdf_path"), py::arg("locked_joints"), py::arg("frame"), py::arg("wrench"),
           py::arg("n_particles") = 200, py::arg("dt") = 0.1, py::arg("kp_acc") = 0.0, py::arg("kd_acc") = 0.0,
           py::arg("kp") = 100.0, py::arg("kd") = 10.0, py::arg("w_theta") = 0.5, py::arg("n_threads") = 1,
           py::arg("seed") = 0, py::arg("wrench_profile") = py::none(),
           py::arg("torque_noise") = 0.0, py::arg("weighting") = "joint",
           py::arg("ramp_references") = false, py::arg("contact_selection") = false,
           py::arg("normal_damping") = 100.0, py::arg("switch_time") = 0.05, py::arg("pd_gravity") = false,
           py::arg("release_time") = 2.0)
      .def_property_readonly("nv", [](const PyController& c) { return c.robot->nv(); })
      .def_property_readonly("n_particles", [](PyController& c) { return c.locked([&] { return c.ctl->workspace().settings().n_particles; }); })
      .def_property_readonly("n_threads", [](PyController& c) { return c.locked([&] { return c.ctl->workspace().settings().n_threads; }); })
      .def_property_readonly("dt", [](PyController& c) { return c.locked([&] { return c.ctl->workspace().settings().dt; }); })
      .def(
          "reset",
          [](PyController& c, const py::handle& theta0, std::uint64_t seed) {
            const Vector q0 = as_vec(theta0, "theta0", c.robot->nv());
            c.locked([&] { c.ctl->reset(q0, seed); });
          },
          py::arg("theta0"), py::arg("seed"), "Start at time 0 from the measured angles theta0 (nv), reseeding.")
      .def(
          "__call__",
          [](PyController& c, double t, const py::handle& q, const py::handle& v) {
            const Index n = c.robot->nv();
            const Vector theta = as_vec(q, "q", n), vel = as_vec(v, "v", n);
            return to_numpy(c.locked([&] { return Vector(c.ctl->command(t, theta, vel)); }));
          },
          py::arg("t"), py::arg("q"), py::arg("v"),
          "tau_in (nv) of eq. 11 at time t (s) for the measured q, v (nv); a filter step runs first whenever t "
          "reaches the next reference instant. The signature of hmmotion.sim.run's controllers.")
      .def(
          "step",
          [](PyController& c, const py::handle& theta_prev, const py::handle& theta_prev2, const py::handle& vel_prev) {
            const Index n = c.robot->nv();
            const Vector a = as_vec(theta_prev, "theta_prev", n), b = as_vec(theta_prev2, "theta_prev2", n),
                         v = as_vec(vel_prev, "vel_prev", n);
            Vector theta_ref, tau_ref;
            c.locked([&] {
              ParticleWorkspace& ws = c.ctl->workspace();
              particle_step(c.ctl->model(), ws, a, b, v);
              theta_ref = ws.result.theta_ref;
              tau_ref = ws.result.tau_ref;
            });
            return py::make_tuple(to_numpy(theta_ref), to_numpy(tau_ref));
          },
          py::arg("theta_prev"), py::arg("theta_prev2"), py::arg("vel_prev"),
          "One filter step by itself (eqs. 3-9 and resampling) from theta_{t-1}, theta_{t-2} and the velocity at "
          "t-1 (nv each); returns (theta_ref, tau_ref).")
      .def_property_readonly("theta_ref", [](PyController& c) { return to_numpy(c.locked([&] { return Vector(c.ctl->result().theta_ref); })); })
      .def_property_readonly("tau_ref", [](PyController& c) { return to_numpy(c.locked([&] { return Vector(c.ctl->result().tau_ref); })); })
      .def_property_readonly("ess", [](PyController& c) { return c.locked([&] { return c.ctl->result().ess; }); })
      .def_property_readonly("collapsed", [](PyController& c) { return c.locked([&] { return c.ctl->result().collapsed; }); })
      .def_property_readonly("max_log_weight", [](PyController& c) { return c.locked([&] { return c.ctl->result().max_log_weight; }); })
      .def_property_readonly("map_state", [](PyController& c) { return c.locked([&] { return c.ctl->result().map_state; }); })
      .def_property_readonly("contact_phase", [](PyController& c) { return c.locked([&] { return c.ctl->contact_phase(); }); })
      .def_property_readonly("selection_weight", [](PyController& c) {
        return c.locked([&] { return c.ctl->contact_selection() ? c.ctl->contact_selection()->sigma() : 0.0; });
      })
      .def_property_readonly("n_updates", [](PyController& c) { return c.locked([&] { return c.ctl->n_updates(); }); })
      .def_property(
          "torque_limits", [](PyController& c) { return c.locked([&] { return c.ctl->torque_limits(); }); },
          [](PyController& c, bool on) { c.locked([&] { c.ctl->set_torque_limits(on); }); },
          "Clamp every command to the URDF effort limits (default True).")
      .def_property_readonly("torque_limited", [](PyController& c) { return c.locked([&] { return c.ctl->torque_limited(); }); },
                             "Whether the last command was clamped to an effort limit.")
      .def_property_readonly("effort_limits", [](const PyController& c) {
        return to_numpy(Vector(c.robot->effort_limit()));
      })
      .def_property_readonly("particle_states", [](PyController& c) {
        const auto q = c.locked([&] { return c.ctl->workspace().q; });
        py::array_t<Index> a(static_cast<py::ssize_t>(q.size()));
        std::copy(q.begin(), q.end(), a.mutable_data());
        return a;
      })
      .def_property_readonly("particle_angles", [](PyController& c) { return rows_to_numpy(c.locked([&] { return MatrixR(c.ctl->workspace().theta); })); })
      .def_property_readonly("particle_torques", [](PyController& c) { return rows_to_numpy(c.locked([&] { return MatrixR(c.ctl->workspace().tau); })); })
      .def_property_readonly("weights", [](PyController& c) { return to_numpy(c.locked([&] { return Vector(c.ctl->workspace().p); })); })
      .def_property_readonly("log_weights", [](PyController& c) { return to_numpy(c.locked([&] { return Vector(c.ctl->workspace().log_w); })); });

  py::class_<PySelection>(
      m, "ContactSelection",
      "The contact-normal selection of eq. 11 (cpp/include/hmmotion/control/contact_selection.hpp) around any "
      "eq. 11 controller: correct() the measurement, compute tau_11 on it, then apply().")
      .def(py::init([](const std::string& urdf_path, const std::vector<std::string>& locked_joints,
                       const std::string& frame, const py::handle& normal, double damping, double switch_time,
                       double release_time) {
             robot::RobotOptions o;
             o.locked_joints = locked_joints;
             auto out = std::make_unique<PySelection>();
             out->robot = std::make_shared<const robot::Robot>(urdf_path, o);
             const Vector n = as_vec(normal, "normal", 3);
             ContactSelectionSettings cs;
             cs.damping = damping;
             cs.switch_time = switch_time;
             cs.release_time = release_time;
             out->sel = std::make_unique<ContactSelection>(*out->robot, out->robot->frame_id(frame), Vector3(n), cs);
             return out;
           }),
           py::arg("urdf_path"), py::arg("locked_joints"), py::arg("frame"), py::arg("normal"),
           py::arg("damping") = 100.0, py::arg("switch_time") = 0.05, py::arg("release_time") = 2.0)
      .def("reset", [](PySelection& s, double t0) { s.locked([&] { s.sel->reset(t0); }); }, py::arg("t0") = 0.0)
      .def(
          "correct",
          [](PySelection& s, double t, double phase, const py::handle& q, const py::handle& v) {
            const Index n = s.robot->nv();
            const Vector theta = as_vec(q, "theta", n), vel = as_vec(v, "vel", n);
            Vector ct, cv;
            s.locked([&] {
              s.sel->correct(t, phase, theta, vel);
              ct = s.sel->corrected_theta();
              cv = s.sel->corrected_velocity();
            });
            return py::make_tuple(to_numpy(ct), to_numpy(cv));
          },
          py::arg("t"), py::arg("phase"), py::arg("theta"), py::arg("vel"),
          "Step the selection weight to t from the contact-phase estimate and return the corrected (theta, vel).")
      .def(
          "set_anchor",
          [](PySelection& s, const py::handle& q) {
            const Vector a = as_vec(q, "theta_ref", s.robot->nv());
            s.locked([&] { s.sel->set_anchor(a); });
          },
          py::arg("theta_ref"))
      .def(
          "apply",
          [](PySelection& s, const py::handle& q, const py::handle& v, const py::handle& tau, double force) {
            const Index n = s.robot->nv();
            const Vector theta = as_vec(q, "theta", n), vel = as_vec(v, "vel", n), t11 = as_vec(tau, "tau_11", n);
            return to_numpy(s.locked([&] { return Vector(s.sel->apply(theta, vel, t11, force)); }));
          },
          py::arg("theta"), py::arg("vel"), py::arg("tau_11"), py::arg("force"))
      .def_property_readonly("sigma", [](PySelection& s) { return s.locked([&] { return s.sel->sigma(); }); })
      .def_property_readonly("correction_weight", [](PySelection& s) { return s.locked([&] { return s.sel->correction_weight(); }); })
      .def_property_readonly("effective_mass", [](PySelection& s) { return s.locked([&] { return s.sel->effective_mass(); }); });

  m.def(
      "command_torque",
      [](const py::handle& theta_ref, const py::handle& tau_ref, const py::handle& theta, const py::handle& vel,
         const py::handle& kp, const py::handle& kd, const py::handle& w_theta, double dt) {
        const Vector tr = as_vec(theta_ref, "theta_ref", -1);
        const Index n = tr.size();
        CommandGains g;
        g.kp = gain(kp, "kp", n);
        g.kd = gain(kd, "kd", n);
        g.w_theta = gain(w_theta, "w_theta", n);
        g.dt = dt;
        g.validate(n);
        Vector out(n);
        command_torque(g, tr, as_vec(tau_ref, "tau_ref", n), as_vec(theta, "theta", n), as_vec(vel, "vel", n), out);
        return to_numpy(out);
      },
      py::arg("theta_ref"), py::arg("tau_ref"), py::arg("theta"), py::arg("vel"), py::arg("kp"), py::arg("kd"),
      py::arg("w_theta"), py::arg("dt"),
      "Eq. 11: W_theta {Kp (theta_ref - theta) + Kd ((theta_ref - theta) / dt - vel)} + (I - W_theta) tau_ref (nv).");
}
