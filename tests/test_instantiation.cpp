// SPDX-License-Identifier: MIT
// Every class template of the library, explicitly instantiated (all its members compiled)
// over float and double and over fixed and dynamic sizes; then the float and dynamic
// versions are checked against the double, fixed-size ones on the same small problem.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "eigen_matchers.hpp"
#include "pggpm/pggpm.hpp"

namespace pggpm {
constexpr int Dyn = Eigen::Dynamic;

template class gp::SquaredExponentialKernel<4, double>;
template class gp::SquaredExponentialKernel<4, float>;
template class gp::SquaredExponentialKernel<Dyn, double>;
template class gp::SquaredExponentialKernel<Dyn, float>;
template class gp::AffineScaling<3, double>;
template class gp::AffineScaling<Dyn, float>;
template class gp::SparseOnlineGP<3, 1, 3, double>;
template class gp::SparseOnlineGP<3, 1, 3, float>;
template class gp::SparseOnlineGP<3, 1, 1, double>;
template class gp::SparseOnlineGP<Dyn, Dyn, Dyn, double>;
template class gp::SparseOnlineGP<Dyn, Dyn, Dyn, float>;
template class gp::TransitionRewardGP<3, 1, double>;
template class gp::TransitionRewardGP<3, 1, float>;
template class gp::TransitionRewardGP<Dyn, Dyn, double>;

template class nn::DenseLayer<float>;
template class nn::DenseLayer<double>;
template class nn::MLP<float>;
template class nn::MLP<double>;
template class nn::Adam<float>;
template class nn::Adam<double>;

template struct rl::ReplayBatch<float>;
template struct rl::ReplayBatch<double>;
template class rl::ReplayBuffer<float>;
template class rl::ReplayBuffer<double>;
template class rl::DDPG<float>;
template class rl::DDPG<double>;
template class rl::DDPGActor<float>;
template class rl::DDPGActor<double>;
template class rl::model::GPRolloutModel<3, 1>;
template class rl::model::ImaginaryRollout<envs::Pendulum, float>;
template class rl::model::ImaginaryRollout<envs::Pendulum, double>;
template class rl::model::ModelAugmentation<envs::Pendulum, rl::model::GPRolloutModel<3, 1>, float>;
template class rl::model::ModelAugmentation<envs::Pendulum, rl::model::GPRolloutModel<3, 1>, double>;
// TrainingLoop<envs::Pendulum, float> is instantiated in src/prebuilt/ (pggpm::prebuilt_loops).
template class rl::TrainingLoop<envs::Pendulum, double>;

namespace {

// The same 30 samples of a smooth function of x = [s; a] (S = 3, A = 1) into a GP of
// each kind: the predictions agree with the double, fixed-size GP (float to its precision).
template <class GP>
Eigen::VectorXd gp_means() {
  using S = typename GP::Scalar;
  gp::SparseOnlineGPConfig c;
  c.kernel.length_scales = Eigen::VectorXd::Constant(1, 1.5);
  c.budget = 20;
  GP g(c, 3, 1, 3);
  for (int i = 0; i < 30; ++i) {
    const double u = 0.37 * i, v = std::sin(1.3 * i), w = std::cos(0.7 * i);
    typename GP::Input x(4);
    x << S(std::sin(u)), S(v), S(w), S(0.5 * v * w);
    typename GP::Output y(3);
    y << S(std::sin(u) * v), S(v + w), S(w * w);
    (void)g.add(x, y);
  }
  Eigen::VectorXd out(12);
  for (int k = 0; k < 4; ++k) {
    typename GP::Input x(4);
    x << S(0.1 * k), S(0.2), S(-0.3 * k), S(0.1);
    typename GP::Output mean(3);
    g.predict(x, mean);
    out.segment(3 * k, 3) = mean.template cast<double>();
  }
  return out;
}

TEST(Instantiation, SparseOnlineGPAgreesAcrossScalarsAndSizes) {
  const Eigen::VectorXd reference = gp_means<gp::SparseOnlineGP<3, 1, 3, double>>();
  EXPECT_TRUE(test::IsNear(gp_means<gp::SparseOnlineGP<Dyn, Dyn, Dyn, double>>(), reference, 1e-12));
  EXPECT_TRUE(test::IsNear(gp_means<gp::SparseOnlineGP<3, 1, 3, float>>(), reference, 1e-3));
  EXPECT_TRUE(test::IsNear(gp_means<gp::SparseOnlineGP<Dyn, Dyn, Dyn, float>>(), reference, 1e-3));
  EXPECT_GT(reference.cwiseAbs().maxCoeff(), 1e-2) << "a zero mean would agree trivially";
}

// One DDPG agent per scalar from the same stream: the same actions (float to its precision).
template <class Scalar>
Eigen::VectorXd ddpg_actions() {
  rl::DDPGConfig c;
  c.actor_hidden = {16, 8};
  c.critic_hidden = {16};
  c.batch_size = 4;
  Pcg64 rng(5);
  rl::DDPG<Scalar> agent(3, Eigen::VectorXd::Constant(1, -2), Eigen::VectorXd::Constant(1, 2), c, rng);
  Eigen::VectorXd out(5);
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector3d s(std::cos(k), std::sin(k), 0.5 * k - 1);
    Eigen::Matrix<double, 1, 1> a;
    agent.act(s, a);
    out[k] = a[0];
  }
  return out;
}

TEST(Instantiation, DDPGAgreesAcrossScalars) {
  const Eigen::VectorXd d = ddpg_actions<double>(), f = ddpg_actions<float>();
  EXPECT_TRUE(test::IsNear(f, d, 1e-5));
  EXPECT_GT(d.cwiseAbs().maxCoeff(), 1e-4) << "a zero policy would agree trivially";
}

}  // namespace
}  // namespace pggpm
