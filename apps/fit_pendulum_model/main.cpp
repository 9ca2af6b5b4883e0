// SPDX-License-Identifier: MIT
// fit_pendulum_model: the paper's model-fitting experiment (Sec. V-A, Figs. 1 and 2).
//
// For each run: collect transitions from the C++ Pendulum under seeded uniform random
// actions, feed them one by one to a transition GP and a reward GP, and every --every
// samples record the held-out MSE per output, the basis sizes and the mean update time.
// Settings compared (one CSV, one row per setting × run × checkpoint):
//   paper    Algorithm 1 literally: recursive K⁻¹ (eq. 18), discard non-novel samples,
//            raw inputs [cos θ, sin θ, θ̇, u], next-state targets; transition α = 1,
//            l = 7, budget 1000; reward α = 1, l = 4, budget 800.
//   default  the same kernels and targets with SparseOnlineGPConfig's defaults (robust
//            mode, projected updates).
//   best     Δ-state targets, inputs scaled by the environment's bounds, targets by
//            frozen statistics, ARD length-scales; reward on [θ, θ̇, u] with θ = atan2.
//   learned  best's model, inputs and targets, with each GP's kernel (α, ARD length-scales)
//            and noise learned from the run's first --learn-samples training transitions
//            by maximising the log marginal likelihood (gp/hyperparameter_fit.hpp) from
//            α = 1, l = 1, σn² = 1e-2 (in scaled units); ν and budgets as best. Also
//            reports the exact GP with best's and with the learned kernel on all training
//            points in the same units, the learned values and the fit's wall time.
// It also fits an exact GP (dense Cholesky) with the paper/default kernel on all training
// points of each run and reports the ratios in <out>/model_fit_summary.json.
//
//   fit_pendulum_model --runs 5 --samples 2000 --every 20 --out out/model_fit
//   fit_pendulum_model --settings best learned --runs 5 --samples 2000 --out out/model_fit_learned
//   python3 tools/plot_model_fit.py out/model_fit/model_fit.csv

#include <CLI/CLI.hpp>
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "app_main.hpp"
#include "cli_config.hpp"
#include "pggpm/experiment/run_directory.hpp"

#include "pggpm/core/rng.hpp"
#include "pggpm/envs/pendulum.hpp"
#include "pggpm/gp/hyperparameter_fit.hpp"
#include "pggpm/gp/sparse_online_gp.hpp"
#include "pggpm/gp/transition_reward_gp.hpp"
#include "pggpm/io/file.hpp"

