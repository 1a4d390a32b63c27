// Differential IK: one prioritised QP per step, solved by ProxQP (differential_ik.hpp).
#include "hmmotion/ik/differential_ik.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <proxsuite/proxqp/dense/dense.hpp>

#include "hmmotion/core/error.hpp"
#include "hmmotion/core/interrupt.hpp"

namespace hmmotion::ik {

namespace {

using Clock = std::chrono::steady_clock;
using QP = proxsuite::proxqp::dense::QP<double>;
constexpr double kBig = 1e20;  // an absent bound (ProxQP takes finite bounds)

bool finite_bound(double x) { return std::isfinite(x) && std::abs(x) < 1e300; }

Eigen::Matrix3d skew(const Vector3& r) {
  Eigen::Matrix3d S;
  S << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
  return S;
}

void check_settings(const DifferentialIKSettings& s) {
  HMMOTION_CHECK_ARG(std::isfinite(s.dt) && s.dt > 0.0, "settings.dt", "expected a positive step, got ", s.dt);
  HMMOTION_CHECK_ARG(std::isfinite(s.velocity_scale) && s.velocity_scale > 0.0, "settings.velocity_scale",
                     "expected > 0, got ", s.velocity_scale);
  HMMOTION_CHECK_ARG(std::isfinite(s.damping) && s.damping > 0.0, "settings.damping", "expected > 0, got ", s.damping);
  HMMOTION_CHECK_ARG(s.base_linear_velocity > 0.0 && s.base_angular_velocity > 0.0, "settings.base_linear_velocity",
                     "expected positive base velocity bounds (use a large value for none)");
  HMMOTION_CHECK_ARG(std::isfinite(s.qp_eps) && s.qp_eps > 0.0, "settings.qp_eps", "expected > 0, got ", s.qp_eps);
  HMMOTION_CHECK_ARG(s.qp_max_iter > 0, "settings.qp_max_iter", "expected > 0, got ", s.qp_max_iter);
}

// one level's QP data, sized once per problem layout
// one level's QP data. The level solves for z in dq = x_base + N z, N an orthonormal basis of the null space of
// the hard rows and every higher level's task rows, so those hold exactly and the QP has inequalities only.
struct Level {
  int priority = 0;
  std::vector<Index> tasks;
  Index rows = 0;  // task rows with a positive weight
  Index n_in = 0;
  Matrix H, C;  // (nv x nv) cost and (n_in x nv) inequality rows in dq
  Vector g, l, u;
  Matrix Hz, Cz;  // the same in z: N' H N (k x k), C N (n_in x k)
  Vector gz, lz, uz;
  Matrix M;                       // (rows x nv) this level's weighted task rows, to extend the null space below
  Index qp_dim = -1, qp_in = -1;  // dimensions the QP object was built for
  std::unique_ptr<QP> qp;
};

// rank-revealing QR of M' (M: m x n): an orthonormal basis of null(M) (n x (n - rank)) into N, and when b is given
// the minimum-norm solution of M x = b into x; returns |M x - b|_inf (0 without b).
double null_space(Eigen::ColPivHouseholderQR<Matrix>& qr, Matrix& Q, const Matrix& M, Matrix& N, const Vector* b,
                  Vector* x) {
  const Index n = M.cols();
  if (M.rows() == 0) {
    N.setIdentity(n, n);
    if (x) x->setZero(n);
    return 0.0;
  }
  qr.setThreshold(1e-10);
  qr.compute(M.transpose());
  const Index r = qr.rank();
  Q = qr.householderQ();
  N = Q.rightCols(n - r);
  if (!b) return 0.0;
  // M' P = Q R  =>  P' M x = R' Q' x: with y = Q' x, R11' y1 = (P' b)[0:r], y2 = 0 for the minimum norm
  const Vector pb = qr.colsPermutation().transpose() * (*b);
  const Vector y1 = qr.matrixR().topLeftCorner(r, r).triangularView<Eigen::Upper>().transpose().solve(pb.head(r));
  *x = Q.leftCols(r) * y1;
  return (M * (*x) - *b).cwiseAbs().maxCoeff();
}

}  // namespace

struct DifferentialIK::Impl {
  const robot::Robot* robot;
  DifferentialIKSettings settings;
  robot::RobotWorkspace rws;
  std::vector<Task> tasks;
  std::vector<FrameConstraint> constraints;
  Eigen::MatrixX2d hull;     // (k x 2) counter-clockwise
  Eigen::MatrixX2d normals;  // (k x 2) outward unit normals
  Vector offsets;            // (k) n_k' v_k - margin
  double margin = 0.0;

