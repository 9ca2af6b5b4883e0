// SPDX-License-Identifier: MIT
// FrozenPolicy: equals the DDPG actor, round-trips bit for bit, refuses bad records with
// a status, and act() allocates nothing (Eigen's guard and a counting operator new).
#include "no_malloc.hpp"  // first: the guard, live in Release too

#include "pggpm/nn/freeze.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <vector>

#include "pggpm/core/rng.hpp"
#include "pggpm/nn/init.hpp"
#include "pggpm/rl/ddpg.hpp"

#include "counting_allocator.hpp"  // every operator new of this program is counted

#ifdef PGGPM_EXPECT_NATIVE_LANES  // the SSE build of this file (tests/nn/CMakeLists.txt)
static_assert(pggpm::nn::detail::kMatVecNativeLanes == PGGPM_EXPECT_NATIVE_LANES, "wrong kernel width");
#endif

namespace pggpm::nn {
namespace {

using Vd = Eigen::VectorXd;
using Vf = Eigen::VectorXf;

rl::DDPG<float> make_agent(std::vector<int> hidden, int obs, Vd low, Vd high, std::uint64_t seed) {
  rl::DDPGConfig config;
  config.actor_hidden = hidden;
  config.critic_hidden = {8};
  config.batch_size = 4;
  config.final_layer_init = -1;  // fan-in init everywhere: outputs of order one, not ≈ 0
  Pcg64 rng(seed);
  return rl::DDPG<float>(obs, low, high, config, rng);
}

Vf random_observation(Pcg64& rng, int n) {
  Vf s(n);
  for (int i = 0; i < n; ++i) s[i] = static_cast<float>(rng.uniform(-3, 3));
  return s;
}

// π(s) in double from the actor's float weights, by definition (no kernel, no GEMM).
// `magnitude` receives h ⊙ (|W| |x| + |b|) of the last layer: the size of the terms the
// final sum cancels, the scale a float evaluation's rounding error is relative to.
Vd reference_policy(const MLP<float>& net, const Vd& low, const Vd& high, const Vf& s, Vd* magnitude = nullptr) {
  Vd x = s.cast<double>();
  for (int l = 0; l < net.num_layers(); ++l) {
    if (magnitude && l + 1 == net.num_layers())
      *magnitude = ((high - low) / 2)
                       .cwiseProduct(net.weight(l).cast<double>().cwiseAbs() * x.cwiseAbs() +
                                     net.bias(l).cast<double>().cwiseAbs());
    Vd z = net.weight(l).cast<double>() * x + net.bias(l).cast<double>();
    const bool last = l + 1 == net.num_layers();
    for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = last ? std::tanh(z[i]) : std::max(z[i], 0.0);
    x = z;
  }
  return (high + low) / 2 + ((high - low) / 2).cwiseProduct(x);
}

void expect_equals_actor(std::vector<int> hidden, int obs, Vd low, Vd high) {
  auto agent = make_agent(hidden, obs, low, high, 7);
  FrozenPolicy policy = freeze(agent.actor(), low, high);
  ASSERT_EQ(policy.observation_dim(), obs);
  ASSERT_EQ(policy.action_dim(), low.size());
  const Vf center = ((high + low) / 2).cast<float>(), scale = ((high - low) / 2).cast<float>();
  Pcg64 rng(11);
  double worst = 0;
  for (int k = 0; k < 50; ++k) {
    const Vf s = random_observation(rng, obs);
    Vf a(low.size());
    ASSERT_TRUE(act(policy, s, a));
    // The actor's own forward pass (batched GEMM path), scaled as DDPG does it.
    const Vf tanh_out = agent.actor().forward(s);
    const Vf by_actor = center + scale.cwiseProduct(tanh_out);
    Vd magnitude;
    const Vd exact = reference_policy(agent.actor(), low, high, s, &magnitude);
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      // Relative to the result, or to the terms it cancels when it is near the centre.
      const double denom = std::max(std::abs(exact[i] - (high[i] + low[i]) / 2), magnitude[i]);
      const double rel_actor = std::abs(double(a[i]) - double(by_actor[i])) / denom;
      const double rel_exact = std::abs(double(a[i]) - exact[i]) / denom;
      EXPECT_LT(rel_actor, 1e-5) << "sample " << k << " action " << i << ": " << a[i] << " vs " << by_actor[i];
      EXPECT_LT(rel_exact, 1e-5) << "sample " << k << " action " << i << ": " << a[i] << " vs " << exact[i];
      worst = std::max(worst, rel_actor);
    }
  }
  ::testing::Test::RecordProperty("worst_relative_error_vs_actor", std::to_string(worst));
}

TEST(FrozenPolicy, EqualsTheActor400x300) {
  expect_equals_actor({400, 300}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2));
}

