// SPDX-License-Identifier: MIT
// gp/detail/cholesky.hpp: each helper against a fresh factorisation (Eigen's LLT) of the
// matrix it should represent afterwards.
#include "pggpm/gp/detail/cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "pggpm/core/rng.hpp"

namespace {

using pggpm::gp::detail::cholesky_in_place;
using pggpm::gp::detail::cholesky_inverse_diagonal;
using pggpm::gp::detail::cholesky_rank_one_update;
using pggpm::gp::detail::cholesky_remove_index;
using pggpm::gp::detail::drop_index;
using pggpm::gp::detail::drop_index_lower;
using pggpm::gp::detail::invert_cholesky_in_place;
using pggpm::gp::detail::symmetric_column;

// A symmetric positive definite n × n matrix with condition number about 1e4.
Eigen::MatrixXd spd(Eigen::Index n, std::uint64_t seed) {
  pggpm::Pcg64 rng(seed);
  Eigen::MatrixXd B(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) B(i, j) = rng.normal();
  Eigen::MatrixXd A = B * B.transpose() / double(n);
  A.diagonal().array() += 1e-3;
  return A;
}

// Lower triangle of `buffer` (larger than n × n, upper triangle poisoned) from A.
Eigen::MatrixXd lower_buffer(const Eigen::MatrixXd& A, Eigen::Index cap) {
  Eigen::MatrixXd buffer = Eigen::MatrixXd::Constant(cap, cap, std::numeric_limits<double>::quiet_NaN());
  for (Eigen::Index j = 0; j < A.cols(); ++j) buffer.col(j).segment(j, A.rows() - j) = A.col(j).tail(A.rows() - j);
  return buffer;
}

Eigen::MatrixXd fresh_factor(const Eigen::MatrixXd& A) { return Eigen::LLT<Eigen::MatrixXd>(A).matrixL(); }

double rel_lower_diff(const Eigen::MatrixXd& buffer, const Eigen::MatrixXd& L) {
  const Eigen::Index n = L.rows();
  const Eigen::MatrixXd got = buffer.topLeftCorner(n, n).triangularView<Eigen::Lower>();
  const Eigen::MatrixXd want = L.triangularView<Eigen::Lower>();
  return (got - want).cwiseAbs().maxCoeff() / want.cwiseAbs().maxCoeff();
}

TEST(Cholesky, InPlaceFactorMatchesAFreshLLT) {
  const Eigen::MatrixXd A = spd(40, 1);
  Eigen::MatrixXd buffer = lower_buffer(A, 45);
  ASSERT_TRUE(cholesky_in_place(buffer.topLeftCorner(40, 40), A.diagonal().maxCoeff()));
  EXPECT_LT(rel_lower_diff(buffer, fresh_factor(A)), 1e-12);
  EXPECT_TRUE(std::isnan(buffer(0, 1)));  // the upper triangle is never touched
}

TEST(Cholesky, InPlaceFactorRefusesASingularMatrix) {
  Eigen::MatrixXd A = spd(10, 2);
  A.row(7) = A.row(3);
  A.col(7) = A.col(3);  // rows 3 and 7 equal: rank 9
  Eigen::MatrixXd buffer = lower_buffer(A, 10);
  EXPECT_FALSE(cholesky_in_place(buffer.topLeftCorner(10, 10), A.diagonal().maxCoeff()));
}

TEST(Cholesky, RankOneUpdateMatchesTheFactorOfTheUpdatedMatrix) {
  const Eigen::MatrixXd A = spd(30, 3);
  pggpm::Pcg64 rng(4);
  Eigen::VectorXd w(30);
  for (Eigen::Index i = 0; i < 30; ++i) w[i] = rng.normal();
  Eigen::MatrixXd L = fresh_factor(A);
  Eigen::VectorXd scratch = w;
  cholesky_rank_one_update(L.block(0, 0, 30, 30), scratch);
  EXPECT_LT(rel_lower_diff(L, fresh_factor(A + w * w.transpose())), 1e-12);
}

TEST(Cholesky, RemovingAnIndexMatchesTheFactorWithoutItsRowAndColumn) {
  const Eigen::Index n = 25;
  const Eigen::MatrixXd A = spd(n, 5);
  for (Eigen::Index j : {Eigen::Index(0), Eigen::Index(11), n - 1}) {
    Eigen::MatrixXd buffer = lower_buffer(fresh_factor(A), n + 1);
    Eigen::VectorXd scratch(n);
    cholesky_remove_index(buffer, n, j, scratch);
    Eigen::MatrixXd reduced(n - 1, n - 1);
    for (Eigen::Index a = 0, ra = 0; a < n; ++a) {
      if (a == j) continue;
      for (Eigen::Index b = 0, rb = 0; b < n; ++b) {
        if (b == j) continue;
        reduced(ra, rb++) = A(a, b);
      }
      ++ra;
    }
    EXPECT_LT(rel_lower_diff(buffer, fresh_factor(reduced)), 1e-12) << "index " << j;
  }
}

TEST(Cholesky, InverseOfAFactorIsTheInverseMatrix) {
  const Eigen::MatrixXd A = spd(30, 6);
  Eigen::MatrixXd buffer = lower_buffer(fresh_factor(A), 32);
  Eigen::VectorXd scratch(30);
  invert_cholesky_in_place(buffer.topLeftCorner(30, 30), scratch);
  const Eigen::MatrixXd inv = Eigen::LLT<Eigen::MatrixXd>(A).solve(Eigen::MatrixXd::Identity(30, 30));
  EXPECT_LT(rel_lower_diff(buffer, inv), 1e-10);
}

TEST(Cholesky, InverseDiagonalIsTheDiagonalOfTheInverse) {
  const Eigen::MatrixXd A = spd(30, 7);
  const Eigen::MatrixXd L = fresh_factor(A);
  Eigen::VectorXd diagonal(30), scratch(30);
  cholesky_inverse_diagonal(L, diagonal, scratch);
  const Eigen::VectorXd want = Eigen::LLT<Eigen::MatrixXd>(A).solve(Eigen::MatrixXd::Identity(30, 30)).diagonal();
  EXPECT_LT((diagonal - want).cwiseAbs().maxCoeff() / want.cwiseAbs().maxCoeff(), 1e-10);
}

TEST(Cholesky, DropIndexAndSymmetricColumnMoveEntriesExactly) {
  const Eigen::MatrixXd A = spd(8, 8);
  Eigen::MatrixXd buffer = lower_buffer(A, 9);
  Eigen::VectorXd column(8);
  symmetric_column(buffer, 8, 5, column);
  EXPECT_EQ(column, A.col(5));
  drop_index_lower(buffer, 8, 5);
  for (Eigen::Index a = 0; a < 7; ++a)
    for (Eigen::Index b = 0; b <= a; ++b) EXPECT_EQ(buffer(a, b), A(a < 5 ? a : a + 1, b < 5 ? b : b + 1));
  Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(8, 0, 7);
  drop_index(v, 8, 2);
  EXPECT_EQ(v.head(7), (Eigen::VectorXd(7) << 0, 1, 3, 4, 5, 6, 7).finished());
}

}  // namespace
