// A movement library that generates new movements by locally weighted regression over B-spline coefficients
// (seed 002 section 4.5.2, eqs. 4.10-4.18).
//
// Each example M_i is a time-normalised trajectory (trajectory/bspline.hpp, seed 002 eq. 4.10) with N x D spline
// coefficients b_i and a query point q_i = [x_{i,start}; x_{i,end}; T_i; f_i] (seed 002 eq. 4.11, plus F optional
// user query features f_i; length Q = 2 D + 1 + F). For a query q the library returns coefficients b(q) of
// M(q; t) = sum_k b_k(q) B_k(t) (seed 002 eq. 4.12) that minimise
//     C(q) = sum_i K(d_i(q)) sum_k ||b_ik - b_k||^2                         (seed 002 eqs. 4.13, 4.15)
// subject to M(q; 0) = x_start and M(q; 1) = x_end (seed 002 eq. 4.14), with
//     d_i(q) = ||S (q - q_i)|| / a_i,  a_i = min_{j != i} ||S (q_i - q_j)||  (seed 002 eqs. 4.16, 4.18)
//     K(d) = (1 - |d|^3)^3 for |d| < 1, else 0                               (seed 002 eq. 4.17)
// (S = diag(query_scale), the identity by default). The generated movement lasts T (the query's duration).
// Since a_j <= ||q_i - q_j||, only example i has weight at q = q_i, so M(q_i) = M_i whenever M_i itself meets
// its start and end (true by construction: q_i is read from the spline, or the fit goes through the ends).
//
// Named extensions (defaults are the literal paper): bandwidth_neighbours = k > 1 sets a_i to the distance to the
// k-th nearest other example (k = 1 is seed 002 eq. 4.18), or k chosen by leave-one-out over the examples
// (bandwidth_neighbours = 0); with k > 1 M(q_i) = M_i holds only approximately. end_correction = LinearBlend imposes
// seed 002 eq. 4.14 by adding the straight-line blend (1 - t) e_0 + t e_1 of the start and end residuals (the
// correction of sec. 4.5.1's linear path) instead of the minimum-norm projection, which bends only the first and
// last spline segments. residual_correction = Exact restores M(q_i) = M_i for any k: the weighted mean with the
// k-th-neighbour bandwidths, bbar_k(q), is corrected by the literal k = 1 tricube interpolation of its residuals at
// the examples, bbar(q) = bbar_k(q) + sum_i w_i(q) r_i / max(1, sum_i w_i(q)), r_i = b_i - bbar_k(q_i),
// w_i(q) = K(||S (q - q_i)|| / a1_i) with a1_i of seed 002 eq. 4.18 (k = 1); at q = q_j only w_j = 1 is nonzero, so
// bbar(q_j) = b_j, and seed 002 eq. 4.14 is then imposed as above (either correction leaves b_j unchanged).
#pragma once

#include <vector>

#include "hmmotion/core/types.hpp"
#include "hmmotion/trajectory/bspline.hpp"