TEST(FrozenPolicy, EqualsTheActorSmallNets) {
  // Odd sizes: panels of 1..8 vectors, padded rows, a row-major hidden layer (< 16 outputs),
  // a multi-output action layer with asymmetric bounds.
  Vd low(3), high(3);
  low << -2, 0, -0.5;
  high << 2, 1, 3;
  expect_equals_actor({7, 33}, 5, low, high);
  expect_equals_actor({17, 129, 16}, 2, low, high);
  expect_equals_actor({256, 256}, 3, Vd::Constant(1, -1), Vd::Constant(1, 1));
}

TEST(FrozenPolicy, EqualsDDPGAct) {
  auto agent = make_agent({400, 300}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2), 3);
  FrozenPolicy policy = freeze(agent.actor(), agent.action_low(), agent.action_high());
  Pcg64 rng(5);
  for (int k = 0; k < 20; ++k) {
    const Vf s = random_observation(rng, 3);
    Vf a(1), b(1);
    policy.act(s.data(), a.data());
    agent.act(s, b);
    EXPECT_NEAR(a[0], b[0], 1e-5 * std::max(1.0f, std::abs(b[0])));
  }
}

// Skipping the columns of inactive ReLU units changes nothing: with hidden sizes that are
// whole 128-row panels every panel has one accumulator chain, so skip and dense, and the
// agent's own act() (column-major, the same chains), agree bit for bit.
TEST(FrozenPolicy, SkippingInactiveUnitsIsExact) {
  auto agent = make_agent({128, 256}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2), 4);
  FrozenPolicy policy = freeze(agent.actor(), agent.action_low(), agent.action_high());
  EXPECT_TRUE(policy.skip_inactive());
  Pcg64 rng(9);
  int inactive = 0;
  for (int k = 0; k < 50; ++k) {
    const Vf s = random_observation(rng, 3);
    const Vf h = (agent.actor().weight(0) * s + agent.actor().bias(0)).cwiseMax(0.0f);
    inactive += static_cast<int>((h.array() == 0).count());
    float skip[1], dense[1];
    policy.set_skip_inactive(true);
    policy.act(s.data(), skip);
    policy.set_skip_inactive(false);
    policy.act(s.data(), dense);
    Vf by_agent(1);
    agent.act(s, by_agent);
    EXPECT_EQ(skip[0], dense[0]) << "sample " << k;
    EXPECT_EQ(skip[0], by_agent[0]) << "sample " << k;
  }
  EXPECT_GT(inactive, 50 * 128 / 4) << "too few inactive units: the test would not exercise the skip";
  EXPECT_FALSE(policy.skip_inactive());
  FrozenPolicy tanh_net = freeze(MLP<float>({{3, 20, 1}, Activation::kTanh, Activation::kIdentity}, 1));
  EXPECT_FALSE(tanh_net.skip_inactive()) << "only a ReLU's zeros are worth skipping";
}

TEST(FrozenPolicy, NaNPropagatesThroughTheSkip) {
  auto agent = make_agent({40, 30}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2), 1);
  FrozenPolicy policy = freeze(agent.actor(), agent.action_low(), agent.action_high());
  const float s[3] = {0.5f, std::numeric_limits<float>::quiet_NaN(), 0.0f};
  float a[1] = {0};
  policy.act(s, a);
  EXPECT_TRUE(std::isnan(a[0]));
}

TEST(FrozenPolicy, PlainNetworkHasNoOutputMap) {
  Pcg64 rng(2);
  MLP<float> net({{4, 20, 3}, Activation::kTanh, Activation::kIdentity}, 1);
  initialize(net, rng, InitConfig{-1});
  FrozenPolicy policy = freeze(net);
  const Vf s = random_observation(rng, 4);
  Vf a(3);
  ASSERT_TRUE(act(policy, s, a));
  const Vd x = (net.weight(0).cast<double>() * s.cast<double>() + net.bias(0).cast<double>()).array().tanh().matrix();
  const Vd y = net.weight(1).cast<double>() * x + net.bias(1).cast<double>();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], y[i], 1e-5 * std::max(1.0, std::abs(y[i])));
}

