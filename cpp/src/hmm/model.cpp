#include "hmmotion/hmm/model.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>

#include "hmmotion/core/check.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/core/limits.hpp"

namespace hmmotion::hmm {

namespace {
// a model holds its K x K transitions a few times over (mask, probabilities, their logs, expected counts)
void check_states(Index n_states) {
  check_allocation("n_states", static_cast<double>(n_states), 4.0 * 8.0 * static_cast<double>(n_states),
                   "states (K x K transition matrices)");
}
}  // namespace

CovarianceType covariance_type_from_string(const std::string& s, const char* arg) {
  if (s == "diag") return CovarianceType::Diagonal;
  if (s == "full") return CovarianceType::Full;
  throw InvalidArgument(arg, "expected \"diag\" or \"full\", got \"" + s + "\"");
}

const char* to_string(CovarianceType c) { return c == CovarianceType::Diagonal ? "diag" : "full"; }

Topology Topology::left_to_right(Index n_states, Index skip, bool require_end) {
  HMMOTION_CHECK_ARG(n_states >= 1, "n_states", "expected at least 1 state, got ", n_states);
  check_states(n_states);
  HMMOTION_CHECK_ARG(skip >= 0, "skip", "expected a non-negative number of skipped states, got ", skip);
  Topology t;
  t.transitions = Matrix::Zero(n_states, n_states);
  for (Index i = 0; i < n_states; ++i)
    for (Index j = i; j <= std::min(n_states - 1, i + 1 + skip); ++j) t.transitions(i, j) = 1.0;
  t.start = Vector::Zero(n_states);
  t.start(0) = 1.0;
  t.end = Vector::Constant(n_states, require_end ? 0.0 : 1.0);
  t.end(n_states - 1) = 1.0;
  return t;
}

Topology Topology::ergodic(Index n_states) {
  HMMOTION_CHECK_ARG(n_states >= 1, "n_states", "expected at least 1 state, got ", n_states);
  check_states(n_states);
  Topology t;
  t.transitions = Matrix::Ones(n_states, n_states);
  t.start = Vector::Ones(n_states);
  t.end = Vector::Ones(n_states);
  return t;
}

Topology Topology::from_mask(const Matrix& mask, const Vector& start, const Vector& end) {
  Topology t;
  t.transitions = mask;
  t.start = start.size() ? start : Vector::Ones(mask.rows());
  t.end = end.size() ? end : Vector::Ones(mask.rows());
  t.validate("topology");
  return t;
}

void Topology::validate(const char* arg) const {
  const std::string a(arg);
  const Index k = transitions.rows();
  HMMOTION_CHECK_ARG(k >= 1 && transitions.cols() == k, a + ".transitions", "expected a square K x K mask, got (",
                     transitions.rows(), ", ", transitions.cols(), ")");
  HMMOTION_CHECK_ARG(start.size() == k, a + ".start", "expected ", k, " entries, got ", start.size());
  HMMOTION_CHECK_ARG(end.size() == k, a + ".end", "expected ", k, " entries, got ", end.size());
  auto zero_one = [](double v) { return v == 0.0 || v == 1.0; };
  for (Index i = 0; i < k; ++i) {
    for (Index j = 0; j < k; ++j)
      HMMOTION_CHECK_ARG(zero_one(transitions(i, j)), a + ".transitions", "expected 0/1 entries, got ",
                         transitions(i, j), " at [", i, ", ", j, "]");
    HMMOTION_CHECK_ARG(transitions.row(i).sum() > 0, a + ".transitions", "state ", i,
                       " has no allowed successor (a zero row would make its transition row undefined)");
    HMMOTION_CHECK_ARG(zero_one(start(i)), a + ".start", "expected 0/1 entries");
    HMMOTION_CHECK_ARG(zero_one(end(i)), a + ".end", "expected 0/1 entries");
  }
  HMMOTION_CHECK_ARG(start.sum() > 0, a + ".start", "expected at least one allowed start state");
  HMMOTION_CHECK_ARG(end.sum() > 0, a + ".end", "expected at least one allowed end state");
  HMMOTION_CHECK_ARG(min_length() > 0, a, "no allowed end state is reachable from an allowed start state");
}

Index Topology::min_length() const {
  // breadth-first search from every start state
  const Index k = transitions.rows();
  std::vector<Index> dist(static_cast<size_t>(k), -1);
  std::deque<Index> queue;
  for (Index i = 0; i < k; ++i)
    if (start(i) > 0) {
      dist[i] = 1;
      queue.push_back(i);
    }
  while (!queue.empty()) {
    const Index i = queue.front();
    queue.pop_front();
    if (end(i) > 0) return dist[i];
    for (Index j = 0; j < k; ++j)
      if (transitions(i, j) > 0 && dist[j] < 0) {
        dist[j] = dist[i] + 1;
        queue.push_back(j);
      }
  }
  return -1;
}

GaussianHMM GaussianHMM::make(const Topology& topology, Index n_dims, CovarianceType covariance_type) {
  topology.validate();
  HMMOTION_CHECK_ARG(n_dims >= 1, "n_dims", "expected at least 1 dimension, got ", n_dims);
  const Index k = topology.n_states();
  // K means and covariances (D or D x D each)
  check_allocation("n_dims", static_cast<double>(k),
                   8.0 * static_cast<double>(n_dims) *
                       (covariance_type == CovarianceType::Diagonal ? 3.0 : 2.0 + static_cast<double>(n_dims)),
                   "states of D-dimensional Gaussians");
  GaussianHMM m;
  m.covariance_type = covariance_type;
  m.topology = topology;
  m.startprob = topology.start / topology.start.sum();
  m.transmat = topology.transitions;
  for (Index i = 0; i < k; ++i) m.transmat.row(i) /= m.transmat.row(i).sum();
  m.means = MatrixR::Zero(k, n_dims);
  if (covariance_type == CovarianceType::Diagonal) {
    m.variances = MatrixR::Ones(k, n_dims);
  } else {
    m.covariances.assign(static_cast<size_t>(k), Matrix::Identity(n_dims, n_dims));
  }
  m.var_floor = Vector::Zero(n_dims);
  return m;
}

Matrix GaussianHMM::covariance(Index k) const {
  HMMOTION_CHECK_ARG(k >= 0 && k < n_states(), "state", "expected a state index in [0, ", n_states(), "), got ", k);
  if (covariance_type == CovarianceType::Diagonal) return variances.row(k).transpose().asDiagonal();
  return covariances[static_cast<size_t>(k)];
}

void GaussianHMM::set_covariance(Index k, const Matrix& c) {
  HMMOTION_CHECK_ARG(k >= 0 && k < n_states(), "state", "expected a state index in [0, ", n_states(), "), got ", k);
  check_shape(c, n_dims(), n_dims(), "covariance");
  if (covariance_type == CovarianceType::Diagonal)
    variances.row(k) = c.diagonal().transpose();
  else
    covariances[static_cast<size_t>(k)] = c;
  touch();
}

std::uint64_t GaussianHMM::next_version() {
  // one counter for every model of the process (not scratch: a version identifies parameter values), so a
  // PreparedModel of one model never passes for another's
  static std::atomic<std::uint64_t> counter{0};
  return counter.fetch_add(1, std::memory_order_relaxed) + 1;
}

namespace {
void check_probability_vector(const Eigen::Ref<const RowVector>& p, const Eigen::Ref<const RowVector>& allowed,
                              const std::string& arg) {
  double sum = 0.0;
  for (Index j = 0; j < p.size(); ++j) {
    HMMOTION_CHECK_ARG(std::isfinite(p(j)) && p(j) >= 0.0, arg, "expected finite non-negative probabilities, got ",
                       p(j), " at ", j);
    HMMOTION_CHECK_ARG(allowed(j) > 0 || p(j) == 0.0, arg, "entry ", j, " is ", p(j),
                       " but the topology forbids it (it must be 0)");
    sum += p(j);
  }
  HMMOTION_CHECK_ARG(std::abs(sum - 1.0) < 1e-8, arg, "expected probabilities summing to 1, got a sum of ", sum);
}
}  // namespace

void GaussianHMM::validate() const {
  topology.validate();
  const Index k = topology.n_states();
  HMMOTION_CHECK_ARG(means.rows() == k && means.cols() >= 1, "means_", "expected shape (", k, ", D), got (",
                     means.rows(), ", ", means.cols(), ")");
  const Index d = means.cols();
  check_finite(means, "means_");
  HMMOTION_CHECK_ARG(startprob.size() == k, "startprob_", "expected ", k, " entries, got ", startprob.size());
  check_probability_vector(startprob.transpose(), topology.start.transpose(), "startprob_");
  check_shape(transmat, k, k, "transmat_");
  for (Index i = 0; i < k; ++i)
    check_probability_vector(transmat.row(i), topology.transitions.row(i), "transmat_[" + std::to_string(i) + "]");
  if (covariance_type == CovarianceType::Diagonal) {
    check_shape(variances, k, d, "covars_");
    check_finite(variances, "covars_");
    for (Index i = 0; i < k; ++i)
      for (Index j = 0; j < d; ++j)
        HMMOTION_CHECK_ARG(variances(i, j) > 0.0, "covars_", "expected positive variances, got ", variances(i, j),
                           " at [", i, ", ", j, "]");
  } else {
    HMMOTION_CHECK_ARG(static_cast<Index>(covariances.size()) == k, "covars_", "expected ", k,
                       " covariance matrices, got ", covariances.size());
    for (Index i = 0; i < k; ++i) {
      const Matrix& c = covariances[static_cast<size_t>(i)];
      const std::string name = "covars_[" + std::to_string(i) + "]";
      check_shape(c, d, d, name.c_str());
      check_finite(c, name.c_str());
      HMMOTION_CHECK_ARG((c - c.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + c.cwiseAbs().maxCoeff()), name,
                         "expected a symmetric matrix");
      Eigen::LLT<Matrix> llt(c);
      HMMOTION_CHECK_ARG(llt.info() == Eigen::Success, name, "expected a positive definite matrix");
    }
  }
  HMMOTION_CHECK_ARG(var_floor.size() == d, "var_floor", "expected ", d, " entries, got ", var_floor.size());
  check_finite(var_floor.transpose(), "var_floor");
  HMMOTION_CHECK_ARG((var_floor.array() >= 0).all(), "var_floor", "expected non-negative floors");
}

Vector GaussianHMM::expected_state_durations() const {
  Vector d(n_states());
  for (Index i = 0; i < n_states(); ++i) {
    const double stay = transmat(i, i);
    d(i) = stay < 1.0 ? 1.0 / (1.0 - stay) : 1e300;
  }
  return d;
}

GaussianHMM GaussianHMM::marginal(const std::vector<Index>& dims) const {
  const Index d = n_dims();
  HMMOTION_CHECK_ARG(!dims.empty(), "dims", "expected at least one dimension");
  std::vector<bool> seen(static_cast<size_t>(d), false);
  for (Index j : dims) {
    HMMOTION_CHECK_ARG(j >= 0 && j < d, "dims", "expected indices in [0, ", d, "), got ", j);
    HMMOTION_CHECK_ARG(!seen[static_cast<size_t>(j)], "dims", "dimension ", j, " appears twice");
    seen[static_cast<size_t>(j)] = true;
  }
  const Index m = static_cast<Index>(dims.size());
  GaussianHMM out;
  out.covariance_type = covariance_type;
  out.topology = topology;
  out.startprob = startprob;
  out.transmat = transmat;
  out.means.resize(n_states(), m);
  out.var_floor.resize(m);
  for (Index c = 0; c < m; ++c) {
    out.means.col(c) = means.col(dims[c]);
    out.var_floor(c) = var_floor(dims[c]);
  }
  if (covariance_type == CovarianceType::Diagonal) {
    out.variances.resize(n_states(), m);
    for (Index c = 0; c < m; ++c) out.variances.col(c) = variances.col(dims[c]);
  } else {
    out.covariances.resize(covariances.size());
    for (size_t k = 0; k < covariances.size(); ++k) {
      Matrix s(m, m);
      for (Index a = 0; a < m; ++a)
        for (Index b = 0; b < m; ++b) s(a, b) = covariances[k](dims[a], dims[b]);
      out.covariances[k] = s;
    }
  }
  return out;
}

}  // namespace hmmotion::hmm
