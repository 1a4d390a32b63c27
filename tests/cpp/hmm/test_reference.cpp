// Every fast path of the hmm area against the reference HMM (hmm/reference.hpp): the specification test.
// One table of cases (topology x covariance type x dimension), each run on sequences of several lengths, from
// one frame (where the topology allows) to 10^4, sampled from the model (well explained) and far from it (badly
// explained: the scaled passes fall back to the log domain and the lockstep checks fail). Checked per case:
// log-likelihood, gamma, summed xi, Viterbi path and score, forward-only scoring, batch scoring and Viterbi, the
// E-step statistics (per-sequence and lockstep), e_step_each, Baum-Welch with reference kernels and
// baum_welch_many against baum_welch. Tolerances are relative (1e-9 on log-likelihoods).
#define BOOST_TEST_MODULE hmm_reference
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "hmmotion/core/error.hpp"
#include "hmmotion/hmm/batch.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/forward_backward.hpp"
#include "hmmotion/hmm/reference.hpp"
#include "hmmotion/hmm/sampling.hpp"
#include "hmmotion/hmm/viterbi.hpp"

using namespace hmmotion;
using namespace hmmotion::hmm;

namespace {

struct Case {
  std::string name;
  Topology topology;
  CovarianceType cov;
  Index dims;
};

// a band i -> i - 2 .. i + 3 (backward moves: not left-to-right), any start, any end
Topology wide_band(Index k) {
  Matrix mask = Matrix::Zero(k, k);
  for (Index i = 0; i < k; ++i)
    for (Index j = std::max<Index>(0, i - 2); j <= std::min<Index>(k - 1, i + 3); ++j) mask(i, j) = 1.0;
  return Topology::from_mask(mask);
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (auto cov : {CovarianceType::Diagonal, CovarianceType::Full}) {
    const std::string c = cov == CovarianceType::Diagonal ? " diag" : " full";
    out.push_back({"ergodic" + c, Topology::ergodic(4), cov, 2});
    out.push_back({"left-to-right" + c, Topology::left_to_right(12), cov, 3});
    out.push_back({"left-to-right free end" + c, Topology::left_to_right(10, 0, false), cov, 2});
    out.push_back({"left-to-right skip 2" + c, Topology::left_to_right(12, 2), cov, 3});
    out.push_back({"left-to-right skip 6 (wide band)" + c, Topology::left_to_right(16, 6, false), cov, 2});
    out.push_back({"backward band" + c, wide_band(14), cov, 2});
    out.push_back({"ergodic 70 states" + c, Topology::ergodic(70), cov, 1});
  }
  out.push_back({"left-to-right 6 dims full", Topology::left_to_right(8), CovarianceType::Full, 6});
  out.push_back({"left-to-right 17 dims full", Topology::left_to_right(5), CovarianceType::Full, 17});
  return out;
}

std::vector<Kernels> fast_kernels() {
  std::vector<Kernels> k{Kernels::Auto, Kernels::Scalar};
  if (avx2_supported()) k.push_back(Kernels::Avx2);
  return k;
}

// |a - b| <= tol max(1, |b|); equal infinities pass
bool close(double a, double b, double tol) {
  if (a == b) return true;
  return std::abs(a - b) <= tol * std::max(1.0, std::abs(b));
}
double rel_diff(const Eigen::Ref<const Matrix>& a, const Eigen::Ref<const Matrix>& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// log p(x, path) under the reference's densities (for telling a tie from a wrong path)
double path_score(const GaussianHMM& m, const MatrixR& x, const VectorI& path) {
  const MatrixR lb = reference::log_emissions(m, x);
  double s = std::log(m.startprob(path(0))) + lb(0, path(0));
  for (Index t = 1; t < x.rows(); ++t) s += std::log(m.transmat(path(t - 1), path(t))) + lb(t, path(t));
  return s;
}

std::vector<MatrixR> sequences_for(const GaussianHMM& m, std::uint64_t seed, bool far,
                                   const std::vector<Index>& lengths) {
  std::vector<MatrixR> out;
  Rng rng(seed);
  for (size_t i = 0; i < lengths.size(); ++i) {
    if (far) {
      out.push_back(test::random_data(lengths[i], m.n_dims(), seed + 17 * i, 25.0));
    } else {
      VectorI s;
      MatrixR x;
      sample(m, lengths[i], rng, s, x);
      out.push_back(x);
    }
  }
  return out;
}

using test::views;

double total_log_likelihood(const GaussianHMM& m, const SeqList& s) {
  double t = 0.0;
  for (const auto& x : s) t += reference::log_likelihood(m, x);
  return t;
}

bool same_statistics(const Statistics& a, const Statistics& b, double tol) {
  bool ok = rel_diff(a.start, b.start) < tol && rel_diff(a.trans, b.trans) < tol &&
            rel_diff(a.occupancy, b.occupancy) < tol && rel_diff(a.first, b.first) < tol;
  if (a.second_full.empty()) {
    ok = ok && rel_diff(a.second_diag, b.second_diag) < tol;
  } else {
    for (size_t k = 0; k < a.second_full.size(); ++k) ok = ok && rel_diff(a.second_full[k], b.second_full[k]) < tol;
  }
  return ok;
}

// Sequences far from the model on which the per-sequence scaled banded passes (the windowed scalar pass, the
// vectorised AVX2 pass) once dropped, by underflow, the path that dominates and returned a wrong answer without
// falling back to the log domain (found by single_sequence_passes_match_the_reference; docs/notes/hmm.md, "Dropped
// emissions"). Data seeds and lengths as that test draws them (far: 25 standard deviations).
struct FarCase {
  const char* name;
  Case c;
  std::uint64_t model_seed, data_seed;
  Index T;
};

void check_far_case(const FarCase& f) {
  const GaussianHMM m = test::random_model(f.c.topology, f.c.dims, f.c.cov, f.model_seed);
  const MatrixR x = test::random_data(f.T, f.c.dims, f.data_seed, 25.0);
  const reference::Posteriors ref = reference::forward_backward(m, x);
  const double post_tol = 1e-8 + 1e-12 * std::abs(ref.log_likelihood);
  Workspace ws;
  PreparedModel pm(m);
  BOOST_REQUIRE(pm.banded);
  for (Kernels kr : fast_kernels()) BOOST_TEST_CONTEXT(f.name << " kernels " << to_string(kr)) {
      const PassResult r = forward_backward(m, pm, ws, x, Algorithm::Scaled, kr);
      BOOST_TEST(close(r.log_likelihood, ref.log_likelihood, 1e-9));
      BOOST_TEST((ws.gamma.topRows(f.T) - ref.gamma).cwiseAbs().maxCoeff() < post_tol);
      BOOST_TEST(rel_diff(ws.xi_sum, ref.xi_sum) < post_tol);
      BOOST_TEST(r.used_log_domain);  // the dominating path is lost in any scaled pass: only the log domain has it
    }
}

}  // namespace

BOOST_AUTO_TEST_CASE(single_sequence_passes_match_the_reference) {
  std::uint64_t seed = 1000;
  for (const Case& c : cases()) {
    const GaussianHMM m = test::random_model(c.topology, c.dims, c.cov, ++seed);
    const Index min_len = std::max<Index>(1, m.topology.min_length());
    std::vector<Index> lengths{min_len, min_len + 1, 57, 300};
    if (c.dims <= 3 && m.n_states() <= 16) lengths.push_back(10000);
    for (bool far : {false, true}) {
      const auto data = sequences_for(m, ++seed, far, lengths);
      for (const MatrixR& x : data) {
        const Index T = x.rows();
        const reference::Posteriors ref = reference::forward_backward(m, x);
        VectorI ref_path;
        const double ref_vit = reference::viterbi(m, x, ref_path);
        BOOST_REQUIRE(std::isfinite(ref.log_likelihood));
        // posteriors from log-domain passes carry an absolute rounding error of about eps |log alpha| per frame,
        // and |log alpha| reaches |log p(x)|: 10^7 nats for 10^4 frames far from the model
        const double post_tol = 1e-8 + 1e-12 * std::abs(ref.log_likelihood);
        BOOST_TEST(close(reference::log_likelihood(m, x), ref.log_likelihood, 1e-12));
        Workspace ws;
        PreparedModel pm(m);
        for (Kernels kr : fast_kernels())
          for (Algorithm algo : {Algorithm::Scaled, Algorithm::Log}) {
            BOOST_TEST_CONTEXT(c.name << " T " << T << (far ? " far" : " near") << " kernels " << to_string(kr)
                                      << (algo == Algorithm::Log ? " log" : " scaled")) {
              // forward-only scoring
              BOOST_TEST(close(forward_log_likelihood(m, pm, ws, x, algo, kr), ref.log_likelihood, 1e-9));
              // forward-backward: log-likelihood, gamma (T x K), summed xi (K x K)
              const PassResult r = forward_backward(m, pm, ws, x, algo, kr);
              BOOST_TEST(close(r.log_likelihood, ref.log_likelihood, 1e-9));
              BOOST_TEST((ws.gamma.topRows(T) - ref.gamma).cwiseAbs().maxCoeff() < post_tol);
              BOOST_TEST(rel_diff(ws.xi_sum, ref.xi_sum) < post_tol);
              // Viterbi: the same score; the same path unless two paths tie to rounding
              VectorI path;
              const double vit = viterbi(m, pm, ws, x, path, kr);
              BOOST_TEST(close(vit, ref_vit, 1e-9));
              if (path != ref_path) BOOST_TEST(close(path_score(m, x, path), ref_vit, 1e-9));
            }
          }
        // the Reference kernels through the fast entry points are the reference
        BOOST_TEST(forward_backward(m, pm, ws, x, Algorithm::Scaled, Kernels::Reference).log_likelihood ==
                   ref.log_likelihood);
        BOOST_TEST((ws.gamma.topRows(T) == ref.gamma));
      }
    }
  }
}

// (cases()[4], seeds as single_sequence_passes_match_the_reference draws its third far sequence: the AVX2 pass
// returned a log-likelihood 979 nats too low)
BOOST_AUTO_TEST_CASE(far_data_skip_6_diag_57_frames) {
  check_far_case({"left-to-right skip 6, diag, 57 frames far", cases()[4], 1013, 1049, 57});
}
// (cases()[2], seeds as e_step_statistics_match_the_reference draws its seventh and ninth far sequences: every
// per-sequence scaled pass returned a log-likelihood 319 and 677 nats too low)
BOOST_AUTO_TEST_CASE(far_data_free_end_diag_48_frames) {
  check_far_case({"left-to-right free end, diag, 48 frames far", cases()[2], 3007, 3009 + 17 * 6, 48});
}
BOOST_AUTO_TEST_CASE(far_data_free_end_diag_45_frames) {
  check_far_case({"left-to-right free end, diag, 45 frames far", cases()[2], 3007, 3009 + 17 * 8, 45});
}

// The dense (ergodic) scaled pass once dropped the dominating path too (found by seed 003's recogniser on a
// DeepMimic block a full-covariance ergodic model explains very badly: log p -5521 against the exact -3403). Two
// states, one dimension: state B starts with probability 1 - 1e-100 but explains frame 0 720 nats worse than A
// (its scaled emission underflows to 0), and explains every later frame 600 nats better than A; A -> B has
// probability 1e-300. The dominating path stays in B (about -720 nats); the scaled pass kept only the paths that
// start in A (about -230 - 600 T or -230 - 691), and no c_t fell below 1e-290 (docs/notes/hmm.md, "Dropped
// emissions").
namespace {
// two states, one dimension, unit variances, means 0 (A) and d = sqrt(1440) (B): log b(A) - log b(B) = d^2 / 2 - x d
// at x, so x = 0 puts B 720 nats below A (its scaled emission underflows), x = (d^2 / 2 + 600) / d puts A 600 below B
GaussianHMM two_state_far_model(double pi_a, double a_ab, double a_ba) {
  GaussianHMM m = GaussianHMM::make(Topology::ergodic(2), 1, CovarianceType::Diagonal);
  m.means << 0.0, std::sqrt(1440.0);
  m.set_covariance(0, Matrix::Identity(1, 1));
  m.set_covariance(1, Matrix::Identity(1, 1));
  m.startprob << pi_a, 1.0 - pi_a;
  m.transmat << 1.0 - a_ab, a_ab, a_ba, 1.0 - a_ba;
  m.touch();
  return m;
}
constexpr double kAWorse = (720.0 + 600.0) / 37.94733192202055;  // (d^2 / 2 + 600) / d

// `floor`: the reference's log p is above it (the path that stays in B), the best path through A well below
void check_dense_far_case(const char* name, const GaussianHMM& m, const MatrixR& x, double floor) {
  const Index T = x.rows();
  const reference::Posteriors ref = reference::forward_backward(m, x);
  BOOST_REQUIRE(ref.log_likelihood > floor);
  const double post_tol = 1e-8 + 1e-12 * std::abs(ref.log_likelihood);
  PreparedModel pm(m);
  BOOST_REQUIRE(!pm.banded);
  Workspace ws;
  for (Kernels kr : fast_kernels()) BOOST_TEST_CONTEXT(name << ", kernels " << to_string(kr)) {
      BOOST_TEST(close(forward_log_likelihood(m, pm, ws, x, Algorithm::Scaled, kr), ref.log_likelihood, 1e-9));
      const PassResult r = forward_backward(m, pm, ws, x, Algorithm::Scaled, kr);
      BOOST_TEST(close(r.log_likelihood, ref.log_likelihood, 1e-9));
      BOOST_TEST((ws.gamma.topRows(T) - ref.gamma).cwiseAbs().maxCoeff() < post_tol);
      BOOST_TEST(rel_diff(ws.xi_sum, ref.xi_sum) < post_tol);
      BOOST_TEST(r.used_log_domain);
      // forward_from_log_b (the scaled pass on emissions the caller computed)
      Workspace ws2;
      ws2.reserve(pm, T);
      ws2.log_b.topRows(T) = reference::log_emissions(m, x);
      BOOST_TEST(close(forward_from_log_b(m, pm, ws2, T, Algorithm::Scaled), ref.log_likelihood, 1e-9));
      // the E-step (per-sequence and, with enough sequences for its lanes, lockstep) and batch scoring
      const std::vector<MatrixR> data(5, x);
      const SeqList s = views(data);
      Statistics ref_stats;
      const double ref_total = reference::e_step(m, s, {}, ref_stats);
      TrainWorkspace tw;
      BOOST_TEST(close(e_step(m, tw, s, {}, Algorithm::Scaled, kr), ref_total, 1e-9));
      BOOST_TEST(same_statistics(tw.stats, ref_stats, 1e-8));
      std::vector<double> ll(s.size());
      forward_log_likelihoods(m, pm, ws, s, ll.data(), 1, Algorithm::Scaled, kr);
      for (double v : ll) BOOST_TEST(close(v, ref.log_likelihood, 1e-9));
    }
}
}  // namespace

// The dense (ergodic) scaled pass once dropped the dominating path too (found by seed 003's recogniser on a
// DeepMimic block a full-covariance ergodic model explains very badly: log p -5521 against the exact -3403;
// docs/notes/hmm.md, "Dropped emissions"). Here B starts with probability 1 - 1e-100, frame 0 puts it 720 nats
// below A (dropped) and the later frames 600 above; A -> B has probability 1e-300. The dominating path stays in B
// (about -740 nats); the scaled pass kept only the paths that start in A (-230 - 691 and below), and no c_t fell
// below 1e-290.
BOOST_AUTO_TEST_CASE(far_data_dense_ergodic_dropped_start) {
  MatrixR x(4, 1);
  x << 0.0, kAWorse, kAWorse, kAWorse;
  check_dense_far_case("dense, drop at frame 0", two_state_far_model(1e-100, 1e-300, 0.5), x, -760.0);
}
// The same with the drop inside the sequence: frame 0 explained equally by both, frame 1 puts B 720 nats below A
// (dropped), B -> A and the start in A have probability 1e-100: the paths through A at frame 1 are 230 + 691 nats
// down, the one that stays in B 720 (about -920 nats in all, frame 0 costing both states 181).
BOOST_AUTO_TEST_CASE(far_data_dense_ergodic_dropped_inside) {
  MatrixR x(5, 1);
  x << 0.5 * std::sqrt(1440.0), 0.0, kAWorse, kAWorse, kAWorse;
  check_dense_far_case("dense, drop at frame 1", two_state_far_model(1e-100, 1e-300, 1e-100), x, -940.0);
}

BOOST_AUTO_TEST_CASE(batch_scoring_and_viterbi_match_the_reference) {
  std::uint64_t seed = 2000;
  for (const Case& c : cases()) {
    const GaussianHMM m = test::random_model(c.topology, c.dims, c.cov, ++seed);
    const Index min_len = std::max<Index>(1, m.topology.min_length());
    // 7 sequences: a group of four, a group of three (the lockstep batch passes), lengths differing per lane
    const std::vector<Index> lengths{min_len, min_len + 40, 90, 31 + min_len, 64, min_len + 3, 120};
    for (bool far : {false, true}) {
      const auto data = sequences_for(m, ++seed, far, lengths);
      const SeqList s = views(data);
      std::vector<double> ref_ll, ref_vit;
      std::vector<VectorI> ref_paths(s.size());
      for (size_t n = 0; n < s.size(); ++n) {
        ref_ll.push_back(reference::log_likelihood(m, data[n]));
        ref_vit.push_back(reference::viterbi(m, data[n], ref_paths[n]));
      }
      Workspace ws;
      PreparedModel pm(m);
      for (Kernels kr : fast_kernels()) {
        BOOST_TEST_CONTEXT(c.name << (far ? " far" : " near") << " kernels " << to_string(kr)) {
          std::vector<double> ll(s.size());
          forward_log_likelihoods(m, pm, ws, s, ll.data(), 1, Algorithm::Scaled, kr);
          std::vector<VectorI> paths;
          std::vector<double> lp;
          viterbi_paths(m, pm, ws, s, paths, &lp, nullptr, kr);
          for (size_t n = 0; n < s.size(); ++n) {
            BOOST_TEST(close(ll[n], ref_ll[n], 1e-9));
            BOOST_TEST(close(lp[n], ref_vit[n], 1e-9));
            if (paths[n] != ref_paths[n]) BOOST_TEST(close(path_score(m, data[n], paths[n]), ref_vit[n], 1e-9));
          }
        }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(e_step_statistics_match_the_reference) {
  // weighted E-step (one zero weight), per-sequence and lockstep (Auto on a banded topology with enough
  // sequences for the lanes), and e_step_each, against reference::e_step
  std::uint64_t seed = 3000;
  for (const Case& c : cases()) {
    const GaussianHMM m = test::random_model(c.topology, c.dims, c.cov, ++seed);
    const Index min_len = std::max<Index>(1, m.topology.min_length());
    const std::vector<Index> lengths{min_len, 40, 55 + min_len, 33, 70, min_len + 9, 48, 61, 45};
    std::vector<double> w;
    for (size_t i = 0; i < lengths.size(); ++i) w.push_back(i == 2 ? 0.0 : 0.5 + 0.25 * static_cast<double>(i));
    for (bool far : {false, true}) {
      const auto data = sequences_for(m, ++seed, far, lengths);
      const SeqList s = views(data);
      Statistics ref;
      const double ref_total = reference::e_step(m, s, w, ref);
      std::vector<Statistics> ref_each(s.size());
      std::vector<double> ref_each_ll(s.size());
      for (size_t n = 0; n < s.size(); ++n) ref_each_ll[n] = reference::e_step(m, SeqList{s[n]}, {}, ref_each[n]);
      for (Kernels kr : fast_kernels())
        for (Algorithm algo : {Algorithm::Scaled, Algorithm::Log}) {
          BOOST_TEST_CONTEXT(c.name << (far ? " far" : " near") << " kernels " << to_string(kr)
                                    << (algo == Algorithm::Log ? " log" : " scaled")) {
            TrainWorkspace ws;
            // (the lockstep pass accepts a lane whose sum_j alpha_t beta_t is within 1e-8 of 1: on data far from
            // the model its statistics carry that error)
            const double tol = far ? 1e-7 : 1e-8;
            // (the per-sequence scaled banded passes; the lockstep pass, where it runs, is checked as well)
            const double total = e_step(m, ws, s, w, algo, kr);
            BOOST_TEST(close(total, ref_total, 1e-9));
            BOOST_TEST(same_statistics(ws.stats, ref, tol));
            std::vector<Statistics> each;
            std::vector<double> each_ll;
            e_step_each(m, ws, s, algo, each, each_ll, kr);
            for (size_t n = 0; n < s.size(); ++n) {
              BOOST_TEST(close(each_ll[n], ref_each_ll[n], 1e-9));
              BOOST_TEST(same_statistics(each[n], ref_each[n], tol));
            }
          }
        }
    }
  }
}

BOOST_AUTO_TEST_CASE(baum_welch_matches_reference_kernels_and_baum_welch_many_matches_baum_welch) {
  std::uint64_t seed = 4000;
  for (const Case& c : cases()) {
    if (c.topology.n_states() > 20) continue;  // (the reference E-step is O(T K^2): the 70-state cases are slow)
    const GaussianHMM truth = test::random_model(c.topology, c.dims, c.cov, ++seed);
    const Index min_len = std::max<Index>(1, truth.topology.min_length());
    std::vector<std::vector<MatrixR>> data;
    for (int m = 0; m < 2; ++m)
      data.push_back(sequences_for(truth, ++seed, false, {min_len + 30, min_len + 41, min_len + 25, 70, 66, 52}));
    TrainSettings st;
    st.n_iter = 5;
    st.tol = -std::numeric_limits<double>::infinity();
    std::vector<GaussianHMM> start;
    for (int m = 0; m < 2; ++m) {
      GaussianHMM g = test::random_model(c.topology, c.dims, c.cov, ++seed);
      g.var_floor = Vector::Constant(c.dims, 1e-3);
      start.push_back(g);
    }
    BOOST_TEST_CONTEXT(c.name) {
      // baum_welch with every kernel choice against the reference kernels
      for (int m = 0; m < 2; ++m) {
        const SeqList s = views(data[static_cast<size_t>(m)]);
        GaussianHMM ref_model = start[static_cast<size_t>(m)];
        TrainWorkspace ref_ws;
        st.kernels = Kernels::Reference;
        const TrainResult ref = baum_welch(ref_model, s, {}, st, ref_ws);
        for (Kernels kr : fast_kernels()) {
          GaussianHMM g = start[static_cast<size_t>(m)];
          TrainWorkspace ws;
          st.kernels = kr;
          const TrainResult r = baum_welch(g, s, {}, st, ws);
          BOOST_REQUIRE(r.history.size() == ref.history.size());
          for (size_t i = 0; i < r.history.size(); ++i) BOOST_TEST(close(r.history[i], ref.history[i], 1e-9));
          // the trained models compared by what they compute (the parameters of a state no data reaches are not
          // identified: a row of transition counts of 1e-300 in one path can be exactly 0 in another)
          BOOST_TEST(close(total_log_likelihood(g, s), total_log_likelihood(ref_model, s), 1e-9));
        }
      }
      // baum_welch_many (lockstep lanes shared by the two models where they apply) against baum_welch
      for (Kernels kr : fast_kernels()) {
        st.kernels = kr;
        std::vector<GaussianHMM> many = start, single = start;
        std::vector<TrainWorkspace> many_ws(2), single_ws(2);
        const std::vector<SeqList> s{views(data[0]), views(data[1])};
        const auto rs = baum_welch_many({&many[0], &many[1]}, s, st, {&many_ws[0], &many_ws[1]});
        for (size_t m = 0; m < 2; ++m) {
          const TrainResult r = baum_welch(single[m], s[m], {}, st, single_ws[m]);
          BOOST_REQUIRE(rs[m].history.size() == r.history.size());
          for (size_t i = 0; i < r.history.size(); ++i) BOOST_TEST(close(rs[m].history[i], r.history[i], 1e-12));
          BOOST_TEST(close(total_log_likelihood(many[m], s[m]), total_log_likelihood(single[m], s[m]), 1e-12));
        }
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(kernels_setting_is_checked) {
  BOOST_TEST((kernels_from_string("auto") == Kernels::Auto));
  BOOST_TEST((kernels_from_string("reference") == Kernels::Reference));
  BOOST_TEST((kernels_from_string("scalar") == Kernels::Scalar));
  BOOST_TEST((kernels_from_string("avx2") == Kernels::Avx2));
  BOOST_CHECK_THROW(kernels_from_string("sse"), InvalidArgument);
  for (Kernels k : {Kernels::Auto, Kernels::Reference, Kernels::Scalar, Kernels::Avx2})
    BOOST_TEST((kernels_from_string(to_string(k)) == k));
  if (avx2_supported())
    BOOST_TEST(use_avx2(Kernels::Avx2));
  else
    BOOST_CHECK_THROW(use_avx2(Kernels::Avx2), InvalidArgument);
  BOOST_TEST(!use_avx2(Kernels::Scalar));
  BOOST_TEST(!use_avx2(Kernels::Reference));
  BOOST_TEST(use_avx2(Kernels::Auto) == avx2_supported());
}
