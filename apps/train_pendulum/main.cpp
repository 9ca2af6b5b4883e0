// SPDX-License-Identifier: MIT
// train_pendulum: the paper's Fig. 3 comparison — PGGPM (Algorithm 2) against plain DDPG
// (the same rl::TrainingLoop with the model off) and against DDPG given PGGPM's update
// ratio (ddpg_r<N>: model_updates_per_step updates per real step, everything else the
// same) on Pendulum-v1, over several seeds. After every episode each run is evaluated
// from the 20 random starts and from the hanging start (θ = π, θ̇ = 0).
//
//   train_pendulum                                   # the default comparison (README)
//   train_pendulum --algo pggpm --seeds 0-9 --episodes 30 --jobs 2 --out out/pendulum
//   train_pendulum --config my.json --horizon 3      # a JSON file; flags override it
//
// Every configuration field is a flag of the same name (--help lists them) and a key of
// the JSON config file. Sizes are bounded and the memory they need is estimated before
// anything is allocated. --out belongs to one process (an exclusive lock); it must be
// empty, or hold a run of the same configuration (--resume), or a previous run whose
// outputs --overwrite removes. Writes to --out:
//   config.json    the resolved configuration (a valid --config file), first
//   runs/<algo>-seed<N>.csv
//                  each run's rows, appended as each episode ends (whole rows, synced)
//   checkpoints/<algo>-seed<N>.ckpt
//                  each run's full state every --checkpoint_every episodes and on Ctrl-C
//                  (atomic; removed when the run ends); --resume continues from them
//   policies/<algo>-seed<N>.pggpm
//                  each run's final actor as an nn::FrozenPolicy record, when it ends:
//                  load it with FrozenPolicy::from_record on the target (float, no
//                  allocation in act)
//   episodes.csv   the finished runs' tidy CSV, one row per (algorithm, seed, episode)
//                  (apps/common/tidy_csv.hpp)
//   summary.json   per algorithm: episodes (and wall seconds) until the evaluation mean
//                  first reaches --threshold, median and IQR over seeds, final evaluation,
//                  the hanging start's figures, updates per real step; PGGPM's ratios
// then prints the summary table and draws the learning curves with
// tools/plot_learning_curves.py through the project's .venv (or says how to).
// Exit codes: 0 all runs finished; 2 bad flags or configuration; 3 some runs failed
// (each is named with its cause; the others finish and are kept); 130 interrupted
// (Ctrl-C: every run finishes its episode and checkpoints); 1 anything else.
//
// Each (algorithm, seed) run is a pure function of (configuration, seed): the CSV bytes
// do not depend on --jobs or on resumes, except the wall_seconds column (docs/sweeps.md).

#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app_main.hpp"
#include "job_runner.hpp"
#include "json_config.hpp"
#include "progress.hpp"
#include "run_directory.hpp"
#include "seeds.hpp"
#include "settings.hpp"
#include "size_limits.hpp"
#include "summary.hpp"
#include "tidy_csv.hpp"

#include "pggpm/core/assert.hpp"
#include "pggpm/envs/pendulum.hpp"
#ifdef PGGPM_HAVE_BOX2D
#include "pggpm/envs/lunar_lander.hpp"
#endif
#include "pggpm/io/binary.hpp"
#include "pggpm/io/file.hpp"
#include "pggpm/nn/freeze.hpp"
#include "pggpm/rl/presets.hpp"
#include "pggpm/rl/training_loop.hpp"
#include "pggpm/version.hpp"

#ifndef PGGPM_SOURCE_DIR
#define PGGPM_SOURCE_DIR ""
#endif

