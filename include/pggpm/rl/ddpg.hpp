// SPDX-License-Identifier: MIT
#pragma once
// Deep Deterministic Policy Gradient (Lillicrap et al. 2015; docs/spec.md §6).
//
//   actor    π(s) = c + h ⊙ tanh(MLP_π(s)),  c = (high+low)/2, h = (high−low)/2
//   critic   Q(s, a) = MLP_Q([s; u(a)])      (state and action concatenated at the input,
//                                             as in TD3, cleanrl and stable-baselines3; the
//                                             DDPG paper fed a into the second layer)
//            u(a) = (a − c) ⊘ h, the action in the actor's [−1, 1] (stable-baselines3's
//            replay stores and its critic sees these), or u(a) = a with
//            normalized_critic_actions = false (the environment's units, as cleanrl)
//   target   y_i = r_i + γ (1 − terminated_i) Q'(s'_i, π'(s'_i))
//            (a time-limit truncation is not a termination and never reaches here)
//   critic   L_Q = (1/N) Σ (Q(s_i, a_i) − y_i)²
//   actor    L_π = −(1/N) Σ Q(s_i, π(s_i)); ∂L_π/∂θ_π through the critic's ∂Q/∂input,
//            taking the action rows; the critic's parameters are not touched
//   targets  θ' ← τ θ + (1 − τ) θ'
//
// update(batch) does one step of all of it and does not care where the batch came
// from (real replay, imaginary replay, a mix). act() and update() allocate nothing and
// run with denormals flushed to zero (see nn/denormals.hpp). DDPG<float>::act evaluates
// π(s) with the single-vector kernel of nn/detail/matvec.hpp on the actor's weights, so it
// leaves the actor's batch activations untouched. DDPGActor adapts act_batch() to the
// rollout actor of rl/model/imaginary_rollout.hpp.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

#include "pggpm/core/assert.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/io/binary.hpp"
#include "pggpm/nn/adam.hpp"
#include "pggpm/nn/denormals.hpp"
#include "pggpm/nn/detail/matvec.hpp"
#include "pggpm/nn/init.hpp"
#include "pggpm/nn/mlp.hpp"
#include "pggpm/rl/replay_buffer.hpp"

namespace pggpm::rl {

/// Hyper-parameters of the agent. Defaults: rl-baselines3-zoo's tuned DDPG for
/// Pendulum-v1 except where noted; their measurement: docs/measurements.md §1.
struct DDPGConfig {
  std::vector<int> actor_hidden = {400, 300};   ///< DDPG paper; rl-zoo Pendulum.
  std::vector<int> critic_hidden = {400, 300};  ///< DDPG paper; rl-zoo Pendulum.
  double actor_learning_rate = 1e-3;            ///< rl-zoo Pendulum (DDPG paper: 1e-4).
  double critic_learning_rate = 1e-3;           ///< rl-zoo Pendulum and DDPG paper.
  double gamma = 0.98;                          ///< rl-zoo Pendulum (DDPG paper: 0.99).
  double tau = 0.005;                           ///< TD3 / SB3 (DDPG paper: 0.001).
  double critic_weight_decay = 0.0;             ///< SB3/cleanrl (DDPG paper: 1e-2).
  /// L2 on the actor (Adam, coupled); off in SB3/cleanrl (rl::pendulum_comparison_config:
  /// 1e-3, docs/measurements.md §3).
  double actor_weight_decay = 0.0;
  double max_grad_norm = 0.0;  ///< off, as in SB3's DDPG and cleanrl.
  /// SB3's DDPG/TD3 default (DDPG paper: 64); also the largest batch update() accepts.
  int batch_size = 256;
  /// Last layer's U(−b, b) bound; ≤ 0: fan-in uniform there too, PyTorch's nn.Linear
  /// default and so stable-baselines3's (the DDPG paper: 3e-3; docs/measurements.md §1).
  double final_layer_init = 0.0;
  /// The critic sees actions in the actor's [−1, 1] (stable-baselines3); false: in the
  /// environment's units (cleanrl, the DDPG paper). docs/measurements.md §1.
  bool normalized_critic_actions = true;

