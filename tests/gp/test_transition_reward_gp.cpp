// SPDX-License-Identifier: MIT
#include "pggpm/gp/transition_reward_gp.hpp"

#include <gtest/gtest.h>

#include <string>

#include "gp_reference.hpp"

namespace {

using pggpm::gp::ScalingSource;
using pggpm::gp::TransitionRewardGP;
using pggpm::gp::TransitionRewardGPConfig;
using pggpm::gp::TransitionTarget;

struct Batch {
  Eigen::MatrixXd s, a, next;
  Eigen::VectorXd r;
};
// Pendulum-like transitions (closed form, no environment) with the Pendulum-v1 reward.
Batch batch(Eigen::Index n, std::uint64_t seed) {
  const auto d = pggpm::test::pendulum_like(n, seed);
  Batch b{d.X.leftCols(3).transpose(), d.X.rightCols(1).transpose(), d.Y.transpose(), Eigen::VectorXd(n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double th = std::atan2(b.s(1, i), b.s(0, i));
    b.r[i] = -(th * th + 0.1 * b.s(2, i) * b.s(2, i) + 0.001 * b.a(0, i) * b.a(0, i));
  }
  return b;
}

struct Predictions {
  Eigen::MatrixXd mean, var;
  Eigen::VectorXd r, rv;
  explicit Predictions(Eigen::Index n) : mean(3, n), var(3, n), r(n), rv(n) {}
};

template <class Model>
Predictions predict(const Model& m, const Batch& b) {
  Predictions p(b.s.cols());
  m.predict(b.s, b.a, p.mean, p.var, p.r, p.rv);
  return p;
}

TEST(TransitionRewardGP, UnscaledNextStateModelIsTheTwoRawGPs) {
  const Batch train = batch(300, 1), test = batch(50, 2);
  TransitionRewardGPConfig c;
  TransitionRewardGP<3, 1> model(c);
  model.fit(train.s, train.a, train.r, train.next);
  pggpm::gp::SparseOnlineGP<3, 1> tgp(c.transition);
  pggpm::gp::SparseOnlineGP<3, 1, 1> rgp(c.reward);
  for (Eigen::Index i = 0; i < 300; ++i) {
    Eigen::Vector4d x;
    x << train.s.col(i), train.a.col(i);
    ASSERT_FALSE(tgp.add(x, train.next.col(i)).refactorization_failed());
    ASSERT_FALSE(rgp.add(x, Eigen::Matrix<double, 1, 1>(train.r[i])).refactorization_failed());
  }
  const Predictions p = predict(model, test);
  for (Eigen::Index i = 0; i < 50; ++i) {
    Eigen::Vector4d x;
    x << test.s.col(i), test.a.col(i);
    Eigen::Vector3d m;
    Eigen::Matrix<double, 1, 1> r;
    const double v = tgp.predict(x, m);
    const double rv = rgp.predict(x, r);
    EXPECT_EQ(p.mean.col(i), m);
    EXPECT_EQ(p.var.col(i), Eigen::Vector3d::Constant(v));
    EXPECT_EQ(p.r[i], r[0]);
    EXPECT_EQ(p.rv[i], rv);
  }
}

// Input scaling by half-widths h_d is the length-scale l·h_d on raw inputs (scaling.hpp).
TEST(TransitionRewardGP, InputBoundsScalingIsARDOnRawInputs) {
  const Batch train = batch(300, 3), test = batch(40, 4);
  TransitionRewardGPConfig c;
  c.transition.kernel.length_scales = Eigen::VectorXd::Constant(1, 1.5);
  c.transition.novelty_threshold = 1e-4;
  c.input_scaling = ScalingSource::kBounds;
  c.input_low = (Eigen::VectorXd(4) << -1, -1, -8, -2).finished();
  c.input_high = -c.input_low;
  TransitionRewardGP<3, 1> model(c);
  model.fit(train.s, train.a, train.r, train.next);
  auto ard = c.transition;
  ard.kernel.length_scales = 1.5 * c.input_high;
  pggpm::gp::SparseOnlineGP<3, 1> gp(ard);
  for (Eigen::Index i = 0; i < 300; ++i) {
    Eigen::Vector4d x;
    x << train.s.col(i), train.a.col(i);
    ASSERT_FALSE(gp.add(x, train.next.col(i)).refactorization_failed());
  }
  EXPECT_EQ(gp.size(), model.transition().size());
  const Predictions p = predict(model, test);
  for (Eigen::Index i = 0; i < 40; ++i) {
    Eigen::Vector4d x;
    x << test.s.col(i), test.a.col(i);
    Eigen::Vector3d m;
    gp.predict(x, m);
    EXPECT_LT((p.mean.col(i) - m).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(TransitionRewardGP, DeltaTargetsWithStatisticsFrozenAtTheFirstFit) {
  const Batch first = batch(200, 5), second = batch(200, 6), test = batch(30, 7);
  TransitionRewardGPConfig c;
  c.target = TransitionTarget::kDelta;
  c.input_scaling = ScalingSource::kStatistics;
  c.target_scaling = ScalingSource::kStatistics;
  c.transition.kernel.length_scales = Eigen::VectorXd::Constant(1, 2.0);
  TransitionRewardGP<3, 1> model(c);
  EXPECT_FALSE(model.scaling_frozen());
  EXPECT_THROW(model.add(first.s.col(0), first.a.col(0), first.r[0], first.next.col(0)), pggpm::Error);
  ASSERT_EQ(model.fit(first.s, first.a, first.r, first.next), 0);
  ASSERT_TRUE(model.scaling_frozen());
  const Eigen::MatrixXd delta = first.next - first.s;
  for (int d = 0; d < 3; ++d) {
    const double mean = delta.row(d).mean();
    const double sd = std::sqrt((delta.row(d).array() - mean).square().sum() / 199.0);
    EXPECT_NEAR(model.target_scaling().offset()[d], mean, 1e-15);
    EXPECT_NEAR(model.target_scaling().scale()[d], sd, 1e-14);
  }
  const auto frozen = model.target_scaling();
  ASSERT_EQ(model.fit(second.s, second.a, second.r, second.next), 0);
  EXPECT_TRUE(model.target_scaling() == frozen);
  // next = s + offset + scale ∘ GP mean on the scaled input.
  const Predictions p = predict(model, test);
  for (Eigen::Index i = 0; i < 30; ++i) {
    Eigen::Vector4d x;
    x << test.s.col(i), test.a.col(i);
    x = ((x - model.input_scaling().offset()).array() / model.input_scaling().scale().array()).matrix();
    Eigen::Vector3d m;
    const double v = model.transition().predict(x, m);
    const Eigen::Vector3d expected =
        test.s.col(i) + model.target_scaling().offset() + (m.array() * frozen.scale().array()).matrix();
    EXPECT_LT((p.mean.col(i) - expected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((p.var.col(i) - v * frozen.scale().array().square().matrix()).cwiseAbs().maxCoeff(), 1e-15);
  }
  // Δ-state learning beats "nothing changes" (s' = s) on held-out data by 5x or more (θ̇ is
  // the hardest: about 6% of these transitions hit the ±8 velocity clip).
  const Eigen::Vector3d rms = ((p.mean - test.next).array().square().rowwise().mean()).sqrt();
  const Eigen::Vector3d naive = ((test.s - test.next).array().square().rowwise().mean()).sqrt();
  EXPECT_LT((rms.array() / naive.array()).maxCoeff(), 0.2) << rms.transpose() << " vs " << naive.transpose();
}

// Outputs left empty are skipped (the variances are the O(m²) part); the means are the
// same bits whichever outputs are asked for.
TEST(TransitionRewardGP, EmptyOutputsAreSkippedAndMeansUnchanged) {
  const Batch train = batch(200, 5), test = batch(30, 7);
  TransitionRewardGPConfig c;
  c.target = TransitionTarget::kDelta;
  c.input_scaling = ScalingSource::kStatistics;
  c.target_scaling = ScalingSource::kStatistics;
  TransitionRewardGP<3, 1> model(c);
  ASSERT_EQ(model.fit(train.s, train.a, train.r, train.next), 0);
  const Predictions all = predict(model, test);
  Predictions some(30);
  some.var.setConstant(-1);
  model.predict(test.s, test.a, some.mean, some.var.leftCols(0), some.r, some.rv.head(0));
  EXPECT_TRUE(some.mean == all.mean);
  EXPECT_TRUE(some.r == all.r);
  EXPECT_TRUE((some.var.array() == -1).all());  // untouched
  Predictions means_only(30);
  model.predict(test.s, test.a, means_only.mean, means_only.var.leftCols(0), means_only.r.head(0),
                means_only.rv.head(0));
  EXPECT_TRUE(means_only.mean == all.mean);
  // A reward variance without the reward mean, or a partial batch, is refused.
  EXPECT_THROW(model.predict(test.s, test.a, some.mean, some.var, some.r.head(0), some.rv), pggpm::Error);
  EXPECT_THROW(model.predict(test.s, test.a, some.mean, some.var.leftCols(3), some.r, some.rv), pggpm::Error);
}

TEST(TransitionRewardGP, SaveLoadRoundTripsAndRefusesOtherChoices) {
  const Batch train = batch(150, 8), test = batch(20, 9);
  TransitionRewardGPConfig c;
  c.target = TransitionTarget::kDelta;
  c.target_scaling = ScalingSource::kStatistics;
  TransitionRewardGP<3, 1> model(c);
  ASSERT_EQ(model.fit(train.s, train.a, train.r, train.next), 0);
  const std::string rec = model.save();
  TransitionRewardGP<3, 1> back(c);
  back.load(rec);
  EXPECT_EQ(back.save(), rec);
  const Predictions a = predict(model, test), b = predict(back, test);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.r, b.r);
  TransitionRewardGP<3, 1> other;  // next-state targets, no scaling
  EXPECT_THROW(other.load(rec), pggpm::Error);
  EXPECT_THROW(back.load(rec.substr(0, rec.size() - 3)), pggpm::Error);
}

// A transition one GP refuses (here a reward beyond the reward GP's range) changes
// neither GP: both samples are checked before either GP learns.
TEST(TransitionRewardGP, AddRefusedByOnePartLeavesBothUnchanged) {
  const Batch b = batch(3, 10);
  TransitionRewardGP<3, 1> model;
  ASSERT_EQ(model.add(b.s.col(0), b.a.col(0), b.r[0], b.next.col(0)).transition.outcome, pggpm::gp::AddOutcome::kAdded);
  const std::string before = model.save();
  try {
    (void)model.add(b.s.col(1), b.a.col(1), 1e300, b.next.col(1));
    ADD_FAILURE() << "accepted a reward of 1e300";
  } catch (const pggpm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("target[0] = 1e+300"), std::string::npos) << e.what();
  }
  EXPECT_EQ(model.transition().stats().updates, 1u);
  EXPECT_EQ(model.reward().stats().updates, 1u);
  EXPECT_EQ(model.save(), before);
}

TEST(Scaling, BoundsMapToUnitBoxAndRejectEmptyRanges) {
  const auto s = pggpm::gp::AffineScaling<2>::from_bounds(Eigen::Vector2d(-8, 0), Eigen::Vector2d(8, 4));
  Eigen::Vector2d z, x;
  s.to_scaled(Eigen::Vector2d(8, 0), z);
  EXPECT_EQ(z, Eigen::Vector2d(1, -1));
  s.from_scaled(z, x);
  EXPECT_EQ(x, Eigen::Vector2d(8, 0));
  EXPECT_THROW(pggpm::gp::AffineScaling<2>::from_bounds(Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0)), pggpm::Error);
}

}  // namespace
