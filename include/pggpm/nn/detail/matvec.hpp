#pragma once
// Single-vector dense layers, y = f(W x + b), in float: the kernel behind
// nn::FrozenPolicy::act and rl::DDPG<float>::act.
//
// One observation through a 400-300 actor is a chain of matrix–vector products over
// ~486 KB of weights: about two flops per weight loaded, so the time is the time to
// stream the weights out of L2 once. The kernel is written for that:
//   * the product is a sequence of axpys, y += W(:, j) x_j, over a panel of up to
//     kPanelRows = 128 rows held in eight 16-wide accumulators (registers), so every
//     weight is loaded once, by a vector load, and never any partial sum;
//   * the accumulators start at the bias and the activation runs on the finished rows
//     while they are still in L1: no temporaries, no second pass over memory;
//   * a narrow panel (fewer than eight vectors) splits its columns over several sets
//     of accumulators so the FMA latency chain does not bind;
//   * a layer with one output (the usual action layer) is one dot product.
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

namespace pggpm::nn::detail {

#if defined(__GNUC__) || defined(__clang__)
#define PGGPM_MATVEC_VECTOR_EXTENSIONS 1
typedef float MatVecF16 __attribute__((vector_size(64)));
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
typedef MatVecArray<16> MatVecF16;
typedef MatVecArray<4> MatVecF4;
#endif

inline constexpr int kMatVecLanes = 16;                      ///< rows per wide vector
inline constexpr int kMatVecPanelVectors = 8;                ///< wide vectors per full panel
inline constexpr int kPanelRows = kMatVecLanes * kMatVecPanelVectors;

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

/// One layer as the kernel sees it.
struct MatVecLayer {
  const float* w = nullptr;
  const float* b = nullptr;
  int in = 0, out = 0;
  std::ptrdiff_t ld = 0;  ///< column stride, kColumnMajor only
  MatVecLayout layout = MatVecLayout::kPackedPanels;
  MatVecActivation activation = MatVecActivation::kIdentity;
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

/// y[0, P L) = b + Σ_j W(:, j) x_j for one panel of P vectors of L = sizeof(V)/4 rows,
/// column j at w + j cs. The columns are spread over U accumulator sets (U P ≥ 8
/// independent chains), added together at the end.
template <class V, int P>
inline void matvec_panel(const float* w, std::ptrdiff_t cs, const float* x, int in, const float* b, float* y) {
  constexpr int L = static_cast<int>(sizeof(V) / sizeof(float));
  constexpr int U = (kMatVecPanelVectors + P - 1) / P;
  V acc[U][P];
  for (int k = 0; k < P; ++k) acc[0][k] = matvec_load<V>(b + k * L);
  for (int u = 1; u < U; ++u)
    for (int k = 0; k < P; ++k) acc[u][k] = V{};
  int j = 0;
  for (; j + U <= in; j += U) {
    for (int u = 0; u < U; ++u) {
      const float xj = x[j + u];
      const float* col = w + (j + u) * cs;
      for (int k = 0; k < P; ++k) acc[u][k] += matvec_load<V>(col + k * L) * xj;
    }
  }
  for (; j < in; ++j) {
    const float xj = x[j];
    const float* col = w + j * cs;
    for (int k = 0; k < P; ++k) acc[0][k] += matvec_load<V>(col + k * L) * xj;
  }
  for (int u = 1; u < U; ++u)
    for (int k = 0; k < P; ++k) acc[0][k] += acc[u][k];
  for (int k = 0; k < P; ++k) matvec_store(y + k * L, acc[0][k]);
}

/// A panel of `vectors` (1..8) wide vectors.
inline void matvec_wide_panel(int vectors, const float* w, std::ptrdiff_t cs, const float* x, int in, const float* b,
                              float* y) {
  switch (vectors) {
    case 1: matvec_panel<MatVecF16, 1>(w, cs, x, in, b, y); break;
    case 2: matvec_panel<MatVecF16, 2>(w, cs, x, in, b, y); break;
    case 3: matvec_panel<MatVecF16, 3>(w, cs, x, in, b, y); break;
    case 4: matvec_panel<MatVecF16, 4>(w, cs, x, in, b, y); break;
    case 5: matvec_panel<MatVecF16, 5>(w, cs, x, in, b, y); break;
    case 6: matvec_panel<MatVecF16, 6>(w, cs, x, in, b, y); break;
    case 7: matvec_panel<MatVecF16, 7>(w, cs, x, in, b, y); break;
    default: matvec_panel<MatVecF16, 8>(w, cs, x, in, b, y); break;
  }
}

/// b + w · x for one contiguous row of n weights.
inline float matvec_dot(const float* w, const float* x, int n, float b) {
  MatVecF16 a0{}, a1{}, a2{}, a3{};
  constexpr int L = static_cast<int>(sizeof(MatVecF16) / sizeof(float));
  int j = 0;
  for (; j + 4 * L <= n; j += 4 * L) {
    a0 += matvec_load<MatVecF16>(w + j) * matvec_load<MatVecF16>(x + j);
    a1 += matvec_load<MatVecF16>(w + j + L) * matvec_load<MatVecF16>(x + j + L);
    a2 += matvec_load<MatVecF16>(w + j + 2 * L) * matvec_load<MatVecF16>(x + j + 2 * L);
    a3 += matvec_load<MatVecF16>(w + j + 3 * L) * matvec_load<MatVecF16>(x + j + 3 * L);
  }
  for (; j + L <= n; j += L) a0 += matvec_load<MatVecF16>(w + j) * matvec_load<MatVecF16>(x + j);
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
    case MatVecActivation::kReLU:
      for (int i = 0; i < n; ++i) y[i] = y[i] > 0.0f ? y[i] : 0.0f;
      break;
    case MatVecActivation::kTanh:
      for (int i = 0; i < n; ++i) y[i] = std::tanh(y[i]);
      break;
  }
}

/// y = f(W x + b) for one layer. x holds `in` values; y receives padded_rows(out)
/// values for kPackedPanels, `out` otherwise. x and y must not overlap.
inline void matvec_layer(const MatVecLayer& l, const float* x, float* y) {
  switch (l.layout) {
    case MatVecLayout::kPackedPanels: {
      const int rows = padded_rows(l.out);
      for (int r0 = 0; r0 < rows; r0 += kPanelRows) {
        const int panel_rows = rows - r0 < kPanelRows ? rows - r0 : kPanelRows;
        matvec_wide_panel(panel_rows / kMatVecLanes, l.w + static_cast<std::ptrdiff_t>(r0) * l.in, panel_rows, x,
                          l.in, l.b + r0, y + r0);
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
      const int wide = l.out / kMatVecLanes * kMatVecLanes;
      for (int r0 = 0; r0 < wide; r0 += kPanelRows) {
        const int panel_rows = wide - r0 < kPanelRows ? wide - r0 : kPanelRows;
        matvec_wide_panel(panel_rows / kMatVecLanes, l.w + r0, l.ld, x, l.in, l.b + r0, y + r0);
      }
      int r0 = wide;
      switch ((l.out - r0) / 4) {  // 0..3 vectors of four rows
        case 1: matvec_panel<MatVecF4, 1>(l.w + r0, l.ld, x, l.in, l.b + r0, y + r0); r0 += 4; break;
        case 2: matvec_panel<MatVecF4, 2>(l.w + r0, l.ld, x, l.in, l.b + r0, y + r0); r0 += 8; break;
        case 3: matvec_panel<MatVecF4, 3>(l.w + r0, l.ld, x, l.in, l.b + r0, y + r0); r0 += 12; break;
        default: break;
      }
      for (; r0 < l.out; ++r0) matvec_panel<float, 1>(l.w + r0, l.ld, x, l.in, l.b + r0, y + r0);
      break;
    }
  }
  matvec_activate(l.activation, y, l.out);
}

}  // namespace pggpm::nn::detail