  // per-step linearisation
  std::vector<Matrix> Jt;  // task Jacobians (m x nv), weighted rows only after build
  std::vector<Vector> et;  // task errors (m)
  std::vector<Matrix> Jc;  // constraint Jacobians (6 x nv)
  std::vector<Vector> ec;
  Matrix Jcom;  // (3 x nv)
  Vector3 com = Vector3::Zero();

  // joint limits in the tangent space: (v index, q index) of every 1-dof joint with a finite bound
  std::vector<std::pair<Index, Index>> limited;

  bool dirty = true;
  std::vector<Level> levels;
  Matrix A_hard;  // (n_hard x nv)
  Vector b_hard;
  Eigen::ColPivHouseholderQR<Matrix> qr;
  Matrix Q, N, Nk;  // QR's Q, the current null-space basis (nv x k), the next one's coordinates
  Vector x, x_base, z;
  StepResult result;

  Impl(const robot::Robot& rb, const DifferentialIKSettings& s) : robot(&rb), settings(s), rws(rb) {
    check_settings(s);
    const Index nv = rb.nv();
    const auto& qi = rb.joint_q_index();
    const auto& vi = rb.joint_v_index();
    const std::size_t nj = qi.size();
    for (std::size_t k = 0; k < nj; ++k) {
      const Index nq_k = (k + 1 < nj ? qi[k + 1] : rb.nq()) - qi[k];
      const Index nv_k = (k + 1 < nj ? vi[k + 1] : nv) - vi[k];
      if (nq_k == 1 && nv_k == 1) limited.emplace_back(vi[k], qi[k]);
    }
    Jcom = Matrix::Zero(3, nv);
    x = Vector::Zero(nv);
    result.dq = Vector::Zero(nv);
    result.q = rb.neutral();
  }

  Index rows_of(const Task& t) const { return t.weights.size(); }
  bool base_rows() const { return robot->floating_base() && settings.velocity_limits; }

  void check_task_index(Index i) const {
    HMMOTION_CHECK_ARG(i >= 0 && i < static_cast<Index>(tasks.size()), "task", "expected a task index in [0, ",
                       tasks.size(), "), got ", i);
  }
  void check_constraint_index(Index i) const {
    HMMOTION_CHECK_ARG(i >= 0 && i < static_cast<Index>(constraints.size()), "constraint",
                       "expected a constraint index in [0, ", constraints.size(), "), got ", i);
  }

  // the levels and their QP sizes for the current tasks and constraints
  void build() {
    const Index nv = robot->nv();
    std::vector<int> prios;
    for (const auto& t : tasks) prios.push_back(t.priority);
    std::sort(prios.begin(), prios.end());
    prios.erase(std::unique(prios.begin(), prios.end()), prios.end());
    Index n_hard = 0;
    for (const auto& c : constraints) n_hard += static_cast<Index>((c.mask.array() > 0.0).count());
    A_hard.resize(n_hard, nv);
    b_hard.resize(n_hard);
    const Index n_in = static_cast<Index>((settings.position_limits || settings.velocity_limits) ? limited.size() : 0) +
                       (base_rows() ? 6 : 0) + hull.rows();
    levels.clear();
    levels.resize(prios.empty() ? 1 : prios.size());  // no task: one level that only keeps the constraints
    for (std::size_t L = 0; L < levels.size(); ++L) {
      Level& lv = levels[L];
      lv.priority = prios.empty() ? 0 : prios[L];
      for (std::size_t i = 0; i < tasks.size(); ++i)
        if (tasks[i].priority == lv.priority) {
          lv.tasks.push_back(static_cast<Index>(i));
          lv.rows += static_cast<Index>((tasks[i].weights.array() > 0.0).count());
        }
      lv.n_in = n_in;
      lv.H.resize(nv, nv);
      lv.g.resize(nv);
      lv.C.resize(n_in, nv);
      lv.l.resize(n_in);
      lv.u.resize(n_in);
      lv.M.resize(lv.rows, nv);
    }
    Jt.resize(tasks.size());
    et.resize(tasks.size());
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      Jt[i].resize(rows_of(tasks[i]), nv);
      et[i].resize(rows_of(tasks[i]));
    }
    Jc.assign(constraints.size(), Matrix::Zero(6, nv));
    ec.assign(constraints.size(), Vector::Zero(6));
    result.task_errors.assign(tasks.size(), 0.0);
    result.constraint_errors.assign(constraints.size(), 0.0);
    dirty = false;
  }

