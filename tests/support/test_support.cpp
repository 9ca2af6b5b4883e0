// SPDX-License-Identifier: MIT
// The test kit's own checks: IsNear fails on a shape mismatch, a difference above the
// tolerance and NaN, and names the worst entry; central_differences matches a known
// gradient and restores its input exactly.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "eigen_matchers.hpp"
#include "gradient_check.hpp"

namespace {

using pggpm::test::IsNear;

TEST(IsNear, PassesWithinTheTolerance) {
  EXPECT_TRUE(IsNear(Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(1.0 + 1e-9, 2.0), 1e-8));
}

TEST(IsNear, FailsAndNamesTheWorstEntry) {
  Eigen::Matrix2d a, b;
  a << 1, 2, 3, 4;
  b << 1, 2, 3.5, 4;
  const ::testing::AssertionResult r = IsNear(a, b, 0.1);
  EXPECT_FALSE(r);
  EXPECT_NE(std::string(r.message()).find("entry (1, 0)"), std::string::npos) << r.message();
  EXPECT_NE(std::string(r.message()).find("expected 3.5"), std::string::npos) << r.message();
}

TEST(IsNear, FailsOnShapesAndNaN) {
  EXPECT_FALSE(IsNear(Eigen::Vector2d(1, 2), Eigen::Vector3d(1, 2, 3), 1.0));
  EXPECT_FALSE(IsNear(Eigen::Vector2d(1, std::nan("")), Eigen::Vector2d(1, 2), 1e300));
}

TEST(CentralDifferences, MatchesAKnownGradientAndRestoresTheInput) {
  Eigen::Vector3d x(0.3, -1.2, 2.0);
  const Eigen::Vector3d before = x;
  const auto f = [&] { return x[0] * x[0] + std::sin(x[1]) * x[2]; };
  const Eigen::VectorXd numeric = pggpm::test::central_differences(x, f);
  const Eigen::Vector3d analytic(2 * x[0], std::cos(x[1]) * x[2], std::sin(x[1]));
  EXPECT_LT(pggpm::test::relative_error(analytic, numeric), 1e-8);
  EXPECT_EQ(x, before);
}

}  // namespace
