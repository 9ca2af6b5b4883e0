// SPDX-License-Identifier: MIT
#pragma once
// pggpm.train's runner: the experiment layer (experiment/run.hpp) on one environment type,
// with the GIL released while the runs train on their threads. Each environment's
// instantiation is a file of its own (train_<env>.cpp), so that they compile in parallel;
// train.cpp binds the entry point.

#include <nanobind/nanobind.h>

#include <string>

#include "pggpm/experiment/run.hpp"
#include "pggpm/experiment/settings.hpp"

namespace pggpm::python {

namespace nb = nanobind;

/// What one call gives the runner besides the settings.
struct TrainCall {
  experiment::Options options;  ///< out, jobs, resume, ... (progress and stop: the runner's)
  nb::object progress;          ///< None, or a callable (text: str, final: bool)
};

/// The outcome, for train.cpp to turn into a return value or an exception.
struct TrainOutcome {
  experiment::Result result;
  bool interrupted_by_user = false;  ///< KeyboardInterrupt (Ctrl-C) while the runs trained
};

TrainOutcome train_pendulum(experiment::Settings& s, TrainCall& call);      // train_pendulum.cpp
TrainOutcome train_mountain_car(experiment::Settings& s, TrainCall& call);  // train_mountain_car.cpp
TrainOutcome train_lunar_lander(experiment::Settings& s, TrainCall& call);  // train_lunar_lander.cpp

/// plan() (its refusals are ValueError), then run() on a thread of its own while this one
/// waits with the GIL released, looking for Ctrl-C every 0.1 s (Python runs signal
/// handlers on the main thread only): Ctrl-C stops every run after its episode, as SIGINT
/// does train_pendulum's. The progress callable is called with the GIL held, from the runs'
/// threads; an exception it raises stops the runs and is raised here.
template <class Env>
TrainOutcome train_on(experiment::Settings& s, TrainCall& call, experiment::Environment<Env> environment = {});

}  // namespace pggpm::python
