// SPDX-License-Identifier: MIT
// pggpm::prebuilt_loops: TrainingLoop<envs::Pendulum, float>, compiled once for the programs
// that link the library (include/pggpm/rl/prebuilt_loops.hpp).
#include "pggpm/envs/pendulum.hpp"
#include "pggpm/rl/training_loop.hpp"

template class pggpm::rl::TrainingLoop<pggpm::envs::Pendulum, float>;
