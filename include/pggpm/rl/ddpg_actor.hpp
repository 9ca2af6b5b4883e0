// SPDX-License-Identifier: MIT
#pragma once
// DDPGActor: rl::DDPG's deterministic policy as the rollout actor of
// rl/model/imaginary_rollout.hpp (double observations in, double actions out).

#include <Eigen/Core>
#include <algorithm>

#include "pggpm/core/assert.hpp"
#include "pggpm/rl/ddpg.hpp"

namespace pggpm::rl {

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
