// SPDX-License-Identifier: MIT
// pggpm_record_observations <policy.pggpm> <episodes> <out.f32> [--transitions]: runs the
// policy on Pendulum-v1 (envs/pendulum.hpp) from reset(seed) for seeds 0 .. episodes−1,
// 200 steps each, and writes every observation it acted on as little-endian float32 (the
// fixture data/embedded/pendulum_observations.f32 the deployment checks replay). With
// --transitions it writes every transition instead, as 7 floats: the observation, the
// action and the next observation (data/embedded/pendulum_transitions.f32, what the
// transition GP of embedded/gp_check.hpp learns from).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "pggpm/envs/pendulum.hpp"
#include "pggpm/io/file.hpp"
#include "pggpm/nn/freeze.hpp"

int main(int argc, char** argv) {
  const bool transitions = argc == 5 && std::string(argv[4]) == "--transitions";
  if (argc != 4 && !transitions) {
    std::fprintf(stderr, "usage: pggpm_record_observations <policy.pggpm> <episodes> <out.f32> [--transitions]\n");
    return 2;
  }
  char* end = nullptr;
  const long episodes = std::strtol(argv[2], &end, 10);
  if (end == argv[2] || *end != '\0' || episodes < 1 || episodes > 10000) {
    std::fprintf(stderr, "pggpm_record_observations: episodes '%s' is not a count in 1..10000\n", argv[2]);
    return 2;
  }
  try {
    pggpm::nn::FrozenPolicy policy = pggpm::nn::load_policy(pggpm::io::read_file(argv[1]));
    if (policy.observation_dim() != 3 || policy.action_dim() != 1) {
      std::fprintf(stderr, "pggpm_record_observations: %s is a %d -> %d policy, Pendulum needs 3 -> 1\n", argv[1],
                   policy.observation_dim(), policy.action_dim());
      return 1;
    }
    pggpm::envs::Pendulum env;
    std::string out;
    for (long e = 0; e < episodes; ++e) {
      auto obs = env.reset(static_cast<std::uint64_t>(e));
      for (int t = 0; t < 200; ++t) {
        const float s[3] = {static_cast<float>(obs[0]), static_cast<float>(obs[1]), static_cast<float>(obs[2])};
        float a = 0;
        policy.act(s, &a);
        out.append(reinterpret_cast<const char*>(s), sizeof s);
        obs = env.step(pggpm::envs::Pendulum::Action::Constant(a)).observation;
        if (transitions) {
          const float next[3] = {static_cast<float>(obs[0]), static_cast<float>(obs[1]), static_cast<float>(obs[2])};
          out.append(reinterpret_cast<const char*>(&a), sizeof a);
          out.append(reinterpret_cast<const char*>(next), sizeof next);
        }
      }
    }
    pggpm::io::write_file_atomic(argv[3], out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pggpm_record_observations: %s\n", e.what());
    return 1;
  }
  return 0;
}