TEST(FrozenPolicy, ReadsBackTheWeights) {
  auto agent = make_agent({40, 30}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2), 1);
  FrozenPolicy policy = freeze(agent.actor(), agent.action_low(), agent.action_high());
  for (int l = 0; l < 3; ++l) {
    const auto W = agent.actor().weight(l);
    for (Eigen::Index j = 0; j < W.cols(); ++j)
      for (Eigen::Index i = 0; i < W.rows(); ++i)
        ASSERT_EQ(policy.weight(l, int(i), int(j)), W(i, j)) << l << " " << i << " " << j;
    for (Eigen::Index i = 0; i < W.rows(); ++i) ASSERT_EQ(policy.bias(l, int(i)), agent.actor().bias(l)[i]);
  }
  EXPECT_EQ(policy.action_center(0), 0.0f);
  EXPECT_EQ(policy.action_scale(0), 2.0f);
}

TEST(FrozenPolicy, DenormalWeightsAreStoredAsZero) {
  Pcg64 rng(4);
  MLP<float> net({{2, 16, 1}, Activation::kReLU, Activation::kTanh}, 1);
  initialize(net, rng, InitConfig{-1});
  net.weight(0)(3, 1) = 1e-40f;
  net.weight(1)(0, 5) = -1e-42f;
  FrozenPolicy policy = freeze(net);
  EXPECT_EQ(policy.weight(0, 3, 1), 0.0f);
  EXPECT_EQ(policy.weight(1, 0, 5), 0.0f);
  EXPECT_EQ(policy.weight(0, 3, 0), net.weight(0)(3, 0));
}

TEST(FrozenPolicy, SaveLoadRoundTripsBitForBit) {
  Vd low(2), high(2);
  low << -2, -0.25;
  high << 2, 0.75;
  auto agent = make_agent({400, 300}, 3, low, high, 9);
  FrozenPolicy policy = freeze(agent.actor(), low, high);
  const std::string record = save_policy(policy);
  PolicyStatus status = PolicyStatus::kBadValue;
  auto loaded = FrozenPolicy::from_record(record, &status);
  ASSERT_TRUE(loaded.has_value()) << policy_status_name(status);
  EXPECT_EQ(status, PolicyStatus::kOk);
  EXPECT_TRUE(loaded->owns_storage());
  EXPECT_EQ(save_policy(*loaded), record);
  EXPECT_EQ(save_policy(load_policy(record)), record);
  Pcg64 rng(3);
  for (int k = 0; k < 20; ++k) {
    const Vf s = random_observation(rng, 3);
    float a[2], b[2];
    policy.act(s.data(), a);
    loaded->act(s.data(), b);
    EXPECT_EQ(std::memcmp(a, b, sizeof a), 0);
  }
  // A moved policy keeps working and still owns its storage.
  FrozenPolicy moved = std::move(*loaded);
  float a[2], b[2];
  const Vf s = random_observation(rng, 3);
  policy.act(s.data(), a);
  moved.act(s.data(), b);
  EXPECT_EQ(std::memcmp(a, b, sizeof a), 0);
}

