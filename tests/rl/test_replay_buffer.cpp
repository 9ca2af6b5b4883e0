// SPDX-License-Identifier: MIT
#include "pggpm/rl/replay_buffer.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace pggpm::rl {
namespace {

void fill(ReplayBuffer<float>& rb, int from, int count) {
  for (int k = from; k < from + count; ++k) {
    const double kd = k;
    Eigen::Vector2d s(kd, -kd), s2(kd + 0.5, 0.0);
    Eigen::Matrix<double, 1, 1> a(k * 0.1);
    rb.add(s, a, -k, s2, k % 4 == 0);
  }
}

TEST(ReplayBuffer, RingOverwritesOldest) {
  ReplayBuffer<float> rb(2, 1, 5);
  fill(rb, 0, 3);
  EXPECT_EQ(rb.size(), 3);
  EXPECT_EQ(rb.observation(0)[0], 0.0f);
  fill(rb, 3, 4);  // 7 added, capacity 5: keeps 2..6
  EXPECT_EQ(rb.size(), 5);
  EXPECT_EQ(rb.added(), 7u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(rb.observation(i)[0], static_cast<float>(i + 2));
    EXPECT_EQ(rb.reward(i), -static_cast<float>(i + 2));
    EXPECT_EQ(rb.next_observation(i)[0], static_cast<float>(i + 2) + 0.5f);
    EXPECT_EQ(rb.terminated(i), (i + 2) % 4 == 0);
  }
}

TEST(ReplayBuffer, SamplesAreStoredTransitionsUniformly) {
  ReplayBuffer<float> rb(2, 1, 10);
  fill(rb, 0, 10);
  Pcg64 rng(1);
  ReplayBatch<float> batch(2, 1, 50);
  std::vector<int> counts(10, 0);
  const int rounds = 2000;
  for (int r = 0; r < rounds; ++r) {
    rb.sample(rng, batch);
    for (int j = 0; j < batch.size(); ++j) {
      const int k = static_cast<int>(batch.observations(0, j));
      ASSERT_GE(k, 0);
      ASSERT_LT(k, 10);
      // Every field of one column comes from the same transition.
      ASSERT_EQ(batch.observations(1, j), -static_cast<float>(k));
      ASSERT_EQ(batch.actions(0, j), static_cast<float>(k * 0.1));
      ASSERT_EQ(batch.rewards[j], -static_cast<float>(k));
      ASSERT_EQ(batch.next_observations(0, j), k + 0.5f);
      ASSERT_EQ(batch.terminated[j], k % 4 == 0 ? 1.0f : 0.0f);
      ++counts[k];
    }
  }
  // Chi-square with 9 degrees of freedom; 27.9 is the 99.9% quantile.
  const double expected = rounds * 50 / 10.0;
  double chi2 = 0;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 27.9);
}

TEST(ReplayBuffer, MixedSamplingTakesTheRequestedShare) {
  ReplayBuffer<float> real(2, 1, 10), imaginary(2, 1, 10);
  fill(real, 0, 10);
  fill(imaginary, 100, 10);
  Pcg64 rng(2);
  ReplayBatch<float> batch(2, 1, 8);
  sample_mixed(real, &imaginary, 0.25, rng, batch);
  for (int j = 0; j < 6; ++j) EXPECT_LT(batch.observations(0, j), 100.0f);
  for (int j = 6; j < 8; ++j) EXPECT_GE(batch.observations(0, j), 100.0f);
  sample_mixed<float>(real, nullptr, 0.5, rng, batch);
  for (int j = 0; j < 8; ++j) EXPECT_LT(batch.observations(0, j), 100.0f);
  ReplayBuffer<float> empty(2, 1, 3);
  sample_mixed(real, &empty, 1.0, rng, batch);
  for (int j = 0; j < 8; ++j) EXPECT_LT(batch.observations(0, j), 100.0f);
  EXPECT_THROW(sample_mixed(real, &imaginary, 1.5, rng, batch), Error);
}

TEST(ReplayBuffer, SameSeedSameSamples) {
  ReplayBuffer<float> rb(2, 1, 10);
  fill(rb, 0, 10);
  Pcg64 a(5), b(5);
  ReplayBatch<float> x(2, 1, 16), y(2, 1, 16);
  rb.sample(a, x);
  rb.sample(b, y);
  EXPECT_EQ(x.observations, y.observations);
}

TEST(ReplayBuffer, SaveLoadRoundTripsBitForBit) {
  ReplayBuffer<float> rb(2, 1, 5);
  fill(rb, 0, 7);
  const std::string saved = rb.save();
  ReplayBuffer<float> other(2, 1, 5);
  other.load(saved);
  EXPECT_EQ(other.save(), saved);
  Pcg64 a(3), b(3);
  ReplayBatch<float> x(2, 1, 20), y(2, 1, 20);
  rb.sample(a, x);
  other.sample(b, y);
  EXPECT_EQ(std::memcmp(x.observations.data(), y.observations.data(), 40 * sizeof(float)), 0);
  // Continues the ring at the same place.
  fill(rb, 7, 1);
  fill(other, 7, 1);
  EXPECT_EQ(rb.save(), other.save());
  ReplayBuffer<float> wrong(2, 1, 6);
  EXPECT_THROW(wrong.load(saved), Error);
  std::string corrupt = saved;
  corrupt[40] ^= 1;
  EXPECT_THROW(other.load(corrupt), Error);
}

TEST(ReplayBuffer, RejectsBadInput) {
  EXPECT_THROW(ReplayBuffer<float>(2, 1, 0), Error);
  ReplayBuffer<float> rb(2, 1, 5);
  ReplayBatch<float> batch(2, 1, 4);
  Pcg64 rng(1);
  EXPECT_THROW(rb.sample(rng, batch), Error);  // empty
  Eigen::Vector2d s(0, std::nan(""));
  Eigen::Matrix<double, 1, 1> a(0);
  EXPECT_THROW(rb.add(s, a, 0, s, false), Error);
  EXPECT_THROW(rb.add(Eigen::Vector3d::Zero(), a, 0, Eigen::Vector2d::Zero(), false), Error);
  fill(rb, 0, 1);
  ReplayBatch<float> wrong(3, 1, 4);
  EXPECT_THROW(rb.sample(rng, wrong), Error);
}

}  // namespace
}  // namespace pggpm::rl
