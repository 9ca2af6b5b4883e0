// SPDX-License-Identifier: MIT
#pragma once
// The training loops that the compiled library pggpm::prebuilt_loops (src/prebuilt/) holds:
// TrainingLoop<Env, float> with its default GP model for Pendulum, the mountain car and,
// when the build has Box2D, the lander. A program that links that library gets
// PGGPM_PREBUILT_LOOPS defined, and rl/training_loop.hpp then includes this header, whose
// explicit instantiation declarations make the program use the library's copy instead of
// compiling its own (about a minute of GCC at -O3 per program, docs/measurements.md §10).
// A program that does not link it compiles the loops it uses, as before: the core stays
// header-only.
#include "pggpm/envs/mountain_car.hpp"
#include "pggpm/envs/pendulum.hpp"
#include "pggpm/rl/training_loop.hpp"
#if defined(PGGPM_PREBUILT_LANDER_LOOP)
#include "pggpm/envs/lunar_lander.hpp"
#endif

namespace pggpm::rl {

extern template class TrainingLoop<envs::Pendulum, float>;
extern template class TrainingLoop<envs::MountainCarContinuous, float>;
#if defined(PGGPM_PREBUILT_LANDER_LOOP)
extern template class TrainingLoop<envs::LunarLander, float>;
#endif

}  // namespace pggpm::rl
