// SPDX-License-Identifier: MIT
#include "pggpm/experiment/summary.hpp"

#include <gtest/gtest.h>

namespace pggpm::experiment {
namespace {

std::vector<EpisodeRow> curve(const std::string& algo, std::uint64_t seed, const std::vector<double>& evals) {
  std::vector<EpisodeRow> rows;
  for (std::size_t k = 0; k < evals.size(); ++k) {
    EpisodeRow r;
    r.algorithm = algo;
    r.seed = seed;
    r.episode = k + 1;
    r.env_steps = 200 * (k + 1);
    r.eval_mean = evals[k];
    r.wall_seconds = 10.0 * static_cast<double>(k + 1);
    rows.push_back(r);
  }
  return rows;
}

TEST(Percentile, MatchesNumpyLinear) {
  // numpy.percentile([1, 2, 3, 4], [25, 50, 75]) = [1.75, 2.5, 3.25]
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 25), 1.75);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 50), 2.5);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 75), 3.25);
  EXPECT_DOUBLE_EQ(percentile({5}, 75), 5);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(percentile({1, 2, inf}, 50), 2);
  EXPECT_TRUE(std::isinf(percentile({1, inf, inf}, 50)));
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
}

TEST(Summary, StepsToThresholdAndTheLastEvaluatedRowIsFinal) {
  // Evaluations every other episode (NaN between them), as with eval_interval_steps.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<EpisodeRow> rows = curve("td3", 0, {nan, -50, nan, 210, nan});        // reaches at 4 (800 steps)
  const std::vector<EpisodeRow> more = curve("td3", 1, {nan, 250, nan, 180, nan});  // at 2 (400 steps)
  rows.insert(rows.end(), more.begin(), more.end());
  const Summary s = summarize(rows, 200);
  ASSERT_EQ(s.algorithms.size(), 1u);
  const AlgorithmSummary& a = s.algorithms[0];
  EXPECT_EQ(*a.seeds[0].steps_to_threshold, 800u);
  EXPECT_EQ(*a.seeds[1].steps_to_threshold, 400u);
  EXPECT_DOUBLE_EQ(a.median_steps, 600);
  EXPECT_DOUBLE_EQ(a.q25_steps, 500);
  EXPECT_DOUBLE_EQ(a.q75_steps, 700);
  EXPECT_DOUBLE_EQ(a.seeds[0].final_eval_mean, 210);  // the last evaluated row, not the NaN after it
  EXPECT_DOUBLE_EQ(a.final_eval_mean, (210.0 + 180.0) / 2);
  const nlohmann::json j = summary_json(s);
  EXPECT_EQ(j["algorithms"][0]["steps_to_threshold"]["median"], 600.0);
  EXPECT_NE(summary_table(s).find("600 [500, 700]"), std::string::npos) << summary_table(s);
}

TEST(Summary, EpisodesToThresholdMedianIQRAndFinal) {
  std::vector<EpisodeRow> rows;
  auto add = [&rows](std::vector<EpisodeRow> r) { rows.insert(rows.end(), r.begin(), r.end()); };
  add(curve("pggpm", 0, {-900, -199, -300, -150}));  // reaches at 2 (≥ −200 counts, later dips ignored)
  add(curve("pggpm", 1, {-200, -180, -170, -160}));  // at 1 (exactly the threshold)
  add(curve("pggpm", 2, {-900, -800, -700, -190}));  // at 4
  add(curve("ddpg", 0, {-1200, -900, -600, -400}));  // never
  add(curve("ddpg", 1, {-1200, -900, -199, -150}));  // at 3
  const Summary s = summarize(rows, -200);
  ASSERT_EQ(s.algorithms.size(), 2u);
  const AlgorithmSummary& d = s.algorithms[0];
  const AlgorithmSummary& p = s.algorithms[1];
  EXPECT_EQ(d.algorithm, "ddpg");
  EXPECT_EQ(p.algorithm, "pggpm");
  EXPECT_EQ(p.reached, 3u);
  EXPECT_EQ(*p.seeds[0].episodes_to_threshold, 2u);
  EXPECT_EQ(*p.seeds[1].episodes_to_threshold, 1u);
  EXPECT_EQ(*p.seeds[2].episodes_to_threshold, 4u);
  EXPECT_EQ(*p.seeds[2].steps_to_threshold, 800u);
  EXPECT_DOUBLE_EQ(*p.seeds[2].wall_seconds_to_threshold, 40.0);
  EXPECT_DOUBLE_EQ(p.median_episodes, 2);  // {1, 2, 4}
  EXPECT_DOUBLE_EQ(p.q25_episodes, 1.5);
  EXPECT_DOUBLE_EQ(p.q75_episodes, 3);
  EXPECT_DOUBLE_EQ(p.median_wall_seconds, 20);
  EXPECT_DOUBLE_EQ(p.final_eval_mean, (-150.0 - 160.0 - 190.0) / 3.0);
  EXPECT_DOUBLE_EQ(p.final_eval_median, -160);
  EXPECT_EQ(d.reached, 1u);
  EXPECT_FALSE(d.seeds[0].episodes_to_threshold.has_value());
  EXPECT_TRUE(std::isinf(d.median_episodes));  // {3, ∞}: median ∞
  EXPECT_TRUE(std::isinf(d.q25_episodes));     // numpy: 3 + 0.25·(∞ − 3) = ∞
  EXPECT_DOUBLE_EQ(d.final_eval_std, 125);

  const nlohmann::json j = summary_json(s);
  EXPECT_EQ(j["threshold"], -200.0);
  EXPECT_EQ(j["algorithms"][0]["episodes_to_threshold"]["median"], "inf");
  EXPECT_EQ(j["algorithms"][1]["episodes_to_threshold"]["median"], 2.0);
  EXPECT_TRUE(j["algorithms"][0]["per_seed"][0]["episodes_to_threshold"].is_null());
  EXPECT_EQ(j["algorithms"][1]["per_seed"][2]["steps_to_threshold"], 800);
  const std::string table = summary_table(s);
  EXPECT_NE(table.find("pggpm"), std::string::npos);
  EXPECT_NE(table.find("2.0 [1.5, 3.0]"), std::string::npos) << table;
  EXPECT_NE(table.find("never [never, never]"), std::string::npos) << table;
}