  // the Jacobian and error of a frame task (or constraint) at q
  void frame_rows(const robot::ConstVectorRef& q, Index frame, const FramePose& target, Matrix& J, Vector& e) {
    FramePose p;
    J = robot::frame_jacobian(*robot, rws, q, frame, p);
    e = pose_error(target, p);
  }

  void linearise(const robot::ConstVectorRef& q) {
    const Index nv = robot->nv();
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      const Task& t = tasks[i];
      switch (t.type) {
        case TaskType::frame: frame_rows(q, t.frame, t.target, Jt[i], et[i]); break;
        case TaskType::relative_frame: {
          // the target moves with the reference frame B: T_t = T_B T*, J = J_A - J_t
          FramePose pb, pa;
          const Matrix JB = robot::frame_jacobian(*robot, rws, q, t.reference, pb);
          FramePose pt;
          pt.position = pb.position + pb.rotation * t.target.position;
          pt.rotation = pb.rotation * t.target.rotation;
          Jt[i] = robot::frame_jacobian(*robot, rws, q, t.frame, pa);
          Jt[i].topRows<3>() -= JB.topRows<3>() - skew(pt.position - pb.position) * JB.bottomRows<3>();
          Jt[i].bottomRows<3>() -= JB.bottomRows<3>();
          et[i] = pose_error(pt, pa);
          break;
        }
        case TaskType::com:
          Jt[i] = robot::center_of_mass_jacobian(*robot, rws, q);
          et[i] = t.com_target - robot::center_of_mass(*robot, rws, q);
          break;
        case TaskType::posture:
          Jt[i].setIdentity(nv, nv);
          robot::difference(*robot, q, t.posture_target, et[i]);
          break;
      }
      result.task_errors[i] = t.weights.cwiseProduct(et[i]).norm();
    }
    for (std::size_t c = 0; c < constraints.size(); ++c) {
      frame_rows(q, constraints[c].frame, constraints[c].target, Jc[c], ec[c]);
      double m = 0.0;
      for (int k = 0; k < 6; ++k)
        if (constraints[c].mask[k] > 0.0) m = std::max(m, std::abs(ec[c][k]));
      result.constraint_errors[c] = m;
    }
    if (hull.rows() > 0) {
      Jcom = robot::center_of_mass_jacobian(*robot, rws, q);
      com = robot::center_of_mass(*robot, rws, q);
    }
  }

  void fill_hard() {
    Index row = 0;
    for (std::size_t c = 0; c < constraints.size(); ++c)
      for (int k = 0; k < 6; ++k)
        if (constraints[c].mask[k] > 0.0) {
          A_hard.row(row) = Jc[c].row(k);
          b_hard[row] = constraints[c].gain * ec[c][k];
          ++row;
        }
  }

  void fill_inequalities(Level& lv, const robot::ConstVectorRef& q) {
    const Index nv = robot->nv();
    Index row = 0;
    lv.C.setZero();
    if (settings.position_limits || settings.velocity_limits) {
      const Vector& lo = robot->lower_position_limit();
      const Vector& hi = robot->upper_position_limit();
      const Vector& vmax = robot->velocity_limit();
      for (const auto& [jv, jq] : limited) {
        double l = -kBig, u = kBig;
        if (settings.position_limits) {
          if (finite_bound(lo[jq])) l = lo[jq] - q[jq];
          if (finite_bound(hi[jq])) u = hi[jq] - q[jq];
        }
        if (settings.velocity_limits && finite_bound(vmax[jv]) && vmax[jv] > 0.0) {
          const double d = settings.velocity_scale * vmax[jv] * settings.dt;
          l = std::max(l, -d);
          u = std::min(u, d);
        }
        if (l > u) l = u;  // outside its limits already: move back as fast as allowed
        lv.C(row, jv) = 1.0;
        lv.l[row] = l;
        lv.u[row] = u;
        ++row;
      }
    }
    if (base_rows()) {
      for (Index k = 0; k < 6; ++k) {
        const double d = (k < 3 ? settings.base_linear_velocity : settings.base_angular_velocity) * settings.dt;
        lv.C(row, k) = 1.0;
        lv.l[row] = -d;
        lv.u[row] = d;
        ++row;
      }
    }
    for (Index k = 0; k < hull.rows(); ++k) {
      lv.C.row(row) = normals.row(k) * Jcom.topRows<2>();
      lv.l[row] = -kBig;
      lv.u[row] = offsets[k] - normals.row(k).dot(com.head<2>());
      ++row;
    }
    (void)nv;
  }

  // max violation of l <= C x <= u
  static double violation(const Level& lv, const Vector& x) {
    double v = 0.0;
    for (Index k = 0; k < lv.n_in; ++k) {
      const double cx = lv.C.row(k).dot(x);
      v = std::max({v, lv.l[k] - cx, cx - lv.u[k]});
    }
    return v;
  }
};

