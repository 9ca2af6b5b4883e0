// SPDX-License-Identifier: MIT
#pragma once
// An experiment's settings: the comparison (environment, algorithms, seeds, budget) and
// every field of rl::LoopConfig, each bound under its own name (experiment/config_binder.hpp)
// as a key of the JSON config, of config.json and of pggpm.train's dict (python/), and as a
// flag of train_pendulum (apps/common/cli_config.hpp). Settings::spec() is what
// experiment::run() takes. Also read by the JSON-config fuzz target (fuzz/fuzz_json_config.cpp).

#include <Eigen/Core>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "pggpm/experiment/config_binder.hpp"
#include "pggpm/experiment/run_spec.hpp"
#include "pggpm/io/file.hpp"

#include "pggpm/gp/sparse_online_gp.hpp"
#include "pggpm/gp/transition_reward_gp.hpp"
#include "pggpm/rl/presets.hpp"
#include "pggpm/rl/training_loop.hpp"

namespace pggpm::experiment {

/// An environment's defaults: its --env name, its preset (rl/presets.hpp), seeds and
/// budget, and the "good control" threshold of its summary.
struct EnvDefaults {
  const char* name;
  rl::LoopConfig (*preset)();
  const char* seeds;
  int episodes;
  std::int64_t steps;
  double threshold;
};

/// The pendulum's: the measured comparison settings (rl/presets.hpp: 128-128 networks,
/// batch 64, tau 0.02, critic learning rate 3e-3, actor weight decay 1e-3, branches from
/// s'), 10 seeds of 30 episodes, the paper's Fig. 3 threshold.
inline constexpr EnvDefaults kPendulumDefaults{"pendulum", rl::pendulum_comparison_config, "0-9", 30, 0, -200};
/// The lander's (rl/presets.hpp): 256-256 networks, batch 100, learned reward and
/// kernels; three seeds of 3·10⁵ real steps, evaluated every 10⁴ steps; "solved" is 200.
inline constexpr EnvDefaults kLunarLanderDefaults{"lunar_lander", rl::lunar_lander_config, "0-2", 1000000, 300000, 200};
/// The mountain car's (rl/presets.hpp): Ornstein-Uhlenbeck exploration σ 0.5, the known
/// transition reward; five seeds of 10⁵ real steps, evaluated every 1000 steps; 90 is
/// "solved" (rl::kMountainCarThreshold).
inline constexpr EnvDefaults kMountainCarDefaults{"mountain_car", rl::mountain_car_config,  "0-4", 1000000,
                                                  100000,         rl::kMountainCarThreshold};

/// The environments above, the pendulum first (the default of every front end).
inline constexpr const EnvDefaults* kEnvDefaults[] = {&kPendulumDefaults, &kLunarLanderDefaults, &kMountainCarDefaults};

/// The defaults of the environment named `name` (one of kEnvDefaults), or null.
inline const EnvDefaults* find_env_defaults(const std::string& name) {
  for (const EnvDefaults* d : kEnvDefaults)
    if (name == d->name) return d;
  return nullptr;
}

/// "pendulum, lunar_lander or mountain_car": kEnvDefaults' names, for messages.
inline std::string env_names() {
  std::string out;
  const std::size_t n = std::size(kEnvDefaults);
  for (std::size_t i = 0; i < n; ++i)
    out += std::string(i == 0 ? "" : i + 1 == n ? " or " : ", ") + kEnvDefaults[i]->name;
  return out;
}

/// What one invocation runs. Defaults = the no-flag command on the environment of
/// `defaults` (the paper's comparison on the pendulum).
struct Settings {
  /// The environment's name: an EnvDefaults::name (pendulum, lunar_lander, mountain_car).
  std::string env;
  /// "all": PGGPM, DDPG and DDPG at PGGPM's update ratio (ddpg_matched, labelled
  /// ddpg_r<updates.with_model.per_real_step>); "both": PGGPM and DDPG.
  std::string algo = "all";
  std::string seeds;
  int episodes;
  /// Real steps per run, at most: a run ends after the episode in which its steps reach
  /// this (0: no limit; the episodes bound it).
  std::int64_t steps;
  double threshold;     ///< "good control" (paper Fig. 3); the lander's "solved" is 200
  rl::LoopConfig loop;  ///< the environment's preset
  // Eigen vectors of the configuration, bound as lists and copied in by resolve().
  std::vector<double> transition_length_scales, reward_length_scales;
  std::vector<double> model_input_low, model_input_high, model_target_low, model_target_high;

