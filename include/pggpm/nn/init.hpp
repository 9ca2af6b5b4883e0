// SPDX-License-Identifier: MIT
#pragma once
// Initialisation of a network's parameters.
//
//   fan-in uniform  W, b ~ U(−1/√fan_in, 1/√fan_in). This is PyTorch's default for
//                   nn.Linear (kaiming_uniform_ with a = √5 gives the bound
//                   √(6/((1+a²) fan_in)) = 1/√fan_in for W; the bias uses the same
//                   bound), and the DDPG paper's rule for the hidden layers
//                   (Lillicrap et al. 2015, Sec. 7: "initialized from uniform
//                   distributions [−1/√f, 1/√f] where f is the fan-in").
//   final layer     W, b ~ U(−bound, bound) for the output layer only; the DDPG paper
//                   uses bound = 3·10⁻³ for both actor and critic so that initial
//                   outputs are near zero.
//
// Draws come from the given Pcg64 in parameter order (layer by layer, W column-major
// then b), so the same seed gives the same network on every platform.

#include "pggpm/core/rng.hpp"
#include "pggpm/nn/mlp.hpp"

namespace pggpm::nn {

struct InitConfig {
  /// Bound of U(−bound, bound) for the last layer's W and b; ≤ 0 means fan-in uniform
  /// there too (PyTorch's default). Default 3e-3: the DDPG paper.
  double final_layer_bound = 3e-3;
};

template <class Scalar>
void initialize(MLP<Scalar>& net, Pcg64& rng, const InitConfig& config = {}) {
  PGGPM_ENSURE(std::isfinite(config.final_layer_bound), "InitConfig.final_layer_bound must be finite");
  auto& p = net.parameters();
  for (int l = 0; l < net.num_layers(); ++l) {
    const auto& layer = net.layer(l);
    const bool last = l + 1 == net.num_layers();
    const double bound = (last && config.final_layer_bound > 0)
                             ? config.final_layer_bound
                             : 1.0 / std::sqrt(static_cast<double>(layer.input_dim()));
    for (Eigen::Index i = 0; i < layer.parameter_count(); ++i)
      p[layer.offset() + i] = static_cast<Scalar>(rng.uniform(-bound, bound));
  }
}

}  // namespace pggpm::nn