DifferentialIK::DifferentialIK(const robot::Robot& robot, const DifferentialIKSettings& settings)
    : impl_(std::make_unique<Impl>(robot, settings)) {}
DifferentialIK::~DifferentialIK() = default;
DifferentialIK::DifferentialIK(DifferentialIK&&) noexcept = default;
DifferentialIK& DifferentialIK::operator=(DifferentialIK&&) noexcept = default;

const robot::Robot& DifferentialIK::robot() const { return *impl_->robot; }
const DifferentialIKSettings& DifferentialIK::settings() const { return impl_->settings; }
void DifferentialIK::set_settings(const DifferentialIKSettings& settings) {
  check_settings(settings);
  impl_->settings = settings;
  impl_->dirty = true;
}

Index DifferentialIK::add_task(const Task& task) {
  const robot::Robot& rb = *impl_->robot;
  Task t = task;
  Index m = 6;
  switch (t.type) {
    case TaskType::relative_frame: rb.check_frame(t.reference); [[fallthrough]];
    case TaskType::frame:
      rb.check_frame(t.frame);
      check_pose(t.target, "task.target");
      break;
    case TaskType::com:
      m = 3;
      HMMOTION_CHECK_ARG(t.com_target.allFinite(), "task.com_target", "expected 3 finite values");
      break;
    case TaskType::posture:
      m = rb.nv();
      rb.check_size(t.posture_target, rb.nq(), "task.posture_target");
      break;
  }
  if (t.weights.size() == 0) t.weights = Vector::Ones(m);
  HMMOTION_CHECK_ARG(t.weights.size() == m, "task.weights", "expected ", m, " weights for this task, got ",
                     t.weights.size());
  HMMOTION_CHECK_ARG(t.weights.allFinite() && (t.weights.array() >= 0.0).all(), "task.weights",
                     "expected finite non-negative weights");
  HMMOTION_CHECK_ARG(std::isfinite(t.gain) && t.gain > 0.0 && t.gain <= 1.0, "task.gain",
                     "expected a gain in (0, 1], got ", t.gain);
  impl_->tasks.push_back(std::move(t));
  impl_->dirty = true;
  return static_cast<Index>(impl_->tasks.size()) - 1;
}

Index DifferentialIK::num_tasks() const { return static_cast<Index>(impl_->tasks.size()); }
const Task& DifferentialIK::task(Index i) const {
  impl_->check_task_index(i);
  return impl_->tasks[static_cast<std::size_t>(i)];
}

void DifferentialIK::set_frame_target(Index i, const FramePose& target) {
  impl_->check_task_index(i);
  Task& t = impl_->tasks[static_cast<std::size_t>(i)];
  HMMOTION_CHECK_ARG(t.type == TaskType::frame || t.type == TaskType::relative_frame, "task", "task ", i,
                     " is not a frame task");
  check_pose(target, "target");
  t.target = target;
}

void DifferentialIK::set_com_target(Index i, const Vector3& target) {
  impl_->check_task_index(i);
  Task& t = impl_->tasks[static_cast<std::size_t>(i)];
  HMMOTION_CHECK_ARG(t.type == TaskType::com, "task", "task ", i, " is not a CoM task");
  HMMOTION_CHECK_ARG(target.allFinite(), "target", "expected 3 finite values");
  t.com_target = target;
}

void DifferentialIK::set_posture_target(Index i, const robot::ConstVectorRef& target) {
  impl_->check_task_index(i);
  Task& t = impl_->tasks[static_cast<std::size_t>(i)];
  HMMOTION_CHECK_ARG(t.type == TaskType::posture, "task", "task ", i, " is not a posture task");
  impl_->robot->check_size(target, impl_->robot->nq(), "target");
  t.posture_target = target;
}

void DifferentialIK::set_weights(Index i, const robot::ConstVectorRef& weights) {
  impl_->check_task_index(i);
  Task& t = impl_->tasks[static_cast<std::size_t>(i)];
  HMMOTION_CHECK_ARG(weights.size() == t.weights.size(), "weights", "expected ", t.weights.size(), " weights, got ",
                     weights.size());
  HMMOTION_CHECK_ARG(weights.allFinite() && (weights.array() >= 0.0).all(), "weights",
                     "expected finite non-negative weights");
  // the QP sizes follow the number of positive weights
  if (((weights.array() > 0.0) != (t.weights.array() > 0.0)).any()) impl_->dirty = true;
  t.weights = weights;
}

