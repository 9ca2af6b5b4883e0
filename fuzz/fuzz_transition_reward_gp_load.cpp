// SPDX-License-Identifier: MIT
// TransitionRewardGP::load on arbitrary bytes, as given and re-sealed (its nested GP
// records first, then itself). A record that loads must predict finite means and
// variances, save a record that loads again and keep both after one more add()
// (tests/support/record_mutation.hpp); anything else aborts.
#include <cstdio>
#include <cstdlib>

#include "fuzz_common.hpp"
#include "pggpm/gp/transition_reward_gp.hpp"
#include "record_mutation.hpp"

namespace {
using Model = pggpm::gp::TransitionRewardGP<3, 1>;

pggpm::gp::TransitionRewardGPConfig config() {
  pggpm::gp::TransitionRewardGPConfig c;
  c.transition.budget = 12;
  c.reward.budget = 12;
  c.target = pggpm::gp::TransitionTarget::kDelta;
  c.input_scaling = pggpm::gp::ScalingSource::kStatistics;
  c.target_scaling = pggpm::gp::ScalingSource::kStatistics;
  return c;
}

bool predicts_finite(const Model& m) {
  Model::StateBatch s(3, 2), mean(3, 2), var(3, 2);
  Model::ActionBatch a(1, 2);
  Eigen::VectorXd r(2), rv(2);
  s << 0.1, 1e3, -0.2, 1e3, 0.3, 1e3;
  a << 0.5, 1e3;
  m.predict(s, a, mean, var, r, rv);
  return mean.allFinite() && var.allFinite() && r.allFinite() && rv.allFinite();
}

void check(const std::string& record) {
  if (!pggpm::test::budgets_at_most(record, 1000)) return;  // a model beyond the 1 GB malloc limit
  Model m(config());
  try {
    m.load(record);
  } catch (const pggpm::Error&) {
    return;
  }
  const std::string why = pggpm::test::model_property_failure(
      m, predicts_finite, [](const Model& g) { Model(config()).load(g.save()); },
      [](Model& g) {
        (void)g.add(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Matrix<double, 1, 1>(0.5), -1.0,
                    Eigen::Vector3d(0.1, -0.1, 0.35));
      });
  if (!why.empty()) {
    std::fprintf(stderr, "fuzz_transition_reward_gp_load: %s\n", why.c_str());
    std::abort();
  }
}
}  // namespace

std::string seed() {
  Model m(config());
  const pggpm::test::RandomTransitions t = pggpm::test::random_transitions(2, 20);
  if (m.fit(t.s, t.a, t.r, t.next) != 0) std::abort();
  return m.save();
}

void consume(std::string_view data) {
  const std::string record(data);
  check(record);
  check(pggpm::test::resealed_nested(record));
}
