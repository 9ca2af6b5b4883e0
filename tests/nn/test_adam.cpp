// SPDX-License-Identifier: MIT
#include "pggpm/nn/adam.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace pggpm::nn {
namespace {

// An independent scalar transcription of torch.optim.Adam's update (with
// clip_grad_norm_ applied before it) in long double.
struct ReferenceAdam {
  AdamConfig c;
  std::vector<long double> m, v;
  int t = 0;
  void step(std::vector<long double>& p, std::vector<long double> g) {
    if (m.empty()) m.assign(p.size(), 0), v.assign(p.size(), 0);
    if (c.max_grad_norm > 0) {
      long double norm = 0;
      for (auto x : g) norm += x * x;
      norm = std::sqrt(norm);
      const long double coef = c.max_grad_norm / (norm + 1e-6L);
      if (coef < 1)
        for (auto& x : g) x *= coef;
    }
    ++t;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const long double gi = g[i] + c.weight_decay * p[i];
      m[i] = c.beta1 * m[i] + (1 - c.beta1) * gi;
      v[i] = c.beta2 * v[i] + (1 - c.beta2) * gi * gi;
      const long double bc1 = 1 - std::pow((long double)c.beta1, t), bc2 = 1 - std::pow((long double)c.beta2, t);
      const long double denom = std::sqrt(v[i]) / std::sqrt(bc2) + c.epsilon;
      p[i] -= (c.learning_rate / bc1) * m[i] / denom;
    }
  }
};

void compare(const AdamConfig& config) {
  const int n = 7;
  Eigen::VectorXd p(n);
  p << 0.5, -1.0, 2.0, 0.0, 3.0, -0.25, 1e-3;
  std::vector<long double> rp(p.data(), p.data() + n);
  Adam<double> adam(n, config);
  ReferenceAdam ref;
  ref.c = config;
  for (int step = 0; step < 25; ++step) {
    Eigen::VectorXd g(n);
    for (int i = 0; i < n; ++i) g[i] = std::sin(1.0 + i * 0.7 + step * 0.3) * (i + 1) + 0.1 * p[i];
    std::vector<long double> rg(g.data(), g.data() + n);
    adam.step(p, g);
    ref.step(rp, rg);
  }
  for (int i = 0; i < n; ++i) EXPECT_NEAR(p[i], static_cast<double>(rp[i]), 1e-12) << i;
  EXPECT_EQ(adam.steps(), 25u);
}

TEST(Adam, MatchesReference) { compare({}); }
TEST(Adam, MatchesReferenceWithWeightDecay) { compare({0.01, 0.8, 0.99, 1e-6, 0.1, 0.0}); }
TEST(Adam, MatchesReferenceWithClipping) { compare({0.01, 0.9, 0.999, 1e-8, 0.0, 0.5}); }

// A schedule changes α between steps and keeps the moments (torch: param_groups' lr).
TEST(Adam, LearningRateChangedBetweenStepsMatchesReference) {
  const int n = 5;
  Eigen::VectorXd p(n);
  p << 0.5, -1.0, 2.0, 0.0, 3.0;
  std::vector<long double> rp(p.data(), p.data() + n);
  Adam<double> adam(n, {0.01});
  ReferenceAdam ref;
  ref.c = adam.config();
  for (int step = 0; step < 20; ++step) {
    if (step == 8 || step == 14) {
      const double lr = step == 8 ? 0.003 : 0.02;
      adam.set_learning_rate(lr);
      ref.c.learning_rate = lr;
    }
    Eigen::VectorXd g(n);
    for (int i = 0; i < n; ++i) g[i] = std::cos(0.4 + i * 0.9 + step * 0.2) * (i + 1);
    std::vector<long double> rg(g.data(), g.data() + n);
    adam.step(p, g);
    ref.step(rp, rg);
  }
  for (int i = 0; i < n; ++i) EXPECT_NEAR(p[i], static_cast<double>(rp[i]), 1e-12) << i;
  EXPECT_EQ(adam.config().learning_rate, 0.02);
  EXPECT_THROW(adam.set_learning_rate(0.0), Error);
  EXPECT_THROW(adam.set_learning_rate(std::nan("")), Error);
  EXPECT_EQ(adam.config().learning_rate, 0.02);
}

TEST(Adam, FirstStepIsLearningRateTimesSign) {
  // m̂ = g, v̂ = g² after one step, so Δθ = −α g/(|g| + ε).
  Adam<double> adam(3, {0.1});
  Eigen::VectorXd p = Eigen::VectorXd::Zero(3), g(3);
  g << 2.0, -0.5, 1e-3;
  adam.step(p, g);
  EXPECT_NEAR(p[0], -0.1, 1e-8);
  EXPECT_NEAR(p[1], 0.1, 1e-8);
  EXPECT_NEAR(p[2], -0.1 * 1e-3 / (1e-3 + 1e-8), 1e-12);
}

TEST(Adam, SaveLoadRoundTripsBitForBit) {
  Adam<float> a(4, {0.01, 0.9, 0.99, 1e-7, 0.01, 1.0});
  Eigen::VectorXf p = Eigen::VectorXf::Ones(4), g(4);
  g << 1, -2, 3, 0.5;
  a.step(p, g);
  a.step(p, g);
  const std::string saved = a.save();
  Adam<float> b(4);
  b.load(saved);
  EXPECT_EQ(b.save(), saved);
  EXPECT_EQ(b.steps(), 2u);
  Eigen::VectorXf p1 = p, p2 = p;
  a.step(p1, g);
  b.step(p2, g);
  EXPECT_EQ(std::memcmp(p1.data(), p2.data(), 4 * sizeof(float)), 0);
  Adam<float> wrong(5);
  EXPECT_THROW(wrong.load(saved), Error);
}

TEST(Adam, RejectsBadConfigAndSizes) {
  EXPECT_THROW(Adam<float>(3, {-1.0}), Error);
  EXPECT_THROW(Adam<float>(3, {1e-3, 1.0}), Error);
  Adam<float> a(3);
  Eigen::VectorXf p(3), g(4);
  EXPECT_THROW(a.step(p, g), Error);
}

}  // namespace
}  // namespace pggpm::nn

#include "pggpm/nn/denormals.hpp"

namespace pggpm::nn {
namespace {

TEST(ScopedFlushDenormals, FlushesInsideAndRestoresOutside) {
  volatile float tiny = 1e-30f;
  volatile float scale = 1e-10f;
  {
    ScopedFlushDenormals flush;
    const float inside = tiny * scale;  // 1e-40 is denormal: flushed
#if PGGPM_HAS_MXCSR || PGGPM_HAS_FPCR
    EXPECT_EQ(inside, 0.0f);
#else
    EXPECT_GT(inside, 0.0f);  // no flush control on this target: gradual underflow
#endif
  }
  const float outside = tiny * scale;
  EXPECT_GT(outside, 0.0f);  // gradual underflow again
}

}  // namespace
}  // namespace pggpm::nn
