// Where the time of the leave-one-out recognition run of bench/bench_hmm.py (section B) goes, part by part: the
// same C++ calls as HMMClassifier.fit (hmmotion._core.train_many: model, data check, variance floor and HTK
// initialisation per model, then Baum-Welch of all the fold's models at once, then Viterbi durations) and
// HMMModel.score_models, timed in thread CPU time. Linked against build/release/libhmmotion.a (symbols kept,
// unlike the stripped Python module), so `perf record` on it names every kernel. Built and run by
// bench/profile_loo.py, which writes the data file:
//   int32 shapes, demos, frames, dims, then shapes x demos sequences of frames x dims doubles (row-major).
//   profile_loo DATA [diag|full] [repeats]
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "hmmotion/hmm/batch.hpp"
#include "hmmotion/hmm/baum_welch.hpp"
#include "hmmotion/hmm/durations.hpp"
#include "hmmotion/hmm/init.hpp"

using namespace hmmotion;

namespace {
double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DATA [diag|full] [repeats]\n", argv[0]);
    return 2;
  }
  const std::string cov = argc > 2 ? argv[2] : "diag";
  const int reps = argc > 3 ? std::atoi(argv[3]) : 3;
  std::ifstream f(argv[1], std::ios::binary);
  int hdr[4];
  f.read(reinterpret_cast<char*>(hdr), sizeof hdr);
  if (!f) {
    std::fprintf(stderr, "%s: cannot read the header\n", argv[1]);
    return 1;
  }
  const int S = hdr[0], N = hdr[1], T = hdr[2], D = hdr[3];
  std::vector<MatrixR> X(static_cast<size_t>(S * N), MatrixR(T, D));
  for (auto& x : X) f.read(reinterpret_cast<char*>(x.data()), static_cast<std::streamsize>(sizeof(double) * T * D));
  const auto ct = cov == "full" ? hmm::CovarianceType::Full : hmm::CovarianceType::Diagonal;
  double t_make = 0, t_check = 0, t_floor = 0, t_init = 0, t_bw = 0, t_dur = 0, t_score = 0, checksum = 0;
  long passes = 0;
  const std::vector<double> w;  // unit weights
  for (int rep = 0; rep < reps; ++rep)
    for (int fold = 0; fold < N; ++fold) {
      // as HMMClassifier.fit (hmmotion._core.train_many): floor and HTK init per model, then Baum-Welch of all
      // the models at once (their demos sharing the lockstep lanes), then durations
      std::vector<hmm::GaussianHMM> models;
      std::vector<hmm::TrainWorkspace> wss(static_cast<size_t>(S));
      std::vector<SeqList> seqs(static_cast<size_t>(S));
      models.reserve(static_cast<size_t>(S));
      for (int s = 0; s < S; ++s) {
        SeqList& sq = seqs[static_cast<size_t>(s)];
        for (int i = 0; i < N; ++i)
          if (i != fold) sq.push_back(as_seq(X[static_cast<size_t>(s * N + i)]));
        hmm::TrainWorkspace& ws = wss[static_cast<size_t>(s)];
        const double t0 = cpu_now();
        models.push_back(hmm::GaussianHMM::make(hmm::Topology::left_to_right(18, 0, true), D, ct));
        hmm::GaussianHMM& m = models.back();
        const double t1 = cpu_now();
        hmm::check_training_data(m, sq, w);
        const double t2 = cpu_now();
        const Vector gv = hmm::global_variance(sq, w);
        m.var_floor = 1e-3 * (gv.array() > 0.0).select(gv, 1.0);
        const double t3 = cpu_now();
        passes += hmm::init_segmental(m, sq, w, 20, ws).n_iter;
        const double t4 = cpu_now();
        t_make += t1 - t0;
        t_check += t2 - t1;
        t_floor += t3 - t2;
        t_init += t4 - t3;
      }
      std::vector<hmm::GaussianHMM*> ms;
      std::vector<hmm::TrainWorkspace*> wp;
      for (int s = 0; s < S; ++s) {
        ms.push_back(&models[static_cast<size_t>(s)]);
        wp.push_back(&wss[static_cast<size_t>(s)]);
      }
      hmm::TrainSettings st;
      st.n_iter = 20;
      st.tol = -std::numeric_limits<double>::infinity();
      const double t4 = cpu_now();
      const auto rs = hmm::baum_welch_many(ms, seqs, st, wp);
      const double t5 = cpu_now();
      t_bw += t5 - t4;
      for (int s = 0; s < S; ++s) {
        const Vector dur =
            hmm::mean_viterbi_durations(models[static_cast<size_t>(s)], seqs[static_cast<size_t>(s)], w,
                                        wss[static_cast<size_t>(s)].prepared, wss[static_cast<size_t>(s)].fb);
        checksum += rs[static_cast<size_t>(s)].history.back() + dur.sum();
      }
      t_dur += cpu_now() - t5;
      // every held-out demo under every model, model by model as score_models
      const double t0 = cpu_now();
      SeqList tests;
      for (int s = 0; s < S; ++s) tests.push_back(as_seq(X[static_cast<size_t>(s * N + fold)]));
      std::vector<double> ll(static_cast<size_t>(S));
      for (int c = 0; c < S; ++c) {
        hmm::TrainWorkspace& tw = wss[static_cast<size_t>(c)];
        tw.prepared.prepare(models[static_cast<size_t>(c)]);
        tw.fb.reserve(tw.prepared, T);
        hmm::forward_log_likelihoods(models[static_cast<size_t>(c)], tw.prepared, tw.fb, tests, ll.data());
        for (double v : ll) checksum += 1e-9 * v;
      }
      t_score += cpu_now() - t0;
    }
  const double total = t_make + t_check + t_floor + t_init + t_bw + t_dur + t_score;
  std::printf(
      "%s, per LOO run (s, CPU, mean of %d): model %.4f, data check %.4f, variance floor %.4f, HTK init %.4f "
      "(%.2f passes per fit), Baum-Welch %.4f, durations %.4f, scoring %.4f; total %.4f (checksum %.10g)\n",
      cov.c_str(), reps, t_make / reps, t_check / reps, t_floor / reps, t_init / reps,
      static_cast<double>(passes) / (reps * S * N), t_bw / reps, t_dur / reps, t_score / reps, total / reps, checksum);
  return 0;
}