namespace hmmotion::learning {

/// How seed 002 eq. 4.14 is imposed on the weighted mean bbar (both exact; both leave an example that meets its
/// ends unchanged).
enum class EndCorrection : int {
  /// literal: the constrained least-squares minimiser of seed 002 eqs. 4.13-4.15, the Euclidean projection of bbar
  Projection = 0,
  /// extension: bbar + g (x) e_1 + (1 - g) (x) e_0, e = the start/end residuals, g the spline coefficients of t
  LinearBlend = 1,
};

/// Whether the k-th-neighbour weighted mean is corrected so that every example reproduces itself.
enum class ResidualCorrection : int {
  /// literal (and the k > 1 extension as it is): no correction
  None = 0,
  /// extension: + the k = 1 tricube interpolation of the residuals r_i = b_i - bbar_k(q_i) (see the file comment)
  Exact = 1,
};

struct MovementLibrarySettings {
  /// The spline fit (N, or N = 0 for cross-validation, and whether the fit goes through the recorded ends).
  trajectory::BSplineFitSettings fit;
  /// Per query component weights S (length Q = 2 D + 1 + F, every entry > 0); empty means all ones (literal).
  Vector query_scale;
  /// Where q_i's start and end come from. false (literal): M_i(0) and M_i(1) of the fitted spline. true: the first
  /// and last recorded samples (then the fit should go through them, fit.through_ends, or M(q_i) != M_i).
  bool ends_from_samples = false;
  /// Impose seed 002 eq. 4.14 (true, the paper) or return the unconstrained weighted mean (false).
  bool constrain_ends = true;
  /// 0 (literal): a query with no example inside any kernel support (every K(d_i) = 0) throws. rho > 1 (named
  /// extension): distances are divided by s(q) = max(1, rho min_i d_i(q)), which is 1 near the examples (so
  /// M(q_i) = M_i still holds) and widens every support just enough that the nearest example has d = 1/rho.
  double support_widening = 0.0;
  /// k of a_i = the distance from q_i to its k-th nearest other example. 1 (literal): seed 002 eq. 4.18. k > 1
  /// (named extension): wider kernels (capped at the farthest example). 0: k chosen by leave-one-out over the
  /// examples from bandwidth_candidates (the smallest held-out error, see bandwidth_cv_error()).
  Index bandwidth_neighbours = 1;
  /// Candidates for bandwidth_neighbours = 0 (each >= 1); empty: 1 .. min(NumEx - 1, 10).
  std::vector<Index> bandwidth_candidates;
  /// How seed 002 eq. 4.14 is imposed (when constrain_ends).
  EndCorrection end_correction = EndCorrection::Projection;
  /// None (literal) or Exact: M(q_i) = M_i for every k (the residual interpolation of the file comment, applied
  /// before seed 002 eq. 4.14). With bandwidth_neighbours = 0 the leave-one-out choice of k scores the uncorrected
  /// mean (a held-out example has no residual).
  ResidualCorrection residual_correction = ResidualCorrection::None;
};

/// Scratch of one query; reuse it across queries (no allocation after the first for the same library).
struct MovementQueryWorkspace {
  Vector dq;
};

struct MovementQueryResult {
  MatrixR coef;         ///< b(q), N x D
  Vector weights;       ///< K(d_i(q)) of every example (after any widening), NumEx
  double scale = 1;     ///< s(q) (1 unless support_widening applied)
  double duration = 0;  ///< T of the query
};

class MovementLibrary {
 public:
  /// Builds the library from examples (T_i x D, T_i >= N), their durations T_i (> 0, one per example) and
  /// optional user query features (NumEx x F; 0 rows means F = 0). Throws InvalidArgument naming "examples"
  /// (empty library, shapes, non-finite), "durations", "features", "query_scale", "support_widening", or
  /// "end_correction" or "residual_correction" (not a listed value), or
  /// "examples" when two examples have the same query point (a_i = 0, seed 002 eq. 4.16 needs a_i > 0).
  MovementLibrary(const SeqList& examples, const Vector& durations, const MatrixR& features,
                  const MovementLibrarySettings& settings);
  /// From fitted coefficients (NumEx matrices N x D) and query points (NumEx x Q): the saved form.
  static MovementLibrary from_coefficients(const std::vector<MatrixR>& coef, const MatrixR& queries,
                                           const MovementLibrarySettings& settings);