  void validate() const {
    for (int h : actor_hidden) PGGPM_ENSURE(h >= 1, "DDPGConfig.actor_hidden sizes must be positive (got %d)", h);
    for (int h : critic_hidden) PGGPM_ENSURE(h >= 1, "DDPGConfig.critic_hidden sizes must be positive (got %d)", h);
    PGGPM_ENSURE(actor_learning_rate > 0 && std::isfinite(actor_learning_rate),
                 "DDPGConfig.actor_learning_rate must be positive (got %g)", actor_learning_rate);
    PGGPM_ENSURE(critic_learning_rate > 0 && std::isfinite(critic_learning_rate),
                 "DDPGConfig.critic_learning_rate must be positive (got %g)", critic_learning_rate);
    PGGPM_ENSURE(gamma >= 0 && gamma <= 1, "DDPGConfig.gamma must be in [0, 1] (got %g)", gamma);
    PGGPM_ENSURE(tau > 0 && tau <= 1, "DDPGConfig.tau must be in (0, 1] (got %g)", tau);
    PGGPM_ENSURE(critic_weight_decay >= 0 && std::isfinite(critic_weight_decay),
                 "DDPGConfig.critic_weight_decay must be >= 0 (got %g)", critic_weight_decay);
    PGGPM_ENSURE(actor_weight_decay >= 0 && std::isfinite(actor_weight_decay),
                 "DDPGConfig.actor_weight_decay must be >= 0 (got %g)", actor_weight_decay);
    PGGPM_ENSURE(max_grad_norm >= 0 && std::isfinite(max_grad_norm), "DDPGConfig.max_grad_norm must be >= 0 (got %g)",
                 max_grad_norm);
    PGGPM_ENSURE(batch_size >= 1, "DDPGConfig.batch_size must be at least 1 (got %d)", batch_size);
    PGGPM_ENSURE(std::isfinite(final_layer_init), "DDPGConfig.final_layer_init must be finite");
  }
};

struct DDPGUpdateStats {
  double critic_loss = 0;  ///< L_Q before the step
  double actor_loss = 0;   ///< L_π = −mean Q(s, π(s)) after the critic step, before the actor step
};

template <class Scalar = float>
class DDPG {
 public:
  using Index = Eigen::Index;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Row = Eigen::Matrix<Scalar, 1, Eigen::Dynamic>;
  using Network = nn::MLP<Scalar>;

