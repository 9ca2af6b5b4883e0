// SPDX-License-Identifier: MIT
#pragma once
// Allocation-free helpers on the leading m × m lower triangle of a matrix buffer (the
// upper triangle is never read or written): a guarded Cholesky factorisation, the
// rank-one update, the inverse of a factor, the diagonal of (LLᵀ)⁻¹, removing one
// row/column of a factor or of a symmetric matrix. Each is tested against a fresh
// factorisation in tests/gp/test_cholesky.cpp.
//
// They are unblocked on purpose: Eigen's blocked LLT allocates panel workspace for large
// m, and these run inside SparseOnlineGP::add().

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <type_traits>

namespace pggpm::gp::detail {

/// The smallest pivot accepted at position j (0-based) of a factor whose diagonal is at
/// most `diagonal_scale`: 8(j + 1)·ε·diagonal_scale. A smaller pivot marks a dependent
/// column.
template <class Scalar>
Scalar pivot_floor(Eigen::Index j, Scalar diagonal_scale) {
  return Scalar(8) * Scalar(j + 1) * std::numeric_limits<Scalar>::epsilon() * diagonal_scale;
}

/// Left-looking Cholesky of the lower triangle of A (square block), in place: on success
/// the lower triangle holds L with LLᵀ = A. Returns false at the first pivot below
/// pivot_floor(j, diagonal_scale) (A is then partly overwritten).
template <class Block, class Scalar>
bool cholesky_in_place(Block&& A, Scalar diagonal_scale) {
  const Eigen::Index m = A.rows();
  for (Eigen::Index j = 0; j < m; ++j) {
    if (j > 0) A.col(j).tail(m - j).noalias() -= A.block(j, 0, m - j, j) * A.row(j).head(j).transpose();
    const Scalar d = A(j, j);
    if (!(d > pivot_floor(j, diagonal_scale))) return false;
    A(j, j) = std::sqrt(d);
    A.col(j).tail(m - j - 1) /= A(j, j);
  }
  return true;
}

/// L̃L̃ᵀ = LLᵀ + wwᵀ for lower-triangular L, in place (w is overwritten). O(n²).
template <class Block, class W>
void cholesky_rank_one_update(Block&& L, W& w) {
  using Scalar = typename std::decay_t<Block>::Scalar;
  const Eigen::Index n = L.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Scalar lii = L(i, i);
    const Scalar r = std::hypot(lii, w[i]);
    const Scalar c = r / lii, s = w[i] / lii;
    L(i, i) = r;
    const Eigen::Index rest = n - i - 1;
    if (rest == 0) break;
    L.col(i).tail(rest) = (L.col(i).tail(rest) + s * w.tail(rest)) / c;
    w.tail(rest) = c * w.tail(rest) - s * L.col(i).tail(rest);
  }
}

/// The lower triangle of A holds L (LLᵀ = K); replaces it by the lower triangle of
/// K⁻¹ = L⁻ᵀL⁻¹. `scratch` needs m − 1 entries. O(m³).
template <class Block, class Scratch>
void invert_cholesky_in_place(Block&& A, Scratch& scratch) {
  using Scalar = typename std::decay_t<Block>::Scalar;
  const Eigen::Index m = A.rows();
  // M = L⁻¹ in place, columns from the last (each uses the already inverted trailing block).
  for (Eigen::Index j = m - 1; j >= 0; --j) {
    A(j, j) = Scalar(1) / A(j, j);
    const Eigen::Index n = m - j - 1;
    if (n == 0) continue;
    auto t = scratch.head(n);
    t.noalias() = A.block(j + 1, j + 1, n, n).template triangularView<Eigen::Lower>() * A.col(j).tail(n);
    A.col(j).tail(n) = -A(j, j) * t;
  }
  // K⁻¹ = MᵀM: (i, j≤i) = M(i:, i)·M(i:, j); row i is written after every read of it.
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < i; ++j) A(i, j) = A.col(i).tail(m - i).dot(A.col(j).tail(m - i));
    A(i, i) = A.col(i).tail(m - i).squaredNorm();
  }
}

/// out[i] = ((LLᵀ)⁻¹)_ii = ‖L⁻¹e_i‖², one triangular solve per i (O(m³/3), no storage
/// beyond `scratch`, m entries).
template <class Block, class Out, class Scratch>
void cholesky_inverse_diagonal(const Block& L, Out&& out, Scratch& scratch) {
  using Scalar = typename Block::Scalar;
  const Eigen::Index m = L.rows();
  for (Eigen::Index i = 0; i < m; ++i) {
    auto z = scratch.head(m - i);
    z.setZero();
    z[0] = Scalar(1);
    L.block(i, i, m - i, m - i).template triangularView<Eigen::Lower>().solveInPlace(z);
    out[i] = z.squaredNorm();
  }
}

/// Removes index j from the leading m × m lower triangle stored in M (column-major,
/// contiguous columns): the result is the (m − 1) × (m − 1) matrix without row and
/// column j. The entries are moved, not recomputed.
template <class Matrix>
void drop_index_lower(Matrix& M, Eigen::Index m, Eigen::Index j) {
  using Scalar = typename Matrix::Scalar;
  const Eigen::Index after = m - 1 - j;
  for (Eigen::Index col = 0; col < j; ++col)
    if (after > 0) std::memmove(&M(j, col), &M(j + 1, col), static_cast<std::size_t>(after) * sizeof(Scalar));
  for (Eigen::Index col = j; col + 1 < m; ++col)
    std::memmove(&M(col, col), &M(col + 1, col + 1), static_cast<std::size_t>(m - 1 - col) * sizeof(Scalar));
}

/// Removes entry j from the first m entries of a contiguous vector.
template <class Col>
void drop_index(Col&& v, Eigen::Index m, Eigen::Index j) {
  using Scalar = typename std::decay_t<Col>::Scalar;
  if (j + 1 < m) std::memmove(&v[j], &v[j + 1], static_cast<std::size_t>(m - 1 - j) * sizeof(Scalar));
}

/// The lower triangle of M holds L with LLᵀ = A (leading m × m); replaces it by the factor
/// of A without row and column j. The trailing block absorbs L's column j below the
/// diagonal by a rank-one update. `scratch` needs m − j − 1 entries. O((m − j)²).
template <class Matrix, class Scratch>
void cholesky_remove_index(Matrix& M, Eigen::Index m, Eigen::Index j, Scratch& scratch) {
  if (j + 1 < m) {
    auto w = scratch.head(m - j - 1);
    w = M.col(j).segment(j + 1, m - j - 1);
    cholesky_rank_one_update(M.block(j + 1, j + 1, m - j - 1, m - j - 1), w);
  }
  drop_index_lower(M, m, j);
}

/// out = column j of the m × m symmetric matrix whose lower triangle M holds.
template <class Matrix, class Out>
void symmetric_column(const Matrix& M, Eigen::Index m, Eigen::Index j, Out& out) {
  out.head(j) = M.row(j).head(j).transpose();
  out.tail(m - j) = M.col(j).segment(j, m - j);
}

}  // namespace pggpm::gp::detail
