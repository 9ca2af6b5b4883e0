// SPDX-License-Identifier: MIT
#pragma once
// C += alpha · op(A) · op(B) on raw column-major storage with packing buffers allocated
// once, so the products of the forward and backward passes allocate nothing.
//
// Eigen's own `C.noalias() = A * B` heap-allocates its packing buffers for every product
// larger than EIGEN_STACK_ALLOCATION_LIMIT (128 KiB; a 400×300 layer at batch 64 already
// is). Gemm keeps one Eigen blocking object, sized for the largest product it will see,
// and calls Eigen's single-threaded GEMM kernel with it. Products with one row or one
// column go to Eigen's matrix–vector kernels, which need no packing buffers.
//
// This uses Eigen 3.4's internal general_matrix_matrix_product / gemm_blocking_space;
// the static_assert below pins the version.

#include <Eigen/Core>
#include <memory>

#include "pggpm/core/assert.hpp"

static_assert(EIGEN_WORLD_VERSION == 3 && EIGEN_MAJOR_VERSION == 4,
              "pggpm/nn/gemm.hpp calls Eigen 3.4 internals; check them before changing Eigen");

// Note: GCC 12 with -march=native on AVX-512 reports a false -Wmaybe-uninitialized in
// Eigen's float GEMM packing (any float GEMM, not only this one: _mm512_undefined_ps in
// ptranspose). It is located in the intrinsics header, so only a flag
// (-Wno-maybe-uninitialized) or a pragma before the first Eigen include silences it.

namespace pggpm::nn::detail {

template <class Scalar>
class Gemm {
 public:
  using Index = Eigen::Index;

  Gemm() = default;
  /// Room for any product with rows ≤ max_rows, cols ≤ max_cols, depth ≤ max_depth.
  Gemm(Index max_rows, Index max_cols, Index max_depth)
      : max_rows_(max_rows), max_cols_(max_cols), max_depth_(max_depth) {
    if (max_rows > 1 && max_cols > 1 && max_depth > 0) {
      blocking_ = std::make_unique<Blocking>(max_rows, max_cols, max_depth, 1, true);
      blocking_->allocateAll();
    }
  }

  /// C (rows×cols, leading dimension ldc) += alpha · op(A) · op(B), op(X) = X or Xᵀ.
  /// A is stored rows×depth (or depth×rows if trans_a) with leading dimension lda; B
  /// depth×cols (or cols×depth if trans_b) with leading dimension ldb.
  void run(bool trans_a, bool trans_b, Index rows, Index cols, Index depth, const Scalar* a, Index lda, const Scalar* b,
           Index ldb, Scalar* c, Index ldc, Scalar alpha) const {
    PGGPM_ASSERT(rows <= max_rows_ && cols <= max_cols_ && depth <= max_depth_);
    if (rows == 0 || cols == 0 || depth == 0) return;
    if (rows == 1 || cols == 1 || !blocking_) {
      vector_product(trans_a, trans_b, rows, cols, depth, a, lda, b, ldb, c, ldc, alpha);
      return;
    }
    using namespace Eigen;
    if (!trans_a && !trans_b)
      internal::general_matrix_matrix_product<Index, Scalar, ColMajor, false, Scalar, ColMajor, false, ColMajor,
                                              1>::run(rows, cols, depth, a, lda, b, ldb, c, 1, ldc, alpha, *blocking_);
    else if (trans_a && !trans_b)
      internal::general_matrix_matrix_product<Index, Scalar, RowMajor, false, Scalar, ColMajor, false, ColMajor,
                                              1>::run(rows, cols, depth, a, lda, b, ldb, c, 1, ldc, alpha, *blocking_);
    else if (!trans_a && trans_b)
      internal::general_matrix_matrix_product<Index, Scalar, ColMajor, false, Scalar, RowMajor, false, ColMajor,
                                              1>::run(rows, cols, depth, a, lda, b, ldb, c, 1, ldc, alpha, *blocking_);
    else
      internal::general_matrix_matrix_product<Index, Scalar, RowMajor, false, Scalar, RowMajor, false, ColMajor,
                                              1>::run(rows, cols, depth, a, lda, b, ldb, c, 1, ldc, alpha, *blocking_);
  }

 private:
  using Blocking = Eigen::internal::gemm_blocking_space<Eigen::ColMajor, Scalar, Scalar, Eigen::Dynamic, Eigen::Dynamic,
                                                        Eigen::Dynamic, 1, false>;
  using Mat = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using CMap = Eigen::Map<const Mat, 0, Eigen::OuterStride<>>;
  using MMap = Eigen::Map<Mat, 0, Eigen::OuterStride<>>;

  static void vector_product(bool trans_a, bool trans_b, Index rows, Index cols, Index depth, const Scalar* a,
                             Index lda, const Scalar* b, Index ldb, Scalar* c, Index ldc, Scalar alpha) {
    MMap cm(c, rows, cols, Eigen::OuterStride<>(ldc));
    const CMap am(a, trans_a ? depth : rows, trans_a ? rows : depth, Eigen::OuterStride<>(lda));
    const CMap bm(b, trans_b ? cols : depth, trans_b ? depth : cols, Eigen::OuterStride<>(ldb));
    // No scalar factor in these expressions: Eigen evaluates `alpha * A` into a heap
    // temporary on its one-row path. Callers in this library pass alpha = 1.
    PGGPM_ENSURE(alpha == Scalar(1), "Gemm: matrix-vector products take alpha = 1 only");
    if (!trans_a && !trans_b) cm.noalias() += am * bm;
    else if (trans_a && !trans_b) cm.noalias() += am.transpose() * bm;
    else if (!trans_a && trans_b) cm.noalias() += am * bm.transpose();
    else cm.noalias() += am.transpose() * bm.transpose();
  }

  Index max_rows_ = 0, max_cols_ = 0, max_depth_ = 0;
  std::unique_ptr<Blocking> blocking_;
};

}  // namespace pggpm::nn::detail
