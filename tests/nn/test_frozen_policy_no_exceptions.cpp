// SPDX-License-Identifier: MIT
// The embedded path needs no exceptions: this file is compiled with -fno-exceptions
// (tests/nn/CMakeLists.txt). It loads a FrozenPolicy from a record, into static storage
// and into its own allocation, runs act(), and reads refusals as statuses.
#include "pggpm/nn/freeze.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pggpm/core/rng.hpp"
#include "pggpm/nn/init.hpp"

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
#error "this test must be compiled with -fno-exceptions"
#endif
static_assert(PGGPM_HAS_EXCEPTIONS == 0, "core/assert.hpp should see exceptions disabled");

namespace pggpm::nn {
namespace {

// The training side (an MLP and its record) also builds without exceptions.
std::string make_record(MLP<float>& net) {
  Pcg64 rng(21);
  initialize(net, rng, InitConfig{-1});
  return save_policy(freeze(net, Eigen::VectorXd::Constant(1, -2), Eigen::VectorXd::Constant(1, 2)));
}

// π(s) in double, by definition, from the network's float weights.
double reference(const MLP<float>& net, const float* s) {
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXf>(s, net.input_dim()).cast<double>();
  for (int l = 0; l < net.num_layers(); ++l) {
    Eigen::VectorXd z = net.weight(l).cast<double>() * x + net.bias(l).cast<double>();
    const bool last = l + 1 == net.num_layers();
    for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = last ? std::tanh(z[i]) : std::max(z[i], 0.0);
    x = z;
  }
  return 2.0 * x[0];
}

alignas(64) float g_storage[FrozenPolicy::storage_floats({3, 400, 300, 1})];

TEST(FrozenPolicyNoExceptions, LoadsFromARecordAndActs) {
  MLP<float> net({{3, 400, 300, 1}, Activation::kReLU, Activation::kTanh}, 1);
  const std::string record = make_record(net);
  PolicyStatus status = PolicyStatus::kBadValue;
  auto owned = FrozenPolicy::from_record(record, &status);
  ASSERT_TRUE(owned.has_value()) << policy_status_name(status);
  auto placed = FrozenPolicy::from_record(record, g_storage, sizeof(g_storage) / sizeof(float), &status);
  ASSERT_TRUE(placed.has_value()) << policy_status_name(status);
  EXPECT_FALSE(placed->owns_storage());
  Pcg64 rng(8);
  for (int k = 0; k < 10; ++k) {
    const float s[3] = {float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-8, 8))};
    float a = 0, b = 0;
    owned->act(s, &a);
    placed->act(s, &b);
    const double exact = reference(net, s);
    EXPECT_EQ(a, b);
    EXPECT_NEAR(a, exact, 1e-5 * std::max(1.0, std::abs(exact)));
  }
}

TEST(FrozenPolicyNoExceptions, RefusalsAreStatuses) {
  MLP<float> net({{3, 24, 1}, Activation::kReLU, Activation::kTanh}, 1);
  std::string record = make_record(net);
  PolicyStatus status = PolicyStatus::kOk;
  EXPECT_FALSE(FrozenPolicy::from_record(record.substr(0, record.size() - 3), &status).has_value());
  EXPECT_EQ(status, PolicyStatus::kSizeMismatch);
  record[30] ^= 1;
  EXPECT_FALSE(FrozenPolicy::from_record(record, &status).has_value());
  EXPECT_EQ(status, PolicyStatus::kChecksumMismatch);
  EXPECT_FALSE(FrozenPolicy::from_record(net.save(), &status).has_value());
  EXPECT_EQ(status, PolicyStatus::kWrongType);
}

}  // namespace
}  // namespace pggpm::nn
