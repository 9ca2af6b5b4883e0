// train_pendulum: the paper's Fig. 3 comparison — PGGPM (Algorithm 2) against plain DDPG
// (the same rl::TrainingLoop with the model off) on Pendulum-v1, over several seeds.
//
//   train_pendulum                                   # the default comparison (README)
//   train_pendulum --algo pggpm --seeds 0-9 --episodes 30 --jobs 2 --out out/pendulum
//   train_pendulum --config my.json --horizon 3      # a JSON file; flags override it
//
// Every configuration field is a flag of the same name (--help lists them) and a key of
// the JSON config file. Writes, atomically, to --out:
//   episodes.csv   tidy CSV, one row per (algorithm, seed, episode) (apps/common/tidy_csv.hpp)
//   config.json    the resolved configuration (a valid --config file)
//   summary.json   per algorithm: episodes (and wall seconds) until the evaluation mean
//                  first reaches --threshold, median and IQR over seeds, final evaluation
//   policies/<algo>-seed<N>.pggpm
//                  each run's final actor as an nn::FrozenPolicy record: load it with
//                  FrozenPolicy::from_record on the target (float, no allocation in act)
// then prints the summary table and draws the learning curves with
// tools/plot_learning_curves.py through the project's .venv (or says how to).
//
// Each (algorithm, seed) run is a pure function of (configuration, seed): the CSV bytes
// do not depend on --jobs, except the wall_seconds column (docs/sweeps.md).

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "job_runner.hpp"
#include "json_config.hpp"
#include "progress.hpp"
#include "seeds.hpp"
#include "summary.hpp"
#include "tidy_csv.hpp"

#include "pggpm/core/assert.hpp"
#include "pggpm/envs/pendulum.hpp"
#include "pggpm/io/file.hpp"
#include "pggpm/nn/frozen_policy.hpp"
#include "pggpm/rl/presets.hpp"
#include "pggpm/rl/training_loop.hpp"
#include "pggpm/version.hpp"

#ifndef PGGPM_SOURCE_DIR
#define PGGPM_SOURCE_DIR ""
#endif

namespace {

using pggpm::apps::ConfigBinder;
using pggpm::apps::EpisodeRow;
using pggpm::envs::Pendulum;
namespace rl = pggpm::rl;
namespace gp = pggpm::gp;

/// What one invocation runs. Defaults = the no-flag command: the paper's comparison.
struct Settings {
  std::string algo = "both";
  /// 10 seeds, 30 episodes: the measurement, a few minutes on 2 cores with the
  /// 128-128 networks of the preset.
  std::string seeds = "0-9";
  int episodes = 30;
  double threshold = -200;  ///< "good control" (paper Fig. 3; facts.md §3)
  rl::LoopConfig loop;  ///< set in the constructor
  // Eigen vectors of the configuration, bound as lists and copied in by resolve().
  std::vector<double> transition_length_scales, reward_length_scales;
  std::vector<double> model_input_low, model_input_high, model_target_low, model_target_high;

  Settings() {
    // The measured comparison settings (rl/presets.hpp): 128-128 networks, batch 64,
    // tau 0.02, critic learning rate 3e-3, actor weight decay 1e-3, branches from s'.
    loop = rl::pendulum_comparison_config();
    const auto to_std = [](const Eigen::VectorXd& v) {
      std::vector<double> out(static_cast<std::size_t>(v.size()));
      for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = v[i];
      return out;
    };
    transition_length_scales = to_std(loop.model.transition.kernel.length_scales);
    reward_length_scales = to_std(loop.model.reward.kernel.length_scales);
  }