  /// Networks initialised from `rng` (actor, then critic; targets are copies).
  DDPG(Index observation_dim, const Eigen::VectorXd& action_low, const Eigen::VectorXd& action_high,
       const DDPGConfig& config, Pcg64& rng)
      : config_((config.validate(), config)),
        observation_dim_(observation_dim),
        action_dim_(action_low.size()),
        actor_(actor_shape(observation_dim, action_low.size(), config), config.batch_size),
        critic_(critic_shape(observation_dim, action_low.size(), config), config.batch_size),
        target_actor_(actor_shape(observation_dim, action_low.size(), config), config.batch_size),
        target_critic_(critic_shape(observation_dim, action_low.size(), config), config.batch_size),
        actor_optimizer_(actor_.parameter_count(), nn::AdamConfig{config.actor_learning_rate, 0.9, 0.999, 1e-8,
                                                                  config.actor_weight_decay, config.max_grad_norm}),
        critic_optimizer_(critic_.parameter_count(), nn::AdamConfig{config.critic_learning_rate, 0.9, 0.999, 1e-8,
                                                                    config.critic_weight_decay, config.max_grad_norm}) {
    PGGPM_ENSURE(observation_dim >= 1, "DDPG: observation_dim must be positive");
    PGGPM_ENSURE(action_low.size() >= 1 && action_low.size() == action_high.size(),
                 "DDPG: action bounds must be non-empty and of equal length (%lld, %lld)",
                 static_cast<long long>(action_low.size()), static_cast<long long>(action_high.size()));
    PGGPM_ENSURE(action_low.allFinite() && action_high.allFinite() && (action_high.array() > action_low.array()).all(),
                 "DDPG: action bounds must be finite with high > low");
    action_low_ = action_low;
    action_high_ = action_high;
    action_center_ = ((action_high + action_low) / 2).cast<Scalar>();
    action_scale_ = ((action_high - action_low) / 2).cast<Scalar>();
    const nn::InitConfig init{config.final_layer_init};
    nn::initialize(actor_, rng, init);
    nn::initialize(critic_, rng, init);
    target_actor_.copy_parameters_from(actor_);
    target_critic_.copy_parameters_from(critic_);
    const Index n = config.batch_size;
    critic_input_ = Matrix::Zero(observation_dim + action_dim_, n);
    dq_dinput_ = Matrix::Zero(observation_dim + action_dim_, n);
    targets_ = Row::Zero(n);
    dloss_dq_ = Row::Zero(n);
    dloss_daction_ = Matrix::Zero(action_dim_, n);
    observation_ = Matrix::Zero(observation_dim, 1);
    Index widest = 0, widest_input = 0;
    for (int l = 0; l < actor_.num_layers(); ++l) {
      widest = std::max(widest, actor_.layer(l).output_dim());
      widest_input = std::max(widest_input, actor_.layer(l).input_dim());
    }
    act_scratch_a_ = Vector::Zero(widest);
    act_scratch_b_ = Vector::Zero(widest);
    act_gather_value_ = Vector::Zero(widest_input);
    act_gather_column_ = Eigen::VectorXi::Zero(widest_input);
  }

  const DDPGConfig& config() const { return config_; }
  Index observation_dim() const { return observation_dim_; }
  Index action_dim() const { return action_dim_; }
  const Eigen::VectorXd& action_low() const { return action_low_; }
  const Eigen::VectorXd& action_high() const { return action_high_; }

  Network& actor() { return actor_; }
  Network& critic() { return critic_; }
  Network& target_actor() { return target_actor_; }
  Network& target_critic() { return target_critic_; }
  const Network& actor() const { return actor_; }
  const Network& critic() const { return critic_; }
  const Network& target_actor() const { return target_actor_; }
  const Network& target_critic() const { return target_critic_; }
  nn::Adam<Scalar>& actor_optimizer() { return actor_optimizer_; }
  nn::Adam<Scalar>& critic_optimizer() { return critic_optimizer_; }
  std::uint64_t updates() const { return updates_; }

