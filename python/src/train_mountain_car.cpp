// SPDX-License-Identifier: MIT
// pggpm.train on MountainCarContinuous-v0.
#include "pggpm/envs/mountain_car.hpp"
#include "train_on.hpp"

namespace pggpm::python {

TrainOutcome train_mountain_car(experiment::Settings& s, TrainCall& call) {
  return train_on<envs::MountainCarContinuous>(s, call);
}

}  // namespace pggpm::python
