// SPDX-License-Identifier: MIT
// The policy image: a 64-64 Pendulum policy (data/embedded/pendulum_ddpg_64x64.pggpm,
// exported by pggpm_export_c) runs from flash through nn::FrozenPolicy::from_parameters,
// with only its workspace in RAM, on 1000 recorded observations. Prints every action's
// bits ("a <k> <hex>", checked on the host by pggpm_compare_actions), an FNV-1a 64
// checksum of them, the instructions per inference and the stack used.
#include <cstdint>
#include <cstring>

#include "pendulum_policy.h"
#include "pggpm/nn/frozen_policy.hpp"
#include "semihosting.hpp"

#ifdef EIGEN_CORE_H
#error "the target side must not include Eigen"
#endif

// The recorded observations, as little-endian float32 triples, in flash.
extern "C" const float pggpm_observations[];
extern "C" const float pggpm_observations_end[];
__asm__(
    ".section .recorded,\"a\"\n\t.balign 4\n\t.global pggpm_observations\npggpm_observations:\n\t.incbin "
    "\"" PGGPM_OBSERVATIONS_FILE "\"\n\t.global pggpm_observations_end\npggpm_observations_end:\n\t.text\n");

namespace firmware {
std::uint32_t stack_used();
int run();
}  // namespace firmware

namespace {

using pggpm::nn::Activation;
using pggpm::nn::FrozenPolicy;
using pggpm::nn::PolicyStatus;

constexpr int kLayers = PENDULUM_POLICY_NUM_LAYERS + 1;
constexpr std::size_t kWorkspace = FrozenPolicy::workspace_floats(pendulum_policy_sizes, kLayers);
static_assert(kWorkspace > 0, "the exported sizes are a valid shape");
float g_workspace[kWorkspace];

// SysTick counts the processor clock down from 2^24 − 1. Under qemu -icount shift=0 an
// instruction takes 1 ns of virtual time and the mps2 processor clock is 25 MHz, so one
// tick is 40 instructions.
constexpr std::uint32_t kInstructionsPerTick = 40;
volatile std::uint32_t& syst_csr = *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
volatile std::uint32_t& syst_rvr = *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u);
volatile std::uint32_t& syst_cvr = *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u);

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
  syst_rvr = 0xFFFFFFu;
  syst_cvr = 0;
  syst_csr = 5;  // enabled, processor clock, no interrupt
  const std::uint32_t t0 = syst_cvr;
  float sink = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    float a;
    infer(*policy, pggpm_observations + k * obs_dim, &a);
    sink += a;
  }
  const std::uint32_t t1 = syst_cvr;
  const std::uint32_t ticks = (t0 - t1) & 0xFFFFFFu;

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
      .dec(ticks * kInstructionsPerTick / count)
      .str(" (qemu -icount shift=0, SysTick ticks x ")
      .dec(kInstructionsPerTick)
      .str(", loop included)")
      .print();
  firmware::Line().str("stack used: ").dec(firmware::stack_used()).str(" bytes").print();
  return bits(sink) == bits(check) ? 0 : 1;  // the two passes agree
}