  /// The deterministic policy π(s) for one observation (any real scalar type).
  template <class DerivedObs, class DerivedAct>
  void act(const Eigen::MatrixBase<DerivedObs>& observation, Eigen::MatrixBase<DerivedAct>& action) {
    PGGPM_ENSURE(observation.size() == observation_dim_ && action.size() == action_dim_,
                 "DDPG::act: observation has %lld entries (expected %lld), action %lld (expected %lld)",
                 static_cast<long long>(observation.size()), static_cast<long long>(observation_dim_),
                 static_cast<long long>(action.size()), static_cast<long long>(action_dim_));
    const nn::ScopedFlushDenormals flush;
    for (Index i = 0; i < observation_dim_; ++i) observation_(i, 0) = static_cast<Scalar>(observation.coeff(i));
    using OutScalar = typename DerivedAct::Scalar;
    if constexpr (std::is_same_v<Scalar, float>) {
      // One observation: the single-vector kernel, reading the actor's
      // own column-major weights in place (the batched GEMM path costs ~2x here) and
      // skipping the columns of inactive ReLU units (exact; see nn/detail/matvec.hpp).
      const nn::detail::MatVecGather gather{act_gather_column_.data(), act_gather_value_.data()};
      const float* x = observation_.data();
      for (int l = 0; l < actor_.num_layers(); ++l) {
        nn::detail::MatVecLayer layer;
        layer.w = actor_.weight(l).data();
        layer.b = actor_.bias(l).data();
        layer.in = static_cast<int>(actor_.layer(l).input_dim());
        layer.out = static_cast<int>(actor_.layer(l).output_dim());
        layer.ld = layer.out;
        layer.layout = nn::detail::MatVecLayout::kColumnMajor;
        layer.activation = static_cast<nn::detail::MatVecActivation>(actor_.layer(l).activation());
        if (l > 0 && actor_.layer(l - 1).activation() == nn::Activation::kReLU)
          layer.inputs = nn::detail::MatVecInputs::kNonZero;
        float* y = (l % 2 == 0 ? act_scratch_a_ : act_scratch_b_).data();
        nn::detail::matvec_layer(layer, x, y, gather);
        x = y;
      }
      for (Index i = 0; i < action_dim_; ++i)
        action.coeffRef(i) = static_cast<OutScalar>(action_center_[i] + action_scale_[i] * x[i]);
    } else {
      const auto out = actor_.forward(observation_);
      for (Index i = 0; i < action_dim_; ++i)
        action.coeffRef(i) = static_cast<OutScalar>(action_center_[i] + action_scale_[i] * out(i, 0));
    }
  }
  template <class DerivedObs, class DerivedAct>
  void act(const Eigen::MatrixBase<DerivedObs>& observation, Eigen::MatrixBase<DerivedAct>&& action) {
    act(observation, action);
  }

  /// π(s) for a batch of observations (S×n) into actions (A×n).
  void act_batch(const Eigen::Ref<const Matrix>& observations, Eigen::Ref<Matrix> actions) {
    PGGPM_ENSURE(actions.rows() == action_dim_ && actions.cols() == observations.cols(),
                 "DDPG::act_batch: actions are %lldx%lld, expected %lldx%lld", static_cast<long long>(actions.rows()),
                 static_cast<long long>(actions.cols()), static_cast<long long>(action_dim_),
                 static_cast<long long>(observations.cols()));
    const auto out = actor_.forward(observations);
    actions = (action_scale_.asDiagonal() * out).colwise() + action_center_;
  }

  /// One DDPG step on `batch` (any size 1..batch_size): critic step, actor step, soft
  /// target updates.
  /// Runs with denormals flushed to zero (nn/denormals.hpp), restored on return.
  DDPGUpdateStats update(const ReplayBatch<Scalar>& batch) {
    const nn::ScopedFlushDenormals flush;
    DDPGUpdateStats stats;
    stats.critic_loss = critic_loss_and_gradient(batch);
    critic_optimizer_.step(critic_.parameters(), critic_.gradient());
    stats.actor_loss = actor_loss_and_gradient(batch.observations);
    actor_optimizer_.step(actor_.parameters(), actor_.gradient());
    soft_update_targets();
    ++updates_;
    check_finite(stats);
    return stats;
  }

  /// y = r + γ(1 − d) Q'(s', π'(s')) into `targets` (1×n).
  void compute_targets(const ReplayBatch<Scalar>& batch, Eigen::Ref<Row> targets) {
    const Index n = check_batch(batch);
    PGGPM_ENSURE(targets.size() == n, "DDPG::compute_targets: targets has %lld entries, batch %lld",
                 static_cast<long long>(targets.size()), static_cast<long long>(n));
    auto input = critic_input_.leftCols(n);
    const auto next_action = target_actor_.forward(batch.next_observations);
    input.topRows(observation_dim_) = batch.next_observations;
    set_critic_actions_from_tanh(next_action, input);
    const auto q_next = target_critic_.forward(input);
    const Scalar gamma = static_cast<Scalar>(config_.gamma);
    targets = batch.rewards.array() + gamma * (Scalar(1) - batch.terminated.array()) * q_next.row(0).array();
  }

