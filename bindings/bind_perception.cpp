// Python bindings of cpp/include/hmmotion/perception/ as hmmotion._core.perception: seed 002 sec. 4.3.1's stereo
// markerless motion capture (cameras, cues, the eq. 4.1 likelihood, the particle tracker). Thin: numpy in and out,
// images as H x W x 3 uint8 arrays checked against the calibration, the GIL released for a tracker frame (under the
// tracker's own lock: one frame at a time per tracker). The user API is python/hmmotion/perception.py.
#include <memory>
#include <mutex>
#include <string>

#include "common.hpp"
#include "hmmotion/perception/particle_tracker.hpp"

namespace py = pybind11;
using namespace hmmotion;
using namespace hmmotion::bind;
using namespace hmmotion::perception;

namespace {

using U8 = py::array_t<std::uint8_t, py::array::c_style>;
using F32 = py::array_t<float, py::array::c_style | py::array::forcecast>;

// an H x W x 3 uint8 C-contiguous image of the calibration's size, or InvalidArgument naming `arg`
U8 as_image(const py::handle& obj, const char* arg, int W, int H) {
  if (!py::isinstance<py::array>(obj) || py::reinterpret_borrow<py::array>(obj).dtype().kind() != 'u' ||
      py::reinterpret_borrow<py::array>(obj).itemsize() != 1)
    throw InvalidArgument(arg, "expected an H x W x 3 uint8 RGB image (numpy array)");
  U8 a = U8::ensure(obj);
  if (!a || a.ndim() != 3 || a.shape(0) != H || a.shape(1) != W || a.shape(2) != 3) {
    std::string got = "a ";
    for (py::ssize_t i = 0; a && i < a.ndim(); ++i) got += (i ? " x " : "") + std::to_string(a.shape(i));
    throw InvalidArgument(arg,
                          hmmotion::detail::concat("expected a ", H, " x ", W,
                                                   " x 3 uint8 image (the calibration's size), got ", got, " array"));
  }
  return a;
}

// an H x W x 3 uint8 image of any size (W, H returned)
U8 any_image(const py::handle& obj, const char* arg, int& W, int& H) {
  const py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 3) throw InvalidArgument(arg, "expected an H x W x 3 uint8 image");
  H = static_cast<int>(a.shape(0));
  W = static_cast<int>(a.shape(1));
  return as_image(obj, arg, W, H);
}

F32 as_gradient(const py::handle& obj, const char* arg, int W, int H) {
  F32 a;
  try {
    a = F32::ensure(obj);
  } catch (const py::error_already_set&) {
    a = F32();
  }
  if (!a || a.ndim() != 2 || a.shape(0) != H || a.shape(1) != W)
    throw InvalidArgument(arg, hmmotion::detail::concat("expected a ", H, " x ", W, " gradient image"));
  return a;
}

BodyVector as_config(const py::handle& obj, const char* arg) {
  const Array a = Array::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != kBodyDof)
    throw InvalidArgument(arg, hmmotion::detail::concat("expected ", kBodyDof, " joint angles"));
  BodyVector s = Eigen::Map<const BodyVector>(a.data());
  check_finite(s, arg);
  return s;
}

Eigen::Matrix3d as_cues(const py::handle& obj, const char* arg) {
  const Array a = Array::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    throw InvalidArgument(arg, "expected a 3 x 3 array (rows: left hand, right hand, head; zero when not found)");
  Eigen::Matrix3d c = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(a.data());
  check_finite(c, arg);
  return c;
}

py::dict pose_dict(const BodyPose& p) {
  MatrixR sh(2, 3), el(2, 3), ha(2, 3);
  for (int i = 0; i < 2; ++i) {
    sh.row(i) = p.shoulder[i].transpose();
    el.row(i) = p.elbow[i].transpose();
    ha.row(i) = p.hand[i].transpose();
  }
  py::dict d;
  d["shoulder"] = sh;
  d["elbow"] = el;
  d["hand"] = ha;
  d["head"] = Vector(p.head);
  return d;
}

