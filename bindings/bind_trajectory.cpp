// Python bindings of cpp/include/hmmotion/trajectory/ as the submodule hmmotion._core.trajectory. Thin: numpy in
// and out, shapes checked with errors naming the argument, the GIL released while MLPG solves. The user API
// (documented shapes, variances instead of precisions, layouts) is python/hmmotion/trajectory.py.
#include <memory>
#include <mutex>

#include "common.hpp"
#include "concurrency.hpp"
#include "hmmotion/trajectory/bspline.hpp"
#include "hmmotion/trajectory/durations.hpp"
#include "hmmotion/trajectory/key_points.hpp"
#include "hmmotion/trajectory/mlpg.hpp"
#include "hmmotion/trajectory/path_adaptation.hpp"
#include "hmmotion/trajectory/resample.hpp"
#include "hmmotion/trajectory/windows.hpp"

namespace py = pybind11;
using namespace hmmotion;
using namespace hmmotion::bind;
using namespace hmmotion::trajectory;

namespace {

DeltaWindows windows_from(const std::vector<std::vector<double>>& windows, double dt) {
  return DeltaWindows(windows, dt);
}

std::vector<PointConstraint> constraints_from(const py::list& items) {
  std::vector<PointConstraint> out;
  for (size_t k = 0; k < items.size(); ++k) {
    const auto pair = items[k].cast<py::tuple>();
    const std::string name = "constraints[" + std::to_string(k) + "]";
    HMMOTION_CHECK_ARG(pair.size() == 2, name, "expected a (frame, point) pair");
    Array v = as_2d(pair[1], name.c_str(), 1);
    Vector value = Eigen::Map<const Vector>(v.data(), v.shape(0));
    out.push_back({pair[0].cast<Index>(), std::move(value)});
  }
  return out;
}

VectorI index_vector(const py::handle& obj, const char* arg) {
  refuse_complex(obj, arg);
  py::array_t<long long, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(obj);
  } catch (const py::error_already_set&) {}
  if (!a || a.ndim() != 1) throw InvalidArgument(arg, "expected a 1-D array of integers");
  VectorI v(a.shape(0));
  for (Index i = 0; i < v.size(); ++i) v(i) = static_cast<Index>(a.data()[i]);
  return v;
}

py::array_t<long long> to_numpy_index(const VectorI& v) {
  py::array_t<long long> a(v.size());
  for (Index i = 0; i < v.size(); ++i) a.mutable_data()[i] = static_cast<long long>(v(i));
  return a;
}

// A workspace the caller reuses across mlpg() calls; a call holds its lock (GIL released) while it solves, so a
// workspace shared by several threads serialises their calls instead of corrupting them
struct PyMLPGWorkspace {
  MLPGWorkspace ws;
  std::mutex mtx;
};

// solve(ws) in the caller's workspace (locked) or a fresh one, with the GIL released; the trajectory (T x D)
template <typename Solve>
py::array_t<double> mlpg_call(const std::shared_ptr<PyMLPGWorkspace>& shared, Solve&& solve) {
  if (!shared) {
    MLPGWorkspace ws;
    {
      py::gil_scoped_release release;
      solve(ws);
    }
    return to_numpy(ws.trajectory());
  }
  return to_numpy(write_locked(shared->mtx, [&] {
    solve(shared->ws);
    return MatrixR(shared->ws.trajectory());
  }));
}

}  // namespace

