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
// underflow only in values below the smallest normal number. No-op off x86.

#if defined(__SSE__) || defined(_M_X64) || defined(_M_AMD64)
#include <xmmintrin.h>
#define PGGPM_HAS_MXCSR 1
#else
#define PGGPM_HAS_MXCSR 0
#endif

namespace pggpm::nn {

class ScopedFlushDenormals {
 public:
#if PGGPM_HAS_MXCSR
  ScopedFlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFlushToZero | kDenormalsAreZero); }
  ~ScopedFlushDenormals() { _mm_setcsr(saved_); }
#else
  ScopedFlushDenormals() = default;
#endif
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

 private:
#if PGGPM_HAS_MXCSR
  static constexpr unsigned kFlushToZero = 0x8000;
  static constexpr unsigned kDenormalsAreZero = 0x0040;
  unsigned saved_;
#endif
};

}  // namespace pggpm::nn
