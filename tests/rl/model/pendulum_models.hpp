// SPDX-License-Identifier: MIT
#pragma once
// Stand-in models for the rollout and augmentation tests. They are fittable models
// (rl/model/concepts.hpp) without any GP code.
//
// TruePendulumModel: the "perfect model". For an observation [c, s, θ̇] and an action it
// steps a gymnasium Pendulum from (atan2(s, c), θ̇) and reports the resulting observation
// and reward with zero variance. Learning is simulated by counting: it is "empty" until
// add() has been called, and it records what it was given (for the fit tests).

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pggpm/envs/pendulum.hpp"
#include "pggpm/io/binary.hpp"

namespace pggpm::test {

/// Element-wise equality of two 3-vectors of any expression types (an element loop: GCC
/// 12 with AVX-512 warns falsely about vectorised fixed-size copies and comparisons).
template <class X, class Y>
bool same3(const X& x, const Y& y) {
  for (int i = 0; i < 3; ++i)
    if (static_cast<double>(x(i)) != static_cast<double>(y(i))) return false;
  return true;
}

struct TruePendulumModel {
  envs::Pendulum env{envs::Pendulum::kDefaultGravity};  // scratch: set_state before every step
  std::uint64_t samples = 0;                            // add() calls since the last reset()
  std::uint64_t resets = 0;
  std::vector<double> added_rewards;  // in add() order (reserved by the test when it matters)
  double variance = 0.0;              // reported predictive variance (both outputs)

  void predict(const Eigen::Ref<const Eigen::MatrixXd>& obs, const Eigen::Ref<const Eigen::MatrixXd>& act,
               Eigen::Ref<Eigen::MatrixXd> next, Eigen::Ref<Eigen::RowVectorXd> next_var,
               Eigen::Ref<Eigen::RowVectorXd> reward, Eigen::Ref<Eigen::RowVectorXd> reward_var) {
    for (Eigen::Index j = 0; j < obs.cols(); ++j) {
      env.set_state(std::atan2(obs(1, j), obs(0, j)), obs(2, j));
      const auto r = env.step(envs::Pendulum::Action(act(0, j)));
      for (int i = 0; i < 3; ++i) next(i, j) = r.observation[i];  // (element loop: GCC 12 AVX-512 false warning)
      if (next_var.size() > 0) next_var[j] = variance;
      if (reward.size() > 0) reward[j] = r.reward;
      if (reward_var.size() > 0) reward_var[j] = variance;
    }
  }
  void reset() {
    samples = 0;
    ++resets;
  }
  void add(const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&, double r,
           const Eigen::Ref<const Eigen::VectorXd>&) {
    ++samples;
    if (added_rewards.size() < added_rewards.capacity()) added_rewards.push_back(r);
  }
  bool empty() const { return samples == 0; }
  Eigen::Index transition_basis_size() const { return static_cast<Eigen::Index>(samples); }
  Eigen::Index reward_basis_size() const { return static_cast<Eigen::Index>(samples / 2); }
  std::string save() const {
    io::BinaryWriter w("TPMD", 1);
    w.pod(samples);
    w.pod(resets);
    w.pod(variance);
    return w.finish();
  }
  void load(std::string_view record) {
    io::BinaryReader r(record, "TPMD", 1, "true pendulum model");
    samples = r.pod<std::uint64_t>();
    resets = r.pod<std::uint64_t>();
    variance = r.pod<double>();
    r.expect_end();
  }
};

/// Predicts next = obs + drift (θ̇ += 1 by default) with variance = θ̇ of the input; the
/// reward is `reward_value` (−1) with variance `reward_variance`. For the early-stop and
/// projection tests.
struct DriftModel {
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d drift = Eigen::Vector3d(0, 0, 1);
  double reward_value = -1.0;
  double reward_variance = 0.0;
  double nan_above = INFINITY;  // predicts NaN when the input θ̇ exceeds this

  void predict(const Eigen::Ref<const Eigen::MatrixXd>& obs, const Eigen::Ref<const Eigen::MatrixXd>&,
               Eigen::Ref<Eigen::MatrixXd> next, Eigen::Ref<Eigen::RowVectorXd> next_var,
               Eigen::Ref<Eigen::RowVectorXd> reward, Eigen::Ref<Eigen::RowVectorXd> reward_var) const {
    for (Eigen::Index j = 0; j < obs.cols(); ++j) {
      next.col(j) = obs.col(j).cwiseProduct(scale) + drift;
      if (obs(2, j) > nan_above) next(0, j) = NAN;
      if (next_var.size() > 0) next_var[j] = obs(2, j);
      if (reward.size() > 0) reward[j] = reward_value;
      if (reward_var.size() > 0) reward_var[j] = reward_variance;
    }
  }
};

}  // namespace pggpm::test
