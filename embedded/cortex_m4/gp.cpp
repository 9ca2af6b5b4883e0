// SPDX-License-Identifier: MIT
// The GP part of the policy_gp image: the transition GP of embedded/gp_check.hpp
// (SparseOnlineGP<3, 1, 3, float, 32>, in .bss) learns from the recorded Pendulum
// transitions (data/embedded/pendulum_transitions.f32, in flash) and predicts at every
// recorded input. Prints the basis size and what each add did ("gp ..."), every
// prediction's bits ("g <k> <mean 0> <mean 1> <mean 2> <latent variance>", checked on
// the host by pggpm_compare_gp), an FNV-1a 64 checksum of them, and the instructions per
// add and per predict. A failed check reaches the handler installed here: the one
// provoked on purpose (a NaN target, refused before add() changes anything) returns
// through longjmp; any other prints its message and fails the run.
#include <csetjmp>
#include <cstdint>
#include <cstring>
#include <limits>

#include "gp_check.hpp"
#include "recorded.hpp"
#include "semihosting.hpp"
#include "systick.hpp"

PGGPM_M4_RECORDED(pggpm_transitions, PGGPM_TRANSITIONS_FILE);

namespace firmware {
int run_gp();
}

namespace {

using pggpm::embedded::TransitionGP;

// In .bss, constructed in run_gp() (no static constructor, no heap).
alignas(TransitionGP) unsigned char g_gp_storage[sizeof(TransitionGP)];

// Set while a check is expected to fail (the refused sample below).
std::jmp_buf g_expected;
bool g_expecting = false;

[[noreturn]] void on_error(const char* file, int line, const char* message) {
  if (g_expecting) {
    firmware::Line().str("gp refused a bad sample: ").str(message).print();
    std::longjmp(g_expected, 1);
  }
  firmware::Line().str("pggpm check failed: ").str(message).print();
  firmware::Line().str("  at ").str(file).str(":").dec(static_cast<std::uint32_t>(line)).print();
  firmware::exit(false);
}

// A non-finite target must reach the handler (PGGPM_NO_STDIO: no formatting, no
// exception) before add() changes anything.
bool refuses_a_bad_sample(TransitionGP& gp) {
  TransitionGP::Input x = TransitionGP::Input::Zero();
  TransitionGP::Output y = TransitionGP::Output::Zero();
  y[1] = std::numeric_limits<float>::quiet_NaN();
  g_expecting = true;
  if (setjmp(g_expected) == 0) {
    (void)gp.add(x, y);
    g_expecting = false;
    return false;
  }
  g_expecting = false;
  return gp.size() == 0 && gp.stats().updates == 0;
}

std::uint32_t bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

__attribute__((noinline)) pggpm::embedded::AddTally add_all(TransitionGP& gp, std::uint32_t count) {
  return pggpm::embedded::add_transitions(gp, pggpm_transitions, count);
}

__attribute__((noinline)) float predict_one(const TransitionGP& gp, std::uint32_t k, TransitionGP::Output& mean) {
  return pggpm::embedded::predict_transition(gp, pggpm_transitions + k * pggpm::embedded::kTransitionFloats, mean);
}

}  // namespace

int firmware::run_gp() {
  pggpm::set_error_handler(&on_error);
  const auto count =
      static_cast<std::uint32_t>((pggpm_transitions_end - pggpm_transitions) / pggpm::embedded::kTransitionFloats);
  const std::uint32_t adds = count < pggpm::embedded::kGPAdds ? count : pggpm::embedded::kGPAdds;
  auto* gp = new (g_gp_storage)
      TransitionGP(pggpm::embedded::transition_gp_settings(), pggpm::embedded::transition_gp_kernel());
  firmware::Line()
      .str("pggpm cortex-m4: gp SparseOnlineGP<3, 1, 3, float, ")
      .dec(pggpm::embedded::kGPBudget)
      .str(">, ")
      .dec(static_cast<std::uint32_t>(sizeof(TransitionGP)))
      .str(" bytes in RAM, ")
      .dec(count)
      .str(" transitions, ")
      .dec(adds)
      .str(" added")
      .print();

  if (!refuses_a_bad_sample(*gp)) {
    firmware::Line().str("gp: a NaN target was not refused through the error handler").print();
    return 1;
  }

  // Timed: the adds, then one prediction per recorded input.
  firmware::SysTick timer;
  const pggpm::embedded::AddTally tally = add_all(*gp, adds);
  const std::uint32_t add_ticks = timer.lap();
  float sink = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    TransitionGP::Output mean;
    sink += predict_one(*gp, k, mean) + mean[0];
  }
  const std::uint32_t predict_ticks = timer.lap();

  firmware::Line()
      .str("gp basis ")
      .dec(static_cast<std::uint32_t>(gp->size()))
      .str(" added ")
      .dec(tally.outcomes[0])
      .str(" projected ")
      .dec(tally.outcomes[1])
      .str(" discarded ")
      .dec(tally.outcomes[2])
      .str(" replaced ")
      .dec(tally.outcomes[3])
      .print();
  // Reported: the same predictions (the model is unchanged), each one's bits.
  std::uint64_t checksum = 14695981039346656037ull;
  float check = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    TransitionGP::Output mean;
    const float variance = predict_one(*gp, k, mean);
    check += variance + mean[0];
    const std::uint32_t b[4] = {bits(mean[0]), bits(mean[1]), bits(mean[2]), bits(variance)};
    for (std::uint32_t v : b)
      for (int i = 0; i < 4; ++i) {
        checksum ^= (v >> (8 * i)) & 0xffu;
        checksum *= 1099511628211ull;
      }
    firmware::Line()
        .str("g ")
        .dec(k)
        .str(" ")
        .hex(b[0], 8)
        .str(" ")
        .hex(b[1], 8)
        .str(" ")
        .hex(b[2], 8)
        .str(" ")
        .hex(b[3], 8)
        .print();
  }
  firmware::Line().str("gp checksum ").hex(checksum, 16).str(" over ").dec(count).str(" predictions").print();
  firmware::Line()
      .str("instructions per gp add: ")
      .dec(add_ticks * firmware::SysTick::kInstructionsPerTick / adds)
      .str(", per gp predict (mean and variance): ")
      .dec(predict_ticks * firmware::SysTick::kInstructionsPerTick / count)
      .str(" (qemu -icount shift=0, loops included)")
      .print();
  return bits(sink) == bits(check) ? 0 : 1;  // the two prediction passes agree
}
