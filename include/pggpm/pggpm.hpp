// SPDX-License-Identifier: MIT
#pragma once
// Umbrella header: the whole header-only library. Each header also compiles on its own;
// include only what you use to keep build times short.

#include "pggpm/version.hpp"

#include "pggpm/core/assert.hpp"
#include "pggpm/core/fp.hpp"
#include "pggpm/core/rng.hpp"

#include "pggpm/io/binary.hpp"
#include "pggpm/io/file.hpp"
#include "pggpm/io/record.hpp"
#include "pggpm/io/rng_record.hpp"

#include "pggpm/envs/environment.hpp"
#include "pggpm/envs/mountain_car.hpp"
#include "pggpm/envs/pendulum.hpp"
#include "pggpm/envs/step_result.hpp"

#include "pggpm/gp/kernel.hpp"
#include "pggpm/gp/scaling.hpp"
#include "pggpm/gp/sparse_online_gp.hpp"
#include "pggpm/gp/transition_reward_gp.hpp"

#include "pggpm/nn/activation.hpp"
#include "pggpm/nn/adam.hpp"
#include "pggpm/nn/dense.hpp"
#include "pggpm/nn/export_c.hpp"
#include "pggpm/nn/freeze.hpp"
#include "pggpm/nn/frozen_policy.hpp"
#include "pggpm/nn/init.hpp"
#include "pggpm/nn/mlp.hpp"
#include "pggpm/nn/vector_forward.hpp"

#include "pggpm/rl/ddpg.hpp"
#include "pggpm/rl/ddpg_actor.hpp"
#include "pggpm/rl/ddpg_config.hpp"
#include "pggpm/rl/model/augmentation.hpp"
#include "pggpm/rl/model/concepts.hpp"
#include "pggpm/rl/model/gp_rollout_model.hpp"
#include "pggpm/rl/model/imaginary_rollout.hpp"
#include "pggpm/rl/noise.hpp"
#include "pggpm/rl/presets.hpp"
#include "pggpm/rl/replay_buffer.hpp"
#include "pggpm/rl/training_loop.hpp"
