#pragma once
// An experiment-local model for GPAcceleration, built directly on gp::SparseOnlineGP
// while gp/dynamics_model.hpp (the GP helper's transition + reward pair) is not in the
// tree: a transition GP on Δobservation targets and a reward GP, both on x = [s; a].
// It satisfies is_acceleration_model_v; the library adapter for DynamicsModel will
// replace it.

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "pggpm/gp/sparse_online_gp.hpp"
#include "pggpm/io/binary.hpp"

namespace pggpm::experiments {

template <int S, int A>
class GPPairModel {
 public:
  using Transition = gp::SparseOnlineGP<S, A, S>;
  using Reward = gp::SparseOnlineGP<S, A, 1>;

  GPPairModel(const gp::SparseOnlineGPConfig& transition, const gp::SparseOnlineGPConfig& reward,
              bool observation_noise_in_variance = false, Eigen::Index max_batch = 1024)
      : transition_(transition), reward_(reward), noisy_(observation_noise_in_variance),
        x_(S + A, max_batch), dmean_(S, max_batch), rmean_(1, max_batch), var_(max_batch) {}

  void predict(const Eigen::Ref<const Eigen::MatrixXd>& obs, const Eigen::Ref<const Eigen::MatrixXd>& act,
               Eigen::Ref<Eigen::MatrixXd> next, Eigen::Ref<Eigen::RowVectorXd> next_var,
               Eigen::Ref<Eigen::RowVectorXd> reward, Eigen::Ref<Eigen::RowVectorXd> reward_var) {
    const Eigen::Index n = obs.cols();
    PGGPM_ENSURE(n <= x_.cols(), "GPPairModel: batch of %lld, at most %lld", static_cast<long long>(n),
                 static_cast<long long>(x_.cols()));
    auto x = x_.leftCols(n);
    x.topRows(S) = obs;
    x.bottomRows(A) = act;
    auto v = var_.head(n);
    if (next_var.size() > 0) {
      transition_.predict(x, dmean_.leftCols(n), v);
      next_var = v.transpose().array() + (noisy_ ? transition_.noise_variance() : 0.0);
    } else {
      transition_.predict_mean(x, dmean_.leftCols(n));
    }
    next = obs + dmean_.leftCols(n);
    if (reward.size() > 0) {
      if (reward_var.size() > 0) {
        reward_.predict(x, rmean_.leftCols(n), v);
        reward_var = v.transpose().array() + (noisy_ ? reward_.noise_variance() : 0.0);
      } else {
        reward_.predict_mean(x, rmean_.leftCols(n));
      }
      reward = rmean_.leftCols(n);
    }
  }

  void reset() {
    transition_.reset();
    reward_.reset();
  }
  void add(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& a, double r,
           const Eigen::Ref<const Eigen::VectorXd>& s_next) {
    Eigen::Matrix<double, S + A, 1> x;
    x.template head<S>() = s;
    x.template tail<A>() = a;
    const Eigen::Matrix<double, S, 1> d = s_next - s;
    transition_.add(x, d);
    reward_.add(x, Eigen::Matrix<double, 1, 1>(r));
  }
  bool empty() const { return transition_.empty(); }
  Eigen::Index transition_basis_size() const { return transition_.size(); }
  Eigen::Index reward_basis_size() const { return reward_.size(); }
  std::string save() const {
    io::BinaryWriter w("GPPM", 1);
    w.record(transition_.save());
    w.record(reward_.save());
    return w.finish();
  }
  void load(std::string_view record) {
    io::BinaryReader r(record, "GPPM", 1, "GP pair model");
    const auto t = r.record(), w = r.record();
    r.expect_end();
    transition_.load(t);
    reward_.load(w);
  }

 private:
  Transition transition_;
  Reward reward_;
  bool noisy_;
  Eigen::Matrix<double, S + A, Eigen::Dynamic> x_;
  Eigen::Matrix<double, S, Eigen::Dynamic> dmean_;
  Eigen::Matrix<double, 1, Eigen::Dynamic> rmean_;
  Eigen::VectorXd var_;
};

}  // namespace pggpm::experiments
