// SPDX-License-Identifier: MIT
#pragma once
// IsNear: element-wise comparison of two Eigen matrices that prints both sides.
//
//   EXPECT_TRUE(IsNear(actual, expected, 1e-12));
//
// On failure the message names the shapes or the worst entry (row, column, both values,
// the difference) and prints both matrices in full precision.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace pggpm::test {

/// Same shape and |actual(i, j) − expected(i, j)| ≤ tolerance everywhere (NaN never passes).
template <class A, class B>
::testing::AssertionResult IsNear(const Eigen::DenseBase<A>& actual, const Eigen::DenseBase<B>& expected,
                                  double tolerance) {
  const auto print = [](std::ostream& os, const auto& m) {
    os << std::setprecision(std::numeric_limits<double>::max_digits10);
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      os << "\n   ";
      for (Eigen::Index j = 0; j < m.cols(); ++j) os << ' ' << static_cast<double>(m(i, j));
    }
  };
  std::ostringstream msg;
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    msg << "shapes differ: actual " << actual.rows() << "x" << actual.cols() << ", expected " << expected.rows() << "x"
        << expected.cols();
    return ::testing::AssertionFailure() << msg.str();
  }
  double worst = 0;
  Eigen::Index wi = -1, wj = -1;
  for (Eigen::Index j = 0; j < actual.cols(); ++j)
    for (Eigen::Index i = 0; i < actual.rows(); ++i) {
      const double d = std::abs(static_cast<double>(actual(i, j)) - static_cast<double>(expected(i, j)));
      if (!(d <= tolerance) && (wi < 0 || !(d <= worst))) {  // NaN counts as worst
        worst = d;
        wi = i;
        wj = j;
      }
    }
  if (wi < 0) return ::testing::AssertionSuccess();
  msg << std::setprecision(std::numeric_limits<double>::max_digits10) << "entry (" << wi << ", " << wj
      << ") differs by " << worst << " > " << tolerance << ": actual " << static_cast<double>(actual(wi, wj))
      << ", expected " << static_cast<double>(expected(wi, wj)) << "\n  actual:";
  print(msg, actual.derived());
  msg << "\n  expected:";
  print(msg, expected.derived());
  return ::testing::AssertionFailure() << msg.str();
}

}  // namespace pggpm::test
