// SPDX-License-Identifier: MIT
#pragma once
// Scoped flush-to-zero / denormals-are-zero for the hot loops of training.
//
// Adam's first moment of a parameter whose gradient is zero (a dead ReLU unit, say)
// decays as 0.9ᵗ and reaches the float denormal range (< 1.2e-38) within about 800
// steps. x86 cores handle denormal operands with microcode assists costing ~100 cycles
// each: measured here, a 400-300 DDPG run slowed from 2.2 to 12.5 ms per step after a few
// episodes. PyTorch offers the same switch (torch.set_flush_denormal). The guard sets
// MXCSR's FTZ and DAZ bits and restores the caller's MXCSR on exit, so nothing leaks out
// of the library call. Results stay deterministic; they differ from IEEE gradual
// underflow only in values below the smallest normal number. On AArch64 it sets FPCR's
// FZ bit (flush denormal inputs and results, both precisions) and restores FPCR the same
// way. No-op elsewhere.

#include <cstdint>

#if defined(__SSE__) || defined(_M_X64) || defined(_M_AMD64)
#include <xmmintrin.h>
#define PGGPM_HAS_MXCSR 1
#else
#define PGGPM_HAS_MXCSR 0
#endif
#if !PGGPM_HAS_MXCSR && defined(__aarch64__) && (defined(__GNUC__) || defined(__clang__))
#define PGGPM_HAS_FPCR 1
#else
#define PGGPM_HAS_FPCR 0
#endif

namespace pggpm::nn {

class ScopedFlushDenormals {
 public:
#if PGGPM_HAS_MXCSR
  ScopedFlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFlushToZero | kDenormalsAreZero); }
  ~ScopedFlushDenormals() { _mm_setcsr(saved_); }
#elif PGGPM_HAS_FPCR
  ScopedFlushDenormals() : saved_(fpcr()) { set_fpcr(saved_ | kFlushToZero); }
  ~ScopedFlushDenormals() { set_fpcr(saved_); }
#else
  ScopedFlushDenormals() {}  // user-provided: a guard that does nothing is still "used"
#endif
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

 private:
#if PGGPM_HAS_MXCSR
  static constexpr unsigned kFlushToZero = 0x8000;
  static constexpr unsigned kDenormalsAreZero = 0x0040;
  unsigned saved_;
#elif PGGPM_HAS_FPCR
  static constexpr std::uint64_t kFlushToZero = std::uint64_t{1} << 24;  // FPCR.FZ
  static std::uint64_t fpcr() {
    std::uint64_t v;
    __asm__ volatile("mrs %0, fpcr" : "=r"(v));
    return v;
  }
  static void set_fpcr(std::uint64_t v) { __asm__ volatile("msr fpcr, %0" : : "r"(v)); }
  std::uint64_t saved_;
#endif
};

}  // namespace pggpm::nn
