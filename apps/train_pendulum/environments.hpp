// SPDX-License-Identifier: MIT
// train_pendulum's environments: what main.cpp's table holds for each, and their training
// entry points. Each entry point is train_on<Env> (train_on.hpp) in a translation unit of its
// own (env_<name>.cpp), so that the instantiations of the experiment runner, most of the
// program's build, compile in parallel.
#pragma once

#include <atomic>

#include "pggpm/experiment/settings.hpp"

#include "pggpm/experiment/run.hpp"
#include "pggpm/rl/ddpg.hpp"

namespace pggpm::apps::train_pendulum {

using experiment::EnvDefaults;
using experiment::Settings;

/// One environment of the tool: its defaults, its training, the fixed start whose return
/// fills eval_hanging (null: none) and its plot's title (empty: episodes on the x axis;
/// else real steps, for episodes of different lengths).
struct Registered {
  EnvDefaults defaults;
  int (*train)(Settings&, experiment::Options, bool plot, const Registered&);
  double (*fixed_start_return)(rl::DDPG<float>&);
  const char* plot_title;
};

/// Set by SIGINT (main.cpp): every run stops after its current episode and checkpoints.
extern std::atomic<bool> g_interrupted;

int train_pendulum_env(Settings& s, experiment::Options o, bool plot, const Registered& reg);  // env_pendulum.cpp
int train_lunar_lander(Settings& s, experiment::Options o, bool plot, const Registered& reg);  // env_lunar_lander.cpp
int train_mountain_car(Settings& s, experiment::Options o, bool plot, const Registered& reg);  // env_mountain_car.cpp

}  // namespace pggpm::apps::train_pendulum