  /// Copies the list-valued settings into the Eigen fields.
  void resolve() {
    const auto to_eigen = [](const std::vector<double>& v) {
      Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
      for (std::size_t i = 0; i < v.size(); ++i) out[static_cast<Eigen::Index>(i)] = v[i];
      return out;
    };
    loop.model.transition.kernel.length_scales = to_eigen(transition_length_scales);
    loop.model.reward.kernel.length_scales = to_eigen(reward_length_scales);
    loop.model.input_low = to_eigen(model_input_low);
    loop.model.input_high = to_eigen(model_input_high);
    loop.model.target_low = to_eigen(model_target_low);
    loop.model.target_high = to_eigen(model_target_high);
  }
};

void bind_gp(ConfigBinder& b, const std::string& p, gp::SparseOnlineGPConfig& c, std::vector<double>& length_scales,
             const std::string& what) {
  b.bind(p + "signal_variance", c.kernel.signal_variance, what + " GP: kernel signal variance alpha");
  b.bind(p + "length_scales", length_scales, what + " GP: kernel length-scales (1 = isotropic, or one per input)");
  b.bind(p + "noise_variance", c.noise_variance, what + " GP: observation noise variance");
  b.bind(p + "jitter", c.jitter, what + " GP: Cholesky jitter");
  b.bind(p + "novelty_threshold", c.novelty_threshold, what + " GP: ALD novelty threshold");
  b.bind(p + "budget", c.budget, what + " GP: maximum basis size");
  b.bind_enum(p + "mode", c.mode, {{"robust", gp::UpdateMode::kRobust}, {"paper", gp::UpdateMode::kPaper}},
              what + " GP: update representation");
  b.bind_enum(p + "non_novel", c.non_novel,
              {{"project", gp::NonNovelPolicy::kProject}, {"discard", gp::NonNovelPolicy::kDiscard}},
              what + " GP: non-novel samples");
  b.bind_enum(p + "budget_full", c.budget_full,
              {{"stop", gp::BudgetPolicy::kStop}, {"replace", gp::BudgetPolicy::kReplace}},
              what + " GP: when the basis is full");
  b.bind(p + "projected_residual", c.projected_residual, what + " GP: FITC-like residual in projected updates");
  b.bind(p + "drift_check_interval", c.drift_check_interval, what + " GP: drift check every this many adds (0 off)");
  b.bind(p + "drift_tolerance", c.drift_tolerance, what + " GP: refactorise above this drift");
}

/// Every configuration field, under its own name.
void bind_all(ConfigBinder& b, Settings& s) {
  // The comparison.
  b.bind("algo", s.algo, "pggpm, ddpg or both");
  b.bind("seeds", s.seeds, "seed list: 7, 0-9, 1,3,5, 0-4,10");
  b.bind("episodes", s.episodes, "training episodes per run");
  b.bind("threshold", s.threshold, "good-control evaluation mean for the summary");
  // DDPG (rl/ddpg.hpp).
  rl::DDPGConfig& a = s.loop.agent;
  b.bind("actor_hidden", a.actor_hidden, "actor hidden layer sizes");
  b.bind("critic_hidden", a.critic_hidden, "critic hidden layer sizes");
  b.bind("actor_learning_rate", a.actor_learning_rate, "actor Adam learning rate");
  b.bind("critic_learning_rate", a.critic_learning_rate, "critic Adam learning rate");
  b.bind("gamma", a.gamma, "discount");
  b.bind("tau", a.tau, "soft target update rate");
  b.bind("critic_weight_decay", a.critic_weight_decay, "critic L2 weight decay");
  b.bind("actor_weight_decay", a.actor_weight_decay, "actor L2 weight decay");
  b.bind("max_grad_norm", a.max_grad_norm, "gradient-norm clip (0 = off)");
  b.bind("batch_size", a.batch_size, "minibatch size");
  b.bind("final_layer_init", a.final_layer_init, "last-layer uniform init bound (<= 0: fan-in)");
  // Training loop (rl/training_loop.hpp).
  rl::TrainingConfig& t = s.loop.training;
  b.bind("warmup_steps", t.warmup_steps, "uniform-random steps before learning");
  b.bind("updates_per_step", t.updates_per_step, "agent updates per real step (DDPG; PGGPM before a model exists)");
  b.bind("model_updates_per_step", t.model_updates_per_step, "agent updates per real step once a model exists (PGGPM)");
  b.bind_enum("noise", t.noise,
              {{"gaussian", rl::NoiseType::kGaussian}, {"ou", rl::NoiseType::kOrnsteinUhlenbeck},
               {"none", rl::NoiseType::kNone}},
              "exploration noise");
  b.bind("noise_sigma", t.noise_sigma, "exploration noise sigma, fraction of the action half-range");
  b.bind("ou_theta", t.ou_theta, "Ornstein-Uhlenbeck theta");
  b.bind("ou_dt", t.ou_dt, "Ornstein-Uhlenbeck dt");
  b.bind("replay_capacity", t.replay_capacity, "real replay capacity");
  b.bind("eval_episodes", t.eval_episodes, "fixed evaluation starts after every episode");
  b.bind("eval_seed_base", t.eval_seed_base, "first evaluation seed (>= 2^31)");
  // Algorithm 2's model part (rl/model/augmentation.hpp, rl/model/imaginary_rollout.hpp).
  rl::ModelAugmentationConfig& g = s.loop.augmentation;
  b.bind("model_buffer_size", g.model_buffer_size, "|B|: real transitions per model fit");
  b.bind("fit_at_episode_end", g.fit_at_episode_end, "fit at the end of the episode in which B filled");
  b.bind_enum("fit_mode", g.fit_mode,
              {{"incremental", rl::ModelFitMode::kIncremental}, {"rebuild", rl::ModelFitMode::kRebuild}},
              "grow one model, or rebuild it from B at every fit");
  b.bind("rollout_interval", g.rollout_interval, "N: real steps between rollout batches");
  b.bind("rollout_batch", g.rollout_batch, "start states per rollout batch");
  b.bind("start_from_next", g.start_from_next, "branch from s' instead of s");
  b.bind("imaginary_fraction", g.imaginary_fraction, "fraction of every minibatch from R_gp");
  b.bind("imaginary_capacity", g.imaginary_capacity, "R_gp capacity");
  b.bind("horizon", g.rollout.horizon, "k: model steps per branch");
  b.bind("rollout_noise_sigma", g.rollout.noise_sigma, "rollout exploration noise sigma (fraction of half-range)");
  b.bind("sample_predictions", g.rollout.sample_predictions, "sample predictions instead of the mean");
  b.bind("known_reward", g.rollout.known_reward, "environment's reward instead of the reward GP");
  b.bind("max_variance", g.rollout.max_variance, "stop a branch above this predictive variance (inf: never)");
  b.bind("project", g.rollout.project, "project predictions onto valid observations");
  // The GP model (gp/dynamics_model.hpp, gp/sparse_online_gp.hpp).
  gp::DynamicsModelConfig& m = s.loop.model;
  bind_gp(b, "transition_", m.transition, s.transition_length_scales, "transition");
  bind_gp(b, "reward_", m.reward, s.reward_length_scales, "reward");
  b.bind_enum("model_target", m.target,
              {{"next_state", gp::TransitionTarget::kNextState}, {"delta", gp::TransitionTarget::kDelta}},
              "transition GP target");
  const std::vector<std::pair<std::string, gp::ScalingSource>> scalings = {
      {"none", gp::ScalingSource::kNone}, {"bounds", gp::ScalingSource::kBounds}};
  b.bind_enum("model_input_scaling", m.input_scaling, scalings, "GP input scaling");
  b.bind("model_input_low", s.model_input_low, "input bounds for bounds scaling (S + A entries)");
  b.bind("model_input_high", s.model_input_high, "input bounds for bounds scaling");
  b.bind_enum("model_target_scaling", m.target_scaling, scalings, "GP target scaling");
  b.bind("model_target_low", s.model_target_low, "target bounds for bounds scaling (S entries)");
  b.bind("model_target_high", s.model_target_high, "target bounds for bounds scaling");
  b.bind("model_reward_low", m.reward_low, "reward bounds for bounds scaling");
  b.bind("model_reward_high", m.reward_high, "reward bounds for bounds scaling");
}

struct RunSpec {
  rl::Algorithm algorithm;
  std::uint64_t seed;
};

std::string run_name(const RunSpec& r) { return std::string(rl::algorithm_name(r.algorithm)) + "/seed " + std::to_string(r.seed); }

/// One run's output: its CSV rows and its final actor, frozen (a FrozenPolicy record).
struct RunResult {
  std::vector<EpisodeRow> rows;
  std::string policy;
};

std::string policy_file(const RunSpec& r) {
  return std::string(rl::algorithm_name(r.algorithm)) + "-seed" + std::to_string(r.seed) + ".pggpm";
}

RunResult run_one(const Settings& s, const RunSpec& spec, pggpm::apps::ProgressPrinter& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  rl::LoopConfig config = s.loop;
  config.algorithm = spec.algorithm;
  rl::TrainingLoop<Pendulum> loop(Pendulum(), Pendulum(), config, spec.seed);
  std::vector<EpisodeRow> rows;
  pggpm::apps::ProgressState p;
  p.run = run_name(spec);
  p.episodes = static_cast<std::uint64_t>(s.episodes);
  for (int e = 0; e < s.episodes; ++e) {
    const rl::EpisodeRecord r = loop.run_episode();
    EpisodeRow row;
    row.algorithm = rl::algorithm_name(spec.algorithm);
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
    row.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rows.push_back(row);
    p.episode = r.episode;
    p.train_return = r.train_return;
    p.eval_mean = r.evaluation.mean;
    p.basis = loop.augmentation() ? static_cast<long long>(r.transition_basis) : -1;
    p.elapsed_seconds = row.wall_seconds;
    progress.update(p);
  }
  progress.finish(p.run, pggpm::apps::format_progress(p) + "  done");
  const pggpm::nn::FrozenPolicy policy(loop.agent().actor(), loop.agent().action_low(), loop.agent().action_high());
  return {std::move(rows), policy.save()};
}

/// Per-seed detail and the PGGPM/DDPG ratio under the summary table.
std::string summary_details(const pggpm::apps::Summary& summary) {
  std::string out;
  const pggpm::apps::AlgorithmSummary *pg = nullptr, *dd = nullptr;
  for (const auto& a : summary.algorithms) {
    std::string eps, secs;
    for (const auto& sd : a.seeds) {
      eps += " " + (sd.episodes_to_threshold ? std::to_string(*sd.episodes_to_threshold) : std::string("never"));
      secs += " " + (sd.wall_seconds_to_threshold ? pggpm::apps::detail::fmt(*sd.wall_seconds_to_threshold)
                                                  : std::string("never"));
    }
    out += a.algorithm + " episodes to threshold per seed:" + eps + "\n";
    out += a.algorithm + " wall s to threshold per seed:  " + secs + "\n";
    if (a.algorithm == "pggpm") pg = &a;
    if (a.algorithm == "ddpg") dd = &a;
  }
  if (pg && dd) {
    char line[160];
    std::snprintf(line, sizeof(line), "median episodes to threshold, pggpm / ddpg: %s\n",
                  pggpm::apps::detail::fmt(pg->median_episodes / dd->median_episodes, "%.3f").c_str());
    out += line;
  }
  return out;
}

bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

/// mkdir -p.
void make_directories(const std::string& path) {
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && !is_directory(partial) && ::mkdir(partial.c_str(), 0777) != 0 && !is_directory(partial))
        throw std::runtime_error("cannot create directory '" + partial + "'");
    }
    if (i < path.size()) partial += path[i];
  }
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

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  ConfigBinder binder;
  bind_all(binder, s);
  std::string out = "out/pendulum";
  unsigned jobs = 0;
  bool plot = true;
  std::string config_path;

  CLI::App app{"PGGPM (paper Algorithm 2) against plain DDPG on Pendulum-v1: learning curves over seeds.\n"
               "With no flags: the paper's comparison, both algorithms, seeds 0-9, 30 episodes."};
  app.set_version_flag("--version", std::string("train_pendulum (pggpm) ") + pggpm::version_string());
  app.add_option("--config", config_path, "JSON config file (keys = flag names); flags override it");
  app.add_option("--out", out, "output directory (episodes.csv, config.json, summary.json, plots)")
      ->capture_default_str();
  app.add_option("--jobs", jobs, "runs in parallel (0 = one per core)")->capture_default_str();
  app.add_option("--plot", plot, "draw the learning curves with tools/plot_learning_curves.py (true/false)")
      ->capture_default_str();
  try {
    // 1. the JSON file over the defaults, 2. the flags over the file.
    if (const auto path = pggpm::apps::find_config_path(argc, argv)) binder.apply_json_file(*path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_pendulum: %s\n", e.what());
    return 2;
  }
  binder.add_cli_options(app);
  CLI11_PARSE(app, argc, argv);

  std::vector<RunSpec> runs;
  try {
    if (s.algo != "pggpm" && s.algo != "ddpg" && s.algo != "both")
      throw std::invalid_argument("algo must be pggpm, ddpg or both (got '" + s.algo + "')");
    if (s.episodes < 1) throw std::invalid_argument("episodes must be at least 1 (got " + std::to_string(s.episodes) + ")");
    s.resolve();
    rl::LoopConfig check = s.loop;
    check.algorithm = s.algo == "ddpg" ? rl::Algorithm::kDDPG : rl::Algorithm::kPGGPM;
    check.validate();
    if (check.algorithm == rl::Algorithm::kPGGPM) {  // the model's own checks, before any run starts
      gp::DynamicsModel<Pendulum::kObservationDim, Pendulum::kActionDim> probe(check.model);
      rl::GPRolloutModel<Pendulum::kObservationDim, Pendulum::kActionDim> model(std::move(probe));
    }
    const auto seeds = pggpm::apps::parse_seeds(s.seeds);
    for (rl::Algorithm a : {rl::Algorithm::kPGGPM, rl::Algorithm::kDDPG})
      if (s.algo == "both" || s.algo == rl::algorithm_name(a))
        for (std::uint64_t seed : seeds) runs.push_back({a, seed});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_pendulum: invalid configuration: %s\n", e.what());
    return 2;
  }

  try {
    make_directories(out);
    const nlohmann::json config_json = binder.to_json();
    pggpm::io::write_file_atomic(out + "/config.json", config_json.dump(2) + "\n");
    if (jobs == 0) jobs = pggpm::apps::hardware_jobs();
    pggpm::apps::ProgressPrinter progress(stderr);
    progress.message("train_pendulum: " + std::to_string(runs.size()) + " runs (" + s.algo + ", seeds " + s.seeds +
                     ", " + std::to_string(s.episodes) + " episodes) on " + std::to_string(jobs) + " threads -> " +
                     out);
    const auto t0 = std::chrono::steady_clock::now();
    const auto results = pggpm::apps::run_jobs<RunResult>(runs.size(), jobs,
                                                          [&](std::size_t i) { return run_one(s, runs[i], progress); });
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<EpisodeRow> rows;
    for (const auto& r : results) rows.insert(rows.end(), r.rows.begin(), r.rows.end());
    pggpm::apps::write_tidy_csv(out + "/episodes.csv", rows);
    make_directories(out + "/policies");
    for (std::size_t i = 0; i < runs.size(); ++i)
      pggpm::io::write_file_atomic(out + "/policies/" + policy_file(runs[i]), results[i].policy);
    const pggpm::apps::Summary summary = pggpm::apps::summarize(rows, s.threshold);
    nlohmann::json sj = pggpm::apps::summary_json(summary);
    sj["total_wall_seconds"] = total;
    sj["jobs"] = jobs;
    pggpm::io::write_file_atomic(out + "/summary.json", sj.dump(2) + "\n");
    std::printf("%s%s", pggpm::apps::summary_table(summary).c_str(), summary_details(summary).c_str());
    std::printf("total wall time %.1f s on %u threads; outputs in %s/\n", total, jobs, out.c_str());

    const std::string source = PGGPM_SOURCE_DIR;
    const std::string script = source + "/tools/plot_learning_curves.py", python = source + "/.venv/bin/python";
    const std::vector<std::string> plot_args = {python, script, out + "/episodes.csv", "--out",
                                                out + "/learning_curves", "--threshold",
                                                pggpm::apps::format_number(s.threshold)};
    if (plot) {
      if (!source.empty() && ::access(python.c_str(), X_OK) == 0 && ::access(script.c_str(), R_OK) == 0) {
        const int rc = run_program(plot_args);
        if (rc == 0) std::printf("learning curves: %s/learning_curves.png and .svg\n", out.c_str());
        else std::fprintf(stderr, "train_pendulum: the plot script failed (exit %d); the data are written\n", rc);
      } else {
        std::string cmd;
        for (std::size_t i = 1; i < plot_args.size(); ++i) cmd += (i > 1 ? " " : "") + shell_quote(plot_args[i]);
        std::printf("to draw the learning curves (needs numpy and matplotlib, see tools/requirements.txt):\n  python3 %s\n",
                    cmd.c_str());
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_pendulum: %s\n", e.what());
    return 1;
  }
  return 0;
}