  explicit Settings(const EnvDefaults& defaults = kPendulumDefaults)
      : env(defaults.name),
        seeds(defaults.seeds),
        episodes(defaults.episodes),
        steps(defaults.steps),
        threshold(defaults.threshold),
        loop(defaults.preset()) {
    const auto to_std = [](const Eigen::VectorXd& v) {
      std::vector<double> out(static_cast<std::size_t>(v.size()));
      for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = v[i];
      return out;
    };
    transition_length_scales = to_std(loop.model.transition.kernel.length_scales);
    reward_length_scales = to_std(loop.model.reward.kernel.length_scales);
    model_input_low = to_std(loop.model.input_low);  // the preset's scaling bounds (the mountain car's)
    model_input_high = to_std(loop.model.input_high);
    model_target_low = to_std(loop.model.target_low);
    model_target_high = to_std(loop.model.target_high);
  }

  /// The experiment these settings describe (resolve() first).
  Spec spec() {
    resolve();
    Spec spec;
    spec.env = env;
    spec.loop = loop;
    spec.algo = algo;
    spec.seeds = seeds;
    spec.episodes = episodes;
    spec.steps = steps;
    spec.threshold = threshold;
    return spec;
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

inline void bind_gp(ConfigBinder& b, const std::string& p, gp::SparseOnlineGPConfig& c,
                    std::vector<double>& length_scales, const std::string& what) {
  b.bind(p + "signal_variance", c.kernel.signal_variance, what + " GP: kernel signal variance alpha");
  b.bind(p + "length_scales", length_scales, what + " GP: kernel length-scales (1 = isotropic, or one per input)");
  b.bind(p + "noise_variance", c.noise_variance, what + " GP: observation noise variance");
  b.bind(p + "jitter", c.jitter, what + " GP: Cholesky jitter");
  b.bind(p + "novelty_threshold", c.novelty_threshold, what + " GP: ALD novelty threshold");
  b.bind(p + "budget", c.budget, what + " GP: maximum basis size");
  b.bind_enum(p + "mode", c.mode, {{"robust", gp::UpdateMode::kCholesky}, {"paper", gp::UpdateMode::kRecursiveInverse}},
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

/// The older names of settings (the flags and config.json keys of earlier releases), kept
/// as documented aliases (README.md, "Flag names"): old commands and the config.json of an
/// old run directory (which --resume reads) keep working; config.json is written with the
/// current names.
inline void bind_aliases(ConfigBinder& b) {
  const std::pair<const char*, const char*> renamed[] = {
      {"updates_per_step", "updates.without_model.per_real_step"},
      {"planning_updates", "updates.without_model.planning_after_episode"},
      {"model_updates_per_step", "updates.with_model.per_real_step"},
      {"model_planning_updates", "updates.with_model.planning_after_episode"},
      {"planning_until_steps", "updates.planning_until_steps"},
      {"learning_rate_decay_start_updates", "learning_rate.decay_start_updates"},
      {"learning_rate_decay_end_updates", "learning_rate.decay_end_updates"},
      {"final_learning_rate_fraction", "learning_rate.final_fraction"},
      {"noise", "exploration.noise"},
      {"noise_sigma", "exploration.sigma"},
      {"ou_theta", "exploration.ou_theta"},
      {"ou_dt", "exploration.ou_dt"},
      {"replay_capacity", "replay.capacity"},
      {"eval_episodes", "evaluation.episodes"},
      {"eval_interval_steps", "evaluation.interval_steps"},
      {"eval_seed_base", "evaluation.seed_base"},
  };
  for (const auto& [old_name, name] : renamed) b.alias(old_name, name);
  b.alias("known_reward", "reward_source", {{true, "known"}, {false, "learned"}});
}

/// Every configuration field, under its own name.
inline void bind_all(ConfigBinder& b, Settings& s) {
  // The comparison.
  b.bind("env", s.env, "environment: pendulum, mountain_car or lunar_lander (whose defaults differ: rl/presets.hpp)");
  b.bind("algo", s.algo,
         "pggpm, ddpg, ddpg_matched (DDPG at updates.with_model.per_real_step updates per real step), both (pggpm "
         "and ddpg) "
         "or all (the three)");
  b.bind("seeds", s.seeds, "seed list: 7, 0-9, 1,3,5, 0-4,10");
  b.bind("episodes", s.episodes, "training episodes per run");
  b.bind("steps", s.steps, "real steps per run at most (0: no limit)");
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
  b.bind("final_layer_init", a.final_layer_init,
         "last-layer uniform init bound (<= 0: fan-in, PyTorch's default; the DDPG paper: 0.003)");
  b.bind("normalized_critic_actions", a.normalized_critic_actions,
         "the critic sees actions in [-1, 1] (false: in newton-metres)");
  b.bind("twin_critics", a.twin_critics, "TD3: two critics, the target takes their minimum");
  b.bind("target_policy_noise", a.target_policy_noise,
         "TD3: target-policy smoothing sigma, fraction of the action half-range (0 = off)");
  b.bind("target_noise_clip", a.target_noise_clip, "TD3: the smoothing noise is clipped to [-c, c] (same units)");
  b.bind("policy_delay", a.policy_delay, "TD3: actor and target updates on every policy_delay-th update");
  // Training loop (rl/training_loop.hpp): TrainingConfig's parts, each under its own prefix.
  rl::TrainingConfig& t = s.loop.training;
  b.bind("warmup_steps", t.warmup_steps, "uniform-random steps before learning");
  b.bind("updates.without_model.per_real_step", t.updates.without_model.per_real_step,
         "agent updates per real step without a model (DDPG; PGGPM before its first fit)");
  b.bind("updates.without_model.planning_after_episode", t.updates.without_model.planning_after_episode,
         "agent updates after each episode without a model (DDPG: minibatches of R)");
  b.bind("updates.with_model.per_real_step", t.updates.with_model.per_real_step,
         "agent updates per real step once a model exists (PGGPM)");
  b.bind("updates.with_model.planning_after_episode", t.updates.with_model.planning_after_episode,
         "agent updates after each episode once a model exists, with fresh rollouts (PGGPM)");
  b.bind("updates.planning_until_steps", t.updates.planning_until_steps,
         "plan only after episodes that end within this many real steps (0: after every episode)");
  b.bind("learning_rate.decay_start_updates", t.learning_rate.decay_start_updates,
         "agent updates after which the linear learning-rate decay starts");
  b.bind("learning_rate.decay_end_updates", t.learning_rate.decay_end_updates,
         "agent updates at which the learning rates reach learning_rate.final_fraction");
  b.bind("learning_rate.final_fraction", t.learning_rate.final_fraction,
         "learning rates at the end of the decay, as a fraction of the configured ones (1: no decay)");
  b.bind_enum("exploration.noise", t.exploration.noise,
              {{"gaussian", rl::NoiseType::kGaussian},
               {"ou", rl::NoiseType::kOrnsteinUhlenbeck},
               {"none", rl::NoiseType::kNone}},
              "exploration noise");
  b.bind("exploration.sigma", t.exploration.sigma, "exploration noise sigma, fraction of the action half-range");
  b.bind("exploration.ou_theta", t.exploration.ou_theta, "Ornstein-Uhlenbeck theta");
  b.bind("exploration.ou_dt", t.exploration.ou_dt, "Ornstein-Uhlenbeck dt");
  b.bind("replay.capacity", t.replay.capacity, "real replay capacity");
  b.bind("evaluation.episodes", t.evaluation.episodes, "fixed evaluation starts per evaluation");
  b.bind("evaluation.interval_steps", t.evaluation.interval_steps,
         "evaluate when the real steps pass a multiple of this (0: after every episode)");
  b.bind("evaluation.seed_base", t.evaluation.seed_base, "first evaluation seed (>= 2^31)");
  // Algorithm 2's model part (rl/model/augmentation.hpp, rl/model/imaginary_rollout.hpp).
  rl::model::ModelAugmentationConfig& g = s.loop.augmentation;
  b.bind("model_buffer_size", g.model_buffer_size, "|B|: real transitions per model fit");
  b.bind("fit_at_episode_end", g.fit_at_episode_end, "fit at the end of the episode in which B filled");
  b.bind_enum("fit_mode", g.fit_mode,
              {{"incremental", rl::model::ModelFitMode::kIncremental}, {"rebuild", rl::model::ModelFitMode::kRebuild}},
              "grow one model, or rebuild it from B at every fit");
  b.bind("rollout_interval", g.rollout_interval, "N: real steps between rollout batches");
  b.bind("rollout_batch", g.rollout_batch, "start states per rollout batch");
  b.bind("start_from_next", g.start_from_next, "branch from s' instead of s");
  b.bind("imaginary_fraction", g.imaginary_fraction, "fraction of every minibatch from R_gp");
  b.bind("imaginary_capacity", g.imaginary_capacity, "R_gp capacity");
  b.bind("horizon", g.rollout.horizon, "k: model steps per branch (the first k of a schedule)");
  b.bind("max_horizon", g.rollout.max_horizon, "k grows linearly to this (0: fixed k)");
  b.bind("horizon_schedule_fits", g.rollout.horizon_schedule_fits, "model fits over which k grows to max_horizon");
  b.bind("rollout_noise_sigma", g.rollout.noise_sigma, "rollout exploration noise sigma (fraction of half-range)");
  b.bind("sample_predictions", g.rollout.sample_predictions, "sample predictions instead of the mean");
  b.bind_enum("reward_source", g.reward_source,
              {{"auto", rl::model::RewardSource::kAuto},
               {"known", rl::model::RewardSource::kKnown},
               {"learned", rl::model::RewardSource::kLearned}},
              "imagined rewards: the environment's known reward, the reward GP's, or auto (known if the environment "
              "has one)");
  b.bind("max_variance", g.rollout.max_variance, "stop a branch above this predictive variance (inf: never)", true);
  b.bind(
      "optimism", g.rollout.optimism,
      "exploration bonus beta: each imagined reward gets min(beta * sqrt(predictive variance), optimism_cap) (0: off)");
  b.bind("optimism_half_life", g.rollout.optimism_half_life,
         "real steps over which the exploration bonus beta halves (0: constant)");
  b.bind("optimism_cap", g.rollout.optimism_cap, "largest exploration bonus of one imagined step (inf: no bound)",
         true);
  b.bind("project", g.rollout.project, "project predictions onto valid observations");
  b.bind("value_expansion_horizon", g.value_expansion.horizon,
         "H: imagined steps of the target policy in the critic's target (0: off)");
  b.bind("value_expansion_max_variance", g.value_expansion.max_variance,
         "value expansion stops a branch above this predictive variance (inf: never)", true);
  b.bind("value_expansion_prior_variance", g.value_expansion.prior_variance,
         "sigma0^2 of the inverse-variance weights of the expanded targets (inf: their plain mean)", true);
  // The GP model (gp/transition_reward_gp.hpp, gp/sparse_online_gp.hpp).
  gp::TransitionRewardGPConfig& m = s.loop.model;
  bind_gp(b, "transition_", m.transition, s.transition_length_scales, "transition");
  bind_gp(b, "reward_", m.reward, s.reward_length_scales, "reward");
  b.bind_enum("model_target", m.target,
              {{"next_state", gp::TransitionTarget::kNextState}, {"delta", gp::TransitionTarget::kDelta}},
              "transition GP target");
  const std::vector<std::pair<std::string, gp::ScalingSource>> scalings = {{"none", gp::ScalingSource::kNone},
                                                                           {"bounds", gp::ScalingSource::kBounds}};
  b.bind_enum("model_input_scaling", m.input_scaling, scalings, "GP input scaling");
  b.bind("model_input_low", s.model_input_low, "input bounds for bounds scaling (S + A entries)");
  b.bind("model_input_high", s.model_input_high, "input bounds for bounds scaling");
  b.bind_enum("model_target_scaling", m.target_scaling, scalings, "GP target scaling");
  b.bind("model_target_low", s.model_target_low, "target bounds for bounds scaling (S entries)");
  b.bind("model_target_high", s.model_target_high, "target bounds for bounds scaling");
  b.bind("model_reward_low", m.reward_low, "reward bounds for bounds scaling");
  b.bind("model_reward_high", m.reward_high, "reward bounds for bounds scaling");
  // Hyper-parameters learned from data (rl/model/gp_rollout_model.hpp, gp/hyperparameter_fit.hpp).
  b.bind("learn_hyperparameters", m.learn_hyperparameters,
         "learn each GP's kernel (ARD) and noise by maximum marginal likelihood, then rebuild it");
  b.bind("hyperparameter_subset", m.hyperparameter_subset, "most transitions the likelihood is evaluated on");
  b.bind("relearn_growth", m.relearn_growth, "re-learn when the transitions seen grew by this factor");
  b.bind("hyperparameter_history", m.hyperparameter_history, "most recent real transitions kept for learning");
  bind_aliases(b);
}

/// The config.json text a --resume of `out` compares with the stored one: the stored
/// file's own bytes when they hold the configuration `text` (written by to_json().dump(2))
/// under older names (an old run directory: bind_aliases), else `text` itself.
inline std::string resumable_config_text(const EnvDefaults& defaults, const std::string& out, const std::string& text) {
  std::string stored;
  try {
    stored = io::read_file(out + "/config.json", ConfigBinder::kMaxFileBytes);
  } catch (const std::exception&) {
    return text;  // no run there yet: prepare_directory() decides
  }
  if (stored == text) return text;
  try {
    Settings old(defaults);
    ConfigBinder b;
    bind_all(b, old);
    b.apply_json_text(stored);
    if (b.to_json().dump(2) + "\n" == text) return stored;
  } catch (const std::invalid_argument&) {
  }
  return text;  // a different configuration: prepare_directory() names the difference
}

}  // namespace pggpm::experiment
