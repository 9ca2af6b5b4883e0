// SPDX-License-Identifier: MIT
#include "pggpm/rl/ddpg.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "ddpg_reference.hpp"
#include "gradient_check.hpp"
#include "pggpm/rl/ddpg_actor.hpp"

namespace pggpm::rl {
namespace {

using Md = Eigen::MatrixXd;
using Vd = Eigen::VectorXd;
using Mf = Eigen::MatrixXf;
using Vf = Eigen::VectorXf;

using test::central_differences;
using test::relative_error;
using namespace ddpg_reference;

struct Fixture {
  Pcg64 rng{42};
  Vd low = Vd::Constant(2, -2.0), high = (Vd(2) << 2.0, 0.5).finished();
  DDPG<double> agent;
  ReplayBatch<double> batch;
  explicit Fixture(bool normalized_critic_actions = true)
      : agent(3, low, high, small_config(normalized_critic_actions), rng), batch(random_batch(rng, 3, 2, 6, -2, 0.5)) {
    // Targets different from the online networks.
    Pcg64 r2(7);
    for (Eigen::Index i = 0; i < agent.target_actor().parameter_count(); ++i)
      agent.target_actor().parameters()[i] += r2.uniform(-0.2, 0.2);
    for (Eigen::Index i = 0; i < agent.target_critic().parameter_count(); ++i)
      agent.target_critic().parameters()[i] += r2.uniform(-0.2, 0.2);
  }
};

double reference_critic_loss(const DDPG<double>& agent, const ReplayBatch<double>& b) {
  double loss = 0;
  for (Eigen::Index j = 0; j < b.size(); ++j) {
    const Vd s2 = b.next_observations.col(j);
    const double y =
        b.rewards[j] + agent.config().gamma * (1 - b.terminated[j]) *
                           q_value(agent, agent.target_critic(), s2, policy(agent, agent.target_actor(), s2));
    const double q = q_value(agent, agent.critic(), b.observations.col(j), b.actions.col(j));
    loss += (q - y) * (q - y);
  }
  return loss / static_cast<double>(b.size());
}
double reference_actor_loss(const DDPG<double>& agent, const Md& obs) {
  double total = 0;
  for (Eigen::Index j = 0; j < obs.cols(); ++j) {
    const Vd s = obs.col(j);
    total += q_value(agent, agent.critic(), s, policy(agent, agent.actor(), s));
  }
  return -total / static_cast<double>(obs.cols());
}

TEST(DDPG, TargetsGateOnTerminatedOnly) {
  Fixture f;
  ReplayBatch<double>::Row y(f.batch.size());
  f.agent.compute_targets(f.batch, y);
  for (Eigen::Index j = 0; j < f.batch.size(); ++j) {
    const Vd s2 = f.batch.next_observations.col(j);
    const double bootstrap = q_value(f.agent, f.agent.target_critic(), s2, policy(f.agent, f.agent.target_actor(), s2));
    const double expected = f.batch.terminated[j] > 0 ? f.batch.rewards[j] : f.batch.rewards[j] + 0.9 * bootstrap;
    EXPECT_NEAR(y[j], expected, 1e-12) << j;
    if (f.batch.terminated[j] > 0) {
      EXPECT_EQ(y[j], f.batch.rewards[j]);
    }
  }
}

// Both critic inputs: actions in [−1, 1] (the default) and in the environment's units.
TEST(DDPG, CriticLossMatchesReference) {
  for (bool normalized : {true, false}) {
    SCOPED_TRACE(normalized ? "normalized critic actions" : "critic actions in environment units");
    Fixture f(normalized);
    EXPECT_NEAR(f.agent.critic_loss_and_gradient(f.batch), reference_critic_loss(f.agent, f.batch), 1e-12);
  }
  // The two inputs are different critics of the same weights.
  Fixture f(false), g(true);
  EXPECT_GT(std::abs(g.agent.critic_loss_and_gradient(g.batch) - f.agent.critic_loss_and_gradient(f.batch)), 1e-6);
}

TEST(DDPGGradient, CriticLossParameters) {
  for (bool normalized : {true, false}) {
    SCOPED_TRACE(normalized ? "normalized critic actions" : "critic actions in environment units");
    Fixture f(normalized);
    f.agent.critic_loss_and_gradient(f.batch);
    const Vd analytic = f.agent.critic().gradient();
    const Vd numeric =
        central_differences(f.agent.critic().parameters(), [&] { return reference_critic_loss(f.agent, f.batch); });
    EXPECT_LT(relative_error(analytic, numeric), 1e-6);
  }
}

TEST(DDPGGradient, CriticActionGradient) {
  // ∂Q/∂a from the critic's backward pass (through its input) against differences of Q.
  Fixture f;
  auto& critic = f.agent.critic();
  const int n = 6;
  Md input(5, n);
  input << f.batch.observations, f.batch.actions;
  critic.forward(input);
  Md dq_dinput(5, n);
  critic.backward(Md::Ones(1, n), dq_dinput, false);
  Vd analytic = dq_dinput.bottomRows(2).reshaped();
  Vd numeric(2 * n);
  for (int j = 0; j < n; ++j) {
    Vd a = f.batch.actions.col(j);
    const Vd s = f.batch.observations.col(j);
    numeric.segment(2 * j, 2) = central_differences(a, [&] {
      Vd x(5);
      x << s, a;
      return mlp_forward(critic, x);
    });
  }
  EXPECT_LT(relative_error(analytic, numeric), 1e-6);
  EXPECT_TRUE((critic.gradient().array() == 0).all()) << "the actor path must not touch the critic's gradient";
}

TEST(DDPGGradient, ActorObjective) {
  for (bool normalized : {true, false}) {
    SCOPED_TRACE(normalized ? "normalized critic actions" : "critic actions in environment units");
    Fixture f(normalized);
    f.agent.critic().zero_gradient();
    const double loss = f.agent.actor_loss_and_gradient(f.batch.observations);
    EXPECT_NEAR(loss, reference_actor_loss(f.agent, f.batch.observations), 1e-12);
    const Vd analytic = f.agent.actor().gradient();
    const Vd numeric = central_differences(f.agent.actor().parameters(),
                                           [&] { return reference_actor_loss(f.agent, f.batch.observations); });
    EXPECT_LT(relative_error(analytic, numeric), 1e-6);
    EXPECT_TRUE((f.agent.critic().gradient().array() == 0).all());
  }
}

// Independent transcription of Adam (PyTorch's arithmetic) for one step.
void reference_adam(Vd& p, const Vd& g, Vd m, Vd v, std::uint64_t t, double lr) {
  const double b1 = 0.9, b2 = 0.999, eps = 1e-8;
  m = b1 * m + (1 - b1) * g;
  v = b2 * v + (1 - b2) * g.cwiseProduct(g);
  const double bc1 = 1 - std::pow(b1, t + 1), bc2 = 1 - std::pow(b2, t + 1);
  p.array() -= (lr / bc1) * m.array() / (v.array().sqrt() / std::sqrt(bc2) + eps);
}

TEST(DDPG, OneUpdateMatchesIndependentComputation) {
  Fixture f;
  DDPGConfig c = small_config();
  // Move the optimiser state away from zero first so the checked step is not the
  // sign-only first Adam step.
  f.agent.update(f.batch);
  Pcg64 rng(3);
  const ReplayBatch<double> batch = random_batch(rng, 3, 2, 6, -2, 0.5);

  // Reference: critic gradient by central differences of the loop-based loss, Adam by
  // hand; then the actor gradient of the *updated* critic, Adam; then soft updates.
  Vd critic_p = f.agent.critic().parameters();
  const Vd target_critic_p = f.agent.target_critic().parameters();
  const Vd target_actor_p = f.agent.target_actor().parameters();
  const Vd gc =
      central_differences(f.agent.critic().parameters(), [&] { return reference_critic_loss(f.agent, batch); });
  reference_adam(critic_p, gc, f.agent.critic_optimizer().first_moment(), f.agent.critic_optimizer().second_moment(),
                 f.agent.critic_optimizer().steps(), c.critic_learning_rate);
  const Vd critic_before = f.agent.critic().parameters();
  f.agent.critic().parameters() = critic_p;
  Vd actor_p = f.agent.actor().parameters();
  const Vd ga = central_differences(f.agent.actor().parameters(),
                                    [&] { return reference_actor_loss(f.agent, batch.observations); });
  reference_adam(actor_p, ga, f.agent.actor_optimizer().first_moment(), f.agent.actor_optimizer().second_moment(),
                 f.agent.actor_optimizer().steps(), c.actor_learning_rate);
  f.agent.critic().parameters() = critic_before;
  const Vd expected_target_critic = c.tau * critic_p + (1 - c.tau) * target_critic_p;
  const Vd expected_target_actor = c.tau * actor_p + (1 - c.tau) * target_actor_p;

  f.agent.update(batch);
  // Central differences carry ~1e-9 error, and Adam divides by √v: compare steps.
  EXPECT_LT((f.agent.critic().parameters() - critic_p).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((f.agent.actor().parameters() - actor_p).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((f.agent.target_critic().parameters() - expected_target_critic).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((f.agent.target_actor().parameters() - expected_target_actor).cwiseAbs().maxCoeff(), 1e-8);
  // And the step is not trivially small: parameters moved by about the learning rate.
  EXPECT_GT((critic_p - critic_before).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_EQ(f.agent.updates(), 2u);
}

TEST(DDPG, SoftUpdateArithmetic) {
  Fixture f;
  const Vd online = f.agent.critic().parameters(), target = f.agent.target_critic().parameters();
  f.agent.soft_update_targets();
  const Vd expected = 0.1 * online + 0.9 * target;
  EXPECT_LT((f.agent.target_critic().parameters() - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(DDPG, ActRespectsBoundsAndMatchesReference) {
  Fixture f;
  for (int k = 0; k < 5; ++k) {
    Vd s(3);
    s << f.rng.uniform(-3, 3), f.rng.uniform(-3, 3), f.rng.uniform(-3, 3);
    Vd a(2);
    f.agent.act(s, a);
    const Vd expected = policy(f.agent, f.agent.actor(), s);
    EXPECT_NEAR(a[0], expected[0], 1e-12);
    EXPECT_NEAR(a[1], expected[1], 1e-12);
    EXPECT_GE(a[0], -2.0);
    EXPECT_LE(a[1], 0.5);
  }
  // A saturated actor hits the bounds, not beyond.
  f.agent.actor().bias(f.agent.actor().num_layers() - 1).setConstant(100.0);
  Vd a(2);
  f.agent.act(Vd::Zero(3), a);
  EXPECT_DOUBLE_EQ(a[0], 2.0);
  EXPECT_DOUBLE_EQ(a[1], 0.5);
}

TEST(DDPG, InitialisationIsPyTorchsByDefaultAndTheDDPGPapersOnRequest) {
  Pcg64 rng(1);
  DDPG<float> agent(3, Vd::Constant(1, -2), Vd::Constant(1, 2), DDPGConfig{}, rng);
  EXPECT_EQ(agent.actor().shape().sizes, (std::vector<int>{3, 400, 300, 1}));
  EXPECT_EQ(agent.critic().shape().sizes, (std::vector<int>{4, 400, 300, 1}));
  // Fan-in uniform everywhere (nn.Linear's default): the last layers' bound is 1/√300.
  const float bound = 1 / std::sqrt(300.0f);
  for (const auto* net : {&agent.actor(), &agent.critic()}) {
    EXPECT_LE(net->weight(2).cwiseAbs().maxCoeff(), bound);
    EXPECT_GT(net->weight(2).cwiseAbs().maxCoeff(), 0.9f * bound);
    EXPECT_LE(net->weight(0).cwiseAbs().maxCoeff(), 1 / std::sqrt(static_cast<float>(net->input_dim())));
  }
  EXPECT_EQ(agent.target_actor().parameters(), agent.actor().parameters());
  EXPECT_EQ(agent.target_critic().parameters(), agent.critic().parameters());
  EXPECT_NE(agent.actor().weight(0), agent.critic().weight(0).leftCols(3)) << "actor and critic draw separately";
  DDPGConfig paper;
  paper.final_layer_init = 3e-3;
  Pcg64 rng2(1);
  DDPG<float> ddpg_paper(3, Vd::Constant(1, -2), Vd::Constant(1, 2), paper, rng2);
  EXPECT_LE(ddpg_paper.actor().weight(2).cwiseAbs().maxCoeff(), 3e-3f);
  EXPECT_LE(ddpg_paper.critic().weight(2).cwiseAbs().maxCoeff(), 3e-3f);
  EXPECT_EQ(ddpg_paper.actor().weight(0), agent.actor().weight(0)) << "only the last layer differs";
}

TEST(DDPG, SaveLoadRoundTripsBitForBit) {
  Fixture f;
  f.agent.update(f.batch);
  const std::string saved = f.agent.save();
  Pcg64 other_rng(999);
  DDPG<double> other(3, f.low, f.high, small_config(), other_rng);
  other.load(saved);
  EXPECT_EQ(other.save(), saved);
  Pcg64 rng(5);
  const auto batch = random_batch(rng, 3, 2, 6, -2, 0.5);
  const auto s1 = f.agent.update(batch);
  const auto s2 = other.update(batch);
  EXPECT_EQ(s1.critic_loss, s2.critic_loss);
  EXPECT_EQ(f.agent.save(), other.save());
  std::string corrupt = saved;
  corrupt[corrupt.size() - 20] ^= 0x40;
  EXPECT_THROW(other.load(corrupt), Error);
  DDPGConfig wider = small_config();
  wider.actor_hidden = {9, 6};
  DDPG<double> wrong(3, f.low, f.high, wider, other_rng);
  EXPECT_THROW(wrong.load(saved), Error);
}

TEST(DDPG, RejectsBadInput) {
  Pcg64 rng(1);
  DDPGConfig c = small_config();
  c.tau = 0;
  EXPECT_THROW(DDPG<float>(3, Vd::Constant(1, -2), Vd::Constant(1, 2), c, rng), Error);
  EXPECT_THROW(DDPG<float>(3, Vd::Constant(1, 2), Vd::Constant(1, -2), small_config(), rng), Error);
  DDPG<float> agent(3, Vd::Constant(1, -2), Vd::Constant(1, 2), small_config(), rng);
  ReplayBatch<float> too_big(3, 1, 7);
  EXPECT_THROW(agent.update(too_big), Error);
  ReplayBatch<float> wrong_dims(2, 1, 4);
  EXPECT_THROW(agent.update(wrong_dims), Error);
  Vd a(1);
  EXPECT_THROW(agent.act(Vd::Zero(4), a), Error);
}

// The rollout actor (DDPGActor) equals act() on each column, across chunks of the
// network's batch capacity.
TEST(DDPGActor, MatchesTheAgentPerColumnAcrossChunks) {
  DDPGConfig config;
  config.actor_hidden = {16, 16};
  config.critic_hidden = {16};
  config.batch_size = 4;  // forces three chunks for 10 columns
  Pcg64 rng(2);
  const Vd low = Vd::Constant(1, -2), high = Vd::Constant(1, 2);
  DDPG<float> agent(3, low, high, config, rng);
  DDPGActor<float> actor(agent);
  Md obs(3, 10);
  for (int j = 0; j < 10; ++j) obs.col(j) << std::cos(0.6 * j), std::sin(0.6 * j), 0.5 * j - 2.0;
  Md actions(1, 10);
  actor(obs, actions);
  for (int j = 0; j < 10; ++j) {
    Eigen::Matrix<double, 1, 1> a;
    agent.act(obs.col(j), a);
    EXPECT_NEAR(actions(0, j), a(0), 1e-5) << j;  // GEMM widths may round differently
  }
  Md wrong(2, 10);
  EXPECT_THROW(actor(obs, wrong), Error);
}

// An update whose critic loss is not finite (rewards near the float range) is refused
// before anything changes: the agent, TD3's smoothing generator included, is byte for
// byte as before, and its next update is the one it would have made without it.
TEST(DDPGDivergence, ARefusedUpdateLeavesTheAgentAsItWas) {
  DDPGConfig c = small_config();
  c.twin_critics = true;
  c.target_policy_noise = 0.2;
  c.target_noise_clip = 0.5;
  c.batch_size = 6;
  const Vf low = Vf::Constant(2, -2.0f), high = (Vf(2) << 2.0f, 0.5f).finished();
  Pcg64 rng_a(3), rng_b(3);
  DDPG<float> a(3, low.cast<double>(), high.cast<double>(), c, rng_a);
  DDPG<float> b(3, low.cast<double>(), high.cast<double>(), c, rng_b);
  Pcg64 data(11);
  ReplayBatch<float> good(3, 2, 6), bad(3, 2, 6);
  for (ReplayBatch<float>* batch : {&good, &bad}) {
    for (Eigen::Index i = 0; i < batch->observations.size(); ++i) {
      batch->observations.data()[i] = static_cast<float>(data.uniform(-1.0, 1.0));
      batch->next_observations.data()[i] = static_cast<float>(data.uniform(-1.0, 1.0));
    }
    for (Eigen::Index i = 0; i < batch->actions.size(); ++i) batch->actions.data()[i] = 0.25f;
    batch->rewards.setConstant(-1.0f);
    batch->terminated.setZero();
  }
  bad.rewards.setConstant(3e38f);  // finite, but (Q - y)^2 overflows
  a.update(good);
  b.update(good);
  const std::string before = a.save();
  ASSERT_EQ(before, b.save());
  try {
    a.update(bad);
    FAIL() << "an update toward rewards of 3e38 was applied";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("DDPG diverged at update 2 (critic loss inf); the update was not applied"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(a.save(), before);
  EXPECT_EQ(a.updates(), 1u);
  a.update(good);
  b.update(good);
  EXPECT_EQ(a.save(), b.save());
}

// A step that makes the parameters non-finite (a critic learning rate of 1e30: the
// critic's loss is finite, its stepped weights overflow the actor's loss) cannot be
// undone cheaply: the agent is marked diverged, and every later call is refused until
// load() restores a saved state.
TEST(DDPGDivergence, ADivergedAgentRefusesFurtherCallsUntilLoad) {
  DDPGConfig c = small_config();
  c.critic_learning_rate = 1e30;
  Pcg64 rng(1);
  DDPG<float> agent(3, Vd::Constant(1, -2), Vd::Constant(1, 2), c, rng);
  ReplayBatch<float> batch(3, 1, 6);
  batch.observations.setConstant(0.5f);
  batch.actions.setConstant(1.0f);
  batch.rewards.setConstant(-3.0f);
  batch.next_observations.setConstant(0.25f);
  batch.terminated.setZero();
  const std::string fresh = agent.save();
  std::uint64_t done = 0;
  std::string message;
  try {
    for (; done < 100; ++done) agent.update(batch);
  } catch (const Error& e) {
    message = e.what();
  }
  ASSERT_FALSE(message.empty()) << "100 updates at critic learning rate 1e30 stayed finite";
  ASSERT_NE(message.find("the agent is unusable until load()"), std::string::npos) << message;
  EXPECT_EQ(agent.updates(), done + 1);
  Vf obs = Vf::Constant(3, 0.5f), act(1);
  Mf obs_batch = Mf::Constant(3, 2, 0.5f), act_batch(1, 2);
  const auto unusable = [&](auto&& call) {
    try {
      call();
      ADD_FAILURE() << "a diverged agent took a call";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("is unusable (load() a saved state)"), std::string::npos) << e.what();
    }
  };
  unusable([&] { agent.update(batch); });
  unusable([&] { agent.act(obs, act); });
  unusable([&] { agent.act_batch(obs_batch, act_batch); });
  unusable([&] { (void)agent.save(); });
  agent.load(fresh);
  EXPECT_EQ(agent.save(), fresh);
  EXPECT_NO_THROW(agent.act(obs, act));
  EXPECT_TRUE(act.allFinite());
}

}  // namespace
}  // namespace pggpm::rl