void hmmotion_bind_trajectory(py::module_& root) {
  py::module_ m =
      root.def_submodule("trajectory", "Dynamic features, MLPG, resampling (cpp/include/hmmotion/trajectory)");

  py::class_<PyMLPGWorkspace, std::shared_ptr<PyMLPGWorkspace>>(
      m, "MLPGWorkspace",
      "Scratch memory for mlpg(); reuse one across calls of the same size to avoid allocation. Calls sharing one "
      "workspace from several threads take turns; give each thread its own to run them in parallel.")
      .def(py::init<>());

  m.def(
      "window_orders",
      [](const std::vector<std::vector<double>>& windows) {
        const DeltaWindows w = windows_from(windows, 1.0);
        std::vector<int> out;
        for (Index j = 0; j < w.size(); ++j) out.push_back(w.order(j));
        return out;
      },
      py::arg("windows"), "Order of each window (its lowest non-vanishing moment); checks the windows.");

  m.def(
      "dynamic_features",
      [](const py::object& x, const std::vector<std::vector<double>>& windows, double dt) {
        const DeltaWindows w = windows_from(windows, dt);
        Array a = as_2d(x, "x");
        return to_numpy(dynamic_features(w, view(a)));
      },
      py::arg("x"), py::arg("windows"), py::arg("dt"), "x: T x D -> T x (D J), window-major.");

  m.def(
      "mlpg",
      [](const py::object& means, const py::object& precisions, const std::vector<std::vector<double>>& windows,
         double dt, const py::list& constraints, bool full, std::shared_ptr<PyMLPGWorkspace> workspace) {
        const DeltaWindows w = windows_from(windows, dt);
        Array mu = as_2d(means, "means");
        Array prec = as_2d(precisions, "precisions");
        const auto cons = constraints_from(constraints);
        return mlpg_call(workspace, [&](MLPGWorkspace& ws) {
          if (full)
            mlpg_full(w, ws, view(mu), view(prec), cons);
          else
            mlpg(w, ws, view(mu), view(prec), cons);
        });
      },
      py::arg("means"), py::arg("precisions"), py::arg("windows"), py::arg("dt"), py::arg("constraints"),
      py::arg("full") = false, py::arg("workspace").none(true) = nullptr,
      "means: T x (D J); precisions: T x (D J) (diag) or T x (D J)^2 (full); constraints: [(frame, point D)].");

  py::class_<DeltaWindows>(
      m, "DeltaWindows", "Checked delta windows scaled by dt (C++ DeltaWindows); build once and reuse: mlpg_windows()")
      .def(py::init<std::vector<std::vector<double>>, double>(), py::arg("windows"), py::arg("dt"))
      .def_property_readonly("size", &DeltaWindows::size);

  // the hot entry point: windows already checked (a DeltaWindows), diagonal variances or precisions as 2-D
  // float64 arrays viewed in place (no copy when C-contiguous), sizes and values checked in C++
  m.def(
      "mlpg_diag",
      [](const py::object& means, const py::object& second, const DeltaWindows& w, bool variances,
         const py::object& constraints, std::shared_ptr<PyMLPGWorkspace> workspace) {
        Array mu = as_2d(means, "means");
        Array b = as_2d(second, variances ? "variances" : "precisions");
        std::vector<PointConstraint> cons;
        if (!constraints.is_none()) cons = constraints_from(constraints.cast<py::list>());
        return mlpg_call(workspace, [&](MLPGWorkspace& ws) {
          if (variances)
            mlpg_variances(w, ws, view(mu), view(b), cons);
          else
            mlpg(w, ws, view(mu), view(b), cons);
        });
      },
      py::arg("means"), py::arg("variances_or_precisions"), py::arg("windows"), py::arg("variances"),
      py::arg("constraints") = py::none(), py::arg("workspace").none(true) = nullptr,
      "means, variances (or precisions): T x (D J); constraints: None or [(frame, point D)].");

  m.def(
      "resample",
      [](const py::object& x, Index n) {
        Array a = as_2d(x, "x");
        return to_numpy(resample(view(a), n));
      },
      py::arg("x"), py::arg("n"), "x: T x D -> n x D, linear over normalised time.");

  m.def(
      "generation_error",
      [](const py::object& y, const py::object& y_hat) {
        Array a = as_2d(y, "y"), b = as_2d(y_hat, "y_hat");
        return generation_error(view(a), view(b));
      },
      py::arg("y"), py::arg("y_hat"), "Seed 000, seed 000 eq. 14.");

  m.def(
      "state_frame_counts",
      [](const py::object& durations, Index n_frames) {
        Array a = as_2d(durations, "durations", 1);
        const Vector d = Eigen::Map<const Vector>(a.data(), a.shape(0));
        return to_numpy_index(state_frame_counts(d, n_frames));
      },
      py::arg("durations"), py::arg("n_frames") = -1, "K durations (frames) -> K whole counts summing to n_frames.");

  m.def(
      "state_sequence",
      [](const py::object& order, const py::object& counts) {
        return to_numpy_index(state_sequence(index_vector(order, "order"), index_vector(counts, "counts")));
      },
      py::arg("order"), py::arg("counts"), "State order(k) repeated counts(k) times.");

  // --- uniform cubic B-splines (seed 002 eq. 4.10) ---
  py::class_<BSplineFitSettings>(m, "BSplineFitSettings",
                                 "Settings of fit_bsplines (cpp/include/hmmotion/trajectory/bspline.hpp).")
      .def(py::init<>())
      .def_readwrite("n_basis", &BSplineFitSettings::n_basis, "N >= 4, or 0 to choose N by cross-validation")
      .def_readwrite("candidates", &BSplineFitSettings::candidates, "candidate N (empty: 4 .. min(40, fit limit))")
      .def_readwrite("cv_folds", &BSplineFitSettings::cv_folds, "folds (sample s held out in fold s mod cv_folds)")
      .def_readwrite("through_ends", &BSplineFitSettings::through_ends,
                     "fit subject to M(0) = first sample, M(1) = last sample");
  m.def(
      "bspline_basis",
      [](Index n_basis, const py::object& t) {
        Array a = as_2d(t, "t", 1);
        const Vector tv = Eigen::Map<const Vector>(a.data(), a.shape(0));
        const Matrix A = UniformCubicBSpline(n_basis).design(tv);
        return to_numpy(MatrixR(A));
      },
      py::arg("n_basis"), py::arg("t"), "The len(t) x N design matrix [B_k(t_s)] of seed 002 eq. 4.10.");
  m.def(
      "bspline_evaluate",
      [](const py::object& coef, const py::object& t) {
        Array c = as_2d(coef, "coef");
        Array a = as_2d(t, "t", 1);
        const Vector tv = Eigen::Map<const Vector>(a.data(), a.shape(0));
        const MatrixR cm = view(c);
        return to_numpy(UniformCubicBSpline(cm.rows()).evaluate(cm, tv));
      },
      py::arg("coef"), py::arg("t"), "M(t) = sum_k b_k B_k(t) for N x D coefficients at times t in [0, 1].");
  m.def(
      "fit_bsplines",
      [](const py::object& sequences, const BSplineFitSettings& st) {
        SeqArgs s = as_seq_list(sequences, "sequences");
        BSplineFitResult r;
        {
          py::gil_scoped_release release;
          r = fit_bsplines(s.views, st);
        }
        py::list coef;
        for (const auto& c : r.coef) coef.append(to_numpy(c));
        py::dict out;
        out["coef"] = coef;
        out["n_basis"] = r.n_basis;
        out["rms"] = r.rms;
        out["candidates"] = r.candidates;
        out["cv_error"] = r.cv_error;
        return out;
      },
      py::arg("sequences"), py::arg_v("settings", BSplineFitSettings{}, "BSplineFitSettings()"),
      "Least-squares uniform cubic B-spline fit of time-normalised sequences, all with the same N "
      "(dict: coef, n_basis, rms, candidates, cv_error).");

  // --- adaptation relative to the linear start-end path (seed 002 sec. 4.5.1) ---
  py::enum_<ReferencePath>(m, "ReferencePath", "The path of seed 002 sec. 4.5.1 the difference is taken against.")
      .value("Linear", ReferencePath::Linear)
      .value("MinimumJerk", ReferencePath::MinimumJerk);
  py::class_<PathAdaptationSettings>(m, "PathAdaptationSettings", "Settings of PathAdaptation.")
      .def(py::init<>())
      .def_readwrite("n_samples", &PathAdaptationSettings::n_samples, "normalised samples of the difference")
      .def_readwrite("reference", &PathAdaptationSettings::reference, "ReferencePath.Linear or MinimumJerk");
  py::class_<PathAdaptation, std::shared_ptr<PathAdaptation>>(
      m, "PathAdaptation", "The difference to the start-end path, learned and reproduced (seed 002 sec. 4.5.1).")
      .def(py::init([](const py::object& demos, const PathAdaptationSettings& st) {
             SeqArgs s = as_seq_list(demos, "demonstrations");
             return std::make_shared<PathAdaptation>(s.views, st);
           }),
           py::arg("demonstrations"), py::arg_v("settings", PathAdaptationSettings{}, "PathAdaptationSettings()"))
      .def_static(
          "from_difference",
          [](const py::object& d, const PathAdaptationSettings& st) {
            Array a = as_2d(d, "difference");
            return std::make_shared<PathAdaptation>(PathAdaptation::from_difference(view(a), st));
          },
          py::arg("difference"), py::arg_v("settings", PathAdaptationSettings{}, "PathAdaptationSettings()"))
      .def_property_readonly("difference", [](const PathAdaptation& p) { return to_numpy(p.difference()); })
      .def_property_readonly("reference", [](const PathAdaptation& p) { return to_numpy(p.reference()); })
      .def(
          "reproduce",
          [](const PathAdaptation& p, const py::object& a, const py::object& b, Index n) {
            Array xa = as_2d(a, "x_start", 1), xb = as_2d(b, "x_end", 1);
            return to_numpy(p.reproduce(Eigen::Map<const Vector>(xa.data(), xa.shape(0)),
                                        Eigen::Map<const Vector>(xb.data(), xb.shape(0)), n));
          },
          py::arg("x_start"), py::arg("x_end"), py::arg("n"), "The movement for a new start and end (n x D).")
      .def(
          "normalise",
          [](const PathAdaptation& p, const py::object& y) {
            Array a = as_2d(y, "y");
            return to_numpy(p.normalise(view(a)));
          },
          py::arg("y"), "A demonstration in its normalised frame.");

  // --- key points (seed 002 sec. 4.4) ---
  py::class_<KeyPointSettings>(m, "KeyPointSettings",
                               "Thresholds of the key-point detector (cpp/include/hmmotion/trajectory/key_points.hpp).")
      .def(py::init<>())
      .def_readwrite("velocity_fraction", &KeyPointSettings::velocity_fraction,
                     "a speed minimum counts below this fraction of the peak speed")
      .def_readwrite("angle_deg", &KeyPointSettings::angle_deg, "a direction change counts beyond this angle (deg)")
      .def_readwrite("window", &KeyPointSettings::window, "half width of the neighbourhoods (samples)")
      .def_readwrite("min_separation", &KeyPointSettings::min_separation,
                     "minimum distance between key points (samples)");
  m.attr("KEY_POINT_START") = static_cast<int>(kStart);
  m.attr("KEY_POINT_END") = static_cast<int>(kEnd);
  m.attr("KEY_POINT_VELOCITY_MINIMUM") = static_cast<int>(kVelocityMinimum);
  m.attr("KEY_POINT_DIRECTION_CHANGE") = static_cast<int>(kDirectionChange);
  m.def(
      "detect_key_points",
      [](const py::object& y, double dt, const KeyPointSettings& st) {
        Array a = as_2d(y, "y");
        KeyPoints kp;
        {
          py::gil_scoped_release release;
          kp = detect_key_points(view(a), dt, st);
        }
        py::dict out;
        out["index"] = kp.index;
        out["kind"] = kp.kind;
        return out;
      },
      py::arg("y"), py::arg("dt"), py::arg_v("settings", KeyPointSettings{}, "KeyPointSettings()"),
      "Key points of y (T x D): dict(index: increasing sample indices, kind: KEY_POINT_* bits).");
  m.def(
      "key_point_sequence",
      [](const py::object& y, const std::vector<Index>& index) {
        Array a = as_2d(y, "y");
        KeyPoints kp;
        kp.index = index;
        kp.kind.assign(index.size(), 0);
        for (size_t j = 0; j < index.size(); ++j)
          HMMOTION_CHECK_ARG(index[j] >= 0 && index[j] < a.shape(0) && (j == 0 || index[j] > index[j - 1]), "index",
                             "expected increasing sample indices in [0, ", a.shape(0), ")");
        return to_numpy(key_point_sequence(view(a), kp));
      },
      py::arg("y"), py::arg("index"), "Rows [y(index_j), index_j / (T - 1)] (n x (D + 1)).");
  m.def(
      "interpolate_through",
      [](const py::object& points, const py::object& times, Index n_out) {
        Array p = as_2d(points, "points"), t = as_2d(times, "times", 1);
        const MatrixR pm = view(p);
        const Vector tv = Eigen::Map<const Vector>(t.data(), t.shape(0));
        return to_numpy(interpolate_through(pm, tv, n_out));
      },
      py::arg("points"), py::arg("times"), py::arg("n_out"),
      "A monotone cubic Hermite path through points (n x D) at increasing times, n_out samples over [t_0, t_n-1].");
}
