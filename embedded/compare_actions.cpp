// SPDX-License-Identifier: MIT
// pggpm_compare_actions <policy.pggpm> <observations.f32> <actions.txt> <tolerance>:
// checks actions computed elsewhere (the C99 header, the Cortex-M4 image) against this
// build's nn::FrozenPolicy on the same observations.
//   observations.f32  little-endian float32, observation_dim per observation
//   actions.txt       lines "a <k> <hex bits>" (action k, in observation order, as the
//                     float's IEEE-754 bits); other lines are ignored
// Passes when every action is present and |a − ref| ≤ tolerance · d (tolerance 0: bit for
// bit), where d = max(|ref − c|, h (|W| |x| + |b|)) of the last layer (x its input, in
// double): the action relative to the centre of its range, or, where the last sum
// cancels, the size of the terms it cancels, which is what a float evaluation's rounding
// error is relative to (tests/nn/test_frozen_policy.cpp uses the same scale). Prints the
// largest such relative difference and how many actions are not bit-identical.
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pggpm/io/file.hpp"
#include "pggpm/nn/freeze.hpp"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: pggpm_compare_actions <policy.pggpm> <observations.f32> <actions.txt> <tolerance>\n");
    return 2;
  }
  try {
    pggpm::nn::FrozenPolicy policy = pggpm::nn::load_policy(pggpm::io::read_file(argv[1]));
    const std::string raw = pggpm::io::read_file(argv[2]);
    const std::size_t obs_bytes = sizeof(float) * static_cast<std::size_t>(policy.observation_dim());
    if (raw.empty() || raw.size() % obs_bytes != 0) {
      std::fprintf(stderr, "pggpm_compare_actions: %s: %zu bytes is not a whole number of %zu-byte observations\n",
                   argv[2], raw.size(), obs_bytes);
      return 1;
    }
    char* end = nullptr;
    const double tolerance = std::strtod(argv[4], &end);
    if (end == argv[4] || *end != '\0' || !(tolerance >= 0)) {
      std::fprintf(stderr, "pggpm_compare_actions: tolerance '%s' is not a number >= 0\n", argv[4]);
      return 2;
    }
    const std::size_t count = raw.size() / obs_bytes * static_cast<std::size_t>(policy.action_dim());
    const auto actions = static_cast<std::size_t>(policy.action_dim());
    std::vector<float> reference(count);
    std::vector<double> scale(count);
    std::vector<float> observation(static_cast<std::size_t>(policy.observation_dim()));
    for (std::size_t n = 0; n * obs_bytes < raw.size(); ++n) {
      std::memcpy(observation.data(), raw.data() + n * obs_bytes, obs_bytes);
      policy.act(observation.data(), reference.data() + n * actions);
      std::vector<double> x(observation.begin(), observation.end());
      for (int l = 0; l < policy.num_layers(); ++l) {
        const bool last = l + 1 == policy.num_layers();
        std::vector<double> z(static_cast<std::size_t>(policy.size(l + 1)));
        for (int i = 0; i < policy.size(l + 1); ++i) {
          double sum = policy.bias(l, i), terms = std::fabs(static_cast<double>(policy.bias(l, i)));
          for (int j = 0; j < policy.size(l); ++j) {
            sum += static_cast<double>(policy.weight(l, i, j)) * x[static_cast<std::size_t>(j)];
            terms += std::fabs(static_cast<double>(policy.weight(l, i, j)) * x[static_cast<std::size_t>(j)]);
          }
          if (last) {
            const std::size_t k = n * actions + static_cast<std::size_t>(i);
            scale[k] = std::max(std::fabs(static_cast<double>(reference[k]) - policy.action_center(i)),
                                std::fabs(static_cast<double>(policy.action_scale(i))) * terms);
          }
          const auto a = policy.hidden_activation();
          z[static_cast<std::size_t>(i)] = last || a == pggpm::nn::Activation::kIdentity ? sum
                                           : a == pggpm::nn::Activation::kReLU           ? std::max(sum, 0.0)
                                                                                         : std::tanh(sum);
        }
        x = z;
      }
    }
    std::vector<int> seen(count, 0);
    std::vector<float> got(count);
    std::istringstream lines(pggpm::io::read_file(argv[3]));
    std::string line;
    while (std::getline(lines, line)) {
      unsigned long long k = 0;
      std::uint32_t bits = 0;
      if (std::sscanf(line.c_str(), "a %llu %" SCNx32, &k, &bits) != 2) continue;
      if (k >= count) {
        std::fprintf(stderr, "pggpm_compare_actions: action %llu, but there are only %zu\n", k, count);
        return 1;
      }
      std::memcpy(&got[k], &bits, sizeof bits);
      ++seen[k];
    }
    std::size_t missing = 0, differ = 0, bad = 0;
    double worst = 0, worst_abs = 0;
    for (std::size_t k = 0; k < count; ++k) {
      if (seen[k] != 1) {
        ++missing;
        continue;
      }
      if (got[k] != reference[k]) ++differ;
      const double diff = std::fabs(static_cast<double>(got[k]) - reference[k]);
      const double rel = diff == 0 ? 0 : diff / scale[k];
      if (!(diff <= tolerance * scale[k])) ++bad;
      if (!(rel <= worst)) worst = rel;
      if (!(diff <= worst_abs)) worst_abs = diff;
    }
    std::printf(
        "pggpm_compare_actions: %zu actions, %zu not bit-identical, largest relative difference %.3g, "
        "absolute %.3g (tolerance %.3g), %zu missing or repeated, %zu outside\n",
        count, differ, worst, worst_abs, tolerance, missing, bad);
    return missing == 0 && bad == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pggpm_compare_actions: %s\n", e.what());
    return 1;
  }
}
