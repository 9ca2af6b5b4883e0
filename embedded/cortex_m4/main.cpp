// SPDX-License-Identifier: MIT
// The policy image: a 64-64 Pendulum policy (data/embedded/pendulum_ddpg_64x64.pggpm,
// exported by pggpm_export_c) runs from flash through nn::FrozenPolicy::from_parameters,
// with only its workspace in RAM, on 1000 recorded observations. Prints every action's
// bits ("a <k> <hex>", checked on the host by pggpm_compare_actions), an FNV-1a 64
// checksum of them, the instructions per inference and the stack used. Built with
// PGGPM_M4_GP (the policy_gp image) it then runs the transition GP too (gp.cpp).
#include <cstdint>
#include <cstring>

#include "pendulum_policy.h"
#include "pggpm/nn/frozen_policy.hpp"
#include "recorded.hpp"
#include "semihosting.hpp"
#include "systick.hpp"

#ifdef EIGEN_CORE_H
#error "the target side must not include Eigen"
#endif

// The recorded observations, as little-endian float32 triples, in flash.
PGGPM_M4_RECORDED(pggpm_observations, PGGPM_OBSERVATIONS_FILE);

namespace firmware {
std::uint32_t stack_used();
int run();
#ifdef PGGPM_M4_GP
int run_gp();  // gp.cpp
#endif
}  // namespace firmware

namespace {

using pggpm::nn::Activation;
using pggpm::nn::FrozenPolicy;
using pggpm::nn::PolicyStatus;

constexpr int kLayers = PENDULUM_POLICY_NUM_LAYERS + 1;
constexpr std::size_t kWorkspace = FrozenPolicy::workspace_floats(pendulum_policy_sizes, kLayers);
static_assert(kWorkspace > 0, "the exported sizes are a valid shape");
float g_workspace[kWorkspace];

// One out-of-line copy of the inference for both passes (act() is inline).
__attribute__((noinline)) void infer(FrozenPolicy& policy, const float* observation, float* action) {
  policy.act(observation, action);
}

std::uint32_t bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

int firmware::run() {
  PolicyStatus status = PolicyStatus::kOk;
  auto policy = FrozenPolicy::from_parameters(pendulum_policy_sizes, kLayers,
                                              static_cast<Activation>(PENDULUM_POLICY_HIDDEN_ACTIVATION),
                                              static_cast<Activation>(PENDULUM_POLICY_OUTPUT_ACTIVATION),
                                              pendulum_policy_parameters, PENDULUM_POLICY_PARAMETER_COUNT, g_workspace,
                                              kWorkspace, &status);
  if (!policy) {
    firmware::Line().str("policy refused: ").str(pggpm::nn::policy_status_name(status)).print();
    return 1;
  }
  const int obs_dim = policy->observation_dim();
  const auto count = static_cast<std::uint32_t>((pggpm_observations_end - pggpm_observations) / obs_dim);
  firmware::Line()
      .str("pggpm cortex-m4: policy ")
      .dec(policy->size(0))
      .str("-")
      .dec(policy->size(1))
      .str("-")
      .dec(policy->size(2))
      .str("-")
      .dec(policy->size(kLayers - 1))
      .str(", ")
      .dec(static_cast<std::uint32_t>(PENDULUM_POLICY_PARAMETER_COUNT))
      .str(" parameter floats in flash, ")
      .dec(static_cast<std::uint32_t>(kWorkspace))
      .str(" workspace floats in RAM, ")
      .dec(count)
      .str(" observations")
      .print();

  // Timed pass: every inference, nothing printed.
  firmware::SysTick timer;
  float sink = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    float a;
    infer(*policy, pggpm_observations + k * obs_dim, &a);
    sink += a;
  }
  const std::uint32_t ticks = timer.lap();

  // Reported pass: the same inferences, each action's bits.
  std::uint64_t checksum = 14695981039346656037ull;
  float check = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    float a;
    infer(*policy, pggpm_observations + k * obs_dim, &a);
    check += a;
    const std::uint32_t b = bits(a);
    for (int i = 0; i < 4; ++i) {
      checksum ^= (b >> (8 * i)) & 0xffu;
      checksum *= 1099511628211ull;
    }
    firmware::Line().str("a ").dec(k).str(" ").hex(b, 8).print();
  }
  firmware::Line().str("checksum ").hex(checksum, 16).str(" over ").dec(count).str(" actions").print();
  firmware::Line()
      .str("instructions per inference: ")
      .dec(ticks * firmware::SysTick::kInstructionsPerTick / count)
      .str(" (qemu -icount shift=0, SysTick ticks x ")
      .dec(firmware::SysTick::kInstructionsPerTick)
      .str(", loop included)")
      .print();
  if (bits(sink) != bits(check)) return 1;  // the two passes agree
#ifdef PGGPM_M4_GP
  if (firmware::run_gp() != 0) return 1;
#endif
  firmware::Line().str("stack used: ").dec(firmware::stack_used()).str(" bytes").print();
  return 0;
}
