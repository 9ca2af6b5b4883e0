// SPDX-License-Identifier: MIT
#pragma once
// Single-vector dense layers, y = f(W x + b), in float: the kernel behind
// nn::FrozenPolicy::act and rl::DDPG<float>::act.
//
// One observation through a 400-300 actor is a chain of matrix–vector products over
// ~486 KB of weights: about two flops per weight loaded, so the time is the time to
// stream the weights out of L2 once. The kernel is written for that:
//   * the product is a sequence of axpys, y += W(:, j) x_j, over a panel of up to
//     kPanelRows = 128 rows held in eight vector accumulators (registers; 16 floats wide
//     with AVX-512, more chunks of narrower ones elsewhere), so every
//     weight is loaded once, by a vector load, and never any partial sum;
//   * the accumulators start at the bias and the activation runs on the finished rows
//     while they are still in L1: no temporaries, no second pass over memory;
//   * a narrow panel (fewer than eight vectors) splits its columns over several sets
//     of accumulators so the FMA latency chain does not bind;
//   * a layer with one output (the usual action layer) is one dot product;
//   * inputs that are exactly zero are skipped (MatVecInputs::kNonZero). After a ReLU
//     about half of them are, so the 400-300 actor's 300×400 layer reads about half
//     its weights. The skip is exact: fma(0, w, acc) = acc (up to the sign of a zero
//     sum, which the next ReLU or the output map cannot tell apart), so the result
//     equals the dense product's whenever a panel has one accumulator set. The inputs
//     are first gathered into a list of (column, value) pairs (a branch-free pass over
//     x), so the panels loop over that list without a data-dependent branch; the time
//     then depends on the number of active inputs, at most the dense time plus that
//     pass. kAll keeps every input, for a time that does not depend on the data.
// Two weight layouts are understood (see MatVecLayout): the packed layout FrozenPolicy
// chooses at freeze time (panel after panel, each column of a panel contiguous, rows
// padded to 16, so the whole network is one sequential stream of aligned loads) and an
// MLP's own column-major layout (what DDPG::act reads, in place).
//
// Portable: the vectors are GCC/Clang vector extensions, lowered to whatever SIMD the
// target has (AVX-512, AVX2, NEON) or to scalar code; other compilers get plain scalar
// loops of the same arithmetic. No allocation, no exceptions, no Eigen.

#include <cmath>
#include <cstddef>
#include <cstring>
#include <utility>