  /// Critic loss L_Q of `batch` against the target networks; leaves ∂L_Q/∂θ_Q in
  /// critic().gradient() (overwritten).
  double critic_loss_and_gradient(const ReplayBatch<Scalar>& batch) {
    const Index n = check_batch(batch);
    auto y = targets_.leftCols(n);
    compute_targets(batch, y);
    auto input = critic_input_.leftCols(n);
    input.topRows(observation_dim_) = batch.observations;
    if (config_.normalized_critic_actions)
      input.bottomRows(action_dim_) =
          action_scale_.cwiseInverse().asDiagonal() * (batch.actions.colwise() - action_center_);
    else input.bottomRows(action_dim_) = batch.actions;
    const auto q = critic_.forward(input);
    auto dloss_dq = dloss_dq_.leftCols(n);
    dloss_dq = q.row(0) - y;
    const double loss = static_cast<double>(dloss_dq.squaredNorm()) / static_cast<double>(n);
    dloss_dq *= Scalar(2) / static_cast<Scalar>(n);
    critic_.zero_gradient();
    critic_.backward(dloss_dq, dq_dinput_.leftCols(0), true);  // no ∂L/∂input needed
    return loss;
  }

  /// Actor loss L_π = −(1/N) Σ Q(s_i, π(s_i)) for observations (S×n); leaves ∂L_π/∂θ_π in
  /// actor().gradient() (overwritten). The critic's gradient is not touched.
  double actor_loss_and_gradient(const Eigen::Ref<const Matrix>& observations) {
    const Index n = observations.cols();
    PGGPM_ENSURE(observations.rows() == observation_dim_ && n >= 1 && n <= config_.batch_size,
                 "DDPG: observations are %lldx%lld, expected %lld rows and 1..%d columns",
                 static_cast<long long>(observations.rows()), static_cast<long long>(n),
                 static_cast<long long>(observation_dim_), config_.batch_size);
    const auto tanh_out = actor_.forward(observations);
    auto input = critic_input_.leftCols(n);
    input.topRows(observation_dim_) = observations;
    set_critic_actions_from_tanh(tanh_out, input);
    const auto q = critic_.forward(input);
    const double loss = -static_cast<double>(q.sum()) / static_cast<double>(n);
    auto dloss_dq = dloss_dq_.leftCols(n);
    dloss_dq.setConstant(Scalar(-1) / static_cast<Scalar>(n));
    auto dq_dinput = dq_dinput_.leftCols(n);
    critic_.backward(dloss_dq, dq_dinput, false);
    // ∂L/∂(tanh output) = ∂L/∂u (normalized actions) or ∂L/∂a ⊙ h; the actor's backward
    // applies tanh'.
    auto dloss_daction = dloss_daction_.leftCols(n);
    if (config_.normalized_critic_actions) dloss_daction = dq_dinput.bottomRows(action_dim_);
    else dloss_daction = action_scale_.asDiagonal() * dq_dinput.bottomRows(action_dim_);
    actor_.zero_gradient();
    actor_.backward(dloss_daction);
    return loss;
  }

  /// After an update: a non-finite loss or parameter means the agent diverged (a learning
  /// rate too large, a poisoned sample). The run cannot continue; the message names the
  /// update and the cause, so it is not mistaken for a later error (a NaN action).
  void check_finite(const DDPGUpdateStats& stats) const {
    const char* cause = nullptr;
    char loss[64];
    if (!std::isfinite(stats.critic_loss)) {
      std::snprintf(loss, sizeof(loss), "critic loss %g", stats.critic_loss);
      cause = loss;
    } else if (!std::isfinite(stats.actor_loss)) {
      std::snprintf(loss, sizeof(loss), "actor loss %g", stats.actor_loss);
      cause = loss;
    } else if (!critic_.parameters().allFinite()) {
      cause = "critic parameters not finite";
    } else if (!actor_.parameters().allFinite()) {
      cause = "actor parameters not finite";
    }
    PGGPM_ENSURE(cause == nullptr, "DDPG diverged at update %llu (%s)", static_cast<unsigned long long>(updates_),
                 cause ? cause : "");
  }