namespace {

using pggpm::apps::ConfigBinder;
using pggpm::apps::EpisodeRow;
using pggpm::apps::train_pendulum::bind_all;
using pggpm::apps::train_pendulum::Settings;
using pggpm::envs::Pendulum;
namespace rl = pggpm::rl;
namespace gp = pggpm::gp;

struct RunSpec {
  rl::Algorithm algorithm;
  std::uint64_t seed;
  /// DDPG at PGGPM's update ratio: this many updates per real step (0: the
  /// configuration's updates_per_step).
  int matched_updates = 0;
  /// The model-free rows' name: "ddpg", or "td3" when the agent has any of TD3's options.
  std::string agent = "ddpg";
};

/// "td3" when the agent uses any of TD3's three changes (rl/ddpg.hpp), else "ddpg".
std::string agent_name(const rl::DDPGConfig& a) { return a.td3_options() ? "td3" : "ddpg"; }

/// The run's algorithm label in the CSV, the summary and file names: "pggpm", the agent
/// ("ddpg" or "td3"), or "<agent>_r<N>" for it given N = model_updates_per_step updates
/// per real step.
std::string algorithm_label(const RunSpec& r) {
  if (r.algorithm == rl::Algorithm::kPGGPM) return rl::algorithm_name(r.algorithm);
  if (r.matched_updates > 0) return r.agent + "_r" + std::to_string(r.matched_updates);
  return r.agent;
}
std::string run_name(const RunSpec& r) { return algorithm_label(r) + "/seed " + std::to_string(r.seed); }
/// "<algo>-seed<N>": the run's file stem in policies/, runs/ and checkpoints/.
std::string run_stem(const RunSpec& r) { return algorithm_label(r) + "-seed" + std::to_string(r.seed); }

/// The files of a run directory (see the top of this file).
const pggpm::apps::OutputLayout& output_layout() {
  static const pggpm::apps::OutputLayout layout{
      {"config.json", "episodes.csv", "summary.json", "learning_curves.png", "learning_curves.svg"},
      {{"policies", {".pggpm"}}, {"runs", {".csv"}}, {"checkpoints", {".ckpt"}}}};
  return layout;
}

/// How a run ended.
enum class RunStatus { kDone, kFailed, kInterrupted };

struct RunResult {
  RunStatus status = RunStatus::kFailed;
  std::vector<EpisodeRow> rows;  ///< every episode written to runs/<stem>.csv
  std::string error;             ///< kFailed: the cause
};

/// Set by SIGINT: every run stops after its current episode and checkpoints.
std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }

/// Fault injection for the resume tests (ctest): PGGPM_TEST_KILL_AFTER_CHECKPOINT=k
/// SIGKILLs the process right after the k-th checkpoint it writes;
/// PGGPM_TEST_SIGINT_AFTER_EPISODE=k raises SIGINT after the k-th episode it runs;
/// PGGPM_TEST_FAIL_RUN=<algo>-seed<N> makes that run throw after its first episode;
/// PGGPM_TEST_KILL_AFTER_CONFIG=1 SIGKILLs it right after config.json is in place.
long long env_count(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoll(v) : 0;
}
std::atomic<long long> g_checkpoints_written{0}, g_episodes_run{0};

struct RunContext {
  const Settings& settings;
  const pggpm::apps::RunDirectory& dir;
  int checkpoint_every;
  bool resume;
  pggpm::apps::ProgressPrinter& progress;
};

constexpr char kCheckpointTag[5] = "TPCK";
constexpr std::uint32_t kCheckpointVersion = 1;

/// A checkpoint: the episodes done, the run's wall seconds so far and the loop's state.
template <class Loop>
void write_checkpoint(const RunContext& c, const RunSpec& spec, const Loop& loop, double elapsed) {
  pggpm::io::BinaryWriter w(kCheckpointTag, kCheckpointVersion);
  w.pod(loop.episodes());
  w.pod(elapsed);
  w.record(loop.save());
  pggpm::io::write_file_atomic(c.dir.file("checkpoints/" + run_stem(spec) + ".ckpt"), w.finish());
  const long long n = g_checkpoints_written.fetch_add(1) + 1;
  if (n == env_count("PGGPM_TEST_KILL_AFTER_CHECKPOINT")) ::raise(SIGKILL);
}

/// The first `episodes` rows of runs/<stem>.csv (written by an earlier process); with
/// `up_to`, every complete row, at most `episodes` (a finished run that a step budget
/// ended early).
std::vector<EpisodeRow> read_rows(const std::string& path, const RunSpec& spec, std::uint64_t episodes,
                                  bool up_to = false) {
  const std::string text = pggpm::io::read_file(path, std::size_t{1} << 30);
  const std::string header = pggpm::apps::tidy_csv_header();
  if (text.compare(0, header.size(), header) != 0)
    throw std::runtime_error("'" + path + "' does not start with the tidy CSV header");
  std::vector<EpisodeRow> rows;
  std::size_t at = header.size();
  while (rows.size() < episodes) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos && up_to && !rows.empty()) break;
    if (end == std::string::npos)
      throw std::runtime_error("'" + path + "' has " + std::to_string(rows.size()) + " complete rows, the checkpoint " +
                               std::to_string(episodes));
    EpisodeRow r = pggpm::apps::parse_row(text.substr(at, end - at));
    if (r.algorithm != algorithm_label(spec) || r.seed != spec.seed || r.episode != rows.size() + 1)
      throw std::runtime_error("'" + path + "': row " + std::to_string(rows.size() + 1) + " is not " + run_name(spec) +
                               " episode " + std::to_string(rows.size() + 1));
    rows.push_back(std::move(r));
    at = end + 1;
  }
  return rows;
}