namespace pggpm::nn::detail {

// The packed layout works in blocks of 16 rows (one AVX-512 register); the kernel
// covers a block with 16 / kMatVecNativeLanes native vectors, so the layout and the
// record are the same on every target and only the instruction width changes.
#if defined(__GNUC__) || defined(__clang__)
#define PGGPM_MATVEC_VECTOR_EXTENSIONS 1
#if defined(__AVX512F__)
typedef float MatVecNative __attribute__((vector_size(64)));
#elif defined(__AVX__)
typedef float MatVecNative __attribute__((vector_size(32)));
#else
typedef float MatVecNative __attribute__((vector_size(16)));  // SSE, NEON, or scalar code
#endif
typedef float MatVecF4 __attribute__((vector_size(16)));
#else
#define PGGPM_MATVEC_VECTOR_EXTENSIONS 0
/// The same arithmetic, lane by lane, for compilers without vector extensions.
template <int N>
struct MatVecArray {
  float v[N];
  MatVecArray& operator+=(const MatVecArray& o) {
    for (int i = 0; i < N; ++i) v[i] += o.v[i];
    return *this;
  }
  friend MatVecArray operator*(MatVecArray a, float s) {
    for (int i = 0; i < N; ++i) a.v[i] *= s;
    return a;
  }
  friend MatVecArray operator*(MatVecArray a, const MatVecArray& b) {
    for (int i = 0; i < N; ++i) a.v[i] *= b.v[i];
    return a;
  }
  friend MatVecArray operator+(MatVecArray a, const MatVecArray& b) { return a += b; }
};
typedef MatVecArray<4> MatVecNative;
typedef MatVecArray<4> MatVecF4;
#endif

inline constexpr int kMatVecLanes = 16;              ///< rows per block of the packed layout
inline constexpr int kMatVecPanelVectors = 8;        ///< accumulators of a full panel
inline constexpr int kPanelRows = kMatVecLanes * 8;  ///< rows per panel of the packed layout
inline constexpr int kMatVecNativeLanes = static_cast<int>(sizeof(MatVecNative) / sizeof(float));
static_assert(kMatVecLanes % kMatVecNativeLanes == 0, "a 16-row block must be whole native vectors");

/// The element-wise activation after a layer (the values of nn::Activation).
enum class MatVecActivation : unsigned char { kIdentity = 0, kReLU = 1, kTanh = 2 };

enum class MatVecLayout : unsigned char {
  /// FrozenPolicy's layout. Rows are padded with zero rows to a multiple of 16
  /// (`padded_rows(out)`). Panel p holds rows [128p, min(128p + 128, padded)) and starts
  /// at w + 128 p in; inside it, column j's rows are contiguous at j × (panel rows).
  /// The bias has padded_rows(out) entries (zero past out) and y receives them all.
  kPackedPanels,
  /// Contiguous rows: W(i, j) at w[i in + j]. Used for layers with fewer than 16 outputs
  /// (a dot product per output).
  kRowMajor,
  /// An MLP's layout: W(i, j) at w[i + j ld], bias of `out` entries; y receives `out`.
  kColumnMajor,
};

/// Which inputs a panel layer reads (kRowMajor layers always read all of them).
enum class MatVecInputs : unsigned char {
  kAll = 0,      ///< every input: time independent of the data
  kNonZero = 1,  ///< only the non-zero ones (exact; fastest after a ReLU)
};

/// One layer as the kernel sees it.
struct MatVecLayer {
  const float* w = nullptr;
  const float* b = nullptr;
  int in = 0, out = 0;
  std::ptrdiff_t ld = 0;  ///< column stride, kColumnMajor only
  MatVecLayout layout = MatVecLayout::kPackedPanels;
  MatVecActivation activation = MatVecActivation::kIdentity;
  MatVecInputs inputs = MatVecInputs::kAll;
};

/// Caller-owned room for the gathered inputs of a layer: `in` entries each.
struct MatVecGather {
  int* column = nullptr;
  float* value = nullptr;
};

constexpr int padded_rows(int out) { return (out + kMatVecLanes - 1) / kMatVecLanes * kMatVecLanes; }

template <class V>
inline V matvec_load(const float* p) {
  V v;
  std::memcpy(&v, p, sizeof(V));  // an unaligned vector load
  return v;
}
template <class V>
inline void matvec_store(float* p, const V& v) {
  std::memcpy(p, &v, sizeof(V));
}

/// The inputs x[0, in) a layer reads, as n (column, value) pairs in column order: all of
/// them, or the non-zero ones. Branch-free. Returns n.
inline int matvec_gather(const float* x, int in, MatVecInputs inputs, const MatVecGather& g) {
  const bool all = inputs == MatVecInputs::kAll;
  int n = 0;
  for (int j = 0; j < in; ++j) {
    g.column[n] = j;
    g.value[n] = x[j];
    n += static_cast<int>(all | (x[j] != 0.0f));  // NaN != 0: kept, and propagates
  }
  return n;
}

/// y[0, P L) = b + Σ_t W(:, column[t]) value[t] for one panel of P vectors of
/// L = sizeof(V)/4 rows, column j at w + j cs. The n gathered columns are spread over U
/// accumulator sets (U P ≥ 8 independent chains), added together at the end.
template <class V, int P>
inline void matvec_panel(const float* w, std::ptrdiff_t cs, const int* column, const float* value, int n,
                         const float* b, float* y) {
  constexpr int L = static_cast<int>(sizeof(V) / sizeof(float));
  constexpr int U = (kMatVecPanelVectors + P - 1) / P;
  V acc[U][P];
  for (int k = 0; k < P; ++k) acc[0][k] = matvec_load<V>(b + k * L);
  for (int u = 1; u < U; ++u)
    for (int k = 0; k < P; ++k) acc[u][k] = V{};
  int t = 0;
  for (; t + U <= n; t += U) {
    for (int u = 0; u < U; ++u) {
      const float xj = value[t + u];
      const float* col = w + column[t + u] * cs;
      for (int k = 0; k < P; ++k) acc[u][k] += matvec_load<V>(col + k * L) * xj;
    }
  }
  for (; t < n; ++t) {
    const float xj = value[t];
    const float* col = w + column[t] * cs;
    for (int k = 0; k < P; ++k) acc[0][k] += matvec_load<V>(col + k * L) * xj;
  }
  for (int u = 1; u < U; ++u)
    for (int k = 0; k < P; ++k) acc[0][k] += acc[u][k];
  for (int k = 0; k < P; ++k) matvec_store(y + k * L, acc[0][k]);
}

/// Most accumulators one pass holds: all but a few of the vector registers (32 with
/// AVX-512, 16 with AVX or SSE). On 32-bit ARM without NEON (Cortex-M4F and the like) the
/// four-float vectors are lowered to scalar FPU code: four of them are 16 of the FPU's 32
/// single-precision registers, and only four panel variants go to flash.
#if defined(__AVX512F__)
inline constexpr int kMatVecMaxVectors = 28;
#elif defined(__arm__) && !defined(__ARM_NEON)
inline constexpr int kMatVecMaxVectors = 4;
#else
inline constexpr int kMatVecMaxVectors = 12;
#endif

template <std::size_t... I>
inline void matvec_panel_of(int vectors, const float* w, std::ptrdiff_t cs, const int* column, const float* value,
                            int n, const float* b, float* y, std::index_sequence<I...>) {
  using Panel = void (*)(const float*, std::ptrdiff_t, const int*, const float*, int, const float*, float*);
  static constexpr Panel panels[] = {&matvec_panel<MatVecNative, static_cast<int>(I) + 1>...};
  panels[vectors - 1](w, cs, column, value, n, b, y);
}

/// `rows` rows (a multiple of kMatVecNativeLanes) whose column j starts at w + j cs, in
/// near-equal passes of at most `max_vectors` native vectors; every gathered column's
/// weights are read once.
inline void matvec_rows(int rows, int max_vectors, const float* w, std::ptrdiff_t cs, const int* column,
                        const float* value, int n, const float* b, float* y) {
  constexpr int L = kMatVecNativeLanes;
  if (max_vectors > kMatVecMaxVectors) max_vectors = kMatVecMaxVectors;
  // Equal passes (400 rows of AVX-512: one pass of 25, not 24 + 1).
  const int total = rows / L;
  const int passes = (total + max_vectors - 1) / max_vectors;
  for (int v0 = 0, p = 0; p < passes; ++p) {
    const int vectors = (total - v0) / (passes - p);
    matvec_panel_of(vectors, w + v0 * L, cs, column, value, n, b + v0 * L, y + v0 * L,
                    std::make_index_sequence<static_cast<std::size_t>(kMatVecMaxVectors)>{});
    v0 += vectors;
  }
}

/// b + w · x for one contiguous row of n weights.
inline float matvec_dot(const float* w, const float* x, int n, float b) {
  MatVecNative a0{}, a1{}, a2{}, a3{};
  constexpr int L = kMatVecNativeLanes;
  int j = 0;
  for (; j + 4 * L <= n; j += 4 * L) {
    a0 += matvec_load<MatVecNative>(w + j) * matvec_load<MatVecNative>(x + j);
    a1 += matvec_load<MatVecNative>(w + j + L) * matvec_load<MatVecNative>(x + j + L);
    a2 += matvec_load<MatVecNative>(w + j + 2 * L) * matvec_load<MatVecNative>(x + j + 2 * L);
    a3 += matvec_load<MatVecNative>(w + j + 3 * L) * matvec_load<MatVecNative>(x + j + 3 * L);
  }
  for (; j + L <= n; j += L) a0 += matvec_load<MatVecNative>(w + j) * matvec_load<MatVecNative>(x + j);
  a0 += a1 + a2 + a3;
  float lanes[L];
  matvec_store(lanes, a0);
  float s = 0;
  for (int k = 0; k < L; ++k) s += lanes[k];
  for (; j < n; ++j) s += w[j] * x[j];
  return s + b;
}

inline void matvec_activate(MatVecActivation a, float* y, int n) {
  switch (a) {
    case MatVecActivation::kIdentity: break;
    case MatVecActivation::kReLU:  // written so that NaN stays NaN (a NaN input gives a NaN action)
      for (int i = 0; i < n; ++i) y[i] = y[i] < 0.0f ? 0.0f : y[i];
      break;
    case MatVecActivation::kTanh:
      for (int i = 0; i < n; ++i) y[i] = std::tanh(y[i]);
      break;
  }
}

/// y = f(W x + b) for one layer. x holds `in` values; y receives padded_rows(out)
/// values for kPackedPanels, `out` otherwise; g has room for `in` entries (unused by
/// kRowMajor and one-output layers). x and y must not overlap.
inline void matvec_layer(const MatVecLayer& l, const float* x, float* y, const MatVecGather& g) {
  switch (l.layout) {
    case MatVecLayout::kPackedPanels: {
      const int n = matvec_gather(x, l.in, l.inputs, g);
      const int rows = padded_rows(l.out);
      for (int r0 = 0; r0 < rows; r0 += kPanelRows) {
        const int panel_rows = rows - r0 < kPanelRows ? rows - r0 : kPanelRows;
        matvec_rows(panel_rows, kMatVecPanelVectors, l.w + static_cast<std::ptrdiff_t>(r0) * l.in, panel_rows, g.column,
                    g.value, n, l.b + r0, y + r0);
      }
      matvec_activate(l.activation, y, rows);
      return;
    }
    case MatVecLayout::kRowMajor:
      for (int i = 0; i < l.out; ++i) y[i] = matvec_dot(l.w + static_cast<std::ptrdiff_t>(i) * l.in, x, l.in, l.b[i]);
      break;
    case MatVecLayout::kColumnMajor: {
      if (l.out == 1) {  // one row, contiguous
        y[0] = matvec_dot(l.w, x, l.in, l.b[0]);
        break;
      }
      // Passes of eight vectors, not one pass over all rows: measured on the 400-300
      // actor (AVX-512), 5.7 µs against 6.4 µs. The 300-row layer's columns start off
      // 64-byte boundaries, so most loads split across cache lines either way.
      const int n = matvec_gather(x, l.in, l.inputs, g);
      const int* c = g.column;
      const float* v = g.value;
      const int wide = l.out / kMatVecNativeLanes * kMatVecNativeLanes;
      matvec_rows(wide, kMatVecPanelVectors, l.w, l.ld, c, v, n, l.b, y);
      int r0 = wide;
      switch ((l.out - r0) / 4) {  // 0..3 vectors of four rows (fewer than a native vector)
        case 1:
          matvec_panel<MatVecF4, 1>(l.w + r0, l.ld, c, v, n, l.b + r0, y + r0);
          r0 += 4;
          break;
        case 2:
          matvec_panel<MatVecF4, 2>(l.w + r0, l.ld, c, v, n, l.b + r0, y + r0);
          r0 += 8;
          break;
        case 3:
          matvec_panel<MatVecF4, 3>(l.w + r0, l.ld, c, v, n, l.b + r0, y + r0);
          r0 += 12;
          break;
        default: break;
      }
      for (; r0 < l.out; ++r0) matvec_panel<float, 1>(l.w + r0, l.ld, c, v, n, l.b + r0, y + r0);
      break;
    }
  }
  matvec_activate(l.activation, y, l.out);
}

}  // namespace pggpm::nn::detail
