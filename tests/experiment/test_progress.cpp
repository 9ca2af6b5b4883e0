// SPDX-License-Identifier: MIT
#include "pggpm/experiment/progress.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace pggpm::experiment {
namespace {

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) s.append(buf, n);
  return s;
}

ProgressState state(const std::string& run, std::uint64_t ep) {
  ProgressState p;
  p.run = run;
  p.episode = ep;
  p.episodes = 10;
  p.train_return = -812.25;
  p.eval_mean = -401.5;
  p.basis = 57;
  p.elapsed_seconds = 30.0 * static_cast<double>(ep);
  return p;
}

TEST(Progress, FormatsEpisodeReturnsBasisElapsedAndTimeLeft) {
  EXPECT_EQ(format_progress(state("pggpm/seed 3", 4)),
            "pggpm/seed 3  ep 4/10  return -812.2  eval -401.5  basis 57  2m00s  ~3m00s left");
  ProgressState p = state("ddpg/seed 0", 0);
  p.basis = -1;
  EXPECT_EQ(format_progress(p), "ddpg/seed 0  ep 0/10  return -812.2  eval -401.5  0s  ~? left");
  p.elapsed_seconds = 4000;
  p.episode = 1;
  EXPECT_NE(format_progress(p).find("1h06m  ~10h00m left"), std::string::npos) << format_progress(p);
}

TEST(Progress, AStepBudgetShowsStepsAndEstimatesByThem) {
  ProgressState p = state("pggpm/seed 0", 41);
  p.max_steps = 300000;
  p.env_steps = 100000;
  p.elapsed_seconds = 600;
  EXPECT_EQ(format_progress(p),
            "pggpm/seed 0  ep 41 step 100000/300000  return -812.2  eval -401.5  basis 57  10m00s  ~20m00s left");
}

TEST(Progress, PlainLinesWhenNotATerminal) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressPrinter printer(f);  // a file is not a terminal
  EXPECT_FALSE(printer.live());
  printer.update(state("a", 1));
  printer.update(state("b", 1));
  printer.finish("a", "a done");
  const std::string out = read_all(f);
  EXPECT_EQ(out, format_progress(state("a", 1)) + "\n" + format_progress(state("b", 1)) + "\na done\n");
  EXPECT_EQ(out.find('\r'), std::string::npos);
  std::fclose(f);
}

TEST(Progress, LiveLineIsRedrawnInPlace) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressPrinter printer(f, 1);
  EXPECT_TRUE(printer.live());
  printer.update(state("a", 1));
  printer.update(state("a", 2));
  printer.finish("a", "a done");
  const std::string out = read_all(f);
  EXPECT_EQ(out.find('\n'), out.find("a done") + 6);  // the only newline ends the final line
  EXPECT_NE(out.find("\r" + format_progress(state("a", 2))), std::string::npos);
  EXPECT_EQ(out.substr(out.size() - 7), "a done\n");
  std::fclose(f);
}

TEST(Progress, ASinkGetsTheLiveLineOfEveryRunAndTheLinesThatStay) {
  std::vector<std::pair<std::string, bool>> lines;
  ProgressPrinter printer([&lines](const std::string& text, bool final) { lines.emplace_back(text, final); });
  EXPECT_TRUE(printer.live());
  printer.update(state("a", 1));
  printer.update(state("b", 1));
  printer.finish("a", "a done");
  printer.message("note");
  const std::string a1 = format_progress(state("a", 1)), b1 = format_progress(state("b", 1));
  const std::vector<std::pair<std::string, bool>> expected = {{a1, false}, {a1 + " | " + b1, false}, {"a done", true},
                                                              {b1, false}, {"note", true},           {b1, false}};
  EXPECT_EQ(lines, expected);
}

}  // namespace
}  // namespace pggpm::experiment