/// Return of the deterministic policy from the hanging start θ = π, θ̇ = 0 (PILCO's and
/// Black-DROPS's protocol), one 200-step episode. NaN for the other environments, which
/// have no such fixed start.
template <class Env>
double hanging_return(rl::DDPG<float>& agent) {
  if constexpr (std::is_same_v<Env, Pendulum>) {
    Pendulum env;
    env.set_state(Pendulum::kDefaultThetaBound, 0.0);
    return rl::policy_return(env, agent, env.observation());
  } else {
    (void)agent;
    return std::numeric_limits<double>::quiet_NaN();
  }
}

EpisodeRow make_row(const RunSpec& spec, const rl::EpisodeRecord& r, double eval_hanging, double wall_seconds) {
  EpisodeRow row;
  row.algorithm = algorithm_label(spec);
  row.eval_hanging = eval_hanging;
  row.seed = spec.seed;
  row.episode = r.episode;
  row.env_steps = r.env_steps;
  row.imaginary_samples = r.imaginary_samples;
  row.transition_basis = r.transition_basis;
  row.reward_basis = r.reward_basis;
  row.train_return = r.train_return;
  row.eval_mean = r.evaluation.mean;
  row.eval_std = r.evaluation.stddev;
  row.critic_loss = r.critic_loss;
  row.actor_loss = r.actor_loss;
  row.updates = r.updates;
  row.model_observation_mse = r.model_observation_mse;
  row.model_reward_mse = r.model_reward_mse;
  row.wall_seconds = wall_seconds;
  return row;
}

/// Removes a finished run's checkpoint, if it is there.
void remove_checkpoint(const std::string& ckpt) {
  if (pggpm::apps::path_exists(ckpt) && ::unlink(ckpt.c_str()) != 0)
    throw std::runtime_error("cannot remove '" + ckpt + "': " + std::strerror(errno));
}

/// One (algorithm, seed) run: streams its rows to runs/<stem>.csv as each episode ends,
/// checkpoints every checkpoint_every episodes (and on SIGINT), writes
/// policies/<stem>.pggpm when it ends. With resume, continues from its checkpoint (or
/// is already done). A run ends after `episodes` episodes or after the episode in which
/// its real steps reach `steps` (when > 0).
template <class Env>
RunResult run_one(const RunContext& c, const RunSpec& spec) {
  const Settings& s = c.settings;
  const std::string stem = run_stem(spec);
  const std::string csv = c.dir.file("runs/" + stem + ".csv"), ckpt = c.dir.file("checkpoints/" + stem + ".ckpt"),
                    policy_path = c.dir.file("policies/" + stem + ".pggpm");
  const auto episodes = static_cast<std::uint64_t>(s.episodes);
  RunResult result;
  if (c.resume && pggpm::apps::path_exists(policy_path)) {  // finished before
    // A kill between writing the policy and removing the checkpoint leaves the latter.
    remove_checkpoint(ckpt);
    result.rows = read_rows(csv, spec, episodes, /*up_to=*/true);
    result.status = RunStatus::kDone;
    c.progress.message(run_name(spec) + "  already done");
    return result;
  }
  rl::LoopConfig config = s.loop;
  config.algorithm = spec.algorithm;
  if (spec.matched_updates > 0) {  // DDPG with PGGPM's updates per step and between episodes
    config.training.updates_per_step = spec.matched_updates;
    config.training.planning_updates = config.training.model_planning_updates;
  }
  rl::TrainingLoop<Env> loop(Env(), Env(), config, spec.seed);
  const auto max_steps = static_cast<std::uint64_t>(s.steps);
  const auto budget_left = [&] {
    return loop.episodes() < episodes && (max_steps == 0 || loop.env_steps() < max_steps);
  };
  double elapsed_before = 0;
  if (c.resume && pggpm::apps::path_exists(ckpt)) {
    const std::string record = pggpm::io::read_file(ckpt);
    pggpm::io::BinaryReader r(record, kCheckpointTag, kCheckpointVersion, "checkpoint");
    const auto done = r.pod<std::uint64_t>();
    elapsed_before = r.pod<double>();
    const std::string_view state = r.record();
    r.expect_end();
    if (done > episodes || !(elapsed_before >= 0))
      throw std::runtime_error("checkpoint '" + ckpt + "' is at episode " + std::to_string(done) + " of " +
                               std::to_string(episodes));
    loop.load(state);
    result.rows = read_rows(csv, spec, done);
    c.progress.message(run_name(spec) + "  resumed after episode " + std::to_string(done));
  }
  // The run's CSV holds exactly the rows of the state it continues from.
  std::string text = pggpm::apps::tidy_csv_header();
  for (const EpisodeRow& row : result.rows) text += pggpm::apps::format_row(row);
  pggpm::io::write_file_atomic(csv, text);
  pggpm::apps::LineAppender out(csv);

  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return elapsed_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  pggpm::apps::ProgressState p;
  p.run = run_name(spec);
  p.episodes = episodes;
  p.max_steps = max_steps;
  while (budget_left()) {
    if (g_interrupted.load()) {
      write_checkpoint(c, spec, loop, elapsed());
      c.progress.finish(p.run,
                        p.run + "  interrupted after episode " + std::to_string(loop.episodes()) + " (checkpointed)");
      result.status = RunStatus::kInterrupted;
      return result;
    }
    const rl::EpisodeRecord r = loop.run_episode();
    const double hanging =
        !std::isnan(r.evaluation.mean) ? hanging_return<Env>(loop.agent()) : std::numeric_limits<double>::quiet_NaN();
    const EpisodeRow row = make_row(spec, r, hanging, elapsed());
    out.append(pggpm::apps::format_row(row));
    result.rows.push_back(row);
    p.episode = r.episode;
    p.env_steps = r.env_steps;
    p.train_return = r.train_return;
    p.eval_mean = r.evaluation.mean;
    p.basis = loop.augmentation() ? static_cast<long long>(r.transition_basis) : -1;
    p.elapsed_seconds = row.wall_seconds;
    c.progress.update(p);
    if (g_episodes_run.fetch_add(1) + 1 == env_count("PGGPM_TEST_SIGINT_AFTER_EPISODE")) ::raise(SIGINT);
    if (const char* fail = std::getenv("PGGPM_TEST_FAIL_RUN"); fail && stem == fail)
      throw std::runtime_error("failure injected by PGGPM_TEST_FAIL_RUN after episode " + std::to_string(r.episode));
    if (c.checkpoint_every > 0 && loop.episodes() % static_cast<std::uint64_t>(c.checkpoint_every) == 0 &&
        budget_left() && !g_interrupted.load())
      write_checkpoint(c, spec, loop, row.wall_seconds);
  }
  const auto policy = pggpm::nn::freeze(loop.agent().actor(), loop.agent().action_low(), loop.agent().action_high());
  pggpm::io::write_file_atomic(policy_path, pggpm::nn::save_policy(policy));
  remove_checkpoint(ckpt);
  c.progress.finish(p.run, pggpm::apps::format_progress(p) + "  done");
  result.status = RunStatus::kDone;
  return result;
}

