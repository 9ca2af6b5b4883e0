// SPDX-License-Identifier: MIT
#pragma once
// Floating-point helpers for bit-exact reproduction of a reference (NumPy, gymnasium)
// whatever flags the including project compiles with.
//
// GCC contracts a*b + c into a fused multiply-add by default (-ffp-contract=fast) when
// the target has FMA (-march=native on x86-64), and its vectoriser may drop a float32
// rounding of a pair of values; NumPy's C code does neither. A value passed through
// `opaque` must be materialised in a register as it is, so a product passed through it is
// rounded before it meets the next addition, and a float stays a float. Costs no
// instruction on GCC/Clang x86-64 and AArch64.

#include <cmath>

namespace pggpm::fp {

template <class T>
inline T opaque(T x) {
#if defined(__GNUC__) && (defined(__x86_64__) || (defined(__i386__) && defined(__SSE2_MATH__)))
  __asm__("" : "+x"(x));
#elif defined(__GNUC__) && defined(__aarch64__)
  __asm__("" : "+w"(x));
#elif defined(__GNUC__)
  __asm__("" : "+m"(x));
#else
  volatile T materialised = x;
  x = materialised;
#endif
  return x;
}

/// A product rounded to double before it is used (never fused into an FMA).
inline double round_product(double x) { return opaque(x); }

/// x rounded to float32 (NumPy's astype(float32)), returned as a double.
inline double round_to_float32(double x) { return static_cast<double>(opaque(static_cast<float>(x))); }

/// NumPy's `x ** 2` for a float64 scalar, which is the C library's pow(x, 2.0), not
/// x * x: glibc's pow is not always correctly rounded and differs from x * x in the last
/// bit for some x (e.g. 1.1615049422825876, met in the recorded Pendulum episodes). The
/// exponent is opaque so that the compiler cannot fold pow(x, 2.0) into x * x.
inline double numpy_square(double x) { return std::pow(x, opaque(2.0)); }

}  // namespace pggpm::fp