namespace {

using namespace pggpm;
using gp::SparseOnlineGPConfig;
using Clock = std::chrono::steady_clock;

struct Transitions {
  Eigen::MatrixXd s, a, next;  // 3 × N, 1 × N, 3 × N
  Eigen::VectorXd r;
};

// Episodes of 200 steps from seeded resets, actions uniform in [−2, 2].
Transitions collect(Eigen::Index n, std::uint64_t seed) {
  envs::Pendulum env;
  Pcg64 actions(SeedSequence(seed, {1}));
  Transitions t{Eigen::MatrixXd(3, n), Eigen::MatrixXd(1, n), Eigen::MatrixXd(3, n), Eigen::VectorXd(n)};
  envs::Pendulum::Observation obs = env.reset(seed);
  for (Eigen::Index i = 0; i < n; ++i) {
    const envs::Pendulum::Action u = envs::Pendulum::Action::Constant(actions.uniform(-2.0, 2.0));
    const auto step = env.step(u);
    t.s.col(i) = obs;
    t.a.col(i) = u;
    t.next.col(i) = step.observation;
    t.r[i] = step.reward;
    obs = step.truncated ? env.reset() : step.observation;
  }
  return t;
}

Eigen::MatrixXd raw_inputs(const Transitions& t) {
  Eigen::MatrixXd x(4, t.s.cols());
  x << t.s, t.a;
  return x;
}
// [θ, θ̇, u] with θ = atan2(sin, cos) ∈ (−π, π]: the reward is a quadratic of these.
Eigen::MatrixXd angle_inputs(const Transitions& t) {
  Eigen::MatrixXd x(3, t.s.cols());
  for (Eigen::Index i = 0; i < t.s.cols(); ++i) x.col(i) << std::atan2(t.s(1, i), t.s(0, i)), t.s(2, i), t.a(0, i);
  return x;
}

Eigen::Vector3d mse3(const Eigen::MatrixXd& pred, const Eigen::MatrixXd& truth) {
  return (pred - truth).array().square().rowwise().mean();
}

// Exact GP (dense Cholesky of K + σ²I) on all training inputs; returns test predictions.
Eigen::MatrixXd exact_gp(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Eigen::MatrixXd& T, double alpha,
                         double l, double noise) {
  auto gram = [&](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
    Eigen::MatrixXd K(A.cols(), B.cols());
    for (Eigen::Index j = 0; j < B.cols(); ++j)
      K.col(j) = (alpha * (-(A.colwise() - B.col(j)).colwise().squaredNorm() / (2 * l * l)).array().exp())
                     .matrix()
                     .transpose();
    return K;
  };
  Eigen::MatrixXd K = gram(X, X);
  K.diagonal().array() += noise;
  const Eigen::MatrixXd W = K.llt().solve(Y.transpose());
  return (gram(T, X) * W).transpose();
}

// The same with an ARD kernel (gp/kernel.hpp's, columns of X and T are points).
Eigen::MatrixXd exact_gp(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, const Eigen::MatrixXd& T,
                         const gp::SquaredExponentialConfig& kernel_config, double noise) {
  const gp::SquaredExponentialKernel<Eigen::Dynamic> kernel(kernel_config, X.rows());
  const Eigen::MatrixXd P = X.transpose();
  Eigen::MatrixXd K = kernel.gram(P);
  K.diagonal().array() += noise;
  const Eigen::MatrixXd W = K.llt().solve(Y.transpose());
  Eigen::MatrixXd Kt(X.cols(), T.cols());
  for (Eigen::Index j = 0; j < T.cols(); ++j) kernel.column(P, T.col(j), Kt.col(j));
  return (Kt.transpose() * W).transpose();
}

struct Row {
  std::string setting;
  int run;
  Eigen::Index samples;
  Eigen::Vector3d mse;
  double mse_reward;
  Eigen::Index basis_t, basis_r;
  double us_t, us_r;
};

struct Settings {
  SparseOnlineGPConfig transition, reward;
};

// A GP whose automatic refactorisation failed is unusable: stop instead of reporting it.
void expect_usable(bool refactorization_failed, const char* which) {
  PGGPM_ENSURE(!refactorization_failed, "fit_pendulum_model: the %s GP's refactorisation failed", which);
}

SparseOnlineGPConfig paper_config(double l, Eigen::Index budget, bool literal) {
  SparseOnlineGPConfig c;
  c.kernel.length_scales = Eigen::VectorXd::Constant(1, l);
  c.budget = budget;
  if (literal) {
    c.mode = gp::UpdateMode::kRecursiveInverse;
    c.non_novel = gp::NonNovelPolicy::kDiscard;
    c.drift_check_interval = 0;
  }
  return c;
}

// best's transition model: Δ targets, inputs scaled by the environment's bounds, targets by
// statistics frozen from the first 100 training transitions ("when fitting starts").
gp::TransitionRewardGP<3, 1> best_dynamics(const SparseOnlineGPConfig& transition, const Transitions& train) {
  gp::TransitionRewardGPConfig dc;
  dc.transition = transition;
  dc.target = gp::TransitionTarget::kDelta;
  dc.input_scaling = gp::ScalingSource::kBounds;
  dc.input_low = (Eigen::VectorXd(4) << -1, -1, -8, -2).finished();
  dc.input_high = -dc.input_low;
  dc.target_scaling = gp::ScalingSource::kStatistics;
  gp::TransitionRewardGP<3, 1> dyn(dc);
  const Eigen::Index k = std::min<Eigen::Index>(100, train.s.cols());
  dyn.freeze_scaling(train.s.leftCols(k), train.a.leftCols(k), train.r.head(k), train.next.leftCols(k));
  return dyn;
}

// best's reward model units: inputs [θ/π, θ̇/8, u/2], target (r − mean)/sd of the first 100.
struct RewardUnits {
  Eigen::Vector3d scale{M_PI, 8.0, 2.0};
  double mean = 0, sd = 1;
  explicit RewardUnits(const Transitions& train) {
    const Eigen::Index k = std::min<Eigen::Index>(100, train.r.size());
    mean = train.r.head(k).mean();
    sd = std::sqrt((train.r.head(k).array() - mean).square().mean());
  }
  Eigen::MatrixXd inputs(const Transitions& t) const {
    return (angle_inputs(t).array().colwise() / scale.array()).matrix();
  }
  Eigen::MatrixXd targets(const Transitions& t) const { return ((t.r.array() - mean) / sd).matrix().transpose(); }
};

// One setting on one run: the paper's and the default settings use SparseOnlineGP on raw
// inputs and next-state targets; "best" and "learned" use TransitionRewardGP (Δ, scaling,
// ARD) for the transition and an angle-input reward GP.
template <class Record>
void run_setting(const std::string& name, const Settings& cfg, const Transitions& train, const Transitions& test,
                 Eigen::Index every, int run, Record&& record) {
  const bool best = name == "best" || name == "learned";
  const Eigen::Index n = train.s.cols(), nt = test.s.cols();
  const Eigen::MatrixXd Xr = raw_inputs(train), Tr = raw_inputs(test);

  gp::TransitionRewardGP<3, 1> dyn = best_dynamics(best ? cfg.transition : SparseOnlineGPConfig{}, train);
  gp::SparseOnlineGP<3, 1> tgp(cfg.transition);
  gp::SparseOnlineGP<3, 1, 1> rgp_raw(best ? SparseOnlineGPConfig{} : cfg.reward);
  gp::SparseOnlineGP<2, 1, 1> rgp_angle(best ? cfg.reward : SparseOnlineGPConfig{});
  const RewardUnits units(train);
  const Eigen::MatrixXd Xa = units.inputs(train), Ta = units.inputs(test);

  double t_acc = 0, r_acc = 0;
  Eigen::MatrixXd pred(3, nt), var(3, nt);
  Eigen::VectorXd rpred(nt), rvar(nt);
  for (Eigen::Index i = 0; i < n; ++i) {
    auto t0 = Clock::now();
    if (best) {
      expect_usable(dyn.add(train.s.col(i), train.a.col(i), train.r[i], train.next.col(i)).refactorization_failed(),
                    "transition or reward");
    } else {
      expect_usable(tgp.add(Xr.col(i), train.next.col(i)).refactorization_failed(), "transition");
    }
    auto t1 = Clock::now();
    if (best) {
      const Eigen::Vector3d x = Xa.col(i);
      expect_usable(
          rgp_angle.add(x, Eigen::Matrix<double, 1, 1>((train.r[i] - units.mean) / units.sd)).refactorization_failed(),
          "reward");
    } else {
      expect_usable(rgp_raw.add(Xr.col(i), Eigen::Matrix<double, 1, 1>(train.r[i])).refactorization_failed(), "reward");
    }
    auto t2 = Clock::now();
    t_acc += std::chrono::duration<double, std::micro>(t1 - t0).count();
    r_acc += std::chrono::duration<double, std::micro>(t2 - t1).count();
    if ((i + 1) % every != 0 && i + 1 != n) continue;
    Eigen::Index bt, br;
    if (best) {
      dyn.predict(test.s, test.a, pred, var, rpred, rvar);
      for (Eigen::Index j = 0; j < nt; ++j) {
        const Eigen::Vector3d x = Ta.col(j);
        Eigen::Matrix<double, 1, 1> m;
        rgp_angle.predict(x, m);
        rpred[j] = m[0] * units.sd + units.mean;
      }
      bt = dyn.transition().size();
      br = rgp_angle.size();
    } else {
      tgp.predict_mean(Tr, pred);
      Eigen::MatrixXd rp(1, nt);
      rgp_raw.predict_mean(Tr, rp);
      rpred = rp.row(0).transpose();
      bt = tgp.size();
      br = rgp_raw.size();
    }
    const Eigen::Index since = (i + 1) % every == 0 ? every : (i + 1) % every;
    record(Row{name, run, i + 1, mse3(pred, test.next), (rpred - test.r).array().square().mean(), bt, br, t_acc / since,
               r_acc / since});
    t_acc = r_acc = 0;
  }
}

// learned: each GP's kernel and noise by type-II maximum likelihood on the first k
// training transitions, in best's units, from α = 1, l = 1 (ARD), σn² = 1e-2.
struct Learned {
  Settings settings;
  gp::HyperparameterFitResult transition, reward;
  double seconds_transition = 0, seconds_reward = 0;
};

Learned learn_settings(const Settings& best, const Transitions& train, Eigen::Index k,
                       const gp::HyperparameterFitConfig& fit) {
  k = std::min(k, train.s.cols());
  const gp::TransitionRewardGP<3, 1> dyn = best_dynamics(best.transition, train);
  Eigen::MatrixXd X, Yt, Yr;
  dyn.model_units(train.s.leftCols(k), train.a.leftCols(k), train.r.head(k), train.next.leftCols(k), X, Yt, Yr);
  const RewardUnits units(train);
  auto start = [](Eigen::Index d) {
    gp::GPHyperparameters h;
    h.kernel.signal_variance = 1.0;
    h.kernel.length_scales = Eigen::VectorXd::Ones(d);
    h.noise_variance = 1e-2;
    return h;
  };
  Learned l{best, {}, {}, 0, 0};
  auto t0 = Clock::now();
  l.transition = gp::fit_hyperparameters(X, Yt, start(4), fit);
  auto t1 = Clock::now();
  l.reward = gp::fit_hyperparameters(units.inputs(train).leftCols(k), units.targets(train).leftCols(k), start(3), fit);
  auto t2 = Clock::now();
  l.seconds_transition = std::chrono::duration<double>(t1 - t0).count();
  l.seconds_reward = std::chrono::duration<double>(t2 - t1).count();
  PGGPM_ENSURE(l.transition.ok && l.reward.ok, "fit_pendulum_model: a hyper-parameter fit found no valid point");
  l.settings.transition.kernel = l.transition.hyperparameters.kernel;
  l.settings.transition.noise_variance = l.transition.hyperparameters.noise_variance;
  l.settings.reward.kernel = l.reward.hyperparameters.kernel;
  l.settings.reward.noise_variance = l.reward.hyperparameters.noise_variance;
  return l;
}

// Exact GPs in best's units on all training points with a setting's kernels and noises:
// held-out MSE per observation entry and of the reward.
std::pair<Eigen::Vector3d, double> exact_in_best_units(const Settings& cfg, const Transitions& train,
                                                       const Transitions& test) {
  const gp::TransitionRewardGP<3, 1> dyn = best_dynamics(cfg.transition, train);
  Eigen::MatrixXd X, Yt, Yr, T, Tt, Tr;
  dyn.model_units(train.s, train.a, train.r, train.next, X, Yt, Yr);
  dyn.model_units(test.s, test.a, test.r, test.next, T, Tt, Tr);
  const Eigen::MatrixXd d = exact_gp(X, Yt, T, cfg.transition.kernel, cfg.transition.noise_variance);
  Eigen::MatrixXd pred(3, test.s.cols());
  for (Eigen::Index j = 0; j < d.cols(); ++j) {
    Eigen::Vector3d v;
    dyn.target_scaling().from_scaled(d.col(j), v);
    pred.col(j) = test.s.col(j) + v;
  }
  const RewardUnits units(train);
  const Eigen::MatrixXd r = exact_gp(units.inputs(train), units.targets(train), units.inputs(test), cfg.reward.kernel,
                                     cfg.reward.noise_variance);
  const Eigen::VectorXd rpred = (r.row(0).transpose().array() * units.sd + units.mean).matrix();
  return {mse3(pred, test.next), (rpred - test.r).array().square().mean()};
}

nlohmann::json to_json(const gp::HyperparameterFitResult& r, double seconds) {
  const auto& h = r.hyperparameters;
  return {{"signal_variance", h.kernel.signal_variance},
          {"length_scales", std::vector<double>(h.kernel.length_scales.data(),
                                                h.kernel.length_scales.data() + h.kernel.length_scales.size())},
          {"noise_variance", h.noise_variance},
          {"log_likelihood", r.log_likelihood},
          {"initial_log_likelihood", r.initial_log_likelihood},
          {"evaluations", r.evaluations},
          {"projected_gradient", r.projected_gradient},
          {"converged", r.converged},
          {"seconds", seconds}};
}

int fit(int argc, char** argv) {
  CLI::App app{"The paper's model-fitting experiment (Figs. 1, 2): online GP fits of Pendulum-v1 dynamics and reward"};
  int runs = 5;
  Eigen::Index samples = 2000, test_samples = 1000, every = 20, learn_samples = 300;
  std::uint64_t seed = 0;
  std::string out = "out/model_fit";
  std::vector<std::string> settings{"paper", "default", "best"};
  bool exact = true;
  // Best settings (scaled units); defaults chosen by a small sweep on seed 0 (see the issue note).
  std::vector<double> best_ls{0.7, 0.7, 1.0, 2.0};
  double best_noise = 1e-6, best_nu = 1e-6;
  std::vector<double> best_reward_ls{1.0, 2.0, 4.0};
  double best_reward_noise = 1e-6, best_reward_nu = 1e-6;
  app.add_option("--runs", runs, "independent runs (seeds seed..seed+runs-1)")->check(CLI::Range(1, 100));
  app.add_option("--samples", samples, "training transitions per run")->check(CLI::Range(2, 100000));
  app.add_option("--test-samples", test_samples, "held-out transitions per run")->check(CLI::Range(1, 100000));
  app.add_option("--every", every, "record every this many samples")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "first seed")->check(pggpm::apps::strict_number<std::uint64_t>());
  app.add_option("--out", out, "output directory");
  app.add_option("--settings", settings, "settings to run: paper default best learned")
      ->check(CLI::IsMember({"paper", "default", "best", "learned"}));
  app.add_option("--learn-samples", learn_samples, "learned: the first this many training transitions")
      ->check(CLI::Range(10, 5000));
  gp::HyperparameterFitConfig fit_config;
  app.add_option("--learn-min-noise", fit_config.min_noise_variance,
                 "learned: lower bound of σn², relative to the targets' mean square");
  app.add_option("--learn-max-signal", fit_config.max_signal_variance,
                 "learned: upper bound of α, relative to the targets' mean square");
  app.add_option("--learn-restarts", fit_config.restarts, "learned: extra seeded starts of the optimiser");
  app.add_option("--exact", exact, "also fit an exact GP on all training points (true/false)");
  app.add_option("--best-length-scales", best_ls, "best: ARD length-scales on [cos/1, sin/1, θ̇/8, u/2]")->expected(4);
  app.add_option("--best-noise", best_noise, "best: σn² in standardised target units");
  app.add_option("--best-novelty", best_nu, "best: ALD threshold ν");
  app.add_option("--best-reward-length-scales", best_reward_ls, "best: reward ARD on [θ/π, θ̇/8, u/2]")->expected(3);
  app.add_option("--best-reward-noise", best_reward_noise, "best: reward σn² (standardised)");
  app.add_option("--best-reward-novelty", best_reward_nu, "best: reward ν");
  CLI11_PARSE(app, argc, argv);
  if (out.empty()) throw std::invalid_argument("--out is empty: give an output directory");

