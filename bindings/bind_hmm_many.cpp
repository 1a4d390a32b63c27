// HMMModel.train for several models at once (hmm::baum_welch_many): the models of a classifier, one per label,
// whose sequences share the lockstep E-step's lanes.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <mutex>

#include "common.hpp"
#include "hmmotion/hmm/durations.hpp"
#include "hmmotion/hmm/init.hpp"
#include "py_hmm.hpp"

namespace py = pybind11;
using namespace hmmotion;
using bind::PyHMM;

namespace {
// the shared lockstep buffers of train_many calls, kept between calls (a classifier's fit trains new models with new
// workspaces every time: buffers in them would be allocated and their pages faulted in again each call)
bind::WorkspacePool<hmm::TrainWorkspace::Lockstep>& lane_pool() {
  static bind::WorkspacePool<hmm::TrainWorkspace::Lockstep> pool(2);
  return pool;
}
}  // namespace

void hmmotion_bind_hmm_many(py::module_& m) {
  m.def(
      "train_many",
      [](const py::list& models, const py::list& sequences, double var_floor, const std::string& init, int init_iter,
         int n_iter, double tol, const std::string& algo, const std::string& params, const std::string& kernels) {
        const size_t M = models.size();
        HMMOTION_CHECK_ARG(M > 0, "models", "expected at least one model");
        HMMOTION_CHECK_ARG(sequences.size() == M, "sequences", "expected one list of sequences per model (", M,
                           "), got ", sequences.size());
        HMMOTION_CHECK_ARG(std::isfinite(var_floor) && var_floor >= 0.0, "var_floor",
                           "expected a finite non-negative fraction of the global variance, got ", var_floor);
        HMMOTION_CHECK_ARG(init == "htk" || init == "given", "init", "expected \"htk\" or \"given\", got \"", init,
                           "\"");
        const hmm::TrainSettings st = bind::settings_from(n_iter, tol, algo, params, py::none(), kernels);
        std::vector<PyHMM*> ps;
        std::vector<bind::SeqArgs> args;
        std::vector<SeqList> views;
        for (size_t i = 0; i < M; ++i) {
          const std::string arg = "models[" + std::to_string(i) + "]";
          if (!py::isinstance<PyHMM>(models[i])) throw InvalidArgument(arg, "expected an HMMModel");
          ps.push_back(&models[i].cast<PyHMM&>());
          for (size_t j = 0; j < i; ++j)
            HMMOTION_CHECK_ARG(ps[j] != ps[i], arg.c_str(), "is models[", j, "] again; expected distinct models");
          args.push_back(bind::as_seq_list(sequences[i], ("sequences[" + std::to_string(i) + "]").c_str()));
          views.push_back(args.back().views);
        }
        std::vector<hmm::InitResult> ir(M);
        std::vector<Vector> durations(M);
        std::vector<hmm::TrainResult> rs;
        {
          // every model's training lock (in address order, so concurrent calls on overlapping sets cannot
          // deadlock), then copies trained together and committed when all succeed (bindings/concurrency.hpp)
          py::gil_scoped_release release;
          bind::InterruptScope interrupt;
          std::vector<PyHMM*> order(ps);
          std::sort(order.begin(), order.end());
          std::vector<std::unique_lock<std::mutex>> training;
          for (PyHMM* p : order) training.emplace_back(p->train_mtx);
          std::vector<hmm::GaussianHMM> copies(M);
          for (size_t i = 0; i < M; ++i) {
            copies[i] = ps[i]->snapshot_unlocked_gil();
            hmm::check_training_data(copies[i], views[i], {});
          }
          std::vector<hmm::GaussianHMM*> ms;
          std::vector<hmm::TrainWorkspace*> ws;
          for (size_t i = 0; i < M; ++i) {
            hmm::GaussianHMM& m = copies[i];
            const Vector gv = hmm::global_variance(views[i], {});
            m.var_floor = var_floor * (gv.array() > 0.0).select(gv, 1.0);
            if (init == "htk") ir[i] = hmm::init_segmental(m, views[i], {}, init_iter, ps[i]->train_ws);
            ms.push_back(&m);
            ws.push_back(&ps[i]->train_ws);
          }
          auto lanes = lane_pool().borrow();
          rs = hmm::baum_welch_many(ms, views, st, ws, &lanes->ws);
          for (size_t i = 0; i < M; ++i)
            durations[i] =
                hmm::mean_viterbi_durations(copies[i], views[i], {}, ps[i]->train_ws.prepared, ps[i]->train_ws.fb);
          for (size_t i = 0; i < M; ++i) {
            ps[i]->commit_unlocked_gil(std::move(copies[i]));
            ps[i]->trim_train_ws();
          }
        }
        py::list out;
        for (size_t i = 0; i < M; ++i)
          out.append(py::make_tuple(rs[i].history, rs[i].n_iter, rs[i].converged, ir[i].n_iter, ir[i].converged,
                                    bind::to_numpy(durations[i])));
        return out;
      },
      py::arg("models"), py::arg("sequences"), py::arg("var_floor") = 1e-3, py::arg("init") = "htk",
      py::arg("init_iter") = 20, py::arg("n_iter") = 100, py::arg("tol") = 1e-2, py::arg("algorithm") = "scaling",
      py::arg("params") = "stmc", py::arg("kernels") = "auto",
      "HMMModel.train for several models at once (models[i] on sequences[i], weights one): variance floor and "
      "initialisation per model, then Baum-Welch with every model's sequences sharing the lockstep passes, then "
      "durations; returns one (history, iterations, converged, init passes, init converged, durations) per model.");
}
