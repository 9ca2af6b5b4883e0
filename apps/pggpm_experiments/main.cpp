// pggpm_experiments: DDPG + GPAcceleration + Pendulum wired together outside the shared
// training loop, to measure defaults for Algorithm 2's open choices (k, mix, |B|, rebuild
// vs incremental, updates per step, ...). Writes the tidy CSV and prints the summary.
//
//   pggpm_experiments --algo both --seeds 0-3 --episodes 10 --jobs 2 --out /tmp/exp
//
// The loop below follows Algorithm 2 line by line; with --algo ddpg the model part is off
// and everything else is identical (same seeds, streams, warm-up, noise, evaluation).

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "job_runner.hpp"
#include "json_config.hpp"
#include "progress.hpp"
#include "seeds.hpp"
#include "summary.hpp"
#include "tidy_csv.hpp"

#include "gp_pair_model.hpp"
#include "pggpm/envs/pendulum.hpp"
#include "pggpm/rl/ddpg.hpp"
#include "pggpm/rl/gp_acceleration.hpp"
#include "pggpm/rl/imaginary_rollout.hpp"
#include "pggpm/rl/noise.hpp"
#include "pggpm/rl/replay_buffer.hpp"

namespace {

using pggpm::Pcg64;
using pggpm::envs::Pendulum;
using namespace pggpm::rl;
using Model = pggpm::experiments::GPPairModel<3, 1>;

struct ExperimentConfig {
  int episodes = 10;
  int warmup_steps = 200;
  int updates_per_step = 1;
  int pggpm_updates_per_step = 1;  // updates per real step once the model exists
  double noise_sigma = 0.1;
  int eval_episodes = 20;
  int actor_hidden = 400, critic_hidden = 300;
  DDPGConfig ddpg;
  GPAccelerationConfig acc;
  // GP
  double transition_length_scale = 7.0, reward_length_scale = 4.0;
  std::vector<double> transition_ard, reward_ard;
  double gp_noise = 1e-4, novelty = 1e-8;
  int transition_budget = 1000, reward_budget = 800;
  bool gp_noise_in_variance = false;
};

Model make_model(const ExperimentConfig& c) {
  pggpm::gp::SparseOnlineGPConfig t, r;
  t.kernel.length_scales = Eigen::VectorXd::Constant(1, c.transition_length_scale);
  if (!c.transition_ard.empty()) t.kernel.length_scales = Eigen::Map<const Eigen::VectorXd>(c.transition_ard.data(), c.transition_ard.size());
  r.kernel.length_scales = Eigen::VectorXd::Constant(1, c.reward_length_scale);
  if (!c.reward_ard.empty()) r.kernel.length_scales = Eigen::Map<const Eigen::VectorXd>(c.reward_ard.data(), c.reward_ard.size());
  t.noise_variance = r.noise_variance = c.gp_noise;
  t.novelty_threshold = r.novelty_threshold = c.novelty;
  t.budget = c.transition_budget;
  r.budget = c.reward_budget;
  return Model(t, r, c.gp_noise_in_variance, std::max(c.acc.rollout_batch, 1024));
}

std::vector<pggpm::apps::EpisodeRow> run(const ExperimentConfig& c, bool pggpm_on, std::uint64_t seed,
                                         pggpm::apps::ProgressPrinter& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string name = pggpm_on ? "pggpm" : "ddpg";
  Pendulum env, eval_env;
  Pcg64 init_rng(seed, {0}), explore_rng(seed, {1}), sample_rng(seed, {2}), reset_rng(seed, {3});
  const Eigen::VectorXd low = env.action_low(), high = env.action_high();
  // Line 1–2: networks and targets.
  DDPG<float> agent(3, low, high, c.ddpg, init_rng);
  DDPGActor<float> actor(agent);
  // Line 3–4: R, R_gp, M = ∅, B = ∅ (R_gp, M and B live in the acceleration component).
  ReplayBuffer<float> R(3, 1, 200000);
  std::unique_ptr<GPAcceleration<Pendulum, Model>> acc;
  if (pggpm_on) acc = std::make_unique<GPAcceleration<Pendulum, Model>>(c.acc, make_model(c), low, high, Pcg64(seed, {4}));
  ReplayBatch<float> batch(3, 1, c.ddpg.batch_size);
  GaussianNoise noise(c.noise_sigma * (high - low) / 2);
  std::uint64_t steps = 0;
  std::vector<pggpm::apps::EpisodeRow> rows;
  for (int episode = 1; episode <= c.episodes; ++episode) {  // line 5
    Pendulum::Observation s = env.reset(reset_rng.below(std::uint64_t{1} << 31));  // line 6–7
    double ret = 0, closs = 0, aloss = 0;
    std::uint64_t nupd = 0;
    for (;;) {  // line 8
      Pendulum::Action a;  // line 9
      if (steps < static_cast<std::uint64_t>(c.warmup_steps)) {
        a[0] = explore_rng.uniform(low[0], high[0]);
      } else {
        agent.act(s, a);
        Eigen::VectorXd n(1);
        noise.sample(explore_rng, n);
        a[0] = std::min(std::max(a[0] + n[0], low[0]), high[0]);
      }
      const auto step = env.step(a);  // line 10
      ++steps;
      ret += step.reward;
      R.add(s, a, step.reward, step.observation, step.terminated);  // line 11
      int updates = c.updates_per_step;
      if (acc) {
        acc->on_real_transition(s, a, step.reward, step.observation);  // line 11 (B)
        acc->maybe_rollout(actor, R);                                  // line 12–16
        if (acc->has_model()) updates = c.pggpm_updates_per_step;
      }
      if (steps > static_cast<std::uint64_t>(c.warmup_steps)) {
        for (int u = 0; u < updates; ++u) {
          if (acc) acc->sample_minibatch(R, sample_rng, batch);  // line 17
          else sample_mixed<float>(R, nullptr, 0.0, sample_rng, batch);
          const auto st = agent.update(batch);  // line 18–21
          closs += st.critic_loss;
          aloss += st.actor_loss;
          ++nupd;
        }
      }
      s = step.observation;
      if (step.terminated || step.truncated) break;
    }
    if (acc) acc->on_episode_end();  // line 23–26
    // Evaluation on the fixed starts.
    double sum = 0, sq = 0;
    std::vector<double> returns;
    for (int i = 0; i < c.eval_episodes; ++i) {
      Pendulum::Observation e = eval_env.reset((std::uint64_t{1} << 31) + static_cast<std::uint64_t>(i));
      double total = 0;
      for (;;) {
        Pendulum::Action a;
        agent.act(e, a);
        const auto st = eval_env.step(a);
        total += st.reward;
        e = st.observation;
        if (st.truncated || st.terminated) break;
      }
      returns.push_back(total);
      sum += total;
    }
    const double mean = sum / c.eval_episodes;
    for (double r : returns) sq += (r - mean) * (r - mean);
    pggpm::apps::EpisodeRow row;
    row.algorithm = name;
    row.seed = seed;
    row.episode = static_cast<std::uint64_t>(episode);
    row.env_steps = steps;
    row.train_return = ret;
    row.eval_mean = mean;
    row.eval_std = std::sqrt(sq / c.eval_episodes);
    if (nupd) {
      row.critic_loss = closs / static_cast<double>(nupd);
      row.actor_loss = aloss / static_cast<double>(nupd);
    }
    row.updates = agent.updates();
    if (acc) {
      row.imaginary_samples = acc->stats().imaginary_samples;
      row.transition_basis = acc->transition_basis_size();
      row.reward_basis = acc->reward_basis_size();
      row.model_observation_mse = acc->stats().holdout_observation_mse;
      row.model_reward_mse = acc->stats().holdout_reward_mse;
    }
    row.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rows.push_back(row);
    pggpm::apps::ProgressState p;
    p.run = name + "/seed " + std::to_string(seed);
    p.episode = static_cast<std::uint64_t>(episode);
    p.episodes = static_cast<std::uint64_t>(c.episodes);
    p.train_return = ret;
    p.eval_mean = mean;
    p.basis = acc ? static_cast<long long>(acc->transition_basis_size()) : -1;
    p.elapsed_seconds = row.wall_seconds;
    progress.update(p);
  }
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  ExperimentConfig c;
  c.ddpg.actor_hidden = {400, 300};
  c.ddpg.critic_hidden = {400, 300};
  std::string algo = "both", seeds_text = "0-3", out;
  unsigned jobs = 2;
  double threshold = -200;
  int fit_mode = 0;
  int hidden = 0;
  CLI::App app("PGGPM experiments: DDPG with and without GP acceleration on Pendulum-v1");
  app.add_option("--algo", algo)->check(CLI::IsMember({"pggpm", "ddpg", "both"}));
  app.add_option("--seeds", seeds_text);
  app.add_option("--jobs", jobs);
  app.add_option("--out", out);
  app.add_option("--threshold", threshold);
  app.add_option("--episodes", c.episodes);
  app.add_option("--warmup_steps", c.warmup_steps);
  app.add_option("--updates_per_step", c.updates_per_step);
  app.add_option("--pggpm_updates_per_step", c.pggpm_updates_per_step);
  app.add_option("--noise_sigma", c.noise_sigma);
  app.add_option("--eval_episodes", c.eval_episodes);
  app.add_option("--hidden", hidden, "both networks' hidden width (two layers); 0: 400-300");
  app.add_option("--batch_size", c.ddpg.batch_size);
  app.add_option("--actor_lr", c.ddpg.actor_learning_rate);
  app.add_option("--critic_lr", c.ddpg.critic_learning_rate);
  app.add_option("--gamma", c.ddpg.gamma);
  app.add_option("--model_buffer_size", c.acc.model_buffer_size);
  app.add_option("--fit_at_episode_end", c.acc.fit_at_episode_end);
  app.add_option("--fit_mode", fit_mode, "0 incremental, 1 rebuild");
  app.add_option("--rollout_interval", c.acc.rollout_interval);
  app.add_option("--rollout_batch", c.acc.rollout_batch);
  app.add_option("--start_from_next", c.acc.start_from_next);
  app.add_option("--imaginary_fraction", c.acc.imaginary_fraction);
  app.add_option("--imaginary_capacity", c.acc.imaginary_capacity);
  app.add_option("--horizon", c.acc.rollout.horizon);
  app.add_option("--rollout_noise", c.acc.rollout.noise_sigma);
  app.add_option("--sample_predictions", c.acc.rollout.sample_predictions);
  app.add_option("--known_reward", c.acc.rollout.known_reward);
  app.add_option("--max_variance", c.acc.rollout.max_variance);
  app.add_option("--transition_length_scale", c.transition_length_scale);
  app.add_option("--reward_length_scale", c.reward_length_scale);
  app.add_option("--transition_ard", c.transition_ard);
  app.add_option("--reward_ard", c.reward_ard);
  app.add_option("--gp_noise", c.gp_noise);
  app.add_option("--novelty", c.novelty);
  app.add_option("--transition_budget", c.transition_budget);
  app.add_option("--reward_budget", c.reward_budget);
  CLI11_PARSE(app, argc, argv);
  try {
    if (hidden > 0) c.ddpg.actor_hidden = c.ddpg.critic_hidden = {hidden, hidden};
    c.acc.fit_mode = fit_mode ? ModelFitMode::kRebuild : ModelFitMode::kIncremental;
    const auto seeds = pggpm::apps::parse_seeds(seeds_text);
    std::vector<std::pair<bool, std::uint64_t>> runs;
    for (bool on : {true, false})
      if (algo == "both" || (algo == "pggpm") == on)
        for (auto s : seeds) runs.push_back({on, s});
    pggpm::apps::ProgressPrinter progress(stderr, 0);
    const auto results = pggpm::apps::run_jobs<std::vector<pggpm::apps::EpisodeRow>>(
        runs.size(), jobs, [&](std::size_t i) { return run(c, runs[i].first, runs[i].second, progress); });
    std::vector<pggpm::apps::EpisodeRow> rows;
    for (const auto& r : results) rows.insert(rows.end(), r.begin(), r.end());
    if (!out.empty()) pggpm::apps::write_tidy_csv(out + ".csv", rows);
    std::printf("%s", pggpm::apps::summary_table(pggpm::apps::summarize(rows, threshold)).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pggpm_experiments: %s\n", e.what());
    return 1;
  }
  return 0;
}
