// SPDX-License-Identifier: MIT
// A downstream program, as a user writes it: the umbrella header, the Pendulum and a GP
// transition model learned online from it. Exits non-zero if anything is off.
#include <pggpm/pggpm.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>

int main() {
  // The header's version against the one CMake found (tests/consumer/CMakeLists.txt).
  if (std::strcmp(pggpm::version_string(), PGGPM_CONSUMER_CMAKE_VERSION) != 0) {
    std::fprintf(stderr, "version mismatch: header %s, CMake %s\n", pggpm::version_string(),
                 PGGPM_CONSUMER_CMAKE_VERSION);
    return 1;
  }

  pggpm::envs::Pendulum env;
  auto obs = env.reset(0);
  if (env.state()(0) != 0.86055566142468631) return 2;  // gymnasium's reset(seed=0)

  pggpm::gp::SparseOnlineGPConfig config;
  config.budget = 100;
  pggpm::gp::SparseOnlineGP<3, 1> model(config);
  pggpm::Pcg64 rng(1);
  Eigen::Vector4d x;
  Eigen::Vector3d mean;
  double last_error = 0.0;
  for (int t = 0; t < 200; ++t) {
    pggpm::envs::Pendulum::Action a;
    a << rng.uniform(-2.0, 2.0);
    x << obs, a;
    const auto step = env.step(a);
    model.predict(x, mean);
    last_error = (mean - step.observation).norm();
    if (model.add(x, step.observation).refactorization_failed()) return 4;
    obs = step.observation;
  }
  std::printf("pggpm %s: consumer ok, basis %ld, last one-step error %.2e\n", pggpm::version_string(),
              static_cast<long>(model.size()), last_error);
  return std::isfinite(last_error) && last_error < 0.5 ? 0 : 3;
}
