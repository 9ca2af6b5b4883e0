// SPDX-License-Identifier: MIT
// Forward, backward and the optimiser step allocate nothing: run them under Eigen's
// runtime malloc guard (any heap allocation by Eigen aborts).
#include "no_malloc.hpp"  // first: the guard, live in Release too

#include <gtest/gtest.h>

#include "pggpm/core/rng.hpp"
#include "pggpm/nn/adam.hpp"
#include "pggpm/nn/init.hpp"
#include "pggpm/nn/mlp.hpp"

namespace pggpm::nn {
namespace {

template <class Scalar>
void run(int batch) {
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Pcg64 rng(1);
  MLP<Scalar> net({{4, 400, 300, 1}, Activation::kReLU, Activation::kIdentity}, 256);
  MLP<Scalar> target({{4, 400, 300, 1}, Activation::kReLU, Activation::kIdentity}, 256);
  initialize(net, rng);
  Adam<Scalar> adam(net.parameter_count(), {1e-3, 0.9, 0.999, 1e-8, 1e-4, 1.0});
  Matrix x = Matrix::Random(4, batch), dy = Matrix::Random(1, batch), dx(4, batch);
  {
    test::NoMallocScope guard;
    for (int rep = 0; rep < 2; ++rep) {
      net.zero_gradient();
      net.forward(x);
      net.backward(dy, dx);
      net.backward(dy);
      net.backward(dy, dx, false);
      adam.step(net.parameters(), net.gradient());
      target.soft_update_from(net, Scalar(0.005));
    }
  }
  EXPECT_TRUE(net.parameters().allFinite());
  EXPECT_TRUE(dx.allFinite());
}

TEST(NoMalloc, FloatBatch1) { run<float>(1); }
TEST(NoMalloc, FloatBatch64) { run<float>(64); }
TEST(NoMalloc, FloatBatch256) { run<float>(256); }
TEST(NoMalloc, DoubleBatch64) { run<double>(64); }
TEST(NoMalloc, DoubleBatch256) { run<double>(256); }

// The guard must be live in this build, or the tests above prove nothing.
TEST(NoMalloc, GuardFires) { PGGPM_EXPECT_MALLOC_GUARD_FIRES(); }

}  // namespace
}  // namespace pggpm::nn
