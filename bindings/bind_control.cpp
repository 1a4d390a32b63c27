// Python bindings of cpp/include/hmmotion/control/ as hmmotion._core.control: the particle controller of seed 001
// (seed 001 sec. 3.2 and eq. 11). Thin: the HMM comes in as its JSON document (GaussianHMM.to_json()), the robot as
// a URDF path (Pinocchio objects cannot cross into pybind11); numpy in and out; the GIL released during a filter step.
// The user API is python/hmmotion/control.py.
#include <memory>
#include <mutex>
#include <optional>

#include "common.hpp"
#include "concurrency.hpp"
#include "hmmotion/control/particle_controller.hpp"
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
  std::unique_ptr<ParticleController> ctl;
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

// a per-joint gain from a settings field: one value broadcast to nv values, or nv values (checked by the C++
// validate() of the settings that holds it)
Vector per_joint(const Vector& v, Index n) { return v.size() == 1 ? Vector::Constant(n, v[0]) : v; }

// a settings field holding per-joint values: a number (one value for every joint) or a 1-D array
Vector field_vec(const py::handle& obj, const char* arg) {
  if (py::isinstance<py::float_>(obj) || py::isinstance<py::int_>(obj)) return gain(obj, arg, 1);
  return as_vec(obj, arg, -1);
}

const char* weighting_name(Weighting w) { return w == Weighting::Joint ? "joint" : "conditional"; }
const char* dynamics_name(Dynamics d) {
  return d == Dynamics::Auto ? "auto" : (d == Dynamics::Chain ? "chain" : "pinocchio");
}

std::string vec_repr(const Vector& v) {
  std::string out = "[";
  for (Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + detail::concat(v[i]);
  return out + "]";
}

// the settings as the controller uses them: per-joint fields broadcast to nv
ParticleSettings resolved(ParticleSettings s, Index nv) {
  if (s.kp.size() == 1) s.kp = per_joint(s.kp, nv);
  if (s.kd.size() == 1) s.kd = per_joint(s.kd, nv);
  s.torque_noise = s.torque_noise.size() == 0 ? Vector::Zero(nv) : per_joint(s.torque_noise, nv);
  return s;
}

CommandGains resolved(CommandGains g, Index nv) {
  g.kp = per_joint(g.kp, nv);
  g.kd = per_joint(g.kd, nv);
  g.w_theta = per_joint(g.w_theta, nv);
  g.validate(nv);
  return g;
}

}  // namespace

