// SPDX-License-Identifier: MIT
// The GP loaders check every stored value against the bound the model keeps when it is
// built and updated: a record mutated at any field to the largest finite value or to a
// bound either is refused (pggpm::Error) or loads a model that predicts finite values,
// saves a record that loads again, and keeps both after one more add()
// (tests/support/record_mutation.hpp; the fuzz targets check the same property).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "expect_error.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/gp/sparse_online_gp.hpp"
#include "pggpm/gp/sparse_online_gp_io.hpp"
#include "pggpm/gp/transition_reward_gp.hpp"
#include "record_mutation.hpp"

namespace {

using pggpm::gp::BudgetPolicy;
using pggpm::gp::SparseOnlineGPConfig;
using pggpm::gp::UpdateMode;
using GP = pggpm::gp::SparseOnlineGP<3, 1>;

SparseOnlineGPConfig small_config(UpdateMode mode, BudgetPolicy full) {
  SparseOnlineGPConfig c;
  c.budget = 6;
  c.mode = mode;
  c.budget_full = full;
  c.drift_check_interval = 5;
  return c;
}

GP trained(const SparseOnlineGPConfig& c) {
  GP g(c);
  Eigen::Vector3d f0(0.1, -0.2, 0.3);
  g.set_prior_mean(f0);
  pggpm::Pcg64 rng(pggpm::SeedSequence(3, {}));
  for (int i = 0; i < 12; ++i) {
    Eigen::Vector4d x;
    for (int k = 0; k < 4; ++k) x[k] = rng.uniform(-3.0, 3.0);
    if (g.add(x, x.head<3>() * 0.5).refactorization_failed()) ADD_FAILURE() << "refactorisation failed";
  }
  return g;
}

struct Tally {
  int accepted = 0, refused = 0, failed = 0;
  std::string first_failure;
};

template <class Model, class Load, class Check>
void try_record(Tally& t, const std::string& rec, Model fresh, Load&& load, Check&& check) {
  try {
    load(fresh, rec);
  } catch (const pggpm::Error&) {
    ++t.refused;
    return;
  }
  ++t.accepted;
  const std::string why = check(fresh);
  if (!why.empty() && t.failed++ == 0) t.first_failure = why;
}

const auto gp_save = [](const GP& g) { return pggpm::gp::save(g); };
const auto gp_load = [](GP& g, const std::string& rec) { pggpm::gp::load(g, rec); };

class GPRecordBounds : public ::testing::TestWithParam<std::pair<UpdateMode, BudgetPolicy>> {};

TEST_P(GPRecordBounds, EveryAcceptedMutationPredictsFiniteAndSavesALoadableRecord) {
  const SparseOnlineGPConfig c = small_config(GetParam().first, GetParam().second);
  const GP g = trained(c);
  ASSERT_EQ(g.size(), c.budget);
  const std::string good = pggpm::gp::save(g);
  Tally t;
  pggpm::test::for_each_mutation(good, [&](const std::string& rec) {
    try_record(t, rec, GP(c), gp_load, [](GP& m) { return pggpm::test::gp_property_failure(m, gp_save, gp_load); });
  });
  std::printf("%d mutated records: %d refused, %d accepted, %d of those failed\n", t.accepted + t.refused, t.refused,
              t.accepted, t.failed);
  EXPECT_EQ(t.failed, 0) << t.failed << " of " << t.accepted << " accepted records; the first: " << t.first_failure;
  // Mutations of data fields (the basis points, most of the mean) are accepted.
  EXPECT_GT(t.accepted, 100);
  EXPECT_GT(t.refused, 100);
}

INSTANTIATE_TEST_SUITE_P(Modes, GPRecordBounds,
                         ::testing::Values(std::make_pair(UpdateMode::kCholesky, BudgetPolicy::kStop),
                                           std::make_pair(UpdateMode::kCholesky, BudgetPolicy::kReplace),
                                           std::make_pair(UpdateMode::kRecursiveInverse, BudgetPolicy::kReplace)));

// Offsets in the record of trained(): header 24; dimensions 3 × 8, scalar width 1, α 8,
// one length-scale (8 + 8 + 1 + 8), σn², jitter, ν (3 × 8); budget 8, three policies and
// a flag 4, drift interval and tolerance 16, m 8; then the drift-check counter.
constexpr std::size_t kCounterAt = 24 + 24 + 1 + 8 + 25 + 24 + 8 + 4 + 16 + 8;
// Counter, jitter, 8 statistics, the prior mean (17 + 3 × 8), the basis (17 + 6 × 4 × 8),
// then the posterior mean's header.
constexpr std::size_t kMeanAt = kCounterAt + 8 + 8 + 64 + 17 + 24 + 17 + 6 * 32 + 17;

template <class T>
std::string with_value(const std::string& good, std::size_t at, T value) {
  std::string rec = good;
  std::memcpy(&rec[at], &value, sizeof(T));
  return pggpm::test::resealed(rec);
}

TEST(GPRecordBounds, RefusesADriftCounterAtOrBeyondItsInterval) {
  const SparseOnlineGPConfig c = small_config(UpdateMode::kCholesky, BudgetPolicy::kStop);
  const GP g = trained(c);
  const std::string good = pggpm::gp::save(g);
  std::int64_t stored;
  std::memcpy(&stored, &good[kCounterAt], 8);
  ASSERT_EQ(stored, 12 % 5) << "record layout changed";
  GP back(c);
  // The largest value add() leaves (interval − 1) loads; the interval and INT64_MAX (whose
  // increment overflowed) are refused.
  pggpm::gp::load(back, with_value<std::int64_t>(good, kCounterAt, 4));
  EXPECT_TRUE(pggpm::test::gp_property_failure(back, gp_save, gp_load).empty());
  pggpm::test::expect_error([&] { pggpm::gp::load(back, with_value<std::int64_t>(good, kCounterAt, 5)); },
                            {"drift-check counter 5 outside [0, 5)"});
  pggpm::test::expect_error(
      [&] { pggpm::gp::load(back, with_value(good, kCounterAt, std::numeric_limits<std::int64_t>::max())); },
      {"drift-check counter"});
}

TEST(GPRecordBounds, RefusesAPosteriorMeanBeyondTheTargetBound) {
  const SparseOnlineGPConfig c = small_config(UpdateMode::kCholesky, BudgetPolicy::kStop);
  const GP g = trained(c);
  const std::string good = pggpm::gp::save(g);
  double stored;
  std::memcpy(&stored, &good[kMeanAt], 8);
  ASSERT_EQ(stored, g.posterior_mean()(0, 0) - 0.1) << "record layout changed";
  GP back(c);
  pggpm::test::expect_error([&] { pggpm::gp::load(back, with_value(good, kMeanAt, 2.2e307)); },
                            {"posterior mean holds 2.2e+307"});
  // At the bound (what add() accepts as a target) it loads and stays usable.
  pggpm::gp::load(back, with_value(good, kMeanAt, GP::max_target_magnitude()));
  EXPECT_EQ(pggpm::test::gp_property_failure(back, gp_save, gp_load), "");
}

// A TransitionRewardGP record: the scalings and both nested GP records, mutated field by
// field (a nested record is re-sealed, then the outer one).
TEST(TransitionRewardGPRecordBounds, EveryAcceptedMutationPredictsFiniteAndSavesALoadableRecord) {
  using Model = pggpm::gp::TransitionRewardGP<3, 1>;
  pggpm::gp::TransitionRewardGPConfig c;
  c.transition = small_config(UpdateMode::kCholesky, BudgetPolicy::kReplace);
  c.reward = small_config(UpdateMode::kCholesky, BudgetPolicy::kStop);
  c.target = pggpm::gp::TransitionTarget::kDelta;
  c.target_scaling = pggpm::gp::ScalingSource::kStatistics;
  c.input_scaling = pggpm::gp::ScalingSource::kStatistics;
  Model model(c);
  const pggpm::test::RandomTransitions data = pggpm::test::random_transitions(5, 10);
  const auto &s = data.s, &next = data.next;
  const auto& a = data.a;
  const Eigen::VectorXd& r = data.r;
  ASSERT_EQ(model.fit(s, a, r, next), 0);
  const std::string good = model.save();
  const auto probe = [&](const Model& m) {
    Model::StateBatch mean(3, 3), var(3, 3);
    Eigen::VectorXd rm(3), rv(3);
    Model::StateBatch ps(3, 3);
    Model::ActionBatch pa(1, 3);
    ps << s.col(0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(1e3);
    pa << a(0, 0), 0.0, 1e3;
    m.predict(ps, pa, mean, var, rm, rv);
    return mean.allFinite() && var.allFinite() && rm.allFinite() && rv.allFinite();
  };
  const auto save_load = [&](const Model& m) {
    Model back(c);
    back.load(m.save());
  };
  const auto add = [&](Model& m) { (void)m.add(s.col(1), a.col(1), r[1] + 1, next.col(1)); };
  const auto check = [&](Model& m) { return pggpm::test::model_property_failure(m, probe, save_load, add); };
  const auto load = [](Model& m, const std::string& rec) { m.load(rec); };
  Tally t;
  // The outer fields (choices, flag, scalings) come before the first nested record.
  const std::size_t scalings_end = good.find("PGGPM", 24) - 8;  // the nested record's length field
  ASSERT_NE(good.find("PGGPM", 24), std::string::npos);
  pggpm::test::for_each_mutation(
      good, [&](const std::string& rec) { try_record(t, rec, Model(c), load, check); }, 24, scalings_end);
  // Each nested GP record: mutated, re-sealed, and the outer record re-sealed around it.
  for (std::size_t start = scalings_end; start + 8 < good.size() - 8;) {
    std::uint64_t size;
    std::memcpy(&size, &good[start], 8);
    const std::size_t at = start + 8;
    const std::string inner = good.substr(at, size);
    pggpm::test::for_each_mutation(inner, [&](const std::string& mutated) {
      std::string rec = good;
      rec.replace(at, size, mutated);
      try_record(t, pggpm::test::resealed(rec), Model(c), load, check);
    });
    start = at + size;
  }
  std::printf("%d mutated records: %d refused, %d accepted, %d of those failed\n", t.accepted + t.refused, t.refused,
              t.accepted, t.failed);
  EXPECT_EQ(t.failed, 0) << t.failed << " of " << t.accepted << " accepted records; the first: " << t.first_failure;
  EXPECT_GT(t.accepted, 100);
  EXPECT_GT(t.refused, 100);
}

TEST(Scaling, RefusesBoundsAndRecordsBeyondItsMagnitude) {
  using S = pggpm::gp::AffineScaling<1>;
  const double max = std::numeric_limits<double>::max();
  // [-max, max] made an infinite scale, which the loader then refused.
  pggpm::test::expect_error(
      [&] { S::from_bounds(Eigen::VectorXd::Constant(1, -max), Eigen::VectorXd::Constant(1, max)); },
      {"a scaling holds |offset| <="});
  pggpm::test::expect_error(
      [&] { S::from_bounds(Eigen::VectorXd::Constant(1, 0.0), Eigen::VectorXd::Constant(1, 1e-300)); },
      {"a scaling holds |offset| <="});
  const double b = S::max_magnitude();
  EXPECT_EQ(S::from_bounds(Eigen::VectorXd::Constant(1, -b), Eigen::VectorXd::Constant(1, b)).scale()[0], b);
}

}  // namespace