  void soft_update_targets() {
    const Scalar tau = static_cast<Scalar>(config_.tau);
    target_actor_.soft_update_from(actor_, tau);
    target_critic_.soft_update_from(critic_, tau);
  }

  static constexpr char kTag[5] = "DDPG";
  static constexpr std::uint32_t kVersion = 1;

  /// Everything that determines future behaviour: the four networks, both optimisers and
  /// the update count. (The configuration is the caller's; load() checks the shapes.)
  std::string save() const {
    io::BinaryWriter w(kTag, kVersion);
    w.matrix(action_low_);
    w.matrix(action_high_);
    w.pod(config_.gamma);
    w.pod(config_.tau);
    w.pod(updates_);
    w.record(actor_.save());
    w.record(critic_.save());
    w.record(target_actor_.save());
    w.record(target_critic_.save());
    w.record(actor_optimizer_.save());
    w.record(critic_optimizer_.save());
    return w.finish();
  }

  void load(std::string_view record) {
    io::BinaryReader r(record, kTag, kVersion, "DDPG agent");
    Eigen::VectorXd low, high;
    r.matrix(low, action_dim_, 1);
    r.matrix(high, action_dim_, 1);
    PGGPM_ENSURE(low == action_low_ && high == action_high_,
                 "DDPG agent: stored action bounds differ from this agent's");
    const double gamma = r.pod<double>(), tau = r.pod<double>();
    PGGPM_ENSURE(gamma == config_.gamma && tau == config_.tau,
                 "DDPG agent: stored gamma/tau (%g/%g) differ from this agent's (%g/%g)", gamma, tau, config_.gamma,
                 config_.tau);
    const auto updates = r.pod<std::uint64_t>();
    // Load into copies first so that a bad record leaves this agent unchanged.
    Network actor(actor_.shape(), 1), critic(critic_.shape(), 1), target_actor(actor_.shape(), 1),
        target_critic(critic_.shape(), 1);
    nn::Adam<Scalar> actor_opt(actor_.parameter_count()), critic_opt(critic_.parameter_count());
    actor.load(r.record());
    critic.load(r.record());
    target_actor.load(r.record());
    target_critic.load(r.record());
    actor_opt.load(r.record());
    critic_opt.load(r.record());
    r.expect_end();
    actor_.copy_parameters_from(actor);
    critic_.copy_parameters_from(critic);
    target_actor_.copy_parameters_from(target_actor);
    target_critic_.copy_parameters_from(target_critic);
    actor_optimizer_ = std::move(actor_opt);
    critic_optimizer_ = std::move(critic_opt);
    updates_ = updates;
  }

  static nn::MLPShape actor_shape(Index observation_dim, Index action_dim, const DDPGConfig& c) {
    nn::MLPShape s;
    s.sizes.push_back(static_cast<int>(observation_dim));
    for (int h : c.actor_hidden) s.sizes.push_back(h);
    s.sizes.push_back(static_cast<int>(action_dim));
    s.hidden_activation = nn::Activation::kReLU;
    s.output_activation = nn::Activation::kTanh;
    return s;
  }
  static nn::MLPShape critic_shape(Index observation_dim, Index action_dim, const DDPGConfig& c) {
    nn::MLPShape s;
    s.sizes.push_back(static_cast<int>(observation_dim + action_dim));
    for (int h : c.critic_hidden) s.sizes.push_back(h);
    s.sizes.push_back(1);
    s.hidden_activation = nn::Activation::kReLU;
    s.output_activation = nn::Activation::kIdentity;
    return s;
  }

