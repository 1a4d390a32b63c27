// Python bindings of seed 003's learning pieces (cpp/include/hmmotion/learning/{association,online_recognition,
// key_features,speed_adaptation,nac}.hpp): the submodule _core.association.
#include "common.hpp"
#include "hmmotion/learning/association.hpp"
#include "hmmotion/learning/key_features.hpp"
#include "hmmotion/learning/nac.hpp"
#include "hmmotion/learning/online_recognition.hpp"
#include "hmmotion/learning/speed_adaptation.hpp"
#include "py_hmm.hpp"

namespace py = pybind11;
using namespace hmmotion;
using namespace hmmotion::bind;

namespace {

std::vector<hmm::GaussianHMM> snapshots(const std::vector<std::shared_ptr<PyHMM>>& models, const char* arg) {
  std::vector<hmm::GaussianHMM> out;
  for (size_t c = 0; c < models.size(); ++c) {
    HMMOTION_CHECK_ARG(models[c] != nullptr, arg, "expected a model at ", c, ", got None");
    out.push_back(models[c]->snapshot());
  }
  return out;
}

Vector as_vec(const py::object& o, const char* arg) {
  if (o.is_none()) return Vector();
  Array a = as_2d(o, arg, 1);
  return Eigen::Map<const Vector>(a.data(), a.shape(0));
}

learning::StateEstimate states_from(const std::string& s) {
  if (s == "viterbi") return learning::StateEstimate::Viterbi;
  if (s == "posterior") return learning::StateEstimate::Posterior;
  throw InvalidArgument("states", "expected \"viterbi\" or \"posterior\", got \"" + s + "\"");
}

const char* states_name(learning::StateEstimate s) {
  return s == learning::StateEstimate::Viterbi ? "viterbi" : "posterior";
}

py::dict assoc_dict(const learning::AssociationResult& r) {
  py::dict d;
  d["trajectory"] = to_numpy(r.trajectory);
  d["conditional_means"] = to_numpy(r.conditional_means);
  d["conditional_vars"] = to_numpy(r.conditional_vars);
  d["gamma"] = to_numpy(r.gamma);
  d["path"] = py::cast(std::vector<Index>(r.path.data(), r.path.data() + r.path.size()));
  d["log_likelihood"] = r.log_likelihood;
  d["observed_dims"] = r.observed_dims;
  d["unobserved_dims"] = r.unobserved_dims;
  return d;
}

py::dict step_dict(const learning::OnlineStep& s) {
  py::dict d;
  d["n_frames"] = s.n_frames;
  d["log_prefix"] = to_numpy(s.log_prefix);
  d["log_complete"] = to_numpy(s.log_complete);
  d["posterior"] = to_numpy(s.posterior);
  d["best"] = s.best;
  d["confidence"] = s.confidence;
  return d;
}

}  // namespace

