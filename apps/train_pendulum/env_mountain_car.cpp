// SPDX-License-Identifier: MIT
// train_pendulum --env mountain_car: MountainCarContinuous-v0.
#include "train_on.hpp"

#include "pggpm/envs/mountain_car.hpp"

namespace pggpm::apps::train_pendulum {

int train_mountain_car(Settings& s, experiment::Options o, bool plot, const Registered& reg) {
  return train_on<envs::MountainCarContinuous>(s, std::move(o), plot, reg);
}

}  // namespace pggpm::apps::train_pendulum
