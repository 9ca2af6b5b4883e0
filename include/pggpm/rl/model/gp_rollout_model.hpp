#pragma once
// GPDynamicsAdapter: gp::DynamicsModel (the transition + reward GP pair) as the Model of
// rl/imaginary_rollout.hpp and rl/gp_acceleration.hpp.
//
//   predict   DynamicsModel::predict into preallocated buffers; the rollout's one variance
//             per input is the largest of the S per-entry next-state variances (the
//             conservative choice for the variance bound; sampling then draws every entry
//             with that variance). Reward mean and variance pass through.
//   add       DynamicsModel::add (one real transition, in the order GPAcceleration fits B).
//
// The model's scalings must be fixed at construction (kNone or kBounds): GPAcceleration
// adds transitions one at a time, so kStatistics scaling (frozen from the first batch)
// is refused here. predict() allocates nothing for batches up to max_batch.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <utility>

#include "pggpm/core/assert.hpp"
#include "pggpm/gp/dynamics_model.hpp"

namespace pggpm::rl {

template <int S, int A>
class GPDynamicsAdapter {
 public:
  using Model = gp::DynamicsModel<S, A, double>;

  explicit GPDynamicsAdapter(Model model, Eigen::Index max_batch = 1024)
      : model_(std::move(model)),
        mean_(S, max_batch),
        variance_(S, max_batch),
        reward_(max_batch),
        reward_variance_(max_batch),
        states_(S, max_batch),
        actions_(A, max_batch) {
    PGGPM_ENSURE(model_.scaling_frozen(),
                 "GPDynamicsAdapter: the model's scaling must be fixed (kNone or kBounds), not kStatistics");
    PGGPM_ENSURE(max_batch >= 1, "GPDynamicsAdapter: max_batch must be at least 1");
  }

  const Model& model() const { return model_; }

  void predict(const Eigen::Ref<const Eigen::MatrixXd>& obs, const Eigen::Ref<const Eigen::MatrixXd>& act,
               Eigen::Ref<Eigen::MatrixXd> next, Eigen::Ref<Eigen::RowVectorXd> next_var,
               Eigen::Ref<Eigen::RowVectorXd> reward, Eigen::Ref<Eigen::RowVectorXd> reward_var) {
    const Eigen::Index n = obs.cols();
    PGGPM_ENSURE(n <= mean_.cols(), "GPDynamicsAdapter::predict: batch of %lld, at most %lld",
                 static_cast<long long>(n), static_cast<long long>(mean_.cols()));
    PGGPM_ENSURE(obs.rows() == S && act.rows() == A && act.cols() == n,
                 "GPDynamicsAdapter::predict: observations %lldx%lld, actions %lldx%lld (expected %d and %d rows)",
                 static_cast<long long>(obs.rows()), static_cast<long long>(n), static_cast<long long>(act.rows()),
                 static_cast<long long>(act.cols()), S, A);
    states_.leftCols(n) = obs;  // fixed-row copies: DynamicsModel takes S×n / A×n batches
    actions_.leftCols(n) = act;
    model_.predict(states_.leftCols(n), actions_.leftCols(n), mean_.leftCols(n), variance_.leftCols(n),
                   reward_.head(n), reward_variance_.head(n));
    next = mean_.leftCols(n);
    if (next_var.size() > 0) next_var = variance_.leftCols(n).colwise().maxCoeff();
    if (reward.size() > 0) reward = reward_.head(n).transpose();
    if (reward_var.size() > 0) reward_var = reward_variance_.head(n).transpose();
  }

  void reset() { model_.reset(); }
  void add(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& a, double r,
           const Eigen::Ref<const Eigen::VectorXd>& s_next) {
    model_.add(s, a, r, s_next);
  }
  bool empty() const { return model_.transition().empty(); }
  Eigen::Index transition_basis_size() const { return model_.transition().size(); }
  Eigen::Index reward_basis_size() const { return model_.reward().size(); }
  std::string save() const { return model_.save(); }
  void load(std::string_view record) { model_.load(record); }

 private:
  Model model_;
  Eigen::Matrix<double, S, Eigen::Dynamic> mean_, variance_;
  Eigen::VectorXd reward_, reward_variance_;
  Eigen::Matrix<double, S, Eigen::Dynamic> states_;
  Eigen::Matrix<double, A, Eigen::Dynamic> actions_;
};

}  // namespace pggpm::rl