 private:
  Index check_batch(const ReplayBatch<Scalar>& batch) const {
    const Index n = batch.size();
    PGGPM_ENSURE(n >= 1 && n <= config_.batch_size, "DDPG: batch of %lld, the agent takes 1..%d",
                 static_cast<long long>(n), config_.batch_size);
    PGGPM_ENSURE(batch.observations.rows() == observation_dim_ && batch.observations.cols() == n &&
                     batch.next_observations.rows() == observation_dim_ && batch.next_observations.cols() == n &&
                     batch.actions.rows() == action_dim_ && batch.actions.cols() == n && batch.terminated.size() == n,
                 "DDPG: batch dimensions do not match the agent (%lld-dimensional observations, %lld-dimensional "
                 "actions)",
                 static_cast<long long>(observation_dim_), static_cast<long long>(action_dim_));
    return n;
  }

  /// The critic input's action rows from the actor's tanh output t: u(a) = t when the
  /// critic sees normalized actions, else a = c + h ⊙ t.
  template <class T, class Input>
  void set_critic_actions_from_tanh(const T& t, Input& input) const {
    if (config_.normalized_critic_actions) input.bottomRows(action_dim_) = t;
    else input.bottomRows(action_dim_) = (action_scale_.asDiagonal() * t).colwise() + action_center_;
  }

  DDPGConfig config_;
  Index observation_dim_, action_dim_;
  Eigen::VectorXd action_low_, action_high_;
  Vector action_center_, action_scale_;
  Network actor_, critic_, target_actor_, target_critic_;
  nn::Adam<Scalar> actor_optimizer_, critic_optimizer_;
  Matrix critic_input_, dq_dinput_, dloss_daction_, observation_;
  Vector act_scratch_a_, act_scratch_b_;  // act()'s layer outputs (float: the single-vector kernel)
  Vector act_gather_value_;               // and its gathered inputs
  Eigen::VectorXi act_gather_column_;
  Row targets_, dloss_dq_;
  std::uint64_t updates_ = 0;
};

/// rl::DDPG's deterministic batched actor as a rollout actor: converts to the agent's
/// scalar and calls act_batch() in chunks of at most the network's batch capacity.
template <class Scalar = float>
class DDPGActor {
 public:
  explicit DDPGActor(DDPG<Scalar>& agent)
      : agent_(&agent),
        chunk_(agent.actor().max_batch()),
        obs_(agent.observation_dim(), agent.actor().max_batch()),
        act_(agent.action_dim(), agent.actor().max_batch()) {}

  void operator()(const Eigen::Ref<const Eigen::MatrixXd>& observations, Eigen::Ref<Eigen::MatrixXd> actions) {
    PGGPM_ENSURE(observations.rows() == agent_->observation_dim() && actions.rows() == agent_->action_dim() &&
                     actions.cols() == observations.cols(),
                 "DDPGActor: observations %lldx%lld and actions %lldx%lld do not match the agent (%lld, %lld)",
                 static_cast<long long>(observations.rows()), static_cast<long long>(observations.cols()),
                 static_cast<long long>(actions.rows()), static_cast<long long>(actions.cols()),
                 static_cast<long long>(agent_->observation_dim()), static_cast<long long>(agent_->action_dim()));
    for (Eigen::Index begin = 0; begin < observations.cols(); begin += chunk_) {
      const Eigen::Index n = std::min(chunk_, observations.cols() - begin);
      obs_.leftCols(n) = observations.middleCols(begin, n).template cast<Scalar>();
      agent_->act_batch(obs_.leftCols(n), act_.leftCols(n));
      actions.middleCols(begin, n) = act_.leftCols(n).template cast<double>();
    }
  }

 private:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  DDPG<Scalar>* agent_;
  Eigen::Index chunk_;
  Matrix obs_, act_;
};

}  // namespace pggpm::rl
