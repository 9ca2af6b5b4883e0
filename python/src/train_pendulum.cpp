// SPDX-License-Identifier: MIT
// pggpm.train on Pendulum-v1, with the hanging start's return in eval_hanging.
#include "pggpm/envs/pendulum.hpp"
#include "pggpm/experiment/pendulum.hpp"
#include "train_on.hpp"

namespace pggpm::python {

TrainOutcome train_pendulum(experiment::Settings& s, TrainCall& call) {
  experiment::Environment<envs::Pendulum> environment;
  environment.fixed_start_return = experiment::hanging_return;
  return train_on<envs::Pendulum>(s, call, environment);
}

}  // namespace pggpm::python
