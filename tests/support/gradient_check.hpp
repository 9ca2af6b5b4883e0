// SPDX-License-Identifier: MIT
#pragma once
// Gradient checks: central differences of a scalar function against an analytic gradient.
//
//   const Eigen::VectorXd numeric = central_differences(params, [&] { return loss(); });
//   EXPECT_LT(relative_error(analytic, numeric), 1e-6);

#include <Eigen/Core>
#include <algorithm>

namespace pggpm::test {

/// ‖a − b‖ / ‖a + b‖: the scale-free distance of two gradients (0 when both are 0).
template <class A, class B>
double relative_error(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return (a.template cast<double>() - b.template cast<double>()).norm() /
         std::max((a.template cast<double>() + b.template cast<double>()).norm(), 1e-300);
}

/// ∂f/∂x by central differences, (f(x + h·e_i) − f(x − h·e_i)) / 2h for every entry of x
/// in storage order (column-major): x is perturbed in place, one entry at a time, and
/// each entry is restored exactly before the next. Truncation error O(h²), rounding
/// O(ε·|f| / h): h = 1e-6 suits double-precision losses of order one.
template <class X, class F>
Eigen::VectorXd central_differences(X& x, F&& f, double h = 1e-6) {
  Eigen::VectorXd out(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    auto& entry = x.data()[i];
    const auto keep = entry;
    entry = keep + h;
    const double up = static_cast<double>(f());
    entry = keep - h;
    const double down = static_cast<double>(f());
    entry = keep;
    out[i] = (up - down) / (2 * h);
  }
  return out;
}

}  // namespace pggpm::test
