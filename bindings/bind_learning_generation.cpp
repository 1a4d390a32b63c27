// Python bindings of the motion generator's C++ parts (cpp/include/hmmotion/learning/motion_generator.hpp): the
// submodule _core.generation, used by hmmotion.generation.MotionGenerator.
#include "common.hpp"
#include "hmmotion/learning/motion_generator.hpp"
#include "py_hmm.hpp"

namespace py = pybind11;
using namespace hmmotion;
using namespace hmmotion::bind;

void hmmotion_bind_learning_generation(py::module_& root) {
  py::module_ m =
      root.def_submodule("generation",
                         "The motion generator's branches and start conditioning (cpp/include/hmmotion/learning)");

  m.def(
      "split_branches",
      [](const py::handle& paths, double gap) {
        Array a = as_2d(paths, "paths");
        const Eigen::Map<const MatrixR> X(a.data(), a.shape(0), a.shape(1));
        learning::BranchSettings s;
        s.gap = gap;
        learning::BranchResult r;
        {
          py::gil_scoped_release release;
          r = learning::split_branches(X, s);
        }
        py::dict d;
        d["branches"] = r.branches;
        d["heights"] = to_numpy(r.heights);
        d["split"] = r.split;
        return d;
      },
      py::arg("paths"), py::arg("gap") = 4.0,
      "Average-linkage branches of the demonstrations `paths` (n x F, one flattened time-normalised path per row): "
      "dict with branches (lists of row indices), heights (n - 1 merge heights), split (the merge the cut follows, "
      "-1 for one branch).");

  m.def(
      "condition_on_start",
      [](PyHMM& p, Index n_start, const py::handle& start, double ridge) {
        Array a = as_2d(start, "start", 1);
        const Eigen::Map<const Vector> s(a.data(), a.shape(0));
        learning::StartConditioningSettings st;
        st.ridge = ridge;
        const learning::StartConditionedStates r =
            p.read([&](const hmm::GaussianHMM& g) { return learning::condition_on_start(g, n_start, s, st); });
        const Index K = r.means.rows(), Da = r.means.cols();
        py::array_t<double> covs({K, Da, Da});
        double* out = covs.mutable_data();
        for (Index k = 0; k < K; ++k)
          for (Index i = 0; i < Da; ++i)
            for (Index j = 0; j < Da; ++j) *out++ = r.covariances[static_cast<size_t>(k)](i, j);
        return py::make_tuple(to_numpy(r.means), covs);
      },
      py::arg("model"), py::arg("n_start"), py::arg("start"), py::arg("ridge") = 1.0,
      "Each state of a full-covariance model over [x, x', x'', x(0)] (the last n_start dimensions the start) "
      "conditioned on x(0) = start with a ridge r on the start block: (means (K x Da), covariances (K x Da x Da)).");
}