void hmmotion_bind_control(py::module_& root) {
  py::module_ m = root.def_submodule(
      "control", "Seed 001's sequential Monte Carlo controller and seed 001 eq. 11 (cpp/include/hmmotion/control)");

  py::class_<ParticleSettings>(
      m, "ParticleSettings",
      "Settings of the particle filter (C++ control::ParticleSettings, seed 001 sec. 3.2). Fields are checked when a "
      "controller is built from them. Per-joint fields take one value (every joint) or nv values.")
      .def(py::init<>())
      .def_readwrite("n_particles", &ParticleSettings::n_particles, "N, >= 1")
      .def_readwrite("dt", &ParticleSettings::dt, "the reference period (s), > 0")
      .def_property(
          "kp", [](const ParticleSettings& s) { return to_numpy(s.kp); },
          [](ParticleSettings& s, const py::handle& v) { s.kp = field_vec(v, "kp"); },
          "seed 001 eq. 3 Kp (1/s^2), one value or nv; empty: zeros")
      .def_property(
          "kd", [](const ParticleSettings& s) { return to_numpy(s.kd); },
          [](ParticleSettings& s, const py::handle& v) { s.kd = field_vec(v, "kd"); },
          "seed 001 eq. 3 Kd (1/s), one value or nv; empty: zeros")
      .def_property(
          "wrench", [](const ParticleSettings& s) { return to_numpy(Vector(s.wrench)); },
          [](ParticleSettings& s, const py::handle& v) { s.wrench = as_vec(v, "wrench", 6); },
          "F_des (6): the wrench the environment applies to the robot at the contact frame, world axes")
      .def_property(
          "wrench_profile", [](const ParticleSettings& s) { return to_numpy(s.wrench_profile); },
          [](ParticleSettings& s, const py::object& v) {
            s.wrench_profile = v.is_none() ? Vector() : as_vec(v, "wrench_profile", -1);
          },
          "(K, each in [0, 1]) the fraction of the wrench per HMM state; empty: 1 in every state")
      .def_property(
          "weighting", [](const ParticleSettings& s) { return std::string(weighting_name(s.weighting)); },
          [](ParticleSettings& s, const std::string& w) {
            if (w == "joint")
              s.weighting = Weighting::Joint;
            else if (w == "conditional")
              s.weighting = Weighting::Conditional;
            else
              throw InvalidArgument("weighting",
                                    "expected \"joint\" (seed 001 eq. 5) or \"conditional\", got \"" + w + "\"");
          },
          "\"joint\" (seed 001 eq. 5 as printed) or \"conditional\" (the proposal divided out)")
      .def_property(
          "torque_noise", [](const ParticleSettings& s) { return to_numpy(s.torque_noise); },
          [](ParticleSettings& s, const py::handle& v) { s.torque_noise = field_vec(v, "torque_noise"); },
          "model-error variance added to the torque block in seed 001 eq. 5 (N^2 m^2), one value or nv")
      .def_property(
          "dynamics", [](const ParticleSettings& s) { return std::string(dynamics_name(s.dynamics)); },
          [](ParticleSettings& s, const std::string& d) {
            if (d == "auto")
              s.dynamics = Dynamics::Auto;
            else if (d == "chain")
              s.dynamics = Dynamics::Chain;
            else if (d == "pinocchio")
              s.dynamics = Dynamics::Pinocchio;
            else
              throw InvalidArgument("dynamics", "expected \"auto\", \"chain\" or \"pinocchio\", got \"" + d + "\"");
          },
          "seed 001 eq. 4's inverse dynamics: \"auto\", \"chain\" or \"pinocchio\"")
      .def_readwrite("n_threads", &ParticleSettings::n_threads, "threads per step, 1..256")
      .def_readwrite("seed", &ParticleSettings::seed, "seeds every RNG stream")
      .def("__repr__", [](const ParticleSettings& s) {
        return detail::concat("ParticleSettings(n_particles=", s.n_particles, ", dt=", s.dt, ", kp=", vec_repr(s.kp),
                              ", kd=", vec_repr(s.kd), ", wrench=", vec_repr(Vector(s.wrench)),
                              ", wrench_profile=", vec_repr(s.wrench_profile), ", weighting='",
                              weighting_name(s.weighting), "', torque_noise=", vec_repr(s.torque_noise), ", dynamics='",
                              dynamics_name(s.dynamics), "', n_threads=", s.n_threads, ", seed=", s.seed, ")");
      });

  py::class_<CommandGains>(m, "CommandGains",
                           "Gains of seed 001 eq. 11 (C++ control::CommandGains): Kp, Kd, the diagonal of W_theta "
                           "(one value or nv each) and dt. Checked when used.")
      .def(py::init<>())
      .def_property(
          "kp", [](const CommandGains& g) { return to_numpy(g.kp); },
          [](CommandGains& g, const py::handle& v) { g.kp = field_vec(v, "kp"); }, "Kp (N m / rad), >= 0")
      .def_property(
          "kd", [](const CommandGains& g) { return to_numpy(g.kd); },
          [](CommandGains& g, const py::handle& v) { g.kd = field_vec(v, "kd"); }, "Kd (N m s / rad), >= 0")
      .def_property(
          "w_theta", [](const CommandGains& g) { return to_numpy(g.w_theta); },
          [](CommandGains& g, const py::handle& v) { g.w_theta = field_vec(v, "w_theta"); },
          "the diagonal of W_theta, each in [0, 1]; W_tau = I - W_theta")
      .def_readwrite("dt", &CommandGains::dt, "the reference period of theta_ref_dot = (theta_ref - theta) / dt (s)")
      .def("__repr__", [](const CommandGains& g) {
        return detail::concat("CommandGains(kp=", vec_repr(g.kp), ", kd=", vec_repr(g.kd),
                              ", w_theta=", vec_repr(g.w_theta), ", dt=", g.dt, ")");
      });

  py::class_<ContactSelectionSettings>(
      m, "ContactSelectionSettings",
      "Settings of the contact-normal selection (C++ control::ContactSelectionSettings). Checked when used.")
      .def(py::init<>())
      .def_readwrite("damping", &ContactSelectionSettings::damping, "b (N s / m) along the normal, >= 0")
      .def_readwrite("switch_time", &ContactSelectionSettings::switch_time, "s: sigma ramps over this time, >= 0")
      .def_readwrite("release_time", &ContactSelectionSettings::release_time,
                     "s: the depth correction fades out over this time after contact, >= 0")
      .def_readwrite("contact_stiffness", &ContactSelectionSettings::contact_stiffness,
                     "k (N/m) of the impact-aware approach: normal damping max(damping, damping_ratio 2 sqrt(k "
                     "Lambda_n)); 0: off")
      .def_readwrite("damping_ratio", &ContactSelectionSettings::damping_ratio,
                     "zeta of the impact-aware approach's damping, >= 0")
      .def_readwrite("release_force_time", &ContactSelectionSettings::release_force_time,
                     "s: the gentle release ramps the pressing force to 0 over this time before sigma falls; 0: off")
      .def_readwrite("hold_until_contact", &ContactSelectionSettings::hold_until_contact,
                     "hold the particle controller's references from sigma = 1 until the contact observer says the "
                     "pen touches (at most hold_timeout s)")
      .def_readwrite("hold_timeout", &ContactSelectionSettings::hold_timeout, "s: the longest hold, > 0")
      .def_readwrite("correction_iterations", &ContactSelectionSettings::correction_iterations,
                     "Newton steps of the exact depth correction after the linear one (0: off, at most 10)")
      .def_readwrite("depth_gravity", &ContactSelectionSettings::depth_gravity,
                     "add W_tau (G(theta) - G(theta_c)) to seed 001 eq. 11's torque (the particle controller)")
      .def("__repr__", [](const ContactSelectionSettings& s) {
        return detail::concat("ContactSelectionSettings(damping=", s.damping, ", switch_time=", s.switch_time,
                              ", release_time=", s.release_time, ", contact_stiffness=", s.contact_stiffness,
                              ", damping_ratio=", s.damping_ratio, ", release_force_time=", s.release_force_time,
                              ", hold_until_contact=", s.hold_until_contact ? "True" : "False",
                              ", hold_timeout=", s.hold_timeout, ", correction_iterations=", s.correction_iterations,
                              ", depth_gravity=", s.depth_gravity ? "True" : "False", ")");
      });

  py::class_<PyController>(
      m, "ParticleController",
      "The particle filter of seed 001 sec. 3.2 at the reference period dt and seed 001 eq. 11 at every call. "
      "Sizes: angles, velocities, torques (nv); wrench (6, world axes, what the environment applies to the robot).")
      .def(py::init([](const std::string& hmm_json, const std::string& urdf_path,
                       const std::vector<std::string>& locked_joints, const std::string& frame,
                       const ParticleSettings& settings, const CommandGains& gains, bool ramp_references,
                       bool pd_gravity, const std::optional<ContactSelectionSettings>& contact_selection) {
             robot::RobotOptions o;
             o.locked_joints = locked_joints;
             auto r = std::make_shared<const robot::Robot>(urdf_path, o);
             const Index n = r->nv();
             auto out = std::make_unique<PyController>();
             out->robot = r;
             out->hmm = io::hmm_file_from_string(hmm_json, "hmm_json").model;
             ParticleSettings s = resolved(settings, n);
             s.frame = r->frame_id(frame);
             out->ctl = std::make_unique<ParticleController>(out->hmm, *r, s, resolved(gains, n), ramp_references);
             out->ctl->set_pd_gravity(pd_gravity);
             if (contact_selection) out->ctl->enable_contact_selection(*contact_selection);
             return out;
           }),
           py::arg("hmm_json"), py::arg("urdf_path"), py::arg("locked_joints"), py::arg("frame"), py::arg("settings"),
           py::arg("gains"), py::arg("ramp_references") = false, py::arg("pd_gravity") = false,
           py::arg("contact_selection") = py::none(),
           "hmm_json: the HMM's JSON document; settings: ParticleSettings (frame is set from `frame`); gains: "
           "CommandGains; contact_selection: ContactSelectionSettings to turn the selection on, or None.")
      .def_property_readonly("nv", [](const PyController& c) { return c.robot->nv(); })
      .def_property_readonly("n_particles",
                             [](PyController& c) {
                               return c.locked([&] { return c.ctl->workspace().settings().n_particles; });
                             })
      .def_property_readonly("n_threads",
                             [](PyController& c) {
                               return c.locked([&] { return c.ctl->workspace().settings().n_threads; });
                             })
      .def_property_readonly("dt",
                             [](PyController& c) { return c.locked([&] { return c.ctl->workspace().settings().dt; }); })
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
          "tau_in (nv) of seed 001 eq. 11 at time t (s) for the measured q, v (nv); a filter step runs first whenever "
          "t "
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
          "One filter step by itself (seed 001 eqs. 3-9 and resampling) from theta_{t-1}, theta_{t-2} and the velocity "
          "at "
          "t-1 (nv each); returns (theta_ref, tau_ref).")
      .def_property_readonly("theta_ref",
                             [](PyController& c) {
                               return to_numpy(c.locked([&] { return Vector(c.ctl->result().theta_ref); }));
                             })
      .def_property_readonly("tau_ref",
                             [](PyController& c) {
                               return to_numpy(c.locked([&] { return Vector(c.ctl->result().tau_ref); }));
                             })
      .def_property_readonly("ess", [](PyController& c) { return c.locked([&] { return c.ctl->result().ess; }); })
      .def_property_readonly("collapsed",
                             [](PyController& c) { return c.locked([&] { return c.ctl->result().collapsed; }); })
      .def_property_readonly("max_log_weight",
                             [](PyController& c) { return c.locked([&] { return c.ctl->result().max_log_weight; }); })
      .def_property_readonly("map_state",
                             [](PyController& c) { return c.locked([&] { return c.ctl->result().map_state; }); })
      .def_property_readonly("contact_phase",
                             [](PyController& c) { return c.locked([&] { return c.ctl->contact_phase(); }); })
      .def_property_readonly("selection_weight",
                             [](PyController& c) {
                               return c.locked([&] {
                                 return c.ctl->contact_selection() ? c.ctl->contact_selection()->sigma() : 0.0;
                               });
                             })
      .def_property_readonly(
          "selection_state",
          [](PyController& c) {
            // read under the lock (which may release the GIL), build the dict after it (with the GIL)
            struct State {
              bool on = false, touched = false, holding = false;
              double v[5] = {0, 0, 0, 0, 0};
            };
            const State st = c.locked([&] {
              State r;
              const ContactSelection* s = c.ctl->contact_selection();
              if (s == nullptr) return r;
              r = {true,
                   s->touched(),
                   s->holding(),
                   {s->sigma(), s->correction_weight(), s->press_weight(), s->normal_damping(), s->contact_estimate()}};
              return r;
            });
            py::dict d;
            if (!st.on) return d;
            const char* names[5] = {"sigma", "correction_weight", "press_weight", "normal_damping", "contact_estimate"};
            for (int i = 0; i < 5; ++i) d[names[i]] = st.v[i];
            d["touched"] = st.touched;
            d["holding"] = st.holding;
            return d;
          },
          "The contact-normal selection's state after the last command (empty without the selection): sigma, "
          "correction_weight, press_weight, normal_damping (N s/m), contact_estimate (N, the contact observer), "
          "touched, holding.")
      .def_property_readonly("n_updates", [](PyController& c) { return c.locked([&] { return c.ctl->n_updates(); }); })
      .def_property(
          "torque_limits", [](PyController& c) { return c.locked([&] { return c.ctl->torque_limits(); }); },
          [](PyController& c, bool on) { c.locked([&] { c.ctl->set_torque_limits(on); }); },
          "Clamp every command to the URDF effort limits (default True).")
      .def_property_readonly(
          "torque_limited", [](PyController& c) { return c.locked([&] { return c.ctl->torque_limited(); }); },
          "Whether the last command was clamped to an effort limit.")
      .def_property_readonly("effort_limits",
                             [](const PyController& c) { return to_numpy(Vector(c.robot->effort_limit())); })
      .def_property_readonly("particle_states",
                             [](PyController& c) {
                               const auto q = c.locked([&] { return c.ctl->workspace().q; });
                               py::array_t<Index> a(static_cast<py::ssize_t>(q.size()));
                               std::copy(q.begin(), q.end(), a.mutable_data());
                               return a;
                             })
      .def_property_readonly("particle_angles",
                             [](PyController& c) {
                               return rows_to_numpy(c.locked([&] { return MatrixR(c.ctl->workspace().theta); }));
                             })
      .def_property_readonly("particle_torques",
                             [](PyController& c) {
                               return rows_to_numpy(c.locked([&] { return MatrixR(c.ctl->workspace().tau); }));
                             })
      .def_property_readonly("weights",
                             [](PyController& c) {
                               return to_numpy(c.locked([&] { return Vector(c.ctl->workspace().p); }));
                             })
      .def_property_readonly("log_weights", [](PyController& c) {
        return to_numpy(c.locked([&] { return Vector(c.ctl->workspace().log_w); }));
      });

  py::class_<PySelection>(
      m, "ContactSelection",
      "The contact-normal selection of seed 001 eq. 11 (cpp/include/hmmotion/control/contact_selection.hpp) around any "
      "seed 001 eq. 11 controller: correct() the measurement, compute tau_11 on it, then apply().")
      .def(py::init([](const std::string& urdf_path, const std::vector<std::string>& locked_joints,
                       const std::string& frame, const py::handle& normal, const ContactSelectionSettings& settings) {
             robot::RobotOptions o;
             o.locked_joints = locked_joints;
             auto out = std::make_unique<PySelection>();
             out->robot = std::make_shared<const robot::Robot>(urdf_path, o);
             const Vector n = as_vec(normal, "normal", 3);
             out->sel =
                 std::make_unique<ContactSelection>(*out->robot, out->robot->frame_id(frame), Vector3(n), settings);
             return out;
           }),
           py::arg("urdf_path"), py::arg("locked_joints"), py::arg("frame"), py::arg("normal"),
           py::arg("settings") = ContactSelectionSettings())
      .def(
          "reset", [](PySelection& s, double t0) { s.locked([&] { s.sel->reset(t0); }); }, py::arg("t0") = 0.0)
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
      .def_property_readonly("correction_weight",
                             [](PySelection& s) { return s.locked([&] { return s.sel->correction_weight(); }); })
      .def_property_readonly("effective_mass",
                             [](PySelection& s) { return s.locked([&] { return s.sel->effective_mass(); }); })
      .def_property_readonly("press_weight",
                             [](PySelection& s) { return s.locked([&] { return s.sel->press_weight(); }); })
      .def_property_readonly("normal_damping",
                             [](PySelection& s) { return s.locked([&] { return s.sel->normal_damping(); }); })
      .def_property_readonly("contact_estimate",
                             [](PySelection& s) { return s.locked([&] { return s.sel->contact_estimate(); }); })
      .def_property_readonly("touched", [](PySelection& s) { return s.locked([&] { return s.sel->touched(); }); });

  m.def(
      "command_torque",
      [](const py::handle& theta_ref, const py::handle& tau_ref, const py::handle& theta, const py::handle& vel,
         const CommandGains& gains) {
        const Vector tr = as_vec(theta_ref, "theta_ref", -1);
        const Index n = tr.size();
        const CommandGains g = resolved(gains, n);
        Vector out(n);
        command_torque(g, tr, as_vec(tau_ref, "tau_ref", n), as_vec(theta, "theta", n), as_vec(vel, "vel", n), out);
        return to_numpy(out);
      },
      py::arg("theta_ref"), py::arg("tau_ref"), py::arg("theta"), py::arg("vel"), py::arg("gains"),
      "Seed 001 eq. 11: W_theta {Kp (theta_ref - theta) + Kd ((theta_ref - theta) / dt - vel)} + (I - W_theta) "
      "tau_ref (nv), with the CommandGains `gains`.");
}
