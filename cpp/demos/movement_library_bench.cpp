// Movement-library query time from C++ alone (seed 002 eqs. 4.13-4.18): 30 examples, N = 20 splines, 3-D, the
// issue's target case (<= 50 us per query), plus a few other sizes.
//   hmmotion_movement_library_bench [min_seconds_per_case] [literal|e]
// prints one line per case: n_examples N D microseconds_per_query (the median of 5 repeats); `e` times the
// library-e configuration of the experiments (k by leave-one-out, LinearBlend ends, Exact residuals)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hmmotion/core/rng.hpp"
#include "hmmotion/learning/movement_library.hpp"

using namespace hmmotion;
using namespace hmmotion::learning;

int main(int argc, char** argv) {
  const double min_time = argc > 1 ? std::atof(argv[1]) : 0.2;
  const bool library_e = argc > 2 && std::string(argv[2]) == "e";
  struct Case {
    int n;
    Index N, D;
  };
  std::printf("# n_examples N D us_per_query (support_widening = 2, queries between random pairs of examples%s)\n",
              library_e ? "; library-e: k by leave-one-out, LinearBlend ends, Exact residuals" : "");
  for (Case c : {Case{30, 20, 3}, Case{10, 20, 3}, Case{100, 20, 3}, Case{30, 40, 7}}) {
    Rng rng(1);
    std::vector<MatrixR> ys;
    Vector T(c.n);
    for (int i = 0; i < c.n; ++i) {
      MatrixR y(200, c.D);
      Vector s(c.D), e(c.D);
      for (Index d = 0; d < c.D; ++d) {
        s(d) = rng.normal();
        e(d) = 2 + rng.normal();
      }
      for (Index t = 0; t < 200; ++t) {
        const double u = t / 199.0;
        y.row(t) = (s + u * (e - s)).transpose();
        y(t, 0) += (0.5 + rng.uniform()) * std::sin(M_PI * u);
      }
      ys.push_back(y);
      T(i) = 1 + rng.uniform();
    }
    SeqList v;
    for (const auto& y : ys) v.push_back(as_seq(y));
    MovementLibrarySettings st;
    st.fit.n_basis = c.N;
    st.support_widening = 2.0;
    if (library_e) {
      st.bandwidth_neighbours = 0;
      st.end_correction = EndCorrection::LinearBlend;
      st.residual_correction = ResidualCorrection::Exact;
    }
    const MovementLibrary lib(v, T, MatrixR(), st);
    std::vector<Vector> qs;
    for (int k = 0; k < 64; ++k) {
      const double u = rng.uniform();
      qs.push_back((1 - u) * lib.queries().row(k % c.n).transpose() +
                   u * lib.queries().row((k * 7 + 1) % c.n).transpose());
    }
    MovementQueryResult r;
    MovementQueryWorkspace ws;
    double sink = 0;
    using clock = std::chrono::steady_clock;
    auto t0 = clock::now();
    for (const auto& q : qs) lib.query(q, r, ws);
    const double one = std::max(1e-8, std::chrono::duration<double>(clock::now() - t0).count() / qs.size());
    const long n = std::max(64L, static_cast<long>(min_time / 5 / one));
    std::vector<double> times;
    for (int rep = 0; rep < 5; ++rep) {
      t0 = clock::now();
      for (long k = 0; k < n; ++k) {
        lib.query(qs[k % 64], r, ws);
        sink += r.coef(0, 0);
      }
      times.push_back(std::chrono::duration<double>(clock::now() - t0).count() / n);
    }
    std::sort(times.begin(), times.end());
    std::printf("%d %ld %ld %.3f\n", c.n, static_cast<long>(c.N), static_cast<long>(c.D), times[2] * 1e6);
    if (sink == 12345.678) std::printf("#\n");
  }
  return 0;
}