TEST(Summary, HangingStartUpdateRatioAndRatios) {
  std::vector<EpisodeRow> rows;
  auto add = [&rows](std::vector<EpisodeRow> r, std::vector<double> hanging, std::uint64_t updates_per_step) {
    for (std::size_t k = 0; k < r.size(); ++k) {
      r[k].eval_hanging = hanging[k];
      r[k].updates = updates_per_step * (r[k].env_steps - 200);  // no updates in the first episode
    }
    rows.insert(rows.end(), r.begin(), r.end());
  };
  add(curve("pggpm", 0, {-900, -150, -150}), {-1500, -300, -250}, 10);
  add(curve("pggpm", 1, {-900, -900, -150}), {-1500, -190, -350}, 10);
  add(curve("ddpg_r10", 0, {-900, -900, -190}), {-1500, -800, -400}, 10);
  add(curve("ddpg", 0, {-900, -900, -900}), {-1500, -1500, -1500}, 1);
  const Summary s = summarize(rows, -200);
  const AlgorithmSummary* p = find_algorithm(s, "pggpm");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(find_algorithm(s, "sac"), nullptr);
  EXPECT_DOUBLE_EQ(p->final_hanging_mean, -300);  // {−250, −350}
  EXPECT_DOUBLE_EQ(p->final_hanging_std, 50);
  EXPECT_EQ(p->hanging_reached, 1u);  // seed 1 at episode 2 (−190), though it fell back
  EXPECT_EQ(*p->seeds[1].hanging_episodes_to_threshold, 2u);
  EXPECT_FALSE(p->seeds[0].hanging_episodes_to_threshold.has_value());
  EXPECT_DOUBLE_EQ(p->updates_per_step, 10.0 * 400 / 600);
  EXPECT_DOUBLE_EQ(find_algorithm(s, "ddpg")->updates_per_step, 400.0 / 600);
  // Medians: pggpm {2, 3} = 2.5, ddpg_r10 3, ddpg ∞.
  EXPECT_DOUBLE_EQ(median_episodes_ratio(s, "pggpm", "ddpg_r10"), 2.5 / 3);
  EXPECT_EQ(median_episodes_ratio(s, "pggpm", "ddpg"), 0);
  EXPECT_TRUE(std::isnan(median_episodes_ratio(s, "pggpm", "td3")));
  const nlohmann::json j = summary_json(s);
  EXPECT_EQ(j["algorithms"][2]["algorithm"], "pggpm");
  EXPECT_EQ(j["algorithms"][2]["hanging_start"]["final_mean"], -300.0);
  EXPECT_EQ(j["algorithms"][2]["per_seed"][1]["hanging_episodes_to_threshold"], 2);
  const std::string table = summary_table(s);
  EXPECT_NE(table.find("-300.0 ± 50.0"), std::string::npos) << table;
  EXPECT_NE(table.find("6.67"), std::string::npos) << table;
}

}  // namespace
}  // namespace pggpm::experiment
