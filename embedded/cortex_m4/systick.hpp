// SPDX-License-Identifier: MIT
#pragma once
// Instruction counts from the Cortex-M SysTick timer. It counts the processor clock down
// from 2^24 − 1; under qemu -icount shift=0 an instruction takes 1 ns of virtual time and
// the mps2 processor clock is 25 MHz, so one tick is 40 instructions. A lap must stay
// below 2^24 ticks (671 million instructions).

#include <cstdint>

namespace firmware {

class SysTick {
 public:
  static constexpr std::uint32_t kInstructionsPerTick = 40;

  /// Starts the counter (processor clock, no interrupt).
  SysTick() {
    reg(kReload) = 0xFFFFFFu;
    reg(kCurrent) = 0;
    reg(kControl) = 5;
    last_ = reg(kCurrent);
  }
  /// Ticks since construction or the previous lap.
  std::uint32_t lap() {
    const std::uint32_t now = reg(kCurrent);
    const std::uint32_t ticks = (last_ - now) & 0xFFFFFFu;
    last_ = now;
    return ticks;
  }

 private:
  static constexpr std::uintptr_t kControl = 0xE000E010u, kReload = 0xE000E014u, kCurrent = 0xE000E018u;
  static volatile std::uint32_t& reg(std::uintptr_t address) {
    return *reinterpret_cast<volatile std::uint32_t*>(address);
  }
  std::uint32_t last_ = 0;
};

}  // namespace firmware
