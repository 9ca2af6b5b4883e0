// SPDX-License-Identifier: MIT
// envs/environment.hpp's detection: a complete plant passes is_environment_v and every
// requirement check_environment() asserts one by one; a type that misses one requirement
// fails that check. (That the failing check's message is
// the compiler's first error is tests/experiment/not_an_environment.cpp's ctest case.)
#include "pggpm/envs/environment.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>

// The plants are outside the anonymous namespace: their unused constants would warn there.
namespace pggpm::envs::contract_fixtures {

using Obs = Eigen::Matrix<double, 2, 1>;
using Act = Eigen::Matrix<double, 1, 1>;

// Every requirement met.
struct Plant {
  static constexpr int kObservationDim = 2;
  static constexpr int kActionDim = 1;
  static constexpr int kMaxEpisodeSteps = 10;
  using Observation = Obs;
  using Action = Act;
  Act action_low() const { return Act::Constant(-1.0); }
  Act action_high() const { return Act::Constant(1.0); }
  Obs reset(std::optional<std::uint64_t> = std::nullopt) { return Obs::Zero(); }
  StepResult<Obs> step(const Act&) { return {}; }
  int elapsed_steps() const { return 0; }
  void save(io::BinaryWriter&) const {}
  void load(io::BinaryReader&) {}
};

// Each of the following misses (or breaks) one requirement.
struct NoDims {  // kActionDim missing
  static constexpr int kObservationDim = 2;
  static constexpr int kMaxEpisodeSteps = 10;
};
struct FloatObservation {  // Observation of float
  static constexpr int kObservationDim = 2;
  static constexpr int kActionDim = 1;
  static constexpr int kMaxEpisodeSteps = 10;
  using Observation = Eigen::Matrix<float, 2, 1>;
  using Action = Act;
};
struct NoBounds {
  static constexpr int kObservationDim = 2, kActionDim = 1, kMaxEpisodeSteps = 10;
  using Observation = Obs;
  using Action = Act;
  Act action_low() const { return Act::Constant(-1.0); }
};
struct ResetWithoutSeed {
  static constexpr int kObservationDim = 2, kActionDim = 1, kMaxEpisodeSteps = 10;
  using Observation = Obs;
  using Action = Act;
  Obs reset() { return Obs::Zero(); }
};
struct StepReturnsDouble {
  static constexpr int kObservationDim = 2, kActionDim = 1, kMaxEpisodeSteps = 10;
  using Observation = Obs;
  using Action = Act;
  double step(const Act&) { return 0.0; }
};
struct NoCheckpoints {
  static constexpr int kObservationDim = 2, kActionDim = 1, kMaxEpisodeSteps = 10;
  using Observation = Obs;
  using Action = Act;
  void save(io::BinaryWriter&) const {}
};

}  // namespace pggpm::envs::contract_fixtures

namespace pggpm::envs {
namespace {

using namespace contract_fixtures;

TEST(EnvironmentContract, ACompletePlantMeetsEveryRequirement) {
  static_assert(is_environment_v<Plant>);
  static_assert(check_environment<Plant>());
  EXPECT_TRUE(detail::has_dimensions<Plant>::value);
  EXPECT_TRUE(detail::has_vector_types<Plant>::value);
  EXPECT_TRUE(detail::has_action_bounds<Plant>::value);
  EXPECT_TRUE(detail::has_reset<Plant>::value);
  EXPECT_TRUE(detail::has_step<Plant>::value);
  EXPECT_TRUE(detail::has_elapsed_steps<Plant>::value);
  EXPECT_TRUE(detail::has_checkpoints<Plant>::value);
}

TEST(EnvironmentContract, EachMissingRequirementFailsItsOwnCheck) {
  EXPECT_FALSE(detail::has_dimensions<NoDims>::value);
  EXPECT_TRUE(detail::has_dimensions<FloatObservation>::value);
  EXPECT_FALSE(detail::has_vector_types<FloatObservation>::value);
  EXPECT_TRUE(detail::has_vector_types<NoBounds>::value);
  EXPECT_FALSE(detail::has_action_bounds<NoBounds>::value);
  EXPECT_FALSE(detail::has_reset<ResetWithoutSeed>::value);
  EXPECT_FALSE(detail::has_step<StepReturnsDouble>::value);
  EXPECT_FALSE(detail::has_elapsed_steps<NoCheckpoints>::value);
  EXPECT_FALSE(detail::has_checkpoints<NoCheckpoints>::value);
  EXPECT_FALSE(is_environment_v<NoDims>);
  EXPECT_FALSE(is_environment_v<FloatObservation>);
  EXPECT_FALSE(is_environment_v<StepReturnsDouble>);
}

}  // namespace
}  // namespace pggpm::envs