py::tuple cues_tuple(const StereoCues& c) {
  py::array_t<bool> f(3);
  for (int i = 0; i < 3; ++i) f.mutable_at(i) = c.found[i];
  return py::make_tuple(MatrixR(c.c), f);
}

Observation make_obs(const F32& gl, const F32& gr, const Eigen::Matrix3d& c, int W, int H) {
  Observation o;
  o.gradient_left = gl.data();
  o.gradient_right = gr.data();
  o.width = W;
  o.height = H;
  o.cues.c = c;
  for (int i = 0; i < 3; ++i) o.cues.found[i] = !c.row(i).isZero(0.0);
  return o;
}

struct PyTracker {
  std::unique_ptr<ParticleTracker> t;
  std::mutex mtx;
};

}  // namespace

void hmmotion_bind_perception(py::module_& root) {
  py::module_ m =
      root.def_submodule("perception",
                         "Seed 002 sec. 4.3.1: stereo markerless motion capture (cpp/include/hmmotion/perception)");
  m.attr("N_DOF") = kBodyDof;

  py::class_<Camera>(m, "Camera", "A calibrated pinhole camera: x_cam = R p + t, u = fx x/z + cx, v = fy y/z + cy")
      .def(py::init<>())
      .def_readwrite("width", &Camera::width)
      .def_readwrite("height", &Camera::height)
      .def_readwrite("fx", &Camera::fx)
      .def_readwrite("fy", &Camera::fy)
      .def_readwrite("cx", &Camera::cx)
      .def_readwrite("cy", &Camera::cy)
      .def_readwrite("R", &Camera::R, "(3, 3) world -> camera rotation")
      .def_readwrite("t", &Camera::t, "(3) world -> camera translation, m")
      .def(
          "project",
          [](const Camera& c, const Eigen::Vector3d& p) -> py::object {
            double u, v;
            if (!c.project(p, u, v)) return py::none();
            return py::make_tuple(u, v);
          },
          py::arg("p"), "(u, v) of world point p (3), or None behind the camera")
      .def("center", &Camera::center, "the optical centre (3), world");

  py::class_<StereoCalibration>(m, "StereoCalibration", "Two calibrated cameras of the same image size")
      .def(py::init<>())
      .def(py::init([](const Camera& l, const Camera& r) {
             StereoCalibration s{l, r};
             s.validate();
             return s;
           }),
           py::arg("left"), py::arg("right"))
      .def_readwrite("left", &StereoCalibration::left)
      .def_readwrite("right", &StereoCalibration::right)
      .def("validate", &StereoCalibration::validate);

  py::class_<UpperBodyModel>(m, "UpperBodyModel",
                             "The 8-DOF upper body (cpp/include/hmmotion/perception/body_model.hpp)")
      .def(py::init<>())
      .def_readwrite("shoulder_left", &UpperBodyModel::shoulder_left)
      .def_readwrite("shoulder_right", &UpperBodyModel::shoulder_right)
      .def_readwrite("head", &UpperBodyModel::head)
      .def_readwrite("head_radius", &UpperBodyModel::head_radius)
      .def_readwrite("upper_arm_length", &UpperBodyModel::upper_arm_length)
      .def_readwrite("forearm_length", &UpperBodyModel::forearm_length)
      .def_readwrite("upper_arm_radius", &UpperBodyModel::upper_arm_radius)
      .def_readwrite("forearm_radius", &UpperBodyModel::forearm_radius)
      .def_readwrite("hand_radius", &UpperBodyModel::hand_radius)
      .def_readwrite("lower", &UpperBodyModel::lower, "(8) joint lower limits, rad")
      .def_readwrite("upper", &UpperBodyModel::upper, "(8) joint upper limits, rad")
      .def("validate", &UpperBodyModel::validate);

  py::class_<CueSettings>(m, "CueSettings", "Options of the image cues (C++ perception::CueSettings)")
      .def(py::init<>())
      .def_readwrite("gradient_threshold", &CueSettings::gradient_threshold)
      .def_readwrite("smooth_radius", &CueSettings::smooth_radius)
      .def_readwrite("min_blob_pixels", &CueSettings::min_blob_pixels)
      .def_readwrite("max_row_difference", &CueSettings::max_row_difference)
      .def_readwrite("max_ray_gap", &CueSettings::max_ray_gap)
      .def_readwrite("head_gate", &CueSettings::head_gate)
      .def_readwrite("reach_margin", &CueSettings::reach_margin)
      .def("validate", &CueSettings::validate);

  py::enum_<HandAssignment>(m, "HandAssignment")
      .value("Labeled", HandAssignment::Labeled)
      .value("Best", HandAssignment::Best);

  py::class_<LikelihoodSettings>(m, "LikelihoodSettings", "Options of seed 002 eq. 4.1 (C++ LikelihoodSettings)")
      .def(py::init<>())
      .def_readwrite("sigma_d", &LikelihoodSettings::sigma_d, "σ_d, m")
      .def_readwrite("sigma_g", &LikelihoodSettings::sigma_g, "σ_g")
      .def_readwrite("use_distance", &LikelihoodSettings::use_distance)
      .def_readwrite("use_gradient", &LikelihoodSettings::use_gradient)
      .def_readwrite("edge_samples", &LikelihoodSettings::edge_samples)
      .def_readwrite("circle_samples", &LikelihoodSettings::circle_samples)
      .def_readwrite("hands", &LikelihoodSettings::hands)
      .def("validate", &LikelihoodSettings::validate);

  py::class_<TrackerSettings>(m, "TrackerSettings", "Options of the particle tracker (C++ TrackerSettings)")
      .def(py::init<>())
      .def_readwrite("n_particles", &TrackerSettings::n_particles)
      .def_property(
          "sigma", [](const TrackerSettings& s) { return s.sigma; },
          [](TrackerSettings& s, const Vector& v) { s.sigma = v; }, "(8) diffusion std per DOF (rad) or empty")
      .def_readwrite("n_layers", &TrackerSettings::n_layers)
      .def_readwrite("layer_sigma_factor", &TrackerSettings::layer_sigma_factor)
      .def_readwrite("layer_beta", &TrackerSettings::layer_beta)
      .def_readwrite(
          "redraw_fraction", &TrackerSettings::redraw_fraction,
          "recovery: fraction of particles with one arm re-drawn from its triangulated hand per frame (0 off)")
      .def_readwrite("n_threads", &TrackerSettings::n_threads)
      .def_readwrite("seed", &TrackerSettings::seed)
      .def_readwrite("likelihood", &TrackerSettings::likelihood)
      .def_readwrite("cues", &TrackerSettings::cues)
      .def("validate", &TrackerSettings::validate);

  m.def(
      "forward_kinematics",
      [](const UpperBodyModel& model, const py::handle& s) {
        const BodyVector q = as_config(s, "s");
        BodyPose p;
        forward_kinematics(model, q.data(), p);
        return pose_dict(p);
      },
      py::arg("model"), py::arg("s"), "f(s): dict of shoulder, elbow, hand (2 x 3 each, left first) and head (3)");

  m.def(
      "triangulate",
      [](const StereoCalibration& c, double ul, double vl, double ur, double vr) {
        double gap = 0.0;
        const Vector3 p = triangulate(c, ul, vl, ur, vr, &gap);
        return py::make_tuple(Vector(p), gap);
      },
      py::arg("calibration"), py::arg("ul"), py::arg("vl"), py::arg("ur"), py::arg("vr"),
      "(point (3), gap (m)): the midpoint of the two pixels' rays");

  m.def(
      "gradient_image",
      [](const py::handle& rgb, const CueSettings& settings) {
        settings.validate();
        int W = 0, H = 0;
        const U8 img = any_image(rgb, "rgb", W, H);
        py::array_t<float> out({H, W});
        CueWorkspace ws;
        {
          py::gil_scoped_release nogil;
          gradient_image(img.data(), W, H, settings, ws, out.mutable_data());
        }
        return out;
      },
      py::arg("rgb"), py::arg_v("settings", CueSettings(), "CueSettings()"),
      "the smoothed gradient image (H x W, float32 in [0, 1])");

  m.def(
      "skin_blobs",
      [](const py::handle& rgb, const CueSettings& settings) {
        settings.validate();
        int W = 0, H = 0;
        const U8 img = any_image(rgb, "rgb", W, H);
        CueWorkspace ws;
        std::vector<Blob> blobs;
        skin_blobs(img.data(), W, H, settings, ws, blobs);
        MatrixR out(static_cast<Index>(blobs.size()), 3);
        for (size_t i = 0; i < blobs.size(); ++i)
          out.row(static_cast<Index>(i)) << blobs[i].u, blobs[i].v, static_cast<double>(blobs[i].pixels);
        return out;
      },
      py::arg("rgb"), py::arg_v("settings", CueSettings(), "CueSettings()"),
      "skin blobs, largest first: (n, 3) of u, v, pixels");

  m.def(
      "stereo_cues",
      [](const py::handle& left, const py::handle& right, const StereoCalibration& calib, const UpperBodyModel& model,
         const CueSettings& settings) {
        calib.validate();
        settings.validate();
        const int W = calib.left.width, H = calib.left.height;
        const U8 l = as_image(left, "left", W, H), r = as_image(right, "right", W, H);
        CueWorkspace ws;
        StereoCues c;
        stereo_cues(l.data(), r.data(), calib, model, settings, ws, c);
        return cues_tuple(c);
      },
      py::arg("left"), py::arg("right"), py::arg("calibration"), py::arg("model"),
      py::arg_v("settings", CueSettings(), "CueSettings()"),
      "(c (3 x 3: left hand, right hand, head; zero rows when not found), found (3))");

  m.def(
      "likelihood_terms",
      [](const UpperBodyModel& model, const StereoCalibration& calib, const py::handle& gl, const py::handle& gr,
         const py::handle& c, const py::handle& s, const LikelihoodSettings& settings) {
        calib.validate();
        settings.validate();
        const int W = calib.left.width, H = calib.left.height;
        const F32 a = as_gradient(gl, "gradient_left", W, H), b = as_gradient(gr, "gradient_right", W, H);
        const Observation o = make_obs(a, b, as_cues(c, "c"), W, H);
        const BodyVector q = as_config(s, "s");
        BodyPose p;
        const LikelihoodTerms t = likelihood_terms(model, calib, o, q.data(), settings, p);
        return py::make_tuple(t.distance, t.gradient, t.m_g, log_likelihood(model, calib, o, q.data(), settings, p));
      },
      py::arg("model"), py::arg("calibration"), py::arg("gradient_left"), py::arg("gradient_right"), py::arg("c"),
      py::arg("s"), py::arg_v("settings", LikelihoodSettings(), "LikelihoodSettings()"),
      "seed 002 eq. 4.1 at s: (Σ d_i (m^2), 1 - mean g, M_g, log p(z|s) up to its constant)");

  m.def(
      "contour_points",
      [](const UpperBodyModel& model, const StereoCalibration& calib, const py::handle& s,
         const LikelihoodSettings& settings) {
        const BodyVector q = as_config(s, "s");
        BodyPose p;
        forward_kinematics(model, q.data(), p);
        std::vector<double> pts;
        visit_contour(model, calib, p, settings, [&](double u, double v, int im) {
          pts.push_back(u);
          pts.push_back(v);
          pts.push_back(im);
        });
        MatrixR out = Eigen::Map<const MatrixR>(pts.data(), static_cast<Index>(pts.size() / 3), 3);
        return out;
      },
      py::arg("model"), py::arg("calibration"), py::arg("s"),
      py::arg_v("settings", LikelihoodSettings(), "LikelihoodSettings()"),
      "the projected contour points of s: (M, 3) of u, v, image (0 left, 1 right)");

  py::class_<PyTracker>(m, "ParticleTracker",
                        "Seed 002 sec. 4.3.1's particle filter in configuration space (C++ ParticleTracker)")
      .def(py::init([](const UpperBodyModel& model, const StereoCalibration& calib, const TrackerSettings& settings) {
             auto p = std::make_unique<PyTracker>();
             p->t = std::make_unique<ParticleTracker>(model, calib, settings);
             return p;
           }),
           py::arg("model"), py::arg("calibration"), py::arg("settings"))
      .def(
          "reset",
          [](PyTracker& self, const py::handle& s0, double spread, std::uint64_t seed) {
            const BodyVector q = as_config(s0, "s0");
            py::gil_scoped_release nogil;
            std::lock_guard<std::mutex> lk(self.mtx);
            self.t->reset(q, spread, seed);
          },
          py::arg("s0"), py::arg("spread"), py::arg("seed"))
      .def(
          "update",
          [](PyTracker& self, const py::handle& left, const py::handle& right) {
            const int W = self.t->calibration().left.width, H = self.t->calibration().left.height;
            const U8 l = as_image(left, "left", W, H), r = as_image(right, "right", W, H);
            TrackResult res;
            {
              py::gil_scoped_release nogil;
              std::lock_guard<std::mutex> lk(self.mtx);
              res = self.t->update(l.data(), r.data());
            }
            py::dict d = pose_dict(res.pose);
            d["estimate"] = Vector(res.estimate);
            d["ess"] = res.ess;
            d["max_log_weight"] = res.max_log_weight;
            d["frame"] = res.frame;
            py::tuple c = cues_tuple(res.cues);
            d["c"] = c[0];
            d["found"] = c[1];
            return d;
          },
          py::arg("left"), py::arg("right"),
          "one frame from the two RGB images (H x W x 3 uint8): a dict with estimate (8), hand/elbow/shoulder "
          "(2 x 3), head (3), c (3 x 3), found (3), ess, max_log_weight, frame")
      .def(
          "step",
          [](PyTracker& self, const py::handle& gl, const py::handle& gr, const py::handle& c) {
            const int W = self.t->calibration().left.width, H = self.t->calibration().left.height;
            const F32 a = as_gradient(gl, "gradient_left", W, H), b = as_gradient(gr, "gradient_right", W, H);
            const Observation o = make_obs(a, b, as_cues(c, "c"), W, H);
            BodyVector est;
            {
              py::gil_scoped_release nogil;
              std::lock_guard<std::mutex> lk(self.mtx);
              est = self.t->step(o).estimate;
            }
            return Vector(est);
          },
          py::arg("gradient_left"), py::arg("gradient_right"), py::arg("c"),
          "one frame from precomputed cues; returns the estimate (8)")
      .def_property_readonly("particles",
                             [](PyTracker& self) {
                               std::lock_guard<std::mutex> lk(self.mtx);
                               return MatrixR(self.t->particles());
                             })
      .def_property_readonly("weights",
                             [](PyTracker& self) {
                               std::lock_guard<std::mutex> lk(self.mtx);
                               return Vector(self.t->weights());
                             })
      .def(
          "gradient",
          [](PyTracker& self, int image) {
            if (image != 0 && image != 1) throw InvalidArgument("image", "expected 0 (left) or 1 (right)");
            std::lock_guard<std::mutex> lk(self.mtx);
            const int W = self.t->calibration().left.width, H = self.t->calibration().left.height;
            py::array_t<float> out({H, W});
            std::copy(self.t->gradient(image).begin(), self.t->gradient(image).end(), out.mutable_data());
            return out;
          },
          py::arg("image"), "the last update()'s gradient image (H x W)");
}
