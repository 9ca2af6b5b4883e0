// SPDX-License-Identifier: MIT
#pragma once
// nn::VectorForward: one input vector through an MLP<float>, reading the network's own
// column-major weights in place with the single-vector kernel of nn/detail/matvec.hpp
// (it skips the columns of inputs a ReLU made zero, exactly). For one vector the batched
// MLP::forward costs about twice as much, and it overwrites the network's batch
// activations; this leaves the network untouched. rl::DDPG<float>::act runs on it.
// The scratch is sized at construction from the network's shape: a call allocates
// nothing and throws nothing.

#include <algorithm>
#include <cstddef>
#include <vector>

#include "pggpm/nn/detail/matvec.hpp"
#include "pggpm/nn/mlp.hpp"

namespace pggpm::nn {

class VectorForward {
 public:
  VectorForward() = default;
  /// Room for networks of `shape` (or any with no wider layer).
  explicit VectorForward(const MLPShape& shape) {
    std::size_t widest = 0, widest_input = 0;
    for (std::size_t l = 0; l + 1 < shape.sizes.size(); ++l) {
      widest_input = std::max(widest_input, static_cast<std::size_t>(shape.sizes[l]));
      widest = std::max(widest, static_cast<std::size_t>(shape.sizes[l + 1]));
    }
    a_.assign(widest, 0.0f);
    b_.assign(widest, 0.0f);
    gather_value_.assign(widest_input, 0.0f);
    gather_column_.assign(widest_input, 0);
  }

  /// net(x) for one input x (net.layer(0).input_dim() floats). Returns the output
  /// (the last layer's output_dim() floats), valid until the next call.
  const float* operator()(const MLP<float>& net, const float* x) {
    const detail::MatVecGather gather{gather_column_.data(), gather_value_.data()};
    for (int l = 0; l < net.num_layers(); ++l) {
      detail::MatVecLayer layer;
      layer.w = net.weight(l).data();
      layer.b = net.bias(l).data();
      layer.in = static_cast<int>(net.layer(l).input_dim());
      layer.out = static_cast<int>(net.layer(l).output_dim());
      layer.ld = layer.out;
      layer.layout = detail::MatVecLayout::kColumnMajor;
      layer.activation = static_cast<detail::MatVecActivation>(net.layer(l).activation());
      if (l > 0 && net.layer(l - 1).activation() == Activation::kReLU) layer.inputs = detail::MatVecInputs::kNonZero;
      float* y = (l % 2 == 0 ? a_ : b_).data();
      detail::matvec_layer(layer, x, y, gather);
      x = y;
    }
    return x;
  }

 private:
  std::vector<float> a_, b_;  // the layers' outputs, alternately
  std::vector<float> gather_value_;
  std::vector<int> gather_column_;
};

}  // namespace pggpm::nn