void hmmotion_bind_learning_association(py::module_& root) {
  py::module_ m =
      root.def_submodule("association",
                         "Seed 003: association, recognition from partial observation, key features, speed adaptation, "
                         "natural actor-critic (cpp/include/hmmotion/learning)");

  m.def(
      "condition_states",
      [](PyHMM& p, const std::vector<Index>& observed) {
        const learning::StateConditionals sc =
            p.read([&](const hmm::GaussianHMM& g) { return learning::condition_states(g, observed); });
        py::dict d;
        d["observed"] = sc.observed;
        d["unobserved"] = sc.unobserved;
        d["mean_o"] = to_numpy(sc.mean_o);
        d["mean_u"] = to_numpy(sc.mean_u);
        py::list gains, covs;
        for (size_t k = 0; k < sc.gain.size(); ++k) {
          gains.append(to_numpy(MatrixR(sc.gain[k])));
          covs.append(to_numpy(MatrixR(sc.cov[k])));
        }
        d["gain"] = gains;
        d["cov"] = covs;
        return d;
      },
      py::arg("model"), py::arg("observed"),
      "Per-state Gaussian conditioning of the other model dimensions on `observed`: dict with observed, unobserved, "
      "mean_o (K x Do), mean_u (K x Du), gain (K of Du x Do), cov (K of Du x Du).");

  py::class_<learning::AssociationSettings>(
      m, "AssociationSettings",
      "Settings of associate and associate_chain (C++ learning::AssociationSettings, learning/association.hpp). "
      "Fields are checked when set (a bad value raises InvalidArgument naming the field).")
      .def(py::init<>())
      .def(py::init([](const std::string& states, bool smooth, const std::string& kernels) {
             learning::AssociationSettings st;
             st.states = states_from(states);
             st.smooth = smooth;
             st.kernels = kernels_from(kernels);
             return st;
           }),
           py::arg("states") = "viterbi", py::arg("smooth") = true, py::arg("kernels") = "auto")
      .def_property(
          "states", [](const learning::AssociationSettings& s) { return std::string(states_name(s.states)); },
          [](learning::AssociationSettings& s, const std::string& v) { s.states = states_from(v); },
          "\"viterbi\" (each frame its Viterbi state's conditional) or \"posterior\" (the moment-matched mixture)")
      .def_readwrite("smooth", &learning::AssociationSettings::smooth,
                     "MLPG over the unobserved static and dynamic features (True) or the per-frame conditional means")
      .def_property(
          "kernels", [](const learning::AssociationSettings& s) { return std::string(hmm::to_string(s.kernels)); },
          [](learning::AssociationSettings& s, const std::string& v) { s.kernels = kernels_from(v); },
          "\"auto\", \"reference\", \"scalar\" or \"avx2\" (hmm/kernels.hpp)")
      .def("__repr__", [](const learning::AssociationSettings& s) {
        return std::string("AssociationSettings(states='") + states_name(s.states) +
               "', smooth=" + (s.smooth ? "True" : "False") + ", kernels='" + hmm::to_string(s.kernels) + "')";
      });

  m.def(
      "associate",
      [](PyHMM& p, const std::vector<std::vector<double>>& windows, double dt, const std::vector<Index>& observed,
         const py::object& x, const learning::AssociationSettings& st) {
        Array a = as_2d(x, "x_observed");
        const trajectory::DeltaWindows w(windows, dt);
        const learning::AssociationResult r =
            p.read([&](const hmm::GaussianHMM& g) { return learning::associate(g, w, observed, view(a), st); });
        return assoc_dict(r);
      },
      py::arg("model"), py::arg("windows"), py::arg("dt"), py::arg("observed_static"), py::arg("x_observed"),
      py::arg_v("settings", learning::AssociationSettings{}, "AssociationSettings()"),
      "Associate the unobserved static dimensions from the observed ones (learning/association.hpp).");

  m.def(
      "associate_chain",
      [](PyHMM& te, const std::vector<std::vector<double>>& te_windows, double te_dt,
         const std::vector<Index>& te_object, const std::vector<Index>& te_effector, PyHMM& body,
         const std::vector<std::vector<double>>& body_windows, double body_dt, const std::vector<Index>& body_effector,
         const py::object& x, const learning::AssociationSettings& st) {
        Array a = as_2d(x, "x_object");
        const trajectory::DeltaWindows tw(te_windows, te_dt), bw(body_windows, body_dt);
        const hmm::GaussianHMM tm = te.snapshot(), bm = body.snapshot();
        learning::ChainResult r;
        {
          py::gil_scoped_release release;
          r = learning::associate_chain(tm, tw, te_object, te_effector, bm, bw, body_effector, view(a), st);
        }
        return py::make_tuple(assoc_dict(r.effector), assoc_dict(r.body));
      },
      py::arg("te_model"), py::arg("te_windows"), py::arg("te_dt"), py::arg("te_object"), py::arg("te_effector"),
      py::arg("body_model"), py::arg("body_windows"), py::arg("body_dt"), py::arg("body_effector"), py::arg("x_object"),
      py::arg_v("settings", learning::AssociationSettings{}, "AssociationSettings()"),
      "Object -> effector (TE-HMM) -> whole body (B-HMM), seed 003 Fig. 2: (effector dict, body dict).");

  m.def(
      "recognise_partial",
      [](const std::vector<std::shared_ptr<PyHMM>>& models, const std::vector<Index>& observed, const py::object& x,
         const py::object& log_prior, const std::string& kernels) {
        const auto ms = snapshots(models, "models");
        Array a = as_2d(x, "x");
        const Vector lp = as_vec(log_prior, "log_prior");
        const hmm::Kernels kr = kernels_from(kernels);
        learning::RecognitionResult r;
        {
          py::gil_scoped_release release;
          r = learning::recognise_partial(ms, observed, view(a), lp, kr);
        }
        py::dict d;
        d["log_likelihoods"] = to_numpy(r.log_likelihoods);
        d["posterior"] = to_numpy(r.posterior);
        d["best"] = r.best;
        return d;
      },
      py::arg("models"), py::arg("observed"), py::arg("x"), py::arg("log_prior") = py::none(),
      py::arg("kernels") = "auto", "Offline recognition from partial observation (learning/online_recognition.hpp).");

  py::class_<learning::OnlineRecognizer, std::shared_ptr<learning::OnlineRecognizer>>(
      m, "OnlineRecognizer", "Frame-by-frame recognition from partial observation; one per stream.")
      .def(py::init([](const std::vector<std::shared_ptr<PyHMM>>& models, const std::vector<Index>& observed,
                       const py::object& log_prior) {
             return std::make_shared<learning::OnlineRecognizer>(snapshots(models, "models"), observed,
                                                                 as_vec(log_prior, "log_prior"));
           }),
           py::arg("models"), py::arg("observed"), py::arg("log_prior") = py::none())
      .def("reset", &learning::OnlineRecognizer::reset)
      .def(
          "push",
          [](learning::OnlineRecognizer& r, const py::object& frame) {
            Array a = as_2d(frame, "frame", 1);
            return step_dict(r.push(Eigen::Map<const Vector>(a.data(), a.shape(0))));
          },
          py::arg("frame"),
          "Advance by one frame; dict n_frames, log_prefix, log_complete, posterior, best, confidence.")
      .def_property_readonly("step", [](const learning::OnlineRecognizer& r) { return step_dict(r.step()); })
      .def_property_readonly("n_models", &learning::OnlineRecognizer::n_models)
      .def_property_readonly("n_observed", &learning::OnlineRecognizer::n_observed);

  m.def(
      "key_features",
      [](const std::vector<std::shared_ptr<PyHMM>>& parts, double threshold, const std::string& measure,
         const std::vector<Index>& dims) {
        learning::KeyFeatureSettings st;
        st.threshold = threshold;
        if (measure == "variance")
          st.measure = learning::SpreadMeasure::Variance;
        else if (measure == "std")
          st.measure = learning::SpreadMeasure::StandardDeviation;
        else
          throw InvalidArgument("measure", "expected \"variance\" or \"std\", got \"" + measure + "\"");
        st.dims = dims;
        const learning::KeyFeatureResult r = learning::key_features(snapshots(parts, "part_models"), st);
        py::dict d;
        py::list spread;
        for (const auto& s : r.spread) spread.append(to_numpy(s));
        d["spread"] = spread;
        d["key_states"] = r.key_states;
        d["key_parts"] = r.key_parts;
        d["best_part"] = r.best_part;
        d["best_state"] = r.best_state;
        return d;
      },
      py::arg("part_models"), py::arg("threshold") = 0.02, py::arg("measure") = "variance",
      py::arg("dims") = std::vector<Index>{}, "Seed 003 sec. III step 3 (learning/key_features.hpp).");

  m.def(
      "observed_state_durations",
      [](const std::vector<Index>& path, Index n_states) {
        VectorI p = Eigen::Map<const VectorI>(path.data(), static_cast<Index>(path.size()));
        return to_numpy(learning::observed_state_durations(p, n_states));
      },
      py::arg("path"), py::arg("n_states"));
  m.def(
      "speed_scale",
      [](PyHMM& p, const py::object& d, Index i) {
        const Vector dv = as_vec(d, "observed_durations");
        return p.read([&](const hmm::GaussianHMM& g) { return learning::speed_scale(g, dv, i); });
      },
      py::arg("model"), py::arg("observed_durations"), py::arg("i") = 1, "Seed 003 eq. 11.");
  m.def(
      "adapt_speed",
      [](PyHMM& p, double s, bool clamp) {
        learning::SpeedSettings st;
        st.clamp = clamp;
        const hmm::GaussianHMM a = p.read([&](const hmm::GaussianHMM& g) { return learning::adapt_speed(g, s, st); });
        return to_numpy(MatrixR(a.transmat));
      },
      py::arg("model"), py::arg("s"), py::arg("clamp") = false,
      "Seed 003 eq. 12: the adapted transition matrix (K x K).");

  py::class_<learning::NACSettings>(m, "NACSettings", "Settings of NaturalActorCritic (learning/nac.hpp).")
      .def(py::init<>())
      .def_readwrite("gamma", &learning::NACSettings::gamma, "discount of seed 003 eq. 7, (0, 1]")
      .def_readwrite("alpha", &learning::NACSettings::alpha, "learning rate of seed 003 eq. 8")
      .def_readwrite("beta", &learning::NACSettings::beta, "forgetting of seed 003 eqs. 9-10, [0, 1]")
      .def_readwrite("window", &learning::NACSettings::window, "episodes over which w must have converged")
      .def_readwrite("angle_tol", &learning::NACSettings::angle_tol, "radians")
      .def_readwrite("w_max", &learning::NACSettings::w_max, "upper limit on |w|")
      .def_readwrite("baseline", &learning::NACSettings::baseline, "regress on [phi; 1] (named extension)")
      .def_readwrite("seed", &learning::NACSettings::seed, "exploration seed")
      .def_readwrite("context_baseline", &learning::NACSettings::context_baseline,
                     "regress on [phi; 1; e; e e'] (named extension)")
      .def_readwrite("min_episodes", &learning::NACSettings::min_episodes,
                     "episodes since the last update before w is solved");
  using NAC = learning::NaturalActorCritic;
  py::class_<NAC, std::shared_ptr<NAC>>(m, "NaturalActorCritic",
                                        "Episodic NAC on the key state's mean (seed 003 eqs. 1-10); one per thread.")
      .def(py::init([](Index E, const py::object& mu, const py::object& var, const learning::NACSettings& st) {
             return std::make_shared<NAC>(E, as_vec(mu, "key_mean"), as_vec(var, "key_var"), st);
           }),
           py::arg("n_context"), py::arg("key_mean"), py::arg("key_var"),
           py::arg_v("settings", learning::NACSettings{}, "NACSettings()"))
      .def(
          "key_mean", [](const NAC& n, const py::object& e) { return to_numpy(n.key_mean(as_vec(e, "e"))); },
          py::arg("e"), "Seed 003 eq. 1.")
      .def(
          "sample", [](NAC& n, const py::object& e, Index T) { return to_numpy(n.sample(as_vec(e, "e"), T)); },
          py::arg("e"), py::arg("n_frames"))
      .def(
          "observe",
          [](NAC& n, const py::object& e, const py::object& x, double penalty) {
            Array a = as_2d(x, "x_mod");
            const learning::NACStep& s = n.observe(as_vec(e, "e"), view(a), penalty);
            py::dict d;
            d["episode"] = s.episode;
            d["updated"] = s.updated;
            d["n_updates"] = s.n_updates;
            d["penalty"] = s.penalty;
            d["w"] = to_numpy(s.w);
            return d;
          },
          py::arg("e"), py::arg("x_mod"), py::arg("penalty"))
      .def_property(
          "theta", [](const NAC& n) { return to_numpy(n.theta()); },
          [](NAC& n, const py::object& t) {
            Array a = as_2d(t, "theta");
            n.set_theta(view(a));
          });
}
