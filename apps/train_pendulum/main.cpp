// train_pendulum: trains an agent on Pendulum-v1 and writes one CSV row per episode.
//
//   train_pendulum --algo ddpg --seed 0 --episodes 30 --out run.csv [config flags]
//
// Columns: algorithm, seed, episode, env_steps, train_return, eval_mean, eval_std,
// critic_loss, actor_loss, updates, wall_seconds. The file is rewritten atomically after
// every episode, so an interrupted run leaves every finished row intact.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>

#include "pggpm/envs/pendulum.hpp"
#include "pggpm/io/file.hpp"
#include "pggpm/rl/training_loop.hpp"

namespace {

std::string format_row(const std::string& algo, std::uint64_t seed, const pggpm::rl::EpisodeRecord& r, double wall) {
  char line[512];
  std::snprintf(line, sizeof(line), "%s,%llu,%llu,%llu,%.6f,%.6f,%.6f,%.6g,%.6g,%llu,%.3f\n", algo.c_str(),
                static_cast<unsigned long long>(seed), static_cast<unsigned long long>(r.episode),
                static_cast<unsigned long long>(r.env_steps), r.train_return, r.evaluation.mean, r.evaluation.stddev,
                r.critic_loss, r.actor_loss, static_cast<unsigned long long>(r.updates), wall);
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Train an agent on Pendulum-v1; one CSV row per episode"};
  std::string algo = "ddpg";
  std::uint64_t seed = 0;
  int episodes = 30;
  std::string out;
  bool quiet = false;
  pggpm::rl::DDPGConfig agent;
  pggpm::rl::TrainingConfig training;
  std::string noise = "gaussian";

  app.add_option("--algo", algo, "algorithm")->check(CLI::IsMember({"ddpg"}));
  app.add_option("--seed", seed, "run seed (networks, exploration, sampling, training starts)");
  app.add_option("--episodes", episodes, "training episodes")->check(CLI::PositiveNumber);
  app.add_option("--out", out, "CSV output path")->required();
  app.add_flag("--quiet", quiet, "no per-episode line on stdout");
  app.add_option("--actor-hidden", agent.actor_hidden, "actor hidden sizes")->expected(1, 8);
  app.add_option("--critic-hidden", agent.critic_hidden, "critic hidden sizes")->expected(1, 8);
  app.add_option("--actor-learning-rate", agent.actor_learning_rate, "actor Adam learning rate");
  app.add_option("--critic-learning-rate", agent.critic_learning_rate, "critic Adam learning rate");
  app.add_option("--gamma", agent.gamma, "discount");
  app.add_option("--tau", agent.tau, "soft target update rate");
  app.add_option("--critic-weight-decay", agent.critic_weight_decay, "critic L2 weight decay");
  app.add_option("--max-grad-norm", agent.max_grad_norm, "gradient-norm clip (0 = off)");
  app.add_option("--batch-size", agent.batch_size, "minibatch size");
  app.add_option("--final-layer-init", agent.final_layer_init, "last-layer uniform bound (<= 0: fan-in)");
  app.add_option("--warmup-steps", training.warmup_steps, "uniform-random steps before learning");
  app.add_option("--updates-per-step", training.updates_per_step, "agent updates per environment step");
  app.add_option("--noise", noise, "exploration noise")->check(CLI::IsMember({"gaussian", "ou", "none"}));
  app.add_option("--noise-sigma", training.noise_sigma, "noise sigma as a fraction of the action half-range");
  app.add_option("--ou-theta", training.ou_theta, "Ornstein-Uhlenbeck theta");
  app.add_option("--ou-dt", training.ou_dt, "Ornstein-Uhlenbeck dt");
  app.add_option("--replay-capacity", training.replay_capacity, "replay buffer capacity");
  app.add_option("--eval-episodes", training.eval_episodes, "evaluation episodes after every training episode");
  app.add_option("--eval-seed-base", training.eval_seed_base, "first evaluation seed (>= 2^31)");
  CLI11_PARSE(app, argc, argv);

  training.noise = noise == "ou"     ? pggpm::rl::NoiseType::kOrnsteinUhlenbeck
                   : noise == "none" ? pggpm::rl::NoiseType::kNone
                                     : pggpm::rl::NoiseType::kGaussian;
  try {
    pggpm::rl::TrainingLoop<pggpm::envs::Pendulum> loop(pggpm::envs::Pendulum(), pggpm::envs::Pendulum(), agent,
                                                         training, seed);
    std::string csv =
        "algorithm,seed,episode,env_steps,train_return,eval_mean,eval_std,critic_loss,actor_loss,updates,"
        "wall_seconds\n";
    pggpm::io::write_file_atomic(out, csv);
    const auto start = std::chrono::steady_clock::now();
    for (int e = 0; e < episodes; ++e) {
      const auto record = loop.run_episode();
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      csv += format_row(algo, seed, record, wall);
      pggpm::io::write_file_atomic(out, csv);
      if (!quiet)
        std::printf("episode %3llu  steps %6llu  return %8.1f  eval %8.1f ± %6.1f  wall %.1fs\n",
                    static_cast<unsigned long long>(record.episode), static_cast<unsigned long long>(record.env_steps),
                    record.train_return, record.evaluation.mean, record.evaluation.stddev, wall);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train_pendulum: %s\n", e.what());
    return 1;
  }
  return 0;
}
