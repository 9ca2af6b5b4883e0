// SPDX-License-Identifier: MIT
#include "pggpm/experiment/tidy_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace pggpm::experiment {
namespace {

EpisodeRow row(const std::string& algo, std::uint64_t seed, std::uint64_t ep, double eval) {
  EpisodeRow r;
  r.algorithm = algo;
  r.seed = seed;
  r.episode = ep;
  r.env_steps = 200 * ep;
  r.eval_mean = eval;
  r.wall_seconds = 0.1;
  return r;
}

TEST(TidyCSV, FixedHeaderSortedRowsExactNumbers) {
  std::vector<EpisodeRow> rows = {row("pggpm", 1, 2, -150.0), row("ddpg", 0, 1, -1234.5), row("pggpm", 1, 1, 0.1),
                                  row("pggpm", 0, 1, -1.0 / 3.0)};
  rows[0].transition_basis = 57;
  rows[0].critic_loss = std::numeric_limits<double>::infinity();
  rows[0].eval_hanging = -123.25;
  const std::string text = tidy_csv_text(rows);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "algorithm,seed,episode,env_steps,imaginary_samples,transition_basis,reward_basis,train_return,eval_mean,"
            "eval_std,eval_hanging,critic_loss,actor_loss,updates,model_observation_mse,model_reward_mse,wall_seconds");
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "ddpg,0,1,200,0,0,0,nan,-1234.5,nan,nan,nan,nan,0,nan,nan,0.10000000000000001");
  EXPECT_EQ(lines[1].substr(0, 33), "pggpm,0,1,200,0,0,0,nan,-0.333333");
  EXPECT_EQ(lines[2].substr(0, 31), "pggpm,1,1,200,0,0,0,nan,0.10000");
  EXPECT_EQ(lines[3], "pggpm,1,2,400,0,57,0,nan,-150,nan,-123.25,inf,nan,0,nan,nan,0.10000000000000001");
  // %.17g round-trips.
  const std::size_t p = lines[1].find("-0.3");
  EXPECT_EQ(std::stod(lines[1].substr(p, lines[1].find(',', p) - p)), -1.0 / 3.0);
}

TEST(TidyCSV, ParseRowReadsBackTheExactValues) {
  EpisodeRow r = row("pggpm", 18446744073709551615ull, 7, -1.0 / 3.0);
  r.transition_basis = -1;
  r.train_return = 1e-300;
  r.critic_loss = std::numeric_limits<double>::infinity();
  r.actor_loss = -std::numeric_limits<double>::infinity();
  r.wall_seconds = 0.1 + 0.2;
  r.eval_hanging = -2.0 / 3.0;
  std::string line = format_row(r);
  line.pop_back();  // the newline
  const EpisodeRow back = parse_row(line);
  EXPECT_EQ(format_row(back), format_row(r));
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.eval_mean, r.eval_mean);
  EXPECT_EQ(back.wall_seconds, r.wall_seconds);
  EXPECT_EQ(back.eval_hanging, r.eval_hanging);
  EXPECT_TRUE(std::isnan(back.eval_std));
  EXPECT_THROW(parse_row("pggpm,1,2"), std::invalid_argument);
  EXPECT_THROW(parse_row(line.substr(0, line.size() - 1) + "x"), std::invalid_argument);
  std::string bad_seed = line;
  bad_seed.replace(bad_seed.find(','), 1, ",-");
  EXPECT_THROW(parse_row(bad_seed), std::invalid_argument);
}

TEST(TidyCSV, OrderOfRowsDoesNotMatter) {
  std::vector<EpisodeRow> a = {row("b", 1, 1, 1), row("a", 2, 1, 2), row("a", 1, 2, 3), row("a", 1, 1, 4)};
  std::vector<EpisodeRow> b = {a[3], a[1], a[0], a[2]};
  EXPECT_EQ(tidy_csv_text(a), tidy_csv_text(b));
}

TEST(TidyCSV, RejectsBadRows) {
  EXPECT_THROW(tidy_csv_text({row("a,b", 0, 1, 0)}), std::invalid_argument);
  EXPECT_THROW(tidy_csv_text({row("", 0, 1, 0)}), std::invalid_argument);
  EXPECT_THROW(tidy_csv_text({row("a", 0, 1, 0), row("a", 0, 1, 1)}), std::invalid_argument);
}

TEST(TidyCSV, WritesAtomically) {
  const std::string path = ::testing::TempDir() + "pggpm_tidy_test.csv";
  write_tidy_csv(path, {row("a", 0, 1, -5)});
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), tidy_csv_text({row("a", 0, 1, -5)}));
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());  // no temporary left behind
  // A bad row fails before anything is written: the old file stays intact.
  EXPECT_THROW(write_tidy_csv(path, {row("a,b", 0, 1, 0)}), std::invalid_argument);
  std::ifstream g(path);
  std::stringstream ss2;
  ss2 << g.rdbuf();
  EXPECT_EQ(ss2.str(), ss.str());
  std::remove(path.c_str());
  EXPECT_THROW(write_tidy_csv("/nonexistent-dir/x.csv", {row("a", 0, 1, 0)}), pggpm::Error);
}

}  // namespace
}  // namespace pggpm::experiment