/// Per-seed detail and PGGPM's ratios to both DDPG rows under the summary table.
std::string summary_details(const pggpm::apps::Summary& summary, const std::string& agent, const std::string& matched) {
  std::string out;
  for (const auto& a : summary.algorithms) {
    std::string eps, secs;
    for (const auto& sd : a.seeds) {
      eps += " " + (sd.episodes_to_threshold ? std::to_string(*sd.episodes_to_threshold) : std::string("never"));
      secs += " " + (sd.wall_seconds_to_threshold ? pggpm::apps::detail::fmt(*sd.wall_seconds_to_threshold)
                                                  : std::string("never"));
    }
    out += a.algorithm + " episodes to threshold per seed:" + eps + "\n";
    out += a.algorithm + " wall s to threshold per seed:  " + secs + "\n";
  }
  std::vector<std::string> others = {agent};
  if (matched != agent) others.push_back(matched);
  for (const std::string& other : others) {
    const double ratio = pggpm::apps::median_episodes_ratio(summary, "pggpm", other);
    if (!pggpm::apps::find_algorithm(summary, "pggpm") || !pggpm::apps::find_algorithm(summary, other)) continue;
    out += "median episodes to threshold, pggpm / " + other + ": " + pggpm::apps::detail::fmt(ratio, "%.3f") + "\n";
  }
  return out;
}

