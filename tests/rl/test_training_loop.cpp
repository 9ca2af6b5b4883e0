#include "pggpm/rl/training_loop.hpp"

#include <gtest/gtest.h>

#include "pggpm/envs/pendulum.hpp"

namespace pggpm::rl {
namespace {

using Loop = TrainingLoop<envs::Pendulum>;

DDPGConfig tiny_agent() {
  DDPGConfig c;
  c.actor_hidden = {16};
  c.critic_hidden = {16};
  c.batch_size = 16;
  return c;
}
TrainingConfig quick(int warmup = 50) {
  TrainingConfig t;
  t.warmup_steps = warmup;
  t.eval_episodes = 2;
  t.replay_capacity = 5000;
  return t;
}

TEST(TrainingLoop, EpisodeBookkeeping) {
  Loop loop(envs::Pendulum(), envs::Pendulum(), tiny_agent(), quick(250), 1);
  const EpisodeRecord r1 = loop.run_episode();
  EXPECT_EQ(r1.episode, 1u);
  EXPECT_EQ(r1.env_steps, 200u);  // truncated at the time limit
  EXPECT_EQ(r1.updates, 0u);      // still warming up
  EXPECT_TRUE(std::isnan(r1.critic_loss));
  EXPECT_EQ(loop.replay().size(), 200);
  double total = 0;
  for (Eigen::Index i = 0; i < loop.replay().size(); ++i) {
    EXPECT_FALSE(loop.replay().terminated(i)) << "truncation must not be stored as termination";
    EXPECT_LE(std::abs(loop.replay().action(i)[0]), 2.0f);
    total += loop.replay().reward(i);
  }
  EXPECT_NEAR(total, r1.train_return, 1e-3 * std::abs(r1.train_return));
  const EpisodeRecord r2 = loop.run_episode();
  EXPECT_EQ(r2.env_steps, 400u);
  EXPECT_EQ(r2.updates, 150u);  // updates from step 251 on
  EXPECT_TRUE(std::isfinite(r2.critic_loss) && std::isfinite(r2.actor_loss));
  EXPECT_EQ(r2.evaluation.returns.size(), 2u);
}

TEST(TrainingLoop, EvaluationIsDeterministicAndUsesFixedStarts) {
  Loop loop(envs::Pendulum(), envs::Pendulum(), tiny_agent(), quick(), 2);
  const EvaluationResult a = loop.evaluate(), b = loop.evaluate();
  EXPECT_EQ(a.returns, b.returns);
  // Independent check of the first evaluation episode.
  envs::Pendulum env;
  auto s = env.reset(quick().eval_seed_base);
  double total = 0;
  envs::Pendulum::Action act;
  for (int t = 0; t < 200; ++t) {
    loop.agent().act(s, act);
    const auto step = env.step(act);
    total += step.reward;
    s = step.observation;
  }
  EXPECT_EQ(total, a.returns[0]);
  EXPECT_NEAR(a.mean, (a.returns[0] + a.returns[1]) / 2, 1e-9);
  EXPECT_NEAR(a.stddev, std::abs(a.returns[0] - a.returns[1]) / 2, 1e-9);
}

TEST(TrainingLoop, SameSeedSameRun) {
  Loop a(envs::Pendulum(), envs::Pendulum(), tiny_agent(), quick(), 3);
  Loop b(envs::Pendulum(), envs::Pendulum(), tiny_agent(), quick(), 3);
  Loop c(envs::Pendulum(), envs::Pendulum(), tiny_agent(), quick(), 4);
  for (int e = 0; e < 2; ++e) {
    const auto ra = a.run_episode(), rb = b.run_episode(), rc = c.run_episode();
    EXPECT_EQ(ra.train_return, rb.train_return);
    EXPECT_EQ(ra.critic_loss, rb.critic_loss);
    EXPECT_EQ(ra.evaluation.returns, rb.evaluation.returns);
    EXPECT_NE(ra.train_return, rc.train_return);
  }
  EXPECT_EQ(a.save(), b.save());
}

TEST(TrainingLoop, ResumeFromCheckpointIsBitIdentical) {
  for (NoiseType noise : {NoiseType::kGaussian, NoiseType::kOrnsteinUhlenbeck}) {
    TrainingConfig t = quick();
    t.noise = noise;
    Loop a(envs::Pendulum(), envs::Pendulum(), tiny_agent(), t, 5);
    a.run_episode();
    const std::string checkpoint = a.save();
    Loop b(envs::Pendulum(), envs::Pendulum(), tiny_agent(), t, 5);
    b.load(checkpoint);
    EXPECT_EQ(b.save(), checkpoint);
    for (int e = 0; e < 2; ++e) {
      const auto ra = a.run_episode(), rb = b.run_episode();
      EXPECT_EQ(ra.episode, rb.episode);
      EXPECT_EQ(ra.train_return, rb.train_return);
      EXPECT_EQ(ra.critic_loss, rb.critic_loss);
      EXPECT_EQ(ra.evaluation.returns, rb.evaluation.returns);
    }
    EXPECT_EQ(a.save(), b.save());
    Loop other_seed(envs::Pendulum(), envs::Pendulum(), tiny_agent(), t, 6);
    EXPECT_THROW(other_seed.load(checkpoint), Error);
  }
}

TEST(TrainingLoop, RejectsBadConfig) {
  TrainingConfig t = quick();
  t.eval_seed_base = 5;  // would overlap the training seeds
  EXPECT_THROW(Loop(envs::Pendulum(), envs::Pendulum(), tiny_agent(), t, 1), Error);
  t = quick();
  t.noise_sigma = -0.1;
  EXPECT_THROW(Loop(envs::Pendulum(), envs::Pendulum(), tiny_agent(), t, 1), Error);
}

// A short seeded smoke run: 128-128 networks, 18 episodes (2-3 s in Release). Lenient:
// the untrained policy scores about −1400 on these starts and this seed reaches about
// −200; the check asks for a gain of 400 or more at the best evaluation.
TEST(TrainingLoop, SmokeRunLearns) {
  DDPGConfig c;
  c.actor_hidden = {128, 128};
  c.critic_hidden = {128, 128};
  c.batch_size = 64;
  TrainingConfig t;
  t.eval_episodes = 5;
  t.replay_capacity = 10000;
  Loop loop(envs::Pendulum(), envs::Pendulum(), c, t, 0);
  const double before = loop.evaluate().mean;
  double best = -1e9;
  for (int e = 0; e < 18; ++e) best = std::max(best, loop.run_episode().evaluation.mean);
  RecordProperty("eval_before", std::to_string(before));
  RecordProperty("eval_best", std::to_string(best));
  EXPECT_GT(best, before + 400);
}

}  // namespace
}  // namespace pggpm::rl