Index DifferentialIK::add_constraint(const FrameConstraint& c) {
  impl_->robot->check_frame(c.frame);
  check_pose(c.target, "constraint.target");
  HMMOTION_CHECK_ARG(c.mask.allFinite() && ((c.mask.array() == 0.0) || (c.mask.array() == 1.0)).all(),
                     "constraint.mask", "expected 6 values, each 0 or 1");
  HMMOTION_CHECK_ARG(std::isfinite(c.gain) && c.gain > 0.0 && c.gain <= 1.0, "constraint.gain",
                     "expected a gain in (0, 1], got ", c.gain);
  impl_->constraints.push_back(c);
  impl_->dirty = true;
  return static_cast<Index>(impl_->constraints.size()) - 1;
}

Index DifferentialIK::num_constraints() const { return static_cast<Index>(impl_->constraints.size()); }
const FrameConstraint& DifferentialIK::constraint(Index i) const {
  impl_->check_constraint_index(i);
  return impl_->constraints[static_cast<std::size_t>(i)];
}
void DifferentialIK::set_constraint_target(Index i, const FramePose& target) {
  impl_->check_constraint_index(i);
  check_pose(target, "target");
  impl_->constraints[static_cast<std::size_t>(i)].target = target;
}

Eigen::MatrixX2d convex_hull(const Eigen::Ref<const Eigen::MatrixX2d>& points) {
  HMMOTION_CHECK_ARG(points.allFinite(), "points", "expected finite coordinates");
  std::vector<Eigen::Vector2d> p;
  for (Index i = 0; i < points.rows(); ++i) p.emplace_back(points(i, 0), points(i, 1));
  std::sort(p.begin(), p.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size() + 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower hull
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0.0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0.0) --k;
    h[k++] = p[i];
  }
  const std::size_t n = p.size() < 3 ? p.size() : k - 1;
  Eigen::MatrixX2d out(n, 2);
  for (std::size_t i = 0; i < n; ++i) out.row(static_cast<Index>(i)) = h[i].transpose();
  return out;
}

void DifferentialIK::set_support_polygon(const Eigen::Ref<const Eigen::MatrixX2d>& vertices, double margin) {
  HMMOTION_CHECK_ARG(std::isfinite(margin) && margin >= 0.0, "margin", "expected a finite margin >= 0, got ", margin);
  Impl& m = *impl_;
  if (vertices.rows() == 0) {
    m.hull.resize(0, 2);
    m.normals.resize(0, 2);
    m.offsets.resize(0);
    m.dirty = true;
    return;
  }
  HMMOTION_CHECK_ARG(vertices.rows() >= 3, "vertices", "expected at least 3 points (k x 2), got ", vertices.rows());
  Eigen::MatrixX2d hull = convex_hull(vertices);
  HMMOTION_CHECK_ARG(hull.rows() >= 3, "vertices", "the points are collinear: their hull has no area");
  const Index k = hull.rows();
  m.normals.resize(k, 2);
  m.offsets.resize(k);
  for (Index i = 0; i < k; ++i) {
    const Eigen::Vector2d a = hull.row(i).transpose(), b = hull.row((i + 1) % k).transpose();
    const Eigen::Vector2d d = b - a;
    const Eigen::Vector2d n = Eigen::Vector2d(d.y(), -d.x()).normalized();  // outward for a counter-clockwise hull
    m.normals.row(i) = n.transpose();
    m.offsets[i] = n.dot(a) - margin;
  }
  m.hull = std::move(hull);
  m.margin = margin;
  m.dirty = true;
}

const Eigen::MatrixX2d& DifferentialIK::support_polygon() const { return impl_->hull; }

