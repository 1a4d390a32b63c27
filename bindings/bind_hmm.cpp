// Python bindings of the Gaussian HMM (cpp/include/hmmotion/hmm/). Thin: numpy in and out, sizes checked
// here with errors naming the argument, the GIL released in training and batch scoring.
#include <cmath>
#include <memory>

#include "common.hpp"
#include "hmmotion/hmm/batch.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/durations.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/init.hpp"
#include "hmmotion/hmm/reference.hpp"
#include "hmmotion/hmm/sampling.hpp"
#include "hmmotion/hmm/viterbi.hpp"
#include "hmmotion/io/json.hpp"
#include "py_hmm.hpp"

namespace py = pybind11;
using namespace hmmotion;
using namespace hmmotion::bind;

namespace {

hmm::Topology make_topology(const py::object& topology, Index n_states, Index skip, bool require_end) {
  if (py::isinstance<py::str>(topology)) {
    const std::string t = topology.cast<std::string>();
    if (t == "left-to-right" || t == "ltr") return hmm::Topology::left_to_right(n_states, skip, require_end);
    if (t == "ergodic" || t == "full") return hmm::Topology::ergodic(n_states);
    throw InvalidArgument("topology", "expected \"left-to-right\", \"ergodic\" or a K x K 0/1 mask, got \"" + t + "\"");
  }
  Array mask = as_2d(topology, "topology");
  HMMOTION_CHECK_ARG(mask.shape(0) == n_states && mask.shape(1) == n_states, "topology", "expected a ", n_states, " x ",
                     n_states, " mask, got (", mask.shape(0), ", ", mask.shape(1), ")");
  Matrix m = view(mask);
  return hmm::Topology::from_mask(m);
}

std::vector<double> weights_from(const py::object& w, size_t n) {
  if (w.is_none()) return {};
  Array a = Array::ensure(w);
  if (!a || a.ndim() != 1) throw InvalidArgument("weights", "expected a 1-D array of sequence weights");
  std::vector<double> out(a.data(), a.data() + a.size());
  HMMOTION_CHECK_ARG(out.size() == n, "weights", "expected one weight per sequence (", n, "), got ", out.size());
  return out;
}

py::array_t<double> covars_to_numpy(const hmm::GaussianHMM& m) {
  if (m.covariance_type == hmm::CovarianceType::Diagonal) return to_numpy(m.variances);
  const Index k = m.n_states(), d = m.n_dims();
  py::array_t<double> a({k, d, d});
  auto r = a.mutable_unchecked<3>();
  for (Index i = 0; i < k; ++i)
    for (Index p = 0; p < d; ++p)
      for (Index q = 0; q < d; ++q) r(i, p, q) = m.covariances[static_cast<size_t>(i)](p, q);
  return a;
}

void covars_from_numpy(hmm::GaussianHMM& m, const py::object& obj) {
  const Index k = m.n_states(), d = m.n_dims();
  Array a = Array::ensure(obj);
  if (!a) throw InvalidArgument("covars_", "expected an array of numbers");
  if (m.covariance_type == hmm::CovarianceType::Diagonal) {
    HMMOTION_CHECK_ARG(a.ndim() == 2 && a.shape(0) == k && a.shape(1) == d, "covars_", "expected shape (", k, ", ", d,
                       ") for covariance_type \"diag\"");
    m.variances = view(a);
  } else {
    HMMOTION_CHECK_ARG(a.ndim() == 3 && a.shape(0) == k && a.shape(1) == d && a.shape(2) == d, "covars_",
                       "expected shape (", k, ", ", d, ", ", d, ") for covariance_type \"full\"");
    auto r = a.unchecked<3>();
    for (Index i = 0; i < k; ++i) {
      Matrix c(d, d);
      for (Index p = 0; p < d; ++p)
        for (Index q = 0; q < d; ++q) c(p, q) = r(i, p, q);
      m.covariances[static_cast<size_t>(i)] = c;
    }
  }
}

/// Training settings from the Python arguments; `callback` (may be None) must outlive the settings.
Index max_rows(const SeqList& s) {
  Index m = 0;
  for (const auto& x : s) m = std::max(m, x.rows());
  return m;
}

io::HMMFile make_file(const PyHMM& p, const py::object& durations, const std::string& metadata_json) {
  io::HMMFile f;
  f.model = p.snapshot();
  if (!durations.is_none()) {
    Array a = as_2d(py::module_::import("numpy").attr("reshape")(durations, py::make_tuple(-1, 1)), "durations", 1);
    HMMOTION_CHECK_ARG(a.shape(0) == f.model.n_states(), "durations", "expected ", f.model.n_states(), " entries");
    f.durations = Eigen::Map<const Vector>(a.data(), a.shape(0));
    check_finite(f.durations, "durations");
  }
  const auto md = io::parse_json(metadata_json, "metadata");
  if (!md.is_object()) throw InvalidArgument("metadata", "expected a JSON object");
  f.metadata = md.as_object();
  return f;
}

py::tuple file_to_tuple(io::HMMFile f) {
  auto p = std::make_shared<PyHMM>();
  p->model = std::move(f.model);
  py::object d = f.durations.size() ? py::object(to_numpy(f.durations)) : py::object(py::none());
  return py::make_tuple(p, d, io::dump_json(f.metadata));
}

py::array_t<Index> path_to_numpy(const VectorI& p) {
  py::array_t<Index> a(p.size());
  std::copy(p.data(), p.data() + p.size(), a.mutable_data());
  return a;
}

}  // namespace

