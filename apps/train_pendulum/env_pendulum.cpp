// SPDX-License-Identifier: MIT
// train_pendulum --env pendulum (the default): Pendulum-v1, with the hanging start's return.
#include "train_on.hpp"

#include "pggpm/envs/pendulum.hpp"

namespace pggpm::apps::train_pendulum {

int train_pendulum_env(Settings& s, experiment::Options o, bool plot, const Registered& reg) {
  return train_on<envs::Pendulum>(s, std::move(o), plot, reg);
}

}  // namespace pggpm::apps::train_pendulum
