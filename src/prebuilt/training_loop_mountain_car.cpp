// SPDX-License-Identifier: MIT
// pggpm::prebuilt_loops: TrainingLoop<envs::MountainCarContinuous, float>, compiled once for the programs
// that link the library (include/pggpm/rl/prebuilt_loops.hpp).
#include "pggpm/envs/mountain_car.hpp"
#include "pggpm/rl/training_loop.hpp"

template class pggpm::rl::TrainingLoop<pggpm::envs::MountainCarContinuous, float>;