TEST(FrozenPolicy, CallerOwnedStorage) {
  auto agent = make_agent({400, 300}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2), 2);
  FrozenPolicy policy = freeze(agent.actor(), agent.action_low(), agent.action_high());
  const std::string record = save_policy(policy);
  constexpr std::size_t need = FrozenPolicy::storage_floats({3, 400, 300, 1});
  static_assert(need > 121000, "the 400-300 actor has ~121.5k weights");
  PolicyStatus status;
  EXPECT_EQ(FrozenPolicy::required_storage(record, &status), need);
  EXPECT_EQ(status, PolicyStatus::kOk);
  EXPECT_EQ(policy.storage_size(), need);
  std::vector<float> raw(need + 32);
  float* aligned = raw.data();
  while (reinterpret_cast<std::uintptr_t>(aligned) % 64 != 0) ++aligned;
  EXPECT_FALSE(FrozenPolicy::from_record(record, aligned, need - 1, &status).has_value());
  EXPECT_EQ(status, PolicyStatus::kStorageTooSmall);
  EXPECT_FALSE(FrozenPolicy::from_record(record, aligned + 1, need, &status).has_value());
  EXPECT_EQ(status, PolicyStatus::kStorageMisaligned);
  EXPECT_FALSE(FrozenPolicy::from_record(record, nullptr, need, &status).has_value());
  const long before = test::allocation_count();
  auto placed = FrozenPolicy::from_record(record, aligned, need, &status);
  EXPECT_EQ(test::allocation_count(), before) << "loading into caller storage allocated";
  ASSERT_TRUE(placed.has_value()) << policy_status_name(status);
  EXPECT_FALSE(placed->owns_storage());
  const Vf s(Eigen::Vector3f(0.5f, -0.2f, 1.5f));
  float a, b;
  policy.act(s.data(), &a);
  placed->act(s.data(), &b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(FrozenPolicy::storage_floats({3}), 0u);
  EXPECT_EQ(FrozenPolicy::storage_floats({3, 0, 1}), 0u);
}

// A packed parameter block used in place (const, as in flash), with only a workspace
// written: the same actions as the policy it came from, bit for bit, and no allocation.
TEST(FrozenPolicy, RunsItsParameterBlockInPlace) {
  auto agent = make_agent({64, 64}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2), 12);
  FrozenPolicy policy = freeze(agent.actor(), agent.action_low(), agent.action_high());
  const int sizes[] = {3, 64, 64, 1};
  ASSERT_EQ(policy.parameter_count(), FrozenPolicy::parameter_floats({3, 64, 64, 1}));
  EXPECT_EQ(FrozenPolicy::parameter_floats({3, 64, 64, 1}) + FrozenPolicy::workspace_floats({3, 64, 64, 1}),
            FrozenPolicy::storage_floats({3, 64, 64, 1}));
  const std::vector<float> block(policy.parameters(), policy.parameters() + policy.parameter_count());
  std::vector<float> workspace(FrozenPolicy::workspace_floats({3, 64, 64, 1}));
  PolicyStatus status = PolicyStatus::kBadValue;
  const long before = test::allocation_count();
  auto in_place = FrozenPolicy::from_parameters(sizes, 4, Activation::kReLU, Activation::kTanh, block.data(),
                                                block.size(), workspace.data(), workspace.size(), &status);
  EXPECT_EQ(test::allocation_count(), before) << "from_parameters allocated";
  ASSERT_TRUE(in_place.has_value()) << policy_status_name(status);
  EXPECT_FALSE(in_place->owns_storage());
  EXPECT_EQ(in_place->parameters(), block.data()) << "the block is used in place, not copied";
  EXPECT_EQ(save_policy(*in_place), save_policy(policy));
  Pcg64 rng(5);
  for (int k = 0; k < 200; ++k) {
    const Vf s = random_observation(rng, 3);
    float a, b;
    policy.act(s.data(), &a);
    in_place->act(s.data(), &b);
    ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << k;
  }
  EXPECT_EQ(std::memcmp(block.data(), policy.parameters(), block.size() * sizeof(float)), 0)
      << "act() wrote into the parameter block";

  // Refusals: a block of another length, a non-finite number, an unknown activation, a
  // workspace too small, an invalid shape.
  auto refused = [&](const float* p, std::size_t n, Activation hidden, std::size_t room, const int* shape) {
    status = PolicyStatus::kOk;
    EXPECT_FALSE(
        FrozenPolicy::from_parameters(shape, 4, hidden, Activation::kTanh, p, n, workspace.data(), room, &status)
            .has_value());
    return status;
  };
  EXPECT_EQ(refused(block.data(), block.size() - 1, Activation::kReLU, workspace.size(), sizes),
            PolicyStatus::kBadShape);
  std::vector<float> nan_block = block;
  nan_block[70] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(refused(nan_block.data(), block.size(), Activation::kReLU, workspace.size(), sizes),
            PolicyStatus::kBadValue);
  EXPECT_EQ(refused(block.data(), block.size(), static_cast<Activation>(7), workspace.size(), sizes),
            PolicyStatus::kBadValue);
  EXPECT_EQ(refused(block.data(), block.size(), Activation::kReLU, workspace.size() - 1, sizes),
            PolicyStatus::kStorageTooSmall);
  const int zero[] = {3, 0, 64, 1};
  EXPECT_EQ(refused(block.data(), block.size(), Activation::kReLU, workspace.size(), zero), PolicyStatus::kBadShape);
}

