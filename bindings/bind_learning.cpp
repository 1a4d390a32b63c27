// Python bindings of reference-point-weighted EM (cpp/include/hmmotion/learning/).
#include "common.hpp"
#include "hmmotion/learning/key_points.hpp"
#include "hmmotion/learning/movement_library.hpp"
#include "hmmotion/learning/reference_em.hpp"
#include "py_hmm.hpp"

namespace py = pybind11;
using namespace hmmotion;
using namespace hmmotion::bind;

namespace {

/// candidates: a list (demonstrations) of lists (candidate reference points) of T_l x D arrays.
struct CandidateArgs {
  std::vector<std::vector<Array>> arrays;
  learning::CandidateSets sets;
};

CandidateArgs candidates_from(const py::handle& obj) {
  if (!py::isinstance<py::sequence>(obj) || py::isinstance<py::str>(obj))
    throw InvalidArgument("candidates", "expected a list (one per demonstration) of lists of 2-D arrays");
  py::sequence outer = py::reinterpret_borrow<py::sequence>(obj);
  CandidateArgs out;
  out.arrays.resize(outer.size());
  out.sets.resize(outer.size());
  for (size_t l = 0; l < outer.size(); ++l) {
    const std::string name = "candidates[" + std::to_string(l) + "]";
    SeqArgs s = as_seq_list(outer[l], name.c_str());
    out.arrays[l] = std::move(s.arrays);
    for (const auto& a : out.arrays[l]) out.sets[l].push_back(view(a));
  }
  return out;
}

std::vector<std::vector<double>> weights_from(const py::object& w) {
  if (w.is_none()) return {};
  return w.cast<std::vector<std::vector<double>>>();
}

}  // namespace

