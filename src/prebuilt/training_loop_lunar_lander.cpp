// SPDX-License-Identifier: MIT
// pggpm::prebuilt_loops: TrainingLoop<envs::LunarLander, float>, compiled once for the
// programs that link the library (include/pggpm/rl/prebuilt_loops.hpp), when the build has
// the Box2D environments.
#include "pggpm/envs/lunar_lander.hpp"
#include "pggpm/rl/training_loop.hpp"

template class pggpm::rl::TrainingLoop<pggpm::envs::LunarLander, float>;