// ---- refusals ----------------------------------------------------------------------

std::string small_record() {
  auto agent = make_agent({20, 17}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2), 4);
  return save_policy(freeze(agent.actor(), agent.action_low(), agent.action_high()));
}

PolicyStatus status_of(const std::string& record) {
  PolicyStatus s = PolicyStatus::kOk;
  const auto p = FrozenPolicy::from_record(record, &s);
  EXPECT_FALSE(p.has_value());
  return s;
}

// A correctly framed POLI record with the given payload fields.
struct RecordSpec {
  std::vector<int> sizes = {3, 20, 1};
  int hidden = 1, output = 2;
  int center_rows = 1;
  bool nan_weight = false;
  bool double_bias = false;
  bool trailing = false;
  std::uint32_t version = FrozenPolicy::kVersion;
};
std::string make_record(const RecordSpec& spec) {
  io::BinaryWriter w(FrozenPolicy::kTag, spec.version);
  w.pod(static_cast<std::uint32_t>(spec.sizes.size()));
  for (int s : spec.sizes) w.pod(static_cast<std::int32_t>(s));
  w.pod(static_cast<std::uint8_t>(spec.hidden));
  w.pod(static_cast<std::uint8_t>(spec.output));
  w.matrix(Vf::Zero(spec.center_rows));
  w.matrix(Vf::Ones(spec.center_rows));
  for (std::size_t l = 0; l + 1 < spec.sizes.size(); ++l) {
    Eigen::MatrixXf W = Eigen::MatrixXf::Constant(spec.sizes[l + 1], spec.sizes[l], 0.1f);
    if (spec.nan_weight && l == 0) W(1, 1) = std::nanf("");
    w.matrix(W);
    if (spec.double_bias) w.matrix(Vd::Zero(spec.sizes[l + 1]));
    else w.matrix(Vf::Zero(spec.sizes[l + 1]));
  }
  if (spec.trailing) w.pod(std::uint8_t{0});
  return w.finish();
}

TEST(FrozenPolicyRecord, HandMadeRecordLoadsAndActs) {
  auto p = FrozenPolicy::from_record(make_record({}));
  ASSERT_TRUE(p.has_value());
  // W = 0.1 everywhere, b = 0: hidden = relu(0.1 Σs), a = tanh(20 · 0.1 · hidden).
  const float s[3] = {1.0f, 2.0f, -0.5f};
  float a;
  p->act(s, &a);
  EXPECT_NEAR(a, std::tanh(2.0 * 0.25), 1e-6);
}

