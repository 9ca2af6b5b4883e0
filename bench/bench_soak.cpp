// SPDX-License-Identifier: MIT
// Soak run (not a test, not a speed figure): one million SparseOnlineGP updates at
// budget 1000 with replacement (BudgetPolicy::kReplace), inputs drawn uniformly from a
// box wide enough that most stay novel, so the basis is full and replaced almost every
// step. Every 100 000 updates (and at the end) it checks
//   - NaN: the predictive mean and variance at 256 fixed inputs are finite;
//   - drift: the model's K⁻¹ against a fresh factorisation of the same basis (a copy,
//     refactorize()), relative Frobenius distance, and the same for the predictive means;
//   - memory: resident set size against the one after the first check (flat: the GP
//     allocates nothing after construction).
// Reported as counters: updates, nan_checks_failed, max_inverse_drift, max_mean_drift,
// rss_growth_kb. The reference figure is the update rate of the same binary
// (items_per_second), for comparing runs on a noisy machine.
//
//   build/release/bench/bench_soak                                      # 1 000 000 updates
//   PGGPM_SOAK_UPDATES=200000 build/release/bench/bench_soak            # shorter
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "pggpm/core/rng.hpp"
#include "pggpm/gp/sparse_online_gp.hpp"

namespace {

using GP = pggpm::gp::SparseOnlineGP<3, 1>;

long resident_kb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * (::sysconf(_SC_PAGESIZE) / 1024);
}

std::int64_t soak_updates() {
  const char* v = std::getenv("PGGPM_SOAK_UPDATES");
  return v && *v ? std::max<std::int64_t>(1, std::atoll(v)) : 1000000;
}

struct Check {
  bool finite = true;
  double inverse_drift = 0, mean_drift = 0;
};

Check check(const GP& gp, const Eigen::MatrixXd& probes) {
  Check c;
  Eigen::MatrixXd mean(3, probes.cols()), var(3, probes.cols());
  Eigen::Matrix<double, 3, 1> m;
  for (Eigen::Index j = 0; j < probes.cols(); ++j) {
    const double v = gp.predict(probes.col(j), m);
    mean.col(j) = m;
    c.finite = c.finite && std::isfinite(v) && m.allFinite();
  }
  GP fresh = gp;
  if (!fresh.refactorize()) {
    c.finite = false;
    return c;
  }
  const Eigen::MatrixXd a = gp.inverse_gram(), b = fresh.inverse_gram();
  c.inverse_drift = (a - b).norm() / b.norm();
  Eigen::MatrixXd fresh_mean(3, probes.cols());
  for (Eigen::Index j = 0; j < probes.cols(); ++j) {
    fresh.predict(probes.col(j), m);
    fresh_mean.col(j) = m;
  }
  c.mean_drift = (mean - fresh_mean).norm() / std::max(fresh_mean.norm(), 1e-300);
  return c;
}

void BM_SoakGPReplace1000(benchmark::State& state) {
  pggpm::gp::SparseOnlineGPConfig config;
  config.budget = 1000;
  config.budget_full = pggpm::gp::BudgetPolicy::kReplace;
  config.kernel.length_scales = Eigen::VectorXd::Constant(1, 1.0);
  GP gp(config);
  pggpm::Pcg64 rng(pggpm::SeedSequence(11, {}));
  const auto draw = [&rng](Eigen::Vector4d& x) {
    for (int d = 0; d < 4; ++d) x[d] = rng.uniform(-6.0, 6.0);
  };
  Eigen::MatrixXd probes(4, 256);
  for (Eigen::Index j = 0; j < probes.cols(); ++j) {
    Eigen::Vector4d x;
    draw(x);
    probes.col(j) = x;
  }
  Eigen::Vector4d x;
  Eigen::Matrix<double, 3, 1> y;
  std::int64_t done = 0, failed = 0, refactorizations_failed = 0;
  double max_inverse = 0, max_mean = 0;
  long rss0 = -1, rss_growth = 0;
  const std::int64_t every = 100000;
  for (auto _ : state) {
    draw(x);
    y << std::sin(x[0]), std::cos(x[1]) * x[2], 0.1 * x[3];
    refactorizations_failed += gp.add(x, y).refactorization_failed() ? 1 : 0;
    ++done;
    if (done % every == 0 || done == state.max_iterations) {
      state.PauseTiming();
      const Check c = check(gp, probes);
      failed += c.finite ? 0 : 1;
      max_inverse = std::max(max_inverse, c.inverse_drift);
      max_mean = std::max(max_mean, c.mean_drift);
      const long rss = resident_kb();
      if (rss0 < 0) rss0 = rss;
      rss_growth = std::max(rss_growth, rss - rss0);
      std::fprintf(stderr,
                   "soak: %lld updates, basis %lld, finite %d, inverse drift %.3g, mean drift %.3g, rss %ld kB\n",
                   static_cast<long long>(done), static_cast<long long>(gp.size()), c.finite ? 1 : 0, c.inverse_drift,
                   c.mean_drift, rss);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(done);
  state.counters["updates"] = static_cast<double>(done);
  state.counters["nan_checks_failed"] = static_cast<double>(failed);
  state.counters["refactorizations_failed"] = static_cast<double>(refactorizations_failed);
  state.counters["max_inverse_drift"] = max_inverse;
  state.counters["max_mean_drift"] = max_mean;
  state.counters["rss_growth_kb"] = static_cast<double>(rss_growth);
}
BENCHMARK(BM_SoakGPReplace1000)->Iterations(soak_updates())->Unit(benchmark::kSecond);

}  // namespace