  Settings paper{paper_config(7.0, 1000, true), paper_config(4.0, 800, true)};
  Settings deflt{paper_config(7.0, 1000, false), paper_config(4.0, 800, false)};
  Settings best = deflt;
  best.transition.kernel.length_scales = Eigen::Map<const Eigen::VectorXd>(best_ls.data(), 4);
  best.transition.noise_variance = best_noise;
  best.transition.novelty_threshold = best_nu;
  best.reward.kernel.length_scales = Eigen::Map<const Eigen::VectorXd>(best_reward_ls.data(), 3);
  best.reward.noise_variance = best_reward_noise;
  best.reward.novelty_threshold = best_reward_nu;
  try {  // every GP setting is checked before the directory is touched or anything runs
    fit_config.validate();
    for (const Settings* s : {&paper, &deflt, &best}) {
      gp::SparseOnlineGP<3, 1>{s->transition};
      gp::SparseOnlineGP<3, 1, 1>{s == &best ? SparseOnlineGPConfig{} : s->reward};
    }
    gp::SparseOnlineGP<2, 1, 1>{best.reward};
  } catch (const pggpm::Error& e) {
    throw std::invalid_argument(std::string("invalid setting: ") + e.what());
  }
  const experiment::RunDirectory dir(out);  // created and locked: one process per directory

