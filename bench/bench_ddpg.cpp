// SPDX-License-Identifier: MIT
// The DDPG update (targets, critic step, actor step, soft updates), the same agent with
// TD3's options (rl::td3_config: twin critics, target smoothing, actor delay 2), and single-observation
// actor inference (DDPG::act and nn::FrozenPolicy::act), with two rooflines in the same
// binary: a large square GEMM (compute) and one pass over the frozen policy's weights
// (memory: single-observation inference reads each weight once for two flops, so it is
// bound by the rate at which the ~0.5 MB of weights stream out of L2).
//
//   bench_ddpg --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Counters: flops = arithmetic of the matrix products (multiply-adds × 2); GFLOPS =
// flops / time; GBps = bytes of weights read / time. Quote the update cases as GFLOPS /
// GEMM GFLOPS of the same run, TD3 as TD3Update time / DDPGUpdate time at the same sizes,
// inference also as WeightStream time / inference time.
// GCC 12 + Eigen 3.4 + AVX-512 report a false -Wmaybe-uninitialized inside Eigen's float
// GEMM packing; it can only be silenced before the first Eigen include.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

#include "pggpm/core/rng.hpp"
#include "pggpm/nn/freeze.hpp"
#include "pggpm/rl/ddpg.hpp"
#include "pggpm/rl/replay_buffer.hpp"

namespace {

using pggpm::Pcg64;
using namespace pggpm::rl;

// Multiply-adds of one forward pass per sample of a network with these sizes.
double macs(const std::vector<int>& sizes) {
  double m = 0;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) m += double(sizes[l]) * sizes[l + 1];
  return m;
}

