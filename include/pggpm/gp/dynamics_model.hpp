// SPDX-License-Identifier: MIT
#pragma once
// The former name of gp::TransitionRewardGP (gp/transition_reward_gp.hpp), kept until
// every caller has moved.

#include "pggpm/gp/transition_reward_gp.hpp"

namespace pggpm::gp {

using DynamicsModelConfig = TransitionRewardGPConfig;
template <int StateDim, int ActionDim, class Scalar = double>
using DynamicsModel = TransitionRewardGP<StateDim, ActionDim, Scalar>;

}  // namespace pggpm::gp