  std::vector<Row> rows;
  nlohmann::json summary;
  summary["command"] = [&] {
    std::string s;
    for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
    return s;
  }();
  Eigen::Vector3d exact_mse = Eigen::Vector3d::Zero();
  double exact_reward = 0, exact_seconds = 0;
  const bool learned = std::find(settings.begin(), settings.end(), "learned") != settings.end();
  nlohmann::json learned_runs = nlohmann::json::array();
  Eigen::Vector3d exact_best_mse = Eigen::Vector3d::Zero(), exact_learned_mse = Eigen::Vector3d::Zero();
  double exact_best_reward = 0, exact_learned_reward = 0;
  for (int run = 0; run < runs; ++run) {
    const Transitions train = collect(samples, seed + static_cast<std::uint64_t>(run));
    const Transitions test = collect(test_samples, 1000 + seed + static_cast<std::uint64_t>(run));
    for (const std::string& name : settings) {
      if (name == "learned") {
        const Learned l = learn_settings(best, train, learn_samples, fit_config);
        learned_runs.push_back({{"run", run},
                                {"transition", to_json(l.transition, l.seconds_transition)},
                                {"reward", to_json(l.reward, l.seconds_reward)}});
        run_setting(name, l.settings, train, test, every, run, [&](const Row& r) { rows.push_back(r); });
        if (exact) {
          const auto eb = exact_in_best_units(best, train, test), el = exact_in_best_units(l.settings, train, test);
          exact_best_mse += eb.first / runs;
          exact_best_reward += eb.second / runs;
          exact_learned_mse += el.first / runs;
          exact_learned_reward += el.second / runs;
        }
        continue;
      }
      const Settings& s = name == "paper" ? paper : name == "default" ? deflt : best;
      run_setting(name, s, train, test, every, run, [&](const Row& r) { rows.push_back(r); });
    }
    if (exact) {
      const auto t0 = Clock::now();
      const Eigen::MatrixXd p = exact_gp(raw_inputs(train), train.next, raw_inputs(test), 1.0, 7.0, 1e-4);
      exact_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      exact_mse += mse3(p, test.next) / runs;
      const Eigen::MatrixXd pr = exact_gp(raw_inputs(train), train.r.transpose(), raw_inputs(test), 1.0, 4.0, 1e-4);
      exact_reward += (pr.row(0).transpose() - test.r).array().square().mean() / runs;
    }
  }