const StepResult& DifferentialIK::step(const robot::ConstVectorRef& q) {
  const auto t0 = Clock::now();
  Impl& m = *impl_;
  const robot::Robot& rb = *m.robot;
  rb.check_size(q, rb.nq(), "q");
  if (rb.floating_base()) {
    const double n = q.segment<4>(3).norm();
    HMMOTION_CHECK_ARG(std::abs(n - 1.0) < 1e-6, "q", "the floating-base quaternion q[3:7] must have norm 1, got ", n);
  }
  if (m.dirty) m.build();
  StepResult& res = m.result;
  m.linearise(q);
  m.fill_hard();
  res.qp_iterations = 0;
  res.qp_status = 0;
  res.status = IKStatus::solved;
  const Index nv = rb.nv();

  // the hard equalities: dq = x_base + N z covers every solution; conflicting ones have no solution at all
  const double hard_res = null_space(m.qr, m.Q, m.A_hard, m.N, &m.b_hard, &m.x_base);
  const double hard_tol = 1e-9 * (1.0 + (m.b_hard.size() ? m.b_hard.cwiseAbs().maxCoeff() : 0.0));
  if (hard_res > hard_tol) res.status = IKStatus::infeasible;

  for (std::size_t L = 0; L < m.levels.size() && res.status != IKStatus::infeasible; ++L) {
    Level& lv = m.levels[L];
    const Index k = m.N.cols();
    // cost in dq: Σ ||W (J dq - k e)||² + μ ||dq||², and this level's task rows for the levels below
    lv.H.setIdentity();
    lv.H *= m.settings.damping;
    lv.g.setZero();
    Index row = 0;
    for (Index i : lv.tasks) {
      const Task& t = m.tasks[static_cast<std::size_t>(i)];
      const Vector w2 = t.weights.array().square().matrix();
      lv.H.noalias() += m.Jt[i].transpose() * w2.asDiagonal() * m.Jt[i];
      lv.g.noalias() -= m.Jt[i].transpose() * (w2.cwiseProduct(t.gain * m.et[i]));
      for (Index r = 0; r < t.weights.size(); ++r)
        if (t.weights[r] > 0.0) lv.M.row(row++) = t.weights[r] * m.Jt[i].row(r);
    }
    m.fill_inequalities(lv, q);
    if (k == 0) {  // the levels above fix dq entirely
      m.x = m.x_base;
      continue;
    }
    // the QP in z: min ½ z' N'HN z + (N'(H x_base + g))' z  s.t.  l - C x_base <= C N z <= u - C x_base
    lv.Hz.noalias() = m.N.transpose() * lv.H * m.N;
    lv.gz.noalias() = m.N.transpose() * (lv.H * m.x_base + lv.g);
    // rows that z cannot move (C N = 0: the levels above fixed them) only need checking; ProxQP gets the rest
    const Matrix CN = lv.C * m.N;
    const Vector lo = lv.l - lv.C * m.x_base, hi = lv.u - lv.C * m.x_base;
    Index kept = 0;
    for (Index r = 0; r < lv.n_in; ++r) kept += CN.row(r).cwiseAbs().maxCoeff() > 1e-10;
    lv.Cz.resize(kept, k);
    lv.lz.resize(kept);
    lv.uz.resize(kept);
    double fixed_violation = 0.0;
    for (Index r = 0, j = 0; r < lv.n_in; ++r) {
      if (CN.row(r).cwiseAbs().maxCoeff() > 1e-10) {
        lv.Cz.row(j) = CN.row(r);
        lv.lz[j] = lo[r];
        lv.uz[j] = hi[r];
        ++j;
      } else {
        fixed_violation = std::max({fixed_violation, lo[r], -hi[r]});
      }
    }
    if (L == 0 && fixed_violation > 1e-9) {  // the hard constraints alone break a limit this step
      res.status = IKStatus::infeasible;
      break;
    }
    if (L > 0) {  // z = 0 (the level above's optimum) is feasible: keep it so despite rounding
      lv.lz = lv.lz.cwiseMin(0.0);
      lv.uz = lv.uz.cwiseMax(0.0);
    }
    // ProxQP's tolerances are absolute: scale the cost to a unit Hessian diagonal (the minimiser is unchanged)
    const double scale = 1.0 / std::max(1e-300, lv.Hz.diagonal().maxCoeff());
    lv.Hz *= scale;
    lv.gz *= scale;
    if (lv.qp_dim != k || lv.qp_in != kept) {
      lv.qp = std::make_unique<QP>(k, 0, kept);
      // ProxQP 0.7.3 reads these flags (for its duality gap) before its first active-set update sets them, which
      // UBSan reports as a load of an invalid bool: start them defined
      lv.qp->work.active_set_up.setConstant(false);
      lv.qp->work.active_set_low.setConstant(false);
      lv.qp->settings.eps_abs = m.settings.qp_eps;
      lv.qp->settings.eps_rel = 0.0;
      lv.qp->settings.max_iter = m.settings.qp_max_iter;
      lv.qp->settings.verbose = false;
      lv.qp->settings.initial_guess = proxsuite::proxqp::InitialGuessStatus::EQUALITY_CONSTRAINED_INITIAL_GUESS;
      lv.qp_dim = k;
      lv.qp_in = kept;
    }
    lv.qp->init(lv.Hz, lv.gz, proxsuite::nullopt, proxsuite::nullopt, lv.Cz, lv.lz, lv.uz);
    lv.qp->solve();
    res.qp_iterations += lv.qp->results.info.iter;
    const auto st = lv.qp->results.info.status;
    res.qp_status = static_cast<int>(st);
    const bool failed = st == proxsuite::proxqp::QPSolverOutput::PROXQP_PRIMAL_INFEASIBLE ||
                        st == proxsuite::proxqp::QPSolverOutput::PROXQP_DUAL_INFEASIBLE ||
                        !lv.qp->results.x.allFinite();
    if (failed && L == 0) {
      res.status = IKStatus::infeasible;
      break;
    }
    if (failed) {
      // below the first level z = 0 is feasible by construction, so this is ProxQP's infeasibility test firing
      // on a thin feasible set: keep the level above's optimum and say the step is not optimal
      m.z.setZero(k);
      res.status = IKStatus::budget_exhausted;
    } else {
      if (st != proxsuite::proxqp::QPSolverOutput::PROXQP_SOLVED) res.status = IKStatus::budget_exhausted;
      m.z = lv.qp->results.x;
    }
    m.x.noalias() = m.x_base + m.N * m.z;
    // the levels below keep this level's task rows: restrict the null space to null(M N)
    if (L + 1 < m.levels.size() && lv.rows > 0) {
      const Matrix MN = lv.M * m.N;
      null_space(m.qr, m.Q, MN, m.Nk, nullptr, nullptr);
      m.N = m.N * m.Nk;
    }
    m.x_base = m.x;
  }
  if (m.levels.empty() || (res.status != IKStatus::infeasible && m.N.cols() == 0)) m.x = m.x_base;

  if (res.status == IKStatus::infeasible) {
    res.dq.setZero();
    res.q = q;
    res.equality_residual = hard_res;
    res.inequality_violation = 0.0;
  } else {
    res.equality_residual = m.A_hard.rows() ? (m.A_hard * m.x - m.b_hard).cwiseAbs().maxCoeff() : 0.0;
    res.inequality_violation = Impl::violation(m.levels.back(), m.x);
    res.dq = m.x;
    robot::integrate(rb, q, res.dq, res.q);
  }
  (void)nv;
  res.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

// --- trajectory IK ---------------------------------------------------------------------------------

TrackResult track_path(DifferentialIK& ik, Index task, const std::vector<FramePose>& path,
                       const robot::ConstVectorRef& q0, int max_steps, double tol, const MatrixR* postures,
                       Index posture_task) {
  const auto t0 = Clock::now();
  const robot::Robot& rb = ik.robot();
  HMMOTION_CHECK_ARG(ik.task(task).type == TaskType::frame, "task", "expected a frame task, task ", task, " is not");
  HMMOTION_CHECK_ARG(max_steps > 0, "max_steps", "expected > 0, got ", max_steps);
  HMMOTION_CHECK_ARG(std::isfinite(tol) && tol > 0.0, "tol", "expected a positive tolerance, got ", tol);
  rb.check_size(q0, rb.nq(), "q0");
  const Index T = static_cast<Index>(path.size());
  if (postures) {
    HMMOTION_CHECK_ARG(postures->rows() == T && postures->cols() == rb.nq(), "postures", "expected shape (", T, ", ",
                       rb.nq(), "), got (", postures->rows(), ", ", postures->cols(), ")");
    HMMOTION_CHECK_ARG(ik.task(posture_task).type == TaskType::posture, "posture_task", "expected a posture task");
  }
  for (const auto& p : path) check_pose(p, "path");
  TrackResult out;
  out.q.resize(T, rb.nq());
  out.position_error.resize(T);
  out.rotation_error.resize(T);
  out.constraint_error.resize(T);
  out.com_margin.resize(T);
  out.steps.resize(T);
  out.status.resize(T);
  Vector q = q0, qprev = q0, dv(rb.nv());
  robot::RobotWorkspace rws(rb);
  const Eigen::MatrixX2d& hull = ik.support_polygon();
  const Index frame = ik.task(task).frame;
  // max |error| over the selected rows of every hard constraint at q
  const auto constraint_error = [&](const Vector& q) {
    double ce = 0.0;
    for (Index c = 0; c < ik.num_constraints(); ++c) {
      const auto& con = ik.constraint(c);
      const Vector6 ec = pose_error(con.target, robot::frame_pose(rb, rws, q, con.frame));
      for (int k = 0; k < 6; ++k)
        if (con.mask[k] > 0.0) ce = std::max(ce, std::abs(ec[k]));
    }
    return ce;
  };
  for (Index t = 0; t < T; ++t) {
    poll_interrupt();
    ik.set_frame_target(task, path[static_cast<std::size_t>(t)]);
    if (postures) ik.set_posture_target(posture_task, postures->row(t).transpose());
    int s = 0;
    IKStatus st = IKStatus::solved;
    for (; s < max_steps; ++s) {
      const StepResult& r = ik.step(q);
      st = r.status;
      if (r.status == IKStatus::infeasible) break;
      q = r.q;
      // converged when the step is negligible and the tracked frame and the constraints are within tol
      const Vector6 e = pose_error(path[static_cast<std::size_t>(t)], robot::frame_pose(rb, rws, q, frame));
      const double ce = constraint_error(q);
      // the hard constraints to 1e-9 (they converge quadratically: one more step is enough), the path to tol
      if (e.head<3>().norm() < tol && e.tail<3>().norm() < tol && ce < std::min(tol, 1e-9)) {
        ++s;
        break;
      }
      if (r.dq.cwiseAbs().maxCoeff() < 1e-12) {  // stuck: the target is out of reach under the constraints
        ++s;
        break;
      }
    }
    const Vector6 e = pose_error(path[static_cast<std::size_t>(t)], robot::frame_pose(rb, rws, q, frame));
    out.position_error[t] = e.head<3>().norm();
    out.rotation_error[t] = e.tail<3>().norm();
    out.constraint_error[t] = constraint_error(q);
    if (hull.rows() > 0) {
      const Vector3 c = robot::center_of_mass(rb, rws, q);
      double mg = std::numeric_limits<double>::infinity();
      const Index k = hull.rows();
      for (Index i = 0; i < k; ++i) {
        const Eigen::Vector2d a = hull.row(i).transpose(), b = hull.row((i + 1) % k).transpose();
        const Eigen::Vector2d n = Eigen::Vector2d((b - a).y(), -(b - a).x()).normalized();
        mg = std::min(mg, n.dot(a) - n.dot(c.head<2>()));
      }
      out.com_margin[t] = mg;
    } else {
      out.com_margin[t] = std::numeric_limits<double>::quiet_NaN();
    }
    out.steps[t] = s;
    out.status[t] = static_cast<Index>(st);
    out.q.row(t) = q.transpose();
    if (t > 0) {
      robot::difference(rb, qprev, q, dv);
      out.max_joint_jump = std::max(out.max_joint_jump, dv.cwiseAbs().maxCoeff());
    }
    qprev = q;
  }
  out.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

TrackResult track_path(const PoseIK& ik, PoseIKWorkspace& ws, const std::vector<FramePose>& path,
                       const robot::ConstVectorRef& q0) {
  const auto t0 = Clock::now();
  const robot::Robot& rb = ik.robot();
  rb.check_size(q0, rb.nq(), "q0");
  for (const auto& p : path) check_pose(p, "path");
  const Index T = static_cast<Index>(path.size());
  TrackResult out;
  out.q.resize(T, rb.nq());
  out.position_error.resize(T);
  out.rotation_error.resize(T);
  out.constraint_error = Vector::Zero(T);
  out.com_margin = Vector::Constant(T, std::numeric_limits<double>::quiet_NaN());
  out.steps.resize(T);
  out.status.resize(T);
  Vector q = q0, dv(rb.nv());
  for (Index t = 0; t < T; ++t) {
    poll_interrupt();
    const PoseIKResult& r = solve(ik, ws, path[static_cast<std::size_t>(t)], q);
    out.position_error[t] = r.error.head<3>().norm();
    out.rotation_error[t] = r.error.tail<3>().norm();
    out.steps[t] = r.iterations;
    out.status[t] = static_cast<Index>(r.status);
    // the jump on the configuration manifold: q_t ⊖ q_{t-1} (a continuous joint crossing ±π is a small step)
    if (t > 0) {
      if (ik.flat()) {
        out.max_joint_jump = std::max(out.max_joint_jump, (r.q - q).cwiseAbs().maxCoeff());
      } else {
        robot::difference(rb, q, r.q, dv);
        out.max_joint_jump = std::max(out.max_joint_jump, dv.cwiseAbs().maxCoeff());
      }
    }
    q = r.q;
    out.q.row(t) = q.transpose();
  }
  out.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace hmmotion::ik
