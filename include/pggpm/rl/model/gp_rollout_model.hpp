// SPDX-License-Identifier: MIT
#pragma once
// GPRolloutModel: the paper's model M, a transition GP and a reward GP
// (gp::TransitionRewardGP), as the fittable rollout model of concepts.hpp: what
// ModelAugmentation fits and ImaginaryRollout rolls out. The default model of
// rl::TrainingLoop.
//
//   predict   TransitionRewardGP::predict into preallocated buffers; the rollout's one variance
//             per input is the largest of the S per-entry next-state variances (the
//             conservative choice for the variance bound; sampling then draws every entry
//             with that variance). Reward mean and variance pass through.
//   add       TransitionRewardGP::add (one real transition, in the order ModelAugmentation fits B).
//
// The model's scalings must be fixed at construction (kNone or kBounds): ModelAugmentation
// adds transitions one at a time, so kStatistics scaling (frozen from the first batch)
// is refused here. predict() allocates nothing for batches up to max_batch.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <utility>

#include "pggpm/core/assert.hpp"
#include "pggpm/gp/transition_reward_gp.hpp"

namespace pggpm::rl {

template <int S, int A>
class GPRolloutModel {
 public:
  using GP = gp::TransitionRewardGP<S, A, double>;
  using TransitionGP = typename GP::TransitionGP;
  using RewardGP = typename GP::RewardGP;

  /// A new (empty) model from its configuration; predict() takes up to max_batch columns.
  explicit GPRolloutModel(const gp::TransitionRewardGPConfig& config, Eigen::Index max_batch = 1024)
      : GPRolloutModel(GP(config), max_batch) {}

  /// Wraps an existing GP pair (which may already hold samples).
  explicit GPRolloutModel(GP gp, Eigen::Index max_batch = 1024)
      : gp_(std::move(gp)),
        mean_(S, max_batch),
        variance_(S, max_batch),
        reward_(max_batch),
        reward_variance_(max_batch),
        states_(S, max_batch),
        actions_(A, max_batch) {
    PGGPM_ENSURE(gp_.scaling_frozen(),
                 "GPRolloutModel: the model's scaling must be fixed (kNone or kBounds), not kStatistics");
    PGGPM_ENSURE(max_batch >= 1, "GPRolloutModel: max_batch must be at least 1");
  }

  /// The transition and reward GPs together (scalings, targets, save/load).
  const GP& gp() const { return gp_; }
  /// The transition GP (the S outputs of s' or Δs on x = [s; a]).
  const TransitionGP& transition() const { return gp_.transition(); }
  /// The reward GP.
  const RewardGP& reward() const { return gp_.reward(); }

  void predict(const Eigen::Ref<const Eigen::MatrixXd>& obs, const Eigen::Ref<const Eigen::MatrixXd>& act,
               Eigen::Ref<Eigen::MatrixXd> next, Eigen::Ref<Eigen::RowVectorXd> next_var,
               Eigen::Ref<Eigen::RowVectorXd> reward, Eigen::Ref<Eigen::RowVectorXd> reward_var) {
    const Eigen::Index n = obs.cols();
    PGGPM_ENSURE(n <= mean_.cols(), "GPRolloutModel::predict: batch of %lld, at most %lld", static_cast<long long>(n),
                 static_cast<long long>(mean_.cols()));
    PGGPM_ENSURE(obs.rows() == S && act.rows() == A && act.cols() == n,
                 "GPRolloutModel::predict: observations %lldx%lld, actions %lldx%lld (expected %d and %d rows)",
                 static_cast<long long>(obs.rows()), static_cast<long long>(n), static_cast<long long>(act.rows()),
                 static_cast<long long>(act.cols()), S, A);
    states_.leftCols(n) = obs;  // fixed-row copies: TransitionRewardGP takes S×n / A×n batches
    actions_.leftCols(n) = act;
    // Only what the caller asks for (the variances are the expensive part).
    gp_.predict(states_.leftCols(n), actions_.leftCols(n), mean_.leftCols(n),
                variance_.leftCols(next_var.size() > 0 ? n : 0), reward_.head(reward.size() > 0 ? n : 0),
                reward_variance_.head(reward_var.size() > 0 ? n : 0));
    next = mean_.leftCols(n);
    if (next_var.size() > 0) next_var = variance_.leftCols(n).colwise().maxCoeff();
    if (reward.size() > 0) reward = reward_.head(n).transpose();
    if (reward_var.size() > 0) reward_var = reward_variance_.head(n).transpose();
  }

  void reset() { gp_.reset(); }
  void add(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& a, double r,
           const Eigen::Ref<const Eigen::VectorXd>& s_next) {
    gp_.add(s, a, r, s_next);
  }
  bool empty() const { return gp_.transition().empty(); }
  Eigen::Index transition_basis_size() const { return gp_.transition().size(); }
  Eigen::Index reward_basis_size() const { return gp_.reward().size(); }
  std::string save() const { return gp_.save(); }
  void load(std::string_view record) { gp_.load(record); }

 private:
  GP gp_;
  Eigen::Matrix<double, S, Eigen::Dynamic> mean_, variance_;
  Eigen::VectorXd reward_, reward_variance_;
  Eigen::Matrix<double, S, Eigen::Dynamic> states_;
  Eigen::Matrix<double, A, Eigen::Dynamic> actions_;
};

}  // namespace pggpm::rl