  // CSV: one row per setting × run × checkpoint.
  std::string csv =
      "setting,run,samples,mse_cos,mse_sin,mse_thetadot,mse_reward,basis_transition,basis_reward,"
      "update_us_transition,update_us_reward\n";
  char line[512];
  for (const Row& r : rows) {
    std::snprintf(line, sizeof line, "%s,%d,%lld,%.9g,%.9g,%.9g,%.9g,%lld,%lld,%.6g,%.6g\n", r.setting.c_str(), r.run,
                  static_cast<long long>(r.samples), r.mse[0], r.mse[1], r.mse[2], r.mse_reward,
                  static_cast<long long>(r.basis_t), static_cast<long long>(r.basis_r), r.us_t, r.us_r);
    csv += line;
  }
  io::write_file_atomic(out + "/model_fit.csv", csv);

  // Summary: final MSE per setting averaged over runs, against the exact GP.
  for (const std::string& name : settings) {
    Eigen::Vector3d mse = Eigen::Vector3d::Zero();
    double mr = 0, bt = 0, br = 0, ut = 0;
    for (const Row& r : rows)
      if (r.setting == name && r.samples == samples) {
        mse += r.mse / runs;
        mr += r.mse_reward / runs;
        bt += double(r.basis_t) / runs;
        br += double(r.basis_r) / runs;
      }
    for (const Row& r : rows)
      if (r.setting == name) ut += r.us_t;
    nlohmann::json j;
    j["mse"] = {mse[0], mse[1], mse[2]};
    j["mse_reward"] = mr;
    j["basis_transition"] = bt;
    j["basis_reward"] = br;
    j["mean_update_us_transition"] =
        ut / double(std::count_if(rows.begin(), rows.end(), [&](const Row& r) { return r.setting == name; }));
    if (exact) {
      j["ratio_to_exact"] = {mse[0] / exact_mse[0], mse[1] / exact_mse[1], mse[2] / exact_mse[2]};
      j["reward_ratio_to_exact"] = mr / exact_reward;
    }
    j["ratio_to_issue_exact_reference"] = {mse[0] / 4.2e-7, mse[1] / 7.8e-7, mse[2] / 1.24e-4};
    j["ratio_to_issue_tuned_ard_reference"] = {mse[0] / 4.7e-8, mse[1] / 1.4e-7, mse[2] / 4.9e-5};
    summary["settings"][name] = j;
  }
  if (exact) {
    summary["exact_gp"] = {{"kernel", "alpha=1, l=7 (reward l=4), noise 1e-4, raw inputs, all training points"},
                           {"mse", {exact_mse[0], exact_mse[1], exact_mse[2]}},
                           {"mse_reward", exact_reward},
                           {"fit_and_predict_seconds_per_run", exact_seconds / runs}};
  }
  if (learned) {
    summary["learned"] = {{"learn_samples", learn_samples},
                          {"min_noise_variance", fit_config.min_noise_variance},
                          {"max_signal_variance", fit_config.max_signal_variance},
                          {"restarts", fit_config.restarts},
                          {"start", "alpha=1, l=1 (ARD), noise 1e-2, in best's scaled units"},
                          {"runs", learned_runs}};
    if (exact)
      summary["exact_gp_best_units"] = {
          {"kernel", "all training points in best's units (Δ targets, bounds-scaled inputs, standardised targets)"},
          {"best",
           {{"mse", {exact_best_mse[0], exact_best_mse[1], exact_best_mse[2]}}, {"mse_reward", exact_best_reward}}},
          {"learned",
           {{"mse", {exact_learned_mse[0], exact_learned_mse[1], exact_learned_mse[2]}},
            {"mse_reward", exact_learned_reward}}}};
  }
  summary["runs"] = runs;
  summary["samples"] = samples;
  summary["test_samples"] = test_samples;
  io::write_file_atomic(out + "/model_fit_summary.json", summary.dump(2) + "\n");
  std::printf("%s\n", summary.dump(2).c_str());
  std::printf("wrote %s/model_fit.csv and %s/model_fit_summary.json\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return pggpm::apps::run_main("fit_pendulum_model", argc, argv, fit); }