  Index n_examples() const { return static_cast<Index>(coef_.size()); }
  Index dim() const { return dim_; }
  Index n_basis() const { return basis_.n_basis(); }
  Index query_size() const { return queries_.cols(); }
  Index n_features() const { return queries_.cols() - 2 * dim_ - 1; }
  const std::vector<MatrixR>& coefficients() const { return coef_; }
  const MatrixR& queries() const { return queries_; }  ///< q_i, one per row
  const Vector& bandwidths() const { return a_; }      ///< a_i of seed 002 eq. 4.18 (inf for a single example)
  /// r_i = b_i - bbar_k(q_i) (N x D each) with residual_correction = Exact; empty otherwise.
  const std::vector<MatrixR>& residuals() const { return residuals_; }
  /// The k used for a_i (settings().bandwidth_neighbours, or the leave-one-out choice when that is 0).
  Index bandwidth_neighbours() const { return k_; }
  /// The leave-one-out candidates and their errors (mean over examples of the mean Euclidean distance between the
  /// held-out example and the library's answer for its query, 50 samples; a held-out query with no support counts
  /// as +inf). Empty unless bandwidth_neighbours = 0.
  const std::vector<Index>& bandwidth_cv_candidates() const { return k_candidates_; }
  const std::vector<double>& bandwidth_cv_error() const { return k_error_; }
  const MovementLibrarySettings& settings() const { return settings_; }
  const trajectory::UniformCubicBSpline& basis() const { return basis_; }
  const trajectory::BSplineFitResult& fit_result() const { return fit_; }  ///< empty coef when from_coefficients

  /// Seed 002 eqs. 4.12-4.18 for query q (length Q). Throws InvalidArgument("query") on a wrong length, a non-finite
  /// entry, T <= 0, or (support_widening = 0) a query outside every example's support. Const and thread-safe with
  /// one workspace and result per thread; allocation-free after the first call with the same out and ws.
  void query(const Eigen::Ref<const Vector>& q, MovementQueryResult& out, MovementQueryWorkspace& ws) const;
  MovementQueryResult query(const Vector& q) const;
  /// M(q; t) sampled at n >= 2 equally spaced times over [0, T] (n x D; row s is time s T / (n - 1)).
  MatrixR generate(const Vector& q, Index n) const;

  /// K of seed 002 eq. 4.17.
  static double tricube(double d);
  /// d_i(q) of seed 002 eq. 4.16 (no widening).
  double distance(Index i, const Vector& q) const;

 private:
  MovementLibrary(std::vector<MatrixR> coef, MatrixR queries, const MovementLibrarySettings& settings,
                  trajectory::BSplineFitResult fit);
  void check_query(const Eigen::Ref<const Vector>& q) const;
  /// ||S (q - q_i)||
  double raw_distance(const Eigen::Ref<const Vector>& q, Index i) const;
  /// a_j for every example j != exclude with k-th nearest neighbours among the examples other than j and exclude
  /// (inf where there is none; a_exclude = inf).
  Vector bandwidths_for(Index k, Index exclude) const;
  /// The answer for q from the examples other than exclude with bandwidths a; false when no example has weight.
  /// finish = false stops at the weighted mean (no residual correction, no seed 002 eq. 4.14).
  bool answer(const Eigen::Ref<const Vector>& q, const Vector& a, Index exclude, MovementQueryResult& out,
              bool finish = true) const;

  MovementLibrarySettings settings_;
  trajectory::UniformCubicBSpline basis_;
  trajectory::BSplineFitResult fit_;
  std::vector<MatrixR> coef_;
  MatrixR queries_;
  Index dim_ = 0;
  Vector scale_;                    // S, length Q
  Vector a_;                        // a_i
  Vector a1_;                       // a_i with k = 1 (residual_correction = Exact)
  std::vector<MatrixR> residuals_;  // r_i (residual_correction = Exact)
  Index k_ = 1;                     // the bandwidth neighbours used
  std::vector<Index> k_candidates_;
  std::vector<double> k_error_;
  MatrixR dist_;                           // ||S (q_i - q_j)||
  std::vector<std::vector<Index>> order_;  // per example, the others by increasing distance
  Vector greville_;                        // g: B(t) g = t
  Matrix ends_;                            // C = [B(0); B(1)], 2 x N
  Eigen::Matrix2d ends_gram_inv_;          // (C C')^-1
};

}  // namespace hmmotion::learning
