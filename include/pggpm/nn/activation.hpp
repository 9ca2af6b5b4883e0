// SPDX-License-Identifier: MIT
#pragma once
// Element-wise activations of a dense layer, applied in place to a layer's output, and
// their derivatives expressed through the output (so the backward pass needs only the
// stored activations, not the pre-activations):
//   identity  y = z        dy/dz = 1
//   ReLU      y = max(z,0) dy/dz = [y > 0]
//   tanh      y = tanh(z)  dy/dz = 1 − y²

#include <Eigen/Core>
#include <string>

#include "pggpm/core/assert.hpp"
#include "pggpm/nn/activation_type.hpp"

namespace pggpm::nn {

inline Activation parse_activation(const std::string& name) {
  if (name == "identity" || name == "linear") return Activation::kIdentity;
  if (name == "relu") return Activation::kReLU;
  if (name == "tanh") return Activation::kTanh;
  PGGPM_ENSURE(false, "unknown activation '%s' (expected identity, relu or tanh)", name.c_str());
  return Activation::kIdentity;
}

/// y ← f(y), in place.
template <class Derived>
void apply_activation(Activation a, Eigen::MatrixBase<Derived>& y) {
  using Scalar = typename Derived::Scalar;
  switch (a) {
    case Activation::kIdentity: break;
    case Activation::kReLU: y.derived() = y.derived().cwiseMax(Scalar(0)); break;
    case Activation::kTanh: y.derived() = y.derived().array().tanh().matrix(); break;
  }
}

/// g ← g ⊙ f'(z), with f'(z) written through the output y = f(z).
template <class DerivedG, class DerivedY>
void multiply_by_derivative(Activation a, Eigen::MatrixBase<DerivedG>& g, const Eigen::MatrixBase<DerivedY>& y) {
  using Scalar = typename DerivedG::Scalar;
  switch (a) {
    case Activation::kIdentity: break;
    case Activation::kReLU:
      g.derived() = (y.array() > Scalar(0)).select(g.derived().array(), Scalar(0)).matrix();
      break;
    case Activation::kTanh: g.derived() = (g.derived().array() * (Scalar(1) - y.array().square())).matrix(); break;
  }
}

}  // namespace pggpm::nn
