// SPDX-License-Identifier: MIT
// train_pendulum: PGGPM (paper Algorithm 2) against plain DDPG (the same rl::TrainingLoop
// with the model off) and DDPG at PGGPM's update ratio (ddpg_r<N>), over seeds, on Pendulum-v1
// (the paper's Fig. 3; the default), LunarLanderContinuous-v3 or MountainCarContinuous-v0.
// The flags fill an experiment::Spec; the training, the run directory and its files are the
// experiment layer's (experiment/run.hpp, docs/experiment.md). An environment is one line
// of kEnvironments below and one file, env_<name>.cpp, that instantiates train_on.hpp for it.
//
//   train_pendulum                                   # the default comparison (README)
//   train_pendulum --algo pggpm --seeds 0-9 --episodes 30 --jobs 2 --out out/pendulum
//   train_pendulum --config my.json --horizon 3      # a JSON file; flags override it
//
// Every configuration field is a flag of the same name (--help lists them) and a key of
// the JSON config file, named after its place in rl::LoopConfig (updates.with_model.
// per_real_step, exploration.sigma, ...); the older names are aliases (experiment/settings.hpp). Sizes are bounded and
// the memory they need is estimated before anything is allocated (experiment/run_sizes.hpp). --out belongs to one
// process (an exclusive lock); it must be empty, or hold a run of the same configuration (--resume), or a previous run
// whose outputs --overwrite removes (experiment/outputs.hpp). Writes to
// --out: config.json (the resolved configuration, a valid --config file), runs/<stem>.csv
// (each run's rows as its episodes end), checkpoints/<stem>.ckpt (every --checkpoint_every
// episodes and on Ctrl-C; --resume continues from them), policies/<stem>.pggpm (each run's
// final actor, an nn::FrozenPolicy record), episodes.csv (experiment/tidy_csv.hpp) and
// summary.json (experiment/summary.hpp); then prints the summary table and draws the
// learning curves with tools/plot_learning_curves.py through the project's .venv.
// On the pendulum, eval_hanging is the return from the hanging start (θ = π, θ̇ = 0).
// Exit codes: 0 all runs finished; 2 bad flags or configuration; 3 some runs failed
// (each is named with its cause; the others finish and are kept); 130 interrupted
// (Ctrl-C: every run finishes its episode and checkpoints); 1 anything else.
//
// Each (algorithm, seed) run is a pure function of (configuration, seed): the CSV bytes
// do not depend on --jobs or on resumes, except the wall_seconds column (docs/sweeps.md).

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_main.hpp"
#include "cli_config.hpp"
#include "environments.hpp"

#include "pggpm/experiment/pendulum.hpp"
#include "pggpm/io/file.hpp"
#include "pggpm/version.hpp"

namespace pggpm::apps::train_pendulum {
std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }
}  // namespace pggpm::apps::train_pendulum

namespace {

namespace experiment = pggpm::experiment;
using pggpm::apps::train_pendulum::Registered;
using pggpm::experiment::ConfigBinder;
using pggpm::experiment::Settings;
namespace tp = pggpm::apps::train_pendulum;

/// The environments, one line each: defaults (experiment/settings.hpp), training, fixed start, plot title.
const Registered kEnvironments[] = {
    {experiment::kPendulumDefaults, tp::train_pendulum_env, experiment::hanging_return, ""},
    {experiment::kLunarLanderDefaults, tp::train_lunar_lander, nullptr, "LunarLanderContinuous-v3"},
    {experiment::kMountainCarDefaults, tp::train_mountain_car, nullptr, "MountainCarContinuous-v0"},
};
static_assert(std::size(kEnvironments) == std::size(experiment::kEnvDefaults), "an environment without its training");

/// The environment asked for: --env on the command line, else the JSON config's "env",
/// else the first registered. (Settings' defaults depend on it, so it is known before
/// binding; an unreadable config file is reported later by the binder.)
std::string requested_env(int argc, char** argv) {
  if (const auto env = pggpm::apps::find_config_path(argc, argv, "--env", "a value: " + experiment::env_names()))
    return *env;
  if (const auto path = pggpm::apps::find_config_path(argc, argv)) {
    try {
      const nlohmann::json j = nlohmann::json::parse(pggpm::io::read_file(*path, std::size_t{1} << 20));
      if (j.is_object() && j.contains("env") && j["env"].is_string()) return j["env"].get<std::string>();
    } catch (const std::exception&) {
    }
  }
  return kEnvironments[0].defaults.name;
}

int train(int argc, char** argv) {
  std::string env;
  try {
    env = requested_env(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_pendulum: %s\n", e.what());
    return pggpm::apps::kExitBadInput;
  }
  const Registered* reg = nullptr;
  for (const Registered& r : kEnvironments)
    if (env == r.defaults.name) reg = &r;
  if (!reg) {
    std::fprintf(stderr, "train_pendulum: invalid configuration: env must be %s (got '%s')\n",
                 experiment::env_names().c_str(), experiment::detail::excerpt(env).c_str());
    return pggpm::apps::kExitBadInput;
  }
  Settings s(reg->defaults);
  ConfigBinder binder;
  bind_all(binder, s);
  experiment::Options o;
  o.out = "out/" + env;
  bool plot = true;
  std::string config_path;

  CLI::App app{
      "PGGPM (paper Algorithm 2) against plain DDPG on Pendulum-v1 (or, with --env lunar_lander or\n"
      "mountain_car, LunarLanderContinuous-v3 or MountainCarContinuous-v0): learning curves over seeds.\n"
      "With no flags: PGGPM, DDPG and DDPG at PGGPM's update ratio, seeds 0-9, 30 episodes."};
  app.set_version_flag("--version", std::string("train_pendulum (pggpm) ") + pggpm::version_string());
  app.add_option("--config", config_path, "JSON config file (keys = flag names); flags override it");
  app.add_option("--out", o.out, "output directory (episodes.csv, config.json, summary.json, plots)")
      ->capture_default_str();
  app.add_option("--jobs", o.jobs, "runs in parallel (0 = one per core)")->capture_default_str();
  app.add_option("--plot", plot, "draw the learning curves with tools/plot_learning_curves.py (true/false)")
      ->capture_default_str();
  app.add_option("--checkpoint_every", o.checkpoint_every,
                 "write each run's full state to checkpoints/ every N episodes (0: only on Ctrl-C)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--resume", o.resume, "continue the run in --out (same configuration) from its checkpoints");
  app.add_flag("--overwrite", o.overwrite, "remove the previous run's outputs in --out first");
  // 1. the JSON file over the defaults, 2. the flags over the file.
  if (const auto path = pggpm::apps::find_config_path(argc, argv)) binder.apply_json_file(*path);
  pggpm::apps::add_cli_options(binder, app);
  CLI11_PARSE(app, argc, argv);
  if (s.env != env) {  // cannot happen: requested_env() read the same flag and file
    std::fprintf(stderr, "train_pendulum: invalid configuration: env '%s' differs from '%s'\n", s.env.c_str(),
                 env.c_str());
    return pggpm::apps::kExitBadInput;
  }
  o.config_text = binder.to_json().dump(2) + "\n";
  if (o.resume)
    o.config_text = experiment::resumable_config_text(reg->defaults, o.out, o.config_text);  // older key names
  return reg->train(s, o, plot, *reg);
}

}  // namespace

int main(int argc, char** argv) { return pggpm::apps::run_main("train_pendulum", argc, argv, train); }