void hmmotion_bind_learning(py::module_& root) {
  py::module_ m =
      root.def_submodule("learning", "Reference-point-weighted EM of seed 000 (cpp/include/hmmotion/learning)");
  m.def(
      "init_reference",
      [](PyHMM& p, const py::object& cand, const py::object& w, double var_floor, int max_iter) {
        CandidateArgs c = candidates_from(cand);
        auto weights = weights_from(w);
        learning::ReferenceEMWorkspace ws;
        p.train([&](hmm::GaussianHMM& m, hmm::TrainWorkspace&) {
          learning::init_reference_model(m, c.sets, weights, var_floor, max_iter, ws);
          return 0;
        });
      },
      py::arg("model"), py::arg("candidates"), py::arg("weights") = py::none(), py::arg("var_floor") = 1e-3,
      py::arg("max_iter") = 20, "HTK-style initialisation from every candidate sequence weighted by `weights`.");
  m.def(
      "reference_em",
      [](PyHMM& p, const py::object& cand, const py::object& w, int n_iter, double tol, double prune,
         const std::string& algo, bool update_weights, const py::object& callback, const std::string& kernels) {
        CandidateArgs c = candidates_from(cand);
        auto weights = weights_from(w);
        learning::ReferenceEMSettings st;
        st.n_iter = n_iter;
        st.tol = tol;
        st.prune = prune;
        st.algorithm = algorithm_from(algo);
        st.kernels = bind::kernels_from(kernels);
        st.update_weights = update_weights;
        if (!callback.is_none())
          st.progress = [&callback](int it, double J) {
            py::gil_scoped_acquire acquire;
            py::object r = callback(it, J);
            return r.is_none() || r.cast<bool>();
          };
        learning::ReferenceEMWorkspace ws;
        const learning::ReferenceEMResult r = p.train([&](hmm::GaussianHMM& m, hmm::TrainWorkspace&) {
          return learning::reference_em(m, c.sets, weights, st, ws);
        });
        py::dict out;
        out["weights"] = r.weights;
        out["weight_history"] = r.weight_history;
        out["history"] = r.history;
        out["n_iter"] = r.n_iter;
        out["converged"] = r.converged;
        out["log_likelihoods"] = ws.loglik;
        return out;
      },
      py::arg("model"), py::arg("candidates"), py::arg("weights") = py::none(), py::arg("n_iter") = 50,
      py::arg("tol") = 1e-4, py::arg("prune") = 1e-20, py::arg("algorithm") = "scaling",
      py::arg("update_weights") = true, py::arg("callback") = py::none(), py::arg("kernels") = "auto",
      "Reference-point-weighted EM (seed 000 eq. 8, A.7-A.13) from the model's parameters; returns a dict with "
      "weights, weight_history, history (objective per iteration), n_iter, converged, log_likelihoods (last "
      "E-step, per demonstration and candidate; -inf for pruned candidates).");
  m.def(
      "reference_log_likelihood",
      [](PyHMM& p, const py::object& cand, const py::object& w, const std::string& algo, const std::string& kernels) {
        CandidateArgs c = candidates_from(cand);
        auto weights = weights_from(w);
        if (weights.empty()) weights = learning::uniform_weights(c.sets);
        const hmm::Algorithm al = algorithm_from(algo);
        const hmm::Kernels kr = bind::kernels_from(kernels);
        learning::ReferenceEMWorkspace ws;
        const double J = p.read([&](const hmm::GaussianHMM& m) {
          learning::check_candidates(m, c.sets, weights);
          return learning::reference_log_likelihood(m, c.sets, weights, ws, al, kr);
        });
        return py::make_tuple(J, ws.loglik);
      },
      py::arg("model"), py::arg("candidates"), py::arg("weights") = py::none(), py::arg("algorithm") = "scaling",
      py::arg("kernels") = "auto", "(objective of seed 000 eq. 8, log P(z_{l,r}) per demonstration and candidate).");

  // --- the movement library of seed 002 section 4.5.2 ---
  py::enum_<learning::EndCorrection>(m, "EndCorrection", "How MovementLibrary imposes seed 002 eq. 4.14.")
      .value("Projection", learning::EndCorrection::Projection)
      .value("LinearBlend", learning::EndCorrection::LinearBlend);
  py::enum_<learning::ResidualCorrection>(m, "ResidualCorrection",
                                          "Whether MovementLibrary makes every example reproduce itself for k > 1.")
      .value("None_", learning::ResidualCorrection::None)
      .value("Exact", learning::ResidualCorrection::Exact);
  py::class_<learning::MovementLibrarySettings>(
      m, "MovementLibrarySettings", "Settings of MovementLibrary (cpp/include/hmmotion/learning/movement_library.hpp).")
      .def(py::init<>())
      .def_property(
          "fit",
          [](py::object self) {
            auto& s = self.cast<learning::MovementLibrarySettings&>();
            return py::cast(&s.fit, py::return_value_policy::reference_internal, self);
          },
          [](learning::MovementLibrarySettings& s, const py::object& f) {
            s.fit = f.cast<trajectory::BSplineFitSettings>();
          },
          "the B-spline fit (a trajectory.BSplineFitSettings, bound in place)")
      .def_property(
          "query_scale", [](const learning::MovementLibrarySettings& s) { return to_numpy(s.query_scale); },
          [](learning::MovementLibrarySettings& s, const py::object& v) {
            if (v.is_none()) {
              s.query_scale = Vector();
              return;
            }
            Array a = as_2d(v, "query_scale", 1);
            s.query_scale = Eigen::Map<const Vector>(a.data(), a.shape(0));
          },
          "per query component weights (empty: ones)")
      .def_readwrite("ends_from_samples", &learning::MovementLibrarySettings::ends_from_samples,
                     "q_i's ends from the recorded samples (True) or from the fitted spline (False, literal)")
      .def_readwrite("constrain_ends", &learning::MovementLibrarySettings::constrain_ends, "impose seed 002 eq. 4.14")
      .def_readwrite("support_widening", &learning::MovementLibrarySettings::support_widening,
                     "0: literal (no support -> error); rho > 1: widen the kernels to reach the nearest example")
      .def_readwrite("bandwidth_neighbours", &learning::MovementLibrarySettings::bandwidth_neighbours,
                     "k of a_i (1: seed 002 eq. 4.18; k > 1: k-th nearest example; 0: by leave-one-out)")
      .def_readwrite("bandwidth_candidates", &learning::MovementLibrarySettings::bandwidth_candidates,
                     "candidate k for bandwidth_neighbours = 0 (empty: 1 .. min(NumEx - 1, 10))")
      .def_readwrite("end_correction", &learning::MovementLibrarySettings::end_correction,
                     "EndCorrection.Projection (literal) or LinearBlend")
      .def_readwrite(
          "residual_correction", &learning::MovementLibrarySettings::residual_correction,
          "ResidualCorrection.None_ (literal) or Exact (k = 1 interpolation of the k-th-neighbour residuals)");

  using Lib = learning::MovementLibrary;
  auto query_dict = [](const learning::MovementQueryResult& r) {
    py::dict out;
    out["coef"] = to_numpy(r.coef);
    out["weights"] = to_numpy(r.weights);
    out["scale"] = r.scale;
    out["duration"] = r.duration;
    return out;
  };
  auto as_vector = [](const py::object& o, const char* arg) {
    Array a = as_2d(o, arg, 1);
    return Vector(Eigen::Map<const Vector>(a.data(), a.shape(0)));
  };
  py::class_<Lib, std::shared_ptr<Lib>>(m, "MovementLibrary",
                                        "Locally weighted regression over B-spline coefficients (seed 002 eqs. "
                                        "4.10-4.18); queries are const and run without the GIL.")
      .def(py::init([as_vector](const py::object& examples, const py::object& durations, const py::object& features,
                                const learning::MovementLibrarySettings& st) {
             if (py::isinstance<py::sequence>(examples) && !py::isinstance<py::str>(examples) && py::len(examples) == 0)
               throw InvalidArgument("examples", "expected at least one example (the library is empty)");
             SeqArgs s = as_seq_list(examples, "examples");
             const Vector T = as_vector(durations, "durations");
             MatrixR F;
             if (!features.is_none()) {
               Array f = as_2d(features, "features");
               F = view(f);
             }
             py::gil_scoped_release release;
             return std::make_shared<Lib>(s.views, T, F, st);
           }),
           py::arg("examples"), py::arg("durations"), py::arg("features") = py::none(),
           py::arg_v("settings", learning::MovementLibrarySettings{}, "MovementLibrarySettings()"))
      .def_static(
          "from_coefficients",
          [](const py::object& coef, const py::object& queries, const learning::MovementLibrarySettings& st) {
            SeqArgs c = as_seq_list(coef, "coef");
            std::vector<MatrixR> cm;
            for (const auto& v : c.views) cm.push_back(v);
            Array q = as_2d(queries, "queries");
            return std::make_shared<Lib>(Lib::from_coefficients(cm, view(q), st));
          },
          py::arg("coef"), py::arg("queries"),
          py::arg_v("settings", learning::MovementLibrarySettings{}, "MovementLibrarySettings()"))
      .def_property_readonly("n_examples", &Lib::n_examples)
      .def_property_readonly("dim", &Lib::dim)
      .def_property_readonly("n_basis", &Lib::n_basis)
      .def_property_readonly("query_size", &Lib::query_size)
      .def_property_readonly("n_features", &Lib::n_features)
      .def_property_readonly("coefficients",
                             [](const Lib& l) {
                               py::list out;
                               for (const auto& c : l.coefficients()) out.append(to_numpy(c));
                               return out;
                             })
      .def_property_readonly("queries", [](const Lib& l) { return to_numpy(l.queries()); })
      .def_property_readonly("bandwidths", [](const Lib& l) { return to_numpy(l.bandwidths()); })
      .def_property_readonly("residuals",
                             [](const Lib& l) {
                               py::list out;
                               for (const auto& r : l.residuals()) out.append(to_numpy(r));
                               return out;
                             })
      .def_property_readonly("bandwidth_neighbours", &Lib::bandwidth_neighbours)
      .def_property_readonly("bandwidth_cv_candidates", &Lib::bandwidth_cv_candidates)
      .def_property_readonly("bandwidth_cv_error", &Lib::bandwidth_cv_error)
      .def_property_readonly("fit_rms", [](const Lib& l) { return l.fit_result().rms; })
      .def_property_readonly("cv_candidates", [](const Lib& l) { return l.fit_result().candidates; })
      .def_property_readonly("cv_error", [](const Lib& l) { return l.fit_result().cv_error; })
      .def(
          "query",
          [query_dict, as_vector](const Lib& l, const py::object& q) {
            const Vector qv = as_vector(q, "query");
            learning::MovementQueryResult r;
            {
              py::gil_scoped_release release;
              learning::MovementQueryWorkspace ws;
              l.query(qv, r, ws);
            }
            return query_dict(r);
          },
          py::arg("query"), "dict(coef N x D, weights, scale, duration) for q = [x_start, x_end, T, features].")
      .def(
          "generate",
          [as_vector](const Lib& l, const py::object& q, Index n) {
            const Vector qv = as_vector(q, "query");
            MatrixR out;
            {
              py::gil_scoped_release release;
              out = l.generate(qv, n);
            }
            return to_numpy(out);
          },
          py::arg("query"), py::arg("n"), "M(q; t) at n equally spaced times over [0, T] (n x D).")
      .def(
          "distance",
          [as_vector](const Lib& l, Index i, const py::object& q) { return l.distance(i, as_vector(q, "query")); },
          py::arg("i"), py::arg("query"), "d_i(q) of seed 002 eq. 4.16.")
      .def_static("tricube", &Lib::tricube, py::arg("d"), "K(d) of seed 002 eq. 4.17.");

  // --- common key points (seed 002 sec. 4.4) ---
  py::class_<learning::CommonKeyPointSettings>(
      m, "CommonKeyPointSettings", "Settings of common_key_points (cpp/include/hmmotion/learning/key_points.hpp).")
      .def(py::init<>())
      .def_readwrite("n_states", &learning::CommonKeyPointSettings::n_states, "K (0: the longest sequence's length)")
      .def_readwrite("skip", &learning::CommonKeyPointSettings::skip, "states a transition may skip")
      .def_readwrite("min_fraction", &learning::CommonKeyPointSettings::min_fraction,
                     "fraction of the sequences whose Viterbi path must visit a common state")
      .def_readwrite("n_iter", &learning::CommonKeyPointSettings::n_iter, "Baum-Welch iterations at most")
      .def_readwrite("var_floor_rel", &learning::CommonKeyPointSettings::var_floor_rel,
                     "variance floor relative to the global variance");
  m.def(
      "common_key_points",
      [](const py::object& seqs, const learning::CommonKeyPointSettings& st) {
        SeqArgs s = as_seq_list(seqs, "sequences");
        learning::CommonKeyPointResult r;
        {
          py::gil_scoped_release release;
          r = learning::common_key_points(s.views, st);
        }
        py::dict out;
        out["means"] = to_numpy(r.model.means);
        out["variances"] = to_numpy(r.model.variances);
        out["transmat"] = to_numpy(MatrixR(r.model.transmat));
        out["startprob"] = to_numpy(r.model.startprob);
        py::list paths;
        for (const auto& p : r.paths) paths.append(std::vector<Index>(p.data(), p.data() + p.size()));
        out["paths"] = paths;
        out["common_states"] = r.common_states;
        out["points"] = to_numpy(r.points);
        out["history"] = r.history;
        return out;
      },
      py::arg("sequences"), py::arg_v("settings", learning::CommonKeyPointSettings{}, "CommonKeyPointSettings()"),
      "Baum-Welch over every key-point sequence, the Viterbi path of each and the common key points: dict(means, "
      "variances, transmat, startprob, paths, common_states, points, history).");
}