/// Runs argv (no shell); returns the exit status, or -1 if it could not start.
int run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Bounds on every configured size and the memory they make the runs allocate, checked
/// before anything is allocated (apps/common/size_limits.hpp).
template <class Env>
void check_sizes(const Settings& s, std::size_t runs, unsigned jobs) {
  constexpr double S = Env::kObservationDim, A = Env::kActionDim;
  constexpr double f = sizeof(float), d = sizeof(double);
  const rl::LoopConfig& c = s.loop;
  const bool model = s.algo != "ddpg" && s.algo != "ddpg_matched";
  pggpm::apps::MemoryBudget m;
  const double transition_bytes = (2 * S + A + 2) * f;  // s, a, r, s', terminated
  m.check("replay_capacity", static_cast<double>(c.training.replay_capacity), 1e9,
          static_cast<double>(c.training.replay_capacity) * transition_bytes, "the real replay buffer");
  m.check("imaginary_capacity", static_cast<double>(c.augmentation.imaginary_capacity), 1e9,
          model ? static_cast<double>(c.augmentation.imaginary_capacity) * transition_bytes : 0,
          "the imaginary replay buffer");
  // Networks: parameters of the net, its target, its gradient and two Adam moments.
  const auto check_widths = [&](const char* field, const std::vector<int>& hidden, std::size_t max_layers,
                                double inputs, double outputs) {
    if (hidden.size() > max_layers)
      throw std::invalid_argument(std::string(field) + " has " + std::to_string(hidden.size()) + " layers, at most " +
                                  std::to_string(max_layers));
    double parameters = 0, widths = 0, previous = inputs;
    for (int h : hidden) {
      m.check(field, h, pggpm::nn::FrozenPolicy::kMaxWidth, previous * h * f * 5, "one layer's weights");
      parameters += (previous + 1) * h;
      widths += h;
      previous = h;
    }
    parameters += (previous + 1) * outputs;
    m.check(field, 0, 0, parameters * f * 5, "the network, its target, gradient and optimiser state");
    return widths;
  };
  // The actor is exported as an nn::FrozenPolicy: at most kMaxLayers layers.
  const double actor_widths =
      check_widths("actor_hidden", c.agent.actor_hidden, pggpm::nn::FrozenPolicy::kMaxLayers - 1, S, A);
  const double critic_widths = check_widths("critic_hidden", c.agent.critic_hidden, 64, S + A, 1);
  const double batch = c.agent.batch_size;
  m.check("batch_size", batch, 1e6, batch * ((actor_widths + critic_widths) * 4 * 3 + 4 * transition_bytes) * f,
          "the minibatch and the networks' activations");
  if (model) {
    // A GP of budget b keeps about three (b + 1)² matrices (covariance, factor, scratch).
    const auto gp = [&](const char* field, Eigen::Index budget) {
      const double b = static_cast<double>(budget) + 1;
      m.check(field, static_cast<double>(budget), 100000, 3 * b * b * d, "its GP's matrices");
    };
    gp("transition_budget", c.model.transition.budget);
    gp("reward_budget", c.model.reward.budget);
    m.check("model_buffer_size", static_cast<double>(c.augmentation.model_buffer_size), 1e7,
            static_cast<double>(c.augmentation.model_buffer_size) * (2 * S + A + 1) * d * 2,
            "the model's transition buffer");
    const double branches = c.augmentation.rollout_batch;
    const double budget = static_cast<double>(std::max(c.model.transition.budget, c.model.reward.budget));
    m.check("rollout_batch", branches, 1e7, branches * (budget + 8 * (S + A)) * d * 2,
            "one rollout batch's predictions");
    m.check("horizon", c.augmentation.rollout.horizon, 1e6, 0, "rollouts");
  }
  m.check("episodes", s.episodes, 1e8, s.episodes * 256.0, "the run's CSV rows");
  m.check("eval_episodes", c.training.eval_episodes, 1e7, c.training.eval_episodes * d, "evaluation returns");
  std::string limit;
  const double usable = pggpm::apps::usable_memory_bytes(&limit);
  m.check_total(static_cast<double>(std::min<std::size_t>(runs, jobs)), usable, limit);
}

/// The first key whose value differs between two resolved configurations.
std::string first_difference(const nlohmann::json& stored, const nlohmann::json& now) {
  for (auto it = now.begin(); it != now.end(); ++it)
    if (!stored.contains(it.key()) || stored[it.key()] != it.value())
      return "'" + it.key() + "' is " + (stored.contains(it.key()) ? stored[it.key()].dump() : "missing") + " there, " +
             it.value().dump() + " now";
  for (auto it = stored.begin(); it != stored.end(); ++it)
    if (!now.contains(it.key())) return "'" + it.key() + "' is not a setting of this build";
  return "the files differ";
}

/// Makes `dir` ready for this configuration: empty, a resumable run of the same
/// configuration (--resume), or a previous run whose outputs --overwrite removes.
void prepare_directory(const pggpm::apps::RunDirectory& dir, const std::string& config_text, bool resume,
                       bool overwrite) {
  const auto& layout = output_layout();
  // Killed before its first file was renamed into place: no run yet, a fresh directory.
  if (!pggpm::apps::path_exists(dir.file("config.json")) && layout.holds_only_temporaries(dir))
    layout.remove_temporaries(dir);
  if (!dir.entries().empty()) {
    if (resume) {
      if (!pggpm::apps::path_exists(dir.file("config.json")))
        throw std::invalid_argument("--resume: '" + dir.path() + "' holds no config.json (not a train_pendulum run)");
      const std::string stored = pggpm::io::read_file(dir.file("config.json"), std::size_t{1} << 20);
      if (stored != config_text) {
        nlohmann::json old;
        try {
          old = nlohmann::json::parse(stored);
        } catch (const nlohmann::json::exception&) {
          throw std::invalid_argument("--resume: '" + dir.file("config.json") + "' is not valid JSON");
        }
        throw std::invalid_argument("--resume: the run in '" + dir.path() + "' has a different configuration: " +
                                    first_difference(old, nlohmann::json::parse(config_text)));
      }
      const auto foreign = layout.foreign_entries(dir);
      if (!foreign.empty())
        throw std::invalid_argument("--resume: '" + dir.path() + "' holds '" + foreign.front() +
                                    "', which is not an output of train_pendulum");
      layout.remove_temporaries(dir);
    } else if (overwrite) {
      layout.remove_outputs(dir);
    } else {
      throw std::invalid_argument("output directory '" + dir.path() +
                                  "' is not empty: --resume continues the run in it, --overwrite replaces it");
    }
  }
  if (!pggpm::apps::path_exists(dir.file("config.json")))
    pggpm::io::write_file_atomic(dir.file("config.json"), config_text);
  if (env_count("PGGPM_TEST_KILL_AFTER_CONFIG") == 1) ::raise(SIGKILL);
  for (const auto& folder : layout.folders) pggpm::apps::make_directories(dir.file(folder.name));
}