// One agent update on a fixed Pendulum-shaped batch; td3: with rl::td3_config's options.
template <class Scalar>
void update_benchmark(benchmark::State& state, bool td3) {
  const int h1 = static_cast<int>(state.range(0)), h2 = static_cast<int>(state.range(1));
  const int n = static_cast<int>(state.range(2));
  DDPGConfig config;
  config.actor_hidden = {h1, h2};
  config.critic_hidden = {h1, h2};
  config.batch_size = n;
  if (td3) config = td3_config(config);
  Pcg64 rng(1);
  DDPG<Scalar> agent(3, Eigen::VectorXd::Constant(1, -2), Eigen::VectorXd::Constant(1, 2), config, rng);
  ReplayBuffer<Scalar> replay(3, 1, 10000);
  for (int k = 0; k < 10000; ++k) {
    const double t = rng.uniform(-3.14, 3.14), td = rng.uniform(-8, 8);
    replay.add(Eigen::Vector3d(std::cos(t), std::sin(t), td), Eigen::Matrix<double, 1, 1>(rng.uniform(-2, 2)), -t * t,
               Eigen::Vector3d(std::cos(t + 0.05 * td), std::sin(t + 0.05 * td), td), false);
  }
  ReplayBatch<Scalar> batch(3, 1, n);
  replay.sample(rng, batch);
  for (auto _ : state) {
    const auto stats = agent.update(batch);
    benchmark::DoNotOptimize(stats);
  }
  // Actor (3→h1→h2→1), critic (4→h1→h2→1). The critic step: forward passes of the target
  // actor, the target critic(s) and the critic(s), backward ∂W and ∂x of the critic(s) (no
  // ∂x into layer 0). The actor step (every policy_delay-th update): forward of the actor
  // and the critic, backward critic ∂x, actor ∂W and ∂x.
  const double actor = macs({3, h1, h2, 1}), critic = macs({4, h1, h2, 1});
  const double critics = config.twin_critics ? 2 : 1;
  const double critic_step = actor + 2 * critics * critic + critics * (2 * critic - 4.0 * h1);
  const double actor_step = actor + critic + critic + (2 * actor - 3.0 * h1);
  const double flops = 2 * (critic_step + actor_step / config.policy_delay) * n;
  state.counters["GFLOPS"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

template <class Scalar>
void BM_DDPGUpdate(benchmark::State& state) {
  update_benchmark<Scalar>(state, false);
}

// The TD3 options at the same sizes: compare its time with BM_DDPGUpdate's.
template <class Scalar>
void BM_TD3Update(benchmark::State& state) {
  update_benchmark<Scalar>(state, true);
}

// A single-observation DDPG agent on Pendulum's dimensions with h1-h2 networks.
template <class Scalar>
DDPG<Scalar> inference_agent(const benchmark::State& state) {
  DDPGConfig config;
  config.actor_hidden = {static_cast<int>(state.range(0)), static_cast<int>(state.range(1))};
  config.critic_hidden = config.actor_hidden;
  config.batch_size = 1;
  Pcg64 rng(1);
  return DDPG<Scalar>(3, Eigen::VectorXd::Constant(1, -2), Eigen::VectorXd::Constant(1, 2), config, rng);
}

// Inference inputs: 64 Pendulum observations (θ, θ̇ uniform over the observation space),
// cycled through, so the benchmark sees the spread of active ReLU units a policy meets.
struct InferenceInputs {
  static constexpr int kCount = 64;
  float s[kCount][3];
  InferenceInputs() {
    Pcg64 rng(7);
    for (auto& o : s) {
      const double t = rng.uniform(-3.14159, 3.14159);
      o[0] = static_cast<float>(std::cos(t));
      o[1] = static_cast<float>(std::sin(t));
      o[2] = static_cast<float>(rng.uniform(-8, 8));
    }
  }
  // Mean fraction of the hidden units after layer `l` (< last) that are active (> 0).
  double active_fraction(const pggpm::nn::MLP<float>& actor, int l) const {
    double active = 0, units = 0;
    for (const auto& o : s) {
      Eigen::VectorXf x = Eigen::Map<const Eigen::Vector3f>(o);
      for (int k = 0; k <= l; ++k) x = (actor.weight(k) * x + actor.bias(k)).cwiseMax(0.0f);
      active += (x.array() > 0).count();
      units += static_cast<double>(x.size());
    }
    return active / units;
  }
};

// Counters shared by the inference cases: GFLOPS as if every weight were used, GBps of
// the dense weights, and how many of the units whose columns the kernel may skip are
// active ("active", the layers after the first hidden one read only those columns).
void inference_counters(benchmark::State& state, const pggpm::nn::MLP<float>& actor) {
  const int h1 = static_cast<int>(state.range(0)), h2 = static_cast<int>(state.range(1));
  const double weights = macs({3, h1, h2, 1}) + h1 + h2 + 1;
  state.counters["GFLOPS"] =
      benchmark::Counter(2 * macs({3, h1, h2, 1}) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["GBps"] = benchmark::Counter(4 * weights * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["active"] = InferenceInputs().active_fraction(actor, 0);
}

template <class Scalar>
void BM_ActorInference(benchmark::State& state) {
  DDPG<Scalar> agent = inference_agent<Scalar>(state);
  const InferenceInputs in;
  Eigen::Vector3d s;
  Eigen::Matrix<double, 1, 1> a;
  int k = 0;
  for (auto _ : state) {
    s << in.s[k][0], in.s[k][1], in.s[k][2];
    agent.act(s, a);
    benchmark::DoNotOptimize(a);
    k = (k + 1) % InferenceInputs::kCount;
  }
  if constexpr (std::is_same_v<Scalar, float>) inference_counters(state, agent.actor());
}

// The same actor frozen (nn::FrozenPolicy): one observation, float in, float out.
// range(2) = 1: skip inactive units (the default); 0: read every weight.
void BM_FrozenPolicyInference(benchmark::State& state) {
  DDPG<float> agent = inference_agent<float>(state);
  pggpm::nn::FrozenPolicy policy = pggpm::nn::freeze(agent.actor(), agent.action_low(), agent.action_high());
  policy.set_skip_inactive(state.range(2) != 0);
  const InferenceInputs in;
  float a[1];
  int k = 0;
  for (auto _ : state) {
    policy.act(in.s[k], a);
    benchmark::DoNotOptimize(a);
    k = (k + 1) % InferenceInputs::kCount;
  }
  inference_counters(state, agent.actor());
}

// The memory roofline of inference: one pass over the frozen policy's packed weights and
// biases (the bytes act() reads, padding included), summed with eight independent vector
// accumulators, as fast as a read can go. Compare its time with the inference time.
void BM_WeightStream(benchmark::State& state) {
  DDPG<float> agent = inference_agent<float>(state);
  const pggpm::nn::FrozenPolicy policy = pggpm::nn::freeze(agent.actor(), agent.action_low(), agent.action_high());
  const auto& last = policy.packed_layer(policy.num_layers() - 1);
  const float* begin = policy.packed_layer(0).w;
  const float* end = last.b + last.out;
  using V = pggpm::nn::detail::MatVecNative;
  using pggpm::nn::detail::matvec_load;
  constexpr int L = pggpm::nn::detail::kMatVecNativeLanes;
  const std::size_t n = static_cast<std::size_t>(end - begin) / (8 * L) * (8 * L);
  for (auto _ : state) {
    V acc[8] = {};
    for (std::size_t i = 0; i < n; i += 8 * L)
      for (int k = 0; k < 8; ++k) acc[k] += matvec_load<V>(begin + i + L * k);
    for (int k = 1; k < 8; ++k) acc[0] += acc[k];
    V total = acc[0];  // (taking acc's address would keep the accumulators in memory)
    benchmark::DoNotOptimize(total);
  }
  state.counters["KB"] = static_cast<double>(n) * 4 / 1000;
  state.counters["GBps"] =
      benchmark::Counter(static_cast<double>(n) * 4 * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// The roofline: a large square GEMM through Eigen (single-threaded here).
template <class Scalar>
void BM_GEMM(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  using M = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  M a = M::Random(n, n), b = M::Random(n, n), c(n, n);
  for (auto _ : state) {
    c.noalias() = a * b;
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  state.counters["GFLOPS"] = benchmark::Counter(2.0 * n * n * n * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK_TEMPLATE(BM_GEMM, float)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_GEMM, double)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_DDPGUpdate, float)
    ->Args({400, 300, 64})
    ->Args({400, 300, 256})
    ->Args({256, 256, 64})
    ->Args({256, 256, 256})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_DDPGUpdate, double)->Args({400, 300, 64})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_TD3Update, float)
    ->Args({400, 300, 64})
    ->Args({400, 300, 256})
    ->Args({256, 256, 64})
    ->Args({256, 256, 256})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_TD3Update, double)->Args({400, 300, 64})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ActorInference, float)->Args({400, 300})->Args({256, 256})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FrozenPolicyInference)
    ->ArgNames({"h1", "h2", "skip"})
    ->Args({400, 300, 1})
    ->Args({400, 300, 0})
    ->Args({256, 256, 1})
    ->Args({256, 256, 0})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WeightStream)->Args({400, 300})->Args({256, 256})->Unit(benchmark::kMicrosecond);
