// SPDX-License-Identifier: MIT
// Must not compile: a plant without step() given to experiment::run. The ctest case
// experiment.not_an_environment (CMakeLists.txt) expects envs::check_environment's message
// naming step() as the first error.
#include <pggpm/experiment/run.hpp>

#include <cstdint>
#include <optional>

struct NoStep {
  static constexpr int kObservationDim = 2;
  static constexpr int kActionDim = 1;
  static constexpr int kMaxEpisodeSteps = 100;
  using Observation = Eigen::Matrix<double, 2, 1>;
  using Action = Eigen::Matrix<double, 1, 1>;
  Action action_low() const { return Action::Constant(-1.0); }
  Action action_high() const { return Action::Constant(1.0); }
  Observation reset(std::optional<std::uint64_t> = std::nullopt) { return Observation::Zero(); }
  int elapsed_steps() const { return 0; }
  void save(pggpm::io::BinaryWriter&) const {}
  void load(pggpm::io::BinaryReader&) {}
};

int main() {
  const pggpm::experiment::Spec spec;
  const pggpm::experiment::Options options;
  return pggpm::experiment::run<NoStep>(spec, options).ok() ? 0 : 1;
}