TEST(FrozenPolicyRecord, CorruptTruncatedAndMismatchedRecordsAreRefused) {
  const std::string good = small_record();
  ASSERT_TRUE(FrozenPolicy::from_record(good).has_value());

  EXPECT_EQ(status_of(""), PolicyStatus::kTruncated);
  EXPECT_EQ(status_of(good.substr(0, 20)), PolicyStatus::kTruncated);
  EXPECT_EQ(status_of(good.substr(0, good.size() - 1)), PolicyStatus::kSizeMismatch);
  EXPECT_EQ(status_of(good + "x"), PolicyStatus::kSizeMismatch);
  for (std::size_t at : {std::size_t{40}, good.size() / 2, good.size() - 9}) {
    std::string bad = good;
    bad[at] ^= 0x10;
    EXPECT_EQ(status_of(bad), PolicyStatus::kChecksumMismatch) << "byte " << at;
  }
  std::string magic = good;
  magic[0] = 'X';
  EXPECT_EQ(status_of(magic), PolicyStatus::kNotARecord);
  // Another record type: an MLP record.
  Pcg64 rng(1);
  MLP<float> net({{3, 4, 1}, Activation::kReLU, Activation::kTanh}, 1);
  EXPECT_EQ(status_of(net.save()), PolicyStatus::kWrongType);

  RecordSpec s;
  s.version = 2;
  EXPECT_EQ(status_of(make_record(s)), PolicyStatus::kUnsupportedVersion);
  s = {};
  s.sizes = {3};
  EXPECT_EQ(status_of(make_record(s)), PolicyStatus::kBadShape);
  s.sizes = {3, 0, 1};
  EXPECT_EQ(status_of(make_record(s)), PolicyStatus::kBadShape);
  s.sizes = std::vector<int>(FrozenPolicy::kMaxLayers + 2, 2);
  s.center_rows = 2;
  EXPECT_EQ(status_of(make_record(s)), PolicyStatus::kBadShape);
  s = {};
  s.center_rows = 2;  // two-entry action map for a one-output network
  EXPECT_EQ(status_of(make_record(s)), PolicyStatus::kBadShape);
  s = {};
  s.double_bias = true;  // a double matrix where float is stored
  EXPECT_EQ(status_of(make_record(s)), PolicyStatus::kBadShape);
  s = {};
  s.hidden = 9;
  EXPECT_EQ(status_of(make_record(s)), PolicyStatus::kBadValue);
  s = {};
  s.nan_weight = true;
  EXPECT_EQ(status_of(make_record(s)), PolicyStatus::kBadValue);
  s = {};
  s.trailing = true;
  EXPECT_EQ(status_of(make_record(s)), PolicyStatus::kTrailingBytes);
  // A record that claims more layer sizes than it holds.
  {
    io::BinaryWriter w(FrozenPolicy::kTag, FrozenPolicy::kVersion);
    w.pod(std::uint32_t{3});
    w.pod(std::int32_t{3});
    EXPECT_EQ(status_of(w.finish()), PolicyStatus::kTruncated);
  }
  // The throwing convenience says why.
  EXPECT_THROW(load_policy(magic), Error);
  PolicyStatus st;
  EXPECT_EQ(FrozenPolicy::required_storage(magic, &st), 0u);
  EXPECT_EQ(st, PolicyStatus::kNotARecord);
}

TEST(FrozenPolicyRecord, BadTrainingSideInputIsRejected) {
  auto agent = make_agent({20}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2), 1);
  EXPECT_THROW(freeze(agent.actor(), Vd::Constant(2, -1), Vd::Constant(2, 1)), Error);
  EXPECT_THROW(freeze(agent.actor(), Vd::Constant(1, 1), Vd::Constant(1, -1)), Error);
  agent.actor().parameters()[3] = std::nanf("");
  EXPECT_THROW(freeze(agent.actor(), Vd::Constant(1, -1), Vd::Constant(1, 1)), Error);
}

// ---- allocation-free act -----------------------------------------------------------

TEST(FrozenPolicyNoMalloc, GuardFires) { PGGPM_EXPECT_MALLOC_GUARD_FIRES(); }

TEST(FrozenPolicyNoMalloc, CounterSeesOperatorNew) {
  const long before = test::allocation_count();
  { std::vector<int> v(10); }
  EXPECT_EQ(test::allocation_count(), before + 1) << "the allocation counter must see operator new";
}

TEST(FrozenPolicyNoMalloc, ActAllocatesNothing) {
  auto agent = make_agent({400, 300}, 3, Vd::Constant(1, -2), Vd::Constant(1, 2), 6);
  FrozenPolicy policy = freeze(agent.actor(), agent.action_low(), agent.action_high());
  Vf s(3);
  s << 0.1f, -0.4f, 2.0f;
  Vf a(1);
  Eigen::Matrix<float, 1, 1> fixed;
  float raw[1];
  const Eigen::Vector3f fixed_obs(0.3f, 0.2f, -1.0f);
  const long before = test::allocation_count();
  {
    test::NoMallocScope guard;
    for (int k = 0; k < 3; ++k) {
      policy.act(s.data(), raw);
      EXPECT_TRUE(act(policy, s, a));
      EXPECT_TRUE(act(policy, fixed_obs, fixed));
      EXPECT_TRUE(act(policy, Eigen::Map<const Vf>(s.data(), 3), Eigen::Map<Vf>(raw, 1)));
      EXPECT_FALSE(act(policy, s.head(2), a));  // wrong size: refused, nothing written
    }
  }
  EXPECT_EQ(test::allocation_count(), before);
  EXPECT_TRUE(std::isfinite(a[0]));
  EXPECT_EQ(raw[0], a[0]);
}

}  // namespace
}  // namespace pggpm::nn