/// The options of one invocation besides the configuration.
struct Invocation {
  std::string out;
  unsigned jobs = 0;
  bool plot = true, resume = false, overwrite = false;
  int checkpoint_every = 0;
};

/// The environment asked for: --env on the command line, else the JSON config's "env",
/// else the pendulum. (Settings' defaults depend on it, so it is known before binding;
/// an unreadable config file is reported later by the binder.)
std::string requested_env(int argc, char** argv) {
  if (const auto env = pggpm::apps::find_config_path(argc, argv, "--env", "a value: pendulum or lunar_lander"))
    return *env;
  if (const auto path = pggpm::apps::find_config_path(argc, argv)) {
    try {
      const nlohmann::json j = nlohmann::json::parse(pggpm::io::read_file(*path, std::size_t{1} << 20));
      if (j.is_object() && j.contains("env") && j["env"].is_string()) return j["env"].get<std::string>();
    } catch (const std::exception&) {
    }
  }
  return "pendulum";
}

template <class Env>
int train_on(Settings& s, const ConfigBinder& binder, Invocation inv);

int train(int argc, char** argv) {
  std::string env;
  try {
    env = requested_env(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_pendulum: %s\n", e.what());
    return pggpm::apps::kExitBadInput;
  }
  if (!pggpm::apps::train_pendulum::is_known_env(env)) {
    std::fprintf(stderr, "train_pendulum: invalid configuration: env must be pendulum or lunar_lander (got '%s')\n",
                 pggpm::apps::detail::excerpt(env).c_str());
    return pggpm::apps::kExitBadInput;
  }
  Settings s(env);
  ConfigBinder binder;
  bind_all(binder, s);
  Invocation inv;
  inv.out = env == "pendulum" ? "out/pendulum" : "out/" + env;
  std::string config_path;

  CLI::App app{
      "PGGPM (paper Algorithm 2) against plain DDPG on Pendulum-v1 (or, with --env lunar_lander,\n"
      "LunarLanderContinuous-v3): learning curves over seeds.\n"
      "With no flags: PGGPM, DDPG and DDPG at PGGPM's update ratio, seeds 0-9, 30 episodes."};
  app.set_version_flag("--version", std::string("train_pendulum (pggpm) ") + pggpm::version_string());
  app.add_option("--config", config_path, "JSON config file (keys = flag names); flags override it");
  app.add_option("--out", inv.out, "output directory (episodes.csv, config.json, summary.json, plots)")
      ->capture_default_str();
  app.add_option("--jobs", inv.jobs, "runs in parallel (0 = one per core)")->capture_default_str();
  app.add_option("--plot", inv.plot, "draw the learning curves with tools/plot_learning_curves.py (true/false)")
      ->capture_default_str();
  app.add_option("--checkpoint_every", inv.checkpoint_every,
                 "write each run's full state to checkpoints/ every N episodes (0: only on Ctrl-C)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--resume", inv.resume, "continue the run in --out (same configuration) from its checkpoints");
  app.add_flag("--overwrite", inv.overwrite, "remove the previous run's outputs in --out first");
  // 1. the JSON file over the defaults, 2. the flags over the file.
  if (const auto path = pggpm::apps::find_config_path(argc, argv)) binder.apply_json_file(*path);
  binder.add_cli_options(app);
  CLI11_PARSE(app, argc, argv);
  if (s.env != env) {  // cannot happen: requested_env() read the same flag and file
    std::fprintf(stderr, "train_pendulum: invalid configuration: env '%s' differs from '%s'\n", s.env.c_str(),
                 env.c_str());
    return pggpm::apps::kExitBadInput;
  }
  if (env == "pendulum") return train_on<Pendulum>(s, binder, inv);
#ifdef PGGPM_HAVE_BOX2D
  return train_on<pggpm::envs::LunarLander>(s, binder, inv);
#else
  std::fprintf(stderr,
               "train_pendulum: invalid configuration: this build has no Box2D environments (pggpm::box2d_envs "
               "was not built: install libbox2d-dev and reconfigure)\n");
  return pggpm::apps::kExitBadInput;
#endif
}

template <class Env>
int train_on(Settings& s, const ConfigBinder& binder, Invocation inv) {
  std::string& out = inv.out;
  unsigned& jobs = inv.jobs;
  const bool plot = inv.plot, resume = inv.resume, overwrite = inv.overwrite;
  const int checkpoint_every = inv.checkpoint_every;

  std::vector<RunSpec> runs;
  try {
    if (s.algo != "pggpm" && s.algo != "ddpg" && s.algo != "ddpg_matched" && s.algo != "both" && s.algo != "all")
      throw std::invalid_argument("algo must be pggpm, ddpg, ddpg_matched, both or all (got '" +
                                  pggpm::apps::detail::excerpt(s.algo) + "')");
    if (s.episodes < 1)
      throw std::invalid_argument("episodes must be at least 1 (got " + std::to_string(s.episodes) + ")");
    if (s.steps < 0 || s.steps > (std::int64_t{1} << 40))
      throw std::invalid_argument("steps must be in [0, 2^40] (got " + std::to_string(s.steps) + ")");
    if (out.empty()) throw std::invalid_argument("--out is empty: give an output directory");
    if (resume && overwrite) throw std::invalid_argument("--resume and --overwrite exclude each other");
    s.resolve();
    // The model part is checked whatever --algo says: config.json must be a valid
    // configuration for either algorithm.
    rl::LoopConfig check = s.loop;
    check.algorithm = rl::Algorithm::kPGGPM;
    check.validate();
    rl::ImaginaryRollout<Env>::check_config(check.augmentation.rollout);  // e.g. a known reward it lacks
    const auto seeds = pggpm::apps::parse_seeds(s.seeds, 100000);
    const bool pggpm = s.algo == "pggpm" || s.algo == "both" || s.algo == "all";
    const bool ddpg = s.algo == "ddpg" || s.algo == "both" || s.algo == "all";
    const bool matched = s.algo == "ddpg_matched" || s.algo == "all";
    if (matched && s.loop.training.model_updates_per_step < 1)
      throw std::invalid_argument("ddpg_matched needs model_updates_per_step >= 1 (got " +
                                  std::to_string(s.loop.training.model_updates_per_step) + ")");
    // With "all", DDPG at PGGPM's ratio is left out when it is DDPG itself (the same
    // updates per step and planning): its runs would repeat the ddpg ones bit for bit.
    const rl::TrainingConfig& t = s.loop.training;
    const bool matched_is_ddpg =
        t.model_updates_per_step == t.updates_per_step && t.model_planning_updates == t.planning_updates;
    const bool run_matched = matched && !(s.algo == "all" && matched_is_ddpg);
    const std::string agent = agent_name(s.loop.agent);
    for (std::uint64_t seed : seeds) {
      if (pggpm) runs.push_back({rl::Algorithm::kPGGPM, seed, 0, agent});
      if (ddpg) runs.push_back({rl::Algorithm::kDDPG, seed, 0, agent});
      if (run_matched) runs.push_back({rl::Algorithm::kDDPG, seed, s.loop.training.model_updates_per_step, agent});
    }
    if (jobs == 0) jobs = pggpm::apps::hardware_jobs();
    check_sizes<Env>(s, runs.size(), jobs);  // before the model probe allocates its GPs
    gp::TransitionRewardGP<Env::kObservationDim, Env::kActionDim> probe(check.model);
    rl::GPRolloutModel<Env::kObservationDim, Env::kActionDim> model(std::move(probe));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_pendulum: invalid configuration: %s\n", e.what());
    return pggpm::apps::kExitBadInput;
  }

  const pggpm::apps::RunDirectory dir(out);
  const std::string config_text = binder.to_json().dump(2) + "\n";
  prepare_directory(dir, config_text, resume, overwrite);

  struct sigaction sa {};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);

  pggpm::apps::ProgressPrinter progress(stderr);
  const std::string budget =
      s.steps > 0 ? std::to_string(s.steps) + " steps" : std::to_string(s.episodes) + " episodes";
  progress.message("train_pendulum: " + std::to_string(runs.size()) + " runs on " + s.env + " (" + s.algo + ", seeds " +
                   pggpm::apps::detail::excerpt(s.seeds) + ", " + budget + ") on " + std::to_string(jobs) +
                   " threads -> " + out);
  const RunContext context{s, dir, checkpoint_every, resume, progress};
  const auto t0 = std::chrono::steady_clock::now();
  const auto results = pggpm::apps::run_jobs<RunResult>(runs.size(), jobs, [&](std::size_t i) {
    RunResult r;
    if (g_interrupted.load()) {
      r.status = RunStatus::kInterrupted;  // not started: --resume starts it
      return r;
    }
    try {
      return run_one<Env>(context, runs[i]);
    } catch (const std::bad_alloc&) {
      r.error = "out of memory";
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    progress.finish(run_name(runs[i]), run_name(runs[i]) + "  FAILED: " + r.error);
    return r;
  });
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<EpisodeRow> rows;
  std::vector<std::string> failed;
  bool interrupted = false;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (results[i].status == RunStatus::kDone) rows.insert(rows.end(), results[i].rows.begin(), results[i].rows.end());
    else if (results[i].status == RunStatus::kFailed) failed.push_back(run_name(runs[i]) + ": " + results[i].error);
    else interrupted = true;
  }
  for (const std::string& f : failed) std::fprintf(stderr, "train_pendulum: run %s\n", f.c_str());
  if (interrupted) {
    std::fprintf(stderr, "train_pendulum: interrupted; the runs are checkpointed: continue with --resume --out %s\n",
                 out.c_str());
    return 130;
  }
  if (rows.empty()) {
    std::fprintf(stderr, "train_pendulum: every run failed\n");
    return 3;
  }

  // The finished runs' merged results (sorted rows: independent of --jobs and of resumes).
  pggpm::apps::write_tidy_csv(dir.file("episodes.csv"), rows);
  const pggpm::apps::Summary summary = pggpm::apps::summarize(rows, s.threshold);
  nlohmann::json sj = pggpm::apps::summary_json(summary);
  sj["total_wall_seconds"] = total;
  sj["jobs"] = jobs;
  const bool has_matched =
      std::any_of(runs.begin(), runs.end(), [](const RunSpec& r) { return r.matched_updates > 0; });
  const std::string agent = agent_name(s.loop.agent);
  const std::string matched_label =
      has_matched ? agent + "_r" + std::to_string(s.loop.training.model_updates_per_step) : agent;
  sj["ratios"] = {{"pggpm_over_" + agent,
                   pggpm::apps::json_number(pggpm::apps::median_episodes_ratio(summary, "pggpm", agent))},
                  {"pggpm_over_" + matched_label,
                   pggpm::apps::json_number(pggpm::apps::median_episodes_ratio(summary, "pggpm", matched_label))}};
  pggpm::io::write_file_atomic(dir.file("summary.json"), sj.dump(2) + "\n");
  std::printf("%s%s", pggpm::apps::summary_table(summary).c_str(),
              summary_details(summary, agent, matched_label).c_str());
  std::printf("total wall time %.1f s on %u threads; outputs in %s/\n", total, jobs, out.c_str());

  const std::string source = PGGPM_SOURCE_DIR;
  const std::string script = source + "/tools/plot_learning_curves.py", python = source + "/.venv/bin/python";
  std::vector<std::string> plot_args = {python,
                                        script,
                                        out + "/episodes.csv",
                                        "--out",
                                        out + "/learning_curves",
                                        "--threshold",
                                        pggpm::apps::format_number(s.threshold)};
  if (s.env == "lunar_lander") {
    // Episodes of different lengths: real steps on the x axis, one point per evaluation.
    const std::int64_t bin = s.loop.training.eval_interval_steps > 0 ? s.loop.training.eval_interval_steps : 10000;
    for (const std::string& a :
         {std::string("--x"), std::string("steps"), std::string("--bin"), std::to_string(bin), std::string("--title"),
          std::string("LunarLanderContinuous-v3: evaluation return, median and IQR over seeds")})
      plot_args.push_back(a);
  }
  if (plot) {
    if (!source.empty() && ::access(python.c_str(), X_OK) == 0 && ::access(script.c_str(), R_OK) == 0) {
      const int rc = run_program(plot_args);
      if (rc == 0) std::printf("learning curves: %s/learning_curves.png and .svg\n", out.c_str());
      else std::fprintf(stderr, "train_pendulum: the plot script failed (exit %d); the data are written\n", rc);
    } else {
      std::string cmd;
      for (std::size_t i = 1; i < plot_args.size(); ++i) cmd += (i > 1 ? " " : "") + shell_quote(plot_args[i]);
      std::printf(
          "to draw the learning curves (needs numpy and matplotlib, see tools/requirements.txt):\n  python3 %s\n",
          cmd.c_str());
    }
  }
  if (!failed.empty()) {
    std::fprintf(stderr, "train_pendulum: %zu of %zu runs failed; the results of the others are in %s/\n",
                 failed.size(), runs.size(), out.c_str());
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return pggpm::apps::run_main("train_pendulum", argc, argv, train); }