void hmmotion_bind_hmm(py::module_& m) {
  py::class_<PyHMM, std::shared_ptr<PyHMM>>(
      m, "HMMModel", "A Gaussian HMM with its workspace (the compiled half of hmmotion.GaussianHMM).")
      .def(py::init([](Index n_states, Index n_dims, const std::string& covariance_type, const py::object& topology,
                       Index skip, bool require_end) {
             HMMOTION_CHECK_ARG(n_states >= 1, "n_states", "expected a positive number of states, got ", n_states);
             HMMOTION_CHECK_ARG(n_dims >= 1, "n_dims", "expected a positive dimension, got ", n_dims);
             auto p = std::make_shared<PyHMM>();
             p->model = hmm::GaussianHMM::make(make_topology(topology, n_states, skip, require_end), n_dims,
                                               hmm::covariance_type_from_string(covariance_type));
             return p;
           }),
           py::arg("n_states"), py::arg("n_dims"), py::arg("covariance_type") = "diag",
           py::arg("topology") = "left-to-right", py::arg("skip") = 0, py::arg("require_end") = true)
      .def_property_readonly("n_states",
                             [](const PyHMM& p) {
                               return p.read([](const hmm::GaussianHMM& m) { return m.n_states(); });
                             })
      .def_property_readonly("n_dims",
                             [](const PyHMM& p) {
                               return p.read([](const hmm::GaussianHMM& m) { return m.n_dims(); });
                             })
      .def_property_readonly("covariance_type",
                             [](const PyHMM& p) {
                               return p.read([](const hmm::GaussianHMM& m) {
                                 return std::string(hmm::to_string(m.covariance_type));
                               });
                             })
      .def_property_readonly("min_length",
                             [](const PyHMM& p) {
                               return p.read([](const hmm::GaussianHMM& m) { return m.topology.min_length(); });
                             })
      .def_property_readonly("topology_mask",
                             [](const PyHMM& p) {
                               return to_numpy(
                                   p.read([](const hmm::GaussianHMM& m) { return MatrixR(m.topology.transitions); }));
                             })
      .def_property_readonly("topology_start",
                             [](const PyHMM& p) {
                               return to_numpy(p.read([](const hmm::GaussianHMM& m) { return m.topology.start; }));
                             })
      .def_property_readonly("topology_end",
                             [](const PyHMM& p) {
                               return to_numpy(p.read([](const hmm::GaussianHMM& m) { return m.topology.end; }));
                             })
      .def_property(
          "startprob",
          [](const PyHMM& p) { return to_numpy(p.read([](const hmm::GaussianHMM& m) { return m.startprob; })); },
          [](PyHMM& p, const py::object& v) {
            Array a = as_2d(py::module_::import("numpy").attr("reshape")(v, py::make_tuple(-1, 1)), "startprob_", 1);
            p.update([&](hmm::GaussianHMM& c) {
              HMMOTION_CHECK_ARG(a.shape(0) == c.n_states(), "startprob_", "expected ", c.n_states(), " entries, got ",
                                 a.shape(0));
              c.startprob = Eigen::Map<const Vector>(a.data(), a.shape(0));
            });
          })
      .def_property(
          "transmat",
          [](const PyHMM& p) {
            return to_numpy(p.read([](const hmm::GaussianHMM& m) { return MatrixR(m.transmat); }));
          },
          [](PyHMM& p, const py::object& v) {
            Array a = as_2d(v, "transmat_");
            p.update([&](hmm::GaussianHMM& c) {
              check_shape(view(a), c.n_states(), c.n_states(), "transmat_");
              c.transmat = view(a);
            });
          })
      .def_property(
          "means", [](const PyHMM& p) { return to_numpy(p.read([](const hmm::GaussianHMM& m) { return m.means; })); },
          [](PyHMM& p, const py::object& v) {
            Array a = as_2d(v, "means_");
            p.update([&](hmm::GaussianHMM& c) {
              check_shape(view(a), c.n_states(), c.n_dims(), "means_");
              c.means = view(a);
            });
          })
      .def_property(
          "covars", [](const PyHMM& p) { return covars_to_numpy(p.snapshot()); },
          [](PyHMM& p, const py::object& v) {
            hmm::GaussianHMM shape = p.snapshot();  // the numpy parsing needs the GIL: fill a copy, then swap it in
            covars_from_numpy(shape, v);
            p.update([&](hmm::GaussianHMM& c) {
              HMMOTION_CHECK_ARG(c.n_states() == shape.n_states() && c.n_dims() == shape.n_dims() &&
                                     c.covariance_type == shape.covariance_type,
                                 "covars_", "the model changed shape while covars_ was being set");
              c.variances = shape.variances;
              c.covariances = shape.covariances;
            });
          })
      .def_property(
          "var_floor",
          [](const PyHMM& p) { return to_numpy(p.read([](const hmm::GaussianHMM& m) { return m.var_floor; })); },
          [](PyHMM& p, const py::object& v) {
            Array a = as_2d(py::module_::import("numpy").attr("reshape")(v, py::make_tuple(-1, 1)), "var_floor", 1);
            p.update([&](hmm::GaussianHMM& c) {
              HMMOTION_CHECK_ARG(a.shape(0) == c.n_dims(), "var_floor", "expected ", c.n_dims(), " entries, got ",
                                 a.shape(0));
              c.var_floor = Eigen::Map<const Vector>(a.data(), a.shape(0));
            });
          })
      .def("validate", [](const PyHMM& p) { p.read([](const hmm::GaussianHMM& m) { m.validate(); }); })
      .def(
          "global_variance",
          [](const PyHMM& p, const py::object& seqs, const py::object& w) {
            SeqArgs s = as_seq_list(seqs, "sequences");
            auto weights = weights_from(w, s.views.size());
            return to_numpy(p.read([&](const hmm::GaussianHMM& m) {
              hmm::check_training_data(m, s.views, weights);
              return hmm::global_variance(s.views, weights);
            }));
          },
          py::arg("sequences"), py::arg("weights") = py::none())
      .def(
          "init_segmental",
          [](PyHMM& p, const py::object& seqs, const py::object& w, int max_iter) {
            SeqArgs s = as_seq_list(seqs, "sequences");
            auto weights = weights_from(w, s.views.size());
            const hmm::InitResult r = p.train([&](hmm::GaussianHMM& m, hmm::TrainWorkspace& ws) {
              return hmm::init_segmental(m, s.views, weights, max_iter, ws);
            });
            return py::make_tuple(r.n_iter, r.converged);
          },
          py::arg("sequences"), py::arg("weights") = py::none(), py::arg("max_iter") = 20,
          "HTK HInit-style initialisation (uniform segmentation, then Viterbi re-segmentation); returns (passes, "
          "converged).")
      .def(
          "init_random",
          [](PyHMM& p, const py::object& seqs, const py::object& w, std::uint64_t seed) {
            SeqArgs s = as_seq_list(seqs, "sequences");
            auto weights = weights_from(w, s.views.size());
            p.train([&](hmm::GaussianHMM& m, hmm::TrainWorkspace&) {
              hmm::init_random(m, s.views, weights, seed);
              return 0;
            });
          },
          py::arg("sequences"), py::arg("weights") = py::none(), py::arg("seed") = 0)
      .def(
          "fit",
          [](PyHMM& p, const py::object& seqs, const py::object& w, int n_iter, double tol, const std::string& algo,
             const std::string& params, const py::object& callback, const std::string& kernels) {
            SeqArgs s = as_seq_list(seqs, "sequences");
            auto weights = weights_from(w, s.views.size());
            hmm::TrainSettings st = settings_from(n_iter, tol, algo, params, callback, kernels);
            const hmm::TrainResult r = p.train([&](hmm::GaussianHMM& m, hmm::TrainWorkspace& ws) {
              return hmm::baum_welch(m, s.views, weights, st, ws);
            });
            return py::make_tuple(r.history, r.n_iter, r.converged);
          },
          py::arg("sequences"), py::arg("weights") = py::none(), py::arg("n_iter") = 100, py::arg("tol") = 1e-2,
          py::arg("algorithm") = "scaling", py::arg("params") = "stmc", py::arg("callback") = py::none(),
          py::arg("kernels") = "auto",
          "Baum-Welch from the current parameters; returns (log-likelihood history, iterations, converged).")
      .def(
          "train",
          [](PyHMM& p, const py::object& seqs, const py::object& w, double var_floor, const std::string& init,
             int init_iter, std::uint64_t seed, int n_iter, double tol, const std::string& algo,
             const std::string& params, const py::object& callback, const std::string& kernels) {
            // the whole of GaussianHMM.fit in one call (one check of the data, the GIL released throughout):
            // variance floor relative to the global variance, initialisation, Baum-Welch, Viterbi durations
            SeqArgs s = as_seq_list(seqs, "sequences");
            auto weights = weights_from(w, s.views.size());
            HMMOTION_CHECK_ARG(std::isfinite(var_floor) && var_floor >= 0.0, "var_floor",
                               "expected a finite non-negative fraction of the global variance, got ", var_floor);
            HMMOTION_CHECK_ARG(init == "htk" || init == "random" || init == "given", "init",
                               "expected \"htk\", \"random\" or \"given\", got \"", init, "\"");
            hmm::TrainSettings st = settings_from(n_iter, tol, algo, params, callback, kernels);
            hmm::InitResult ir;
            hmm::TrainResult r;
            Vector durations;
            p.train([&](hmm::GaussianHMM& m, hmm::TrainWorkspace& ws) {
              hmm::check_training_data(m, s.views, weights);
              const Vector gv = hmm::global_variance(s.views, weights);
              m.var_floor = var_floor * (gv.array() > 0.0).select(gv, 1.0);
              if (init == "htk")
                ir = hmm::init_segmental(m, s.views, weights, init_iter, ws);
              else if (init == "random")
                hmm::init_random(m, s.views, weights, seed);
              r = hmm::baum_welch(m, s.views, weights, st, ws);
              durations = hmm::mean_viterbi_durations(m, s.views, weights, ws.prepared, ws.fb);
              return 0;
            });
            return py::make_tuple(r.history, r.n_iter, r.converged, ir.n_iter, ir.converged, to_numpy(durations));
          },
          py::arg("sequences"), py::arg("weights") = py::none(), py::arg("var_floor") = 1e-3, py::arg("init") = "htk",
          py::arg("init_iter") = 20, py::arg("seed") = 0, py::arg("n_iter") = 100, py::arg("tol") = 1e-2,
          py::arg("algorithm") = "scaling", py::arg("params") = "stmc", py::arg("callback") = py::none(),
          py::arg("kernels") = "auto",
          "var floor, initialisation, Baum-Welch and durations in one call; returns (history, iterations, "
          "converged, init passes, init converged, durations).")
      .def(
          "score",
          [](PyHMM& p, const py::object& x, const std::string& algo, const std::string& kernels) {
            Array a = as_2d(x, "X");
            const hmm::Algorithm al = algorithm_from(algo);
            const hmm::Kernels kr = kernels_from(kernels);
            return p.with_workspace(a.shape(0),
                                    [&](const hmm::GaussianHMM& m, const hmm::PreparedModel& pm, hmm::Workspace& ws) {
                                      hmm::check_sequence(m, view(a), "X");
                                      return hmm::forward_log_likelihood(m, pm, ws, view(a), al, kr);
                                    });
          },
          py::arg("X"), py::arg("algorithm") = "scaling", py::arg("kernels") = "auto")
      .def(
          "score_many",
          [](PyHMM& p, const py::object& seqs, const std::string& algo, const std::string& kernels) {
            SeqArgs s = as_seq_list(seqs, "sequences");
            const hmm::Algorithm al = algorithm_from(algo);
            const hmm::Kernels kr = kernels_from(kernels);
            Vector out(static_cast<Index>(s.views.size()));
            p.with_workspace(max_rows(s.views), [&](const hmm::GaussianHMM& m, const hmm::PreparedModel& pm,
                                                    hmm::Workspace& ws) {
              const Index min_len = m.topology.min_length();
              for (size_t n = 0; n < s.views.size(); ++n)
                hmm::check_sequence(m, s.views[n], ("sequences[" + std::to_string(n) + "]").c_str(), min_len);
              hmm::forward_log_likelihoods(m, pm, ws, s.views, out.data(), 1, al, kr);
              return 0;
            });
            return to_numpy(out);
          },
          py::arg("sequences"), py::arg("algorithm") = "scaling", py::arg("kernels") = "auto")
      .def_static(
          "score_models",
          [](const std::vector<std::shared_ptr<PyHMM>>& models, const py::object& seqs, const std::string& algo,
             const std::string& kernels) {
            // a classifier's scoring in one call: every sequence under every model, each model with its
            // own reused workspace
            HMMOTION_CHECK_ARG(!models.empty(), "models", "expected at least one model");
            SeqArgs s = as_seq_list(seqs, "sequences");
            const hmm::Algorithm a = algorithm_from(algo);
            const hmm::Kernels kr = kernels_from(kernels);
            for (size_t c = 0; c < models.size(); ++c)
              HMMOTION_CHECK_ARG(models[c] != nullptr, "models", "expected a model at ", c, ", got None");
            MatrixR out(static_cast<Index>(s.views.size()), static_cast<Index>(models.size()));
            const Index max_len = max_rows(s.views);
            for (size_t c = 0; c < models.size(); ++c)  // column c: four sequences at a time
              models[c]->with_workspace(max_len, [&](const hmm::GaussianHMM& m, const hmm::PreparedModel& pm,
                                                     hmm::Workspace& ws) {
                const Index min_len = m.topology.min_length();
                for (size_t n = 0; n < s.views.size(); ++n)  // the values once, the shapes per model
                  hmm::check_sequence(m, s.views[n], ("sequences[" + std::to_string(n) + "]").c_str(), min_len, c == 0);
                hmm::forward_log_likelihoods(m, pm, ws, s.views, out.data() + c, out.cols(), a, kr);
                return 0;
              });
            return to_numpy(out);
          },
          py::arg("models"), py::arg("sequences"), py::arg("algorithm") = "scaling", py::arg("kernels") = "auto",
          "Log-likelihood of every sequence under every model, shape (N sequences, M models).")
      .def(
          "posteriors",
          [](PyHMM& p, const py::object& x, const std::string& algo, const std::string& kernels) {
            Array a = as_2d(x, "X");
            const hmm::Algorithm al = algorithm_from(algo);
            const hmm::Kernels kr = kernels_from(kernels);
            hmm::PassResult r;
            MatrixR gamma;
            Matrix xi;
            p.with_workspace(a.shape(0),
                             [&](const hmm::GaussianHMM& m, const hmm::PreparedModel& pm, hmm::Workspace& ws) {
                               hmm::check_sequence(m, view(a), "X");
                               r = hmm::forward_backward(m, pm, ws, view(a), al, kr);
                               gamma = ws.gamma.topRows(a.shape(0));
                               xi = ws.xi_sum;
                               return 0;
                             });
            return py::make_tuple(r.log_likelihood, to_numpy(gamma), to_numpy(MatrixR(xi)), r.used_log_domain);
          },
          py::arg("X"), py::arg("algorithm") = "scaling", py::arg("kernels") = "auto",
          "Returns (log-likelihood, state posteriors T x K, transition posteriors summed over t K x K, "
          "used_log_domain).")
      .def(
          "viterbi",
          [](PyHMM& p, const py::object& x, const std::string& kernels) {
            Array a = as_2d(x, "X");
            const hmm::Kernels kr = kernels_from(kernels);
            VectorI path;
            const double lp = p.with_workspace(a.shape(0), [&](const hmm::GaussianHMM& m, const hmm::PreparedModel& pm,
                                                               hmm::Workspace& ws) {
              hmm::check_sequence(m, view(a), "X");
              return hmm::viterbi(m, pm, ws, view(a), path, kr);
            });
            return py::make_tuple(lp, path_to_numpy(path));
          },
          py::arg("X"), py::arg("kernels") = "auto")
      .def(
          "log_emissions",
          [](PyHMM& p, const py::object& x, const std::string& kernels) {
            Array a = as_2d(x, "X");
            const hmm::Kernels kr = kernels_from(kernels);
            MatrixR out;
            p.with_workspace(a.shape(0), [&](const hmm::GaussianHMM& m, const hmm::PreparedModel& pm,
                                             hmm::Workspace& ws) {
              HMMOTION_CHECK_ARG(a.shape(1) == m.n_dims(), "X", "expected ", m.n_dims(), " columns, got ", a.shape(1));
              if (kr == hmm::Kernels::Reference) {
                out = hmm::reference::log_emissions(m, view(a));
                return 0;
              }
              ws.reserve(pm, a.shape(0));
              hmm::log_emissions(m, pm.emission, view(a), ws.log_b, kr);
              out = ws.log_b.topRows(a.shape(0));
              return 0;
            });
            return to_numpy(out);
          },
          py::arg("X"), py::arg("kernels") = "auto")
      .def(
          "sample",
          [](const PyHMM& p, Index n, std::uint64_t seed) {
            Rng rng(seed);
            VectorI states;
            MatrixR obs;
            p.read([&](const hmm::GaussianHMM& m) { hmm::sample(m, n, rng, states, obs); });
            return py::make_tuple(to_numpy(obs), path_to_numpy(states));
          },
          py::arg("n_samples"), py::arg("seed") = 0)
      .def(
          "marginal",
          [](const PyHMM& p, const std::vector<Index>& dims) {
            auto q = std::make_shared<PyHMM>();
            q->model = p.read([&](const hmm::GaussianHMM& m) { return m.marginal(dims); });
            return q;
          },
          py::arg("dims"))
      .def(
          "mean_viterbi_durations",
          [](PyHMM& p, const py::object& seqs, const py::object& w) {
            SeqArgs s = as_seq_list(seqs, "sequences");
            auto weights = weights_from(w, s.views.size());
            return to_numpy(p.read([&](const hmm::GaussianHMM& m) {
              const Index min_len = m.topology.min_length();
              for (size_t n = 0; n < s.views.size(); ++n)
                hmm::check_sequence(m, s.views[n], ("sequences[" + std::to_string(n) + "]").c_str(), min_len);
              hmm::Workspace ws;
              return hmm::mean_viterbi_durations(m, s.views, weights, ws);
            }));
          },
          py::arg("sequences"), py::arg("weights") = py::none())
      .def("expected_state_durations",
           [](const PyHMM& p) {
             return to_numpy(p.read([](const hmm::GaussianHMM& m) { return m.expected_state_durations(); }));
           })
      .def("copy",
           [](const PyHMM& p) {
             auto q = std::make_shared<PyHMM>();
             q->model = p.snapshot();
             return q;
           })
      .def(
          "to_json",
          [](const PyHMM& p, const py::object& durations, const std::string& metadata_json) {
            return io::hmm_file_to_string(make_file(p, durations, metadata_json));
          },
          py::arg("durations") = py::none(), py::arg("metadata_json") = "{}")
      .def(
          "save",
          [](const PyHMM& p, const std::string& path, const py::object& durations, const std::string& metadata_json) {
            io::save_hmm(path, make_file(p, durations, metadata_json));
          },
          py::arg("path"), py::arg("durations") = py::none(), py::arg("metadata_json") = "{}")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& origin) {
            return file_to_tuple(io::hmm_file_from_string(text, origin));
          },
          py::arg("text"), py::arg("origin") = "<string>")
      .def_static(
          "load", [](const std::string& path) { return file_to_tuple(io::load_hmm(path)); }, py::arg("path"),
          "Returns (model, durations or None, metadata JSON text).");
}
