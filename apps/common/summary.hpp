// SPDX-License-Identifier: MIT
#pragma once
// The comparison summary, per algorithm, from the tidy rows (tidy_csv.hpp):
//   - per seed: the first episode whose evaluation mean reaches the threshold (≥), the
//     real steps and wall seconds at that episode, and the final evaluation mean;
//   - over seeds: median and interquartile range (25th/75th percentiles, numpy's default
//     linear interpolation) of episodes and wall seconds to the threshold, where a seed that
//     never reached it counts as +∞ (so the median is ∞ when fewer than half reached it);
//     mean, median and population std of the final evaluation mean.
// Written as JSON (∞ as the string "inf") and formatted as a plain-text table.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "json_config.hpp"
#include "tidy_csv.hpp"

namespace pggpm::apps {

/// numpy.percentile(values, q) with the default "linear" method; ∞ entries propagate.
inline double percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (!(q >= 0 && q <= 100)) throw std::invalid_argument("percentile: q must be in [0, 100]");
  std::sort(values.begin(), values.end());
  const double pos = q / 100.0 * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  if (frac == 0 || values[lo] == values[hi]) return values[lo];
  if (std::isinf(values[hi])) return values[hi];
  return values[lo] + frac * (values[hi] - values[lo]);
}

struct SeedSummary {
  std::uint64_t seed = 0;
  std::optional<std::uint64_t> episodes_to_threshold;  ///< none: never reached
  std::optional<std::uint64_t> steps_to_threshold;
  std::optional<double> wall_seconds_to_threshold;
  double final_eval_mean = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t episodes = 0;
  double wall_seconds = 0;  ///< of the whole run
};

struct AlgorithmSummary {
  std::string algorithm;
  std::vector<SeedSummary> seeds;  ///< by seed
  std::size_t reached = 0;
  double median_episodes = NAN, q25_episodes = NAN, q75_episodes = NAN;
  double median_wall_seconds = NAN, q25_wall_seconds = NAN, q75_wall_seconds = NAN;
  double final_eval_mean = NAN, final_eval_median = NAN, final_eval_std = NAN;
};

struct Summary {
  double threshold = -200;
  std::vector<AlgorithmSummary> algorithms;  ///< by name
};

inline Summary summarize(const std::vector<EpisodeRow>& unsorted, double threshold) {
  Summary out;
  out.threshold = threshold;
  const std::vector<EpisodeRow> rows = sorted_rows(unsorted);
  std::map<std::string, std::map<std::uint64_t, SeedSummary>> by;
  for (const EpisodeRow& r : rows) {
    SeedSummary& s = by[r.algorithm][r.seed];
    s.seed = r.seed;
    if (!s.episodes_to_threshold && !std::isnan(r.eval_mean) && r.eval_mean >= threshold) {
      s.episodes_to_threshold = r.episode;
      s.steps_to_threshold = r.env_steps;
      s.wall_seconds_to_threshold = r.wall_seconds;
    }
    // Rows are sorted by episode: the last one is final.
    s.final_eval_mean = r.eval_mean;
    s.episodes = r.episode;
    s.wall_seconds = r.wall_seconds;
  }
  const double inf = std::numeric_limits<double>::infinity();
  for (auto& [name, seeds] : by) {
    AlgorithmSummary a;
    a.algorithm = name;
    std::vector<double> eps, secs, finals;
    for (auto& [seed, s] : seeds) {
      a.seeds.push_back(s);
      if (s.episodes_to_threshold) ++a.reached;
      eps.push_back(s.episodes_to_threshold ? static_cast<double>(*s.episodes_to_threshold) : inf);
      secs.push_back(s.wall_seconds_to_threshold ? *s.wall_seconds_to_threshold : inf);
      if (!std::isnan(s.final_eval_mean)) finals.push_back(s.final_eval_mean);
    }
    a.median_episodes = percentile(eps, 50);
    a.q25_episodes = percentile(eps, 25);
    a.q75_episodes = percentile(eps, 75);
    a.median_wall_seconds = percentile(secs, 50);
    a.q25_wall_seconds = percentile(secs, 25);
    a.q75_wall_seconds = percentile(secs, 75);
    if (!finals.empty()) {
      double sum = 0, sq = 0;
      for (double f : finals) sum += f;
      a.final_eval_mean = sum / static_cast<double>(finals.size());
      for (double f : finals) sq += (f - a.final_eval_mean) * (f - a.final_eval_mean);
      a.final_eval_std = std::sqrt(sq / static_cast<double>(finals.size()));
      a.final_eval_median = percentile(finals, 50);
    }
    out.algorithms.push_back(std::move(a));
  }
  return out;
}

inline nlohmann::json summary_json(const Summary& s) {
  using nlohmann::json;
  json j;
  j["threshold"] = json_number(s.threshold);
  j["algorithms"] = json::array();
  for (const AlgorithmSummary& a : s.algorithms) {
    json ja;
    ja["algorithm"] = a.algorithm;
    ja["seeds"] = a.seeds.size();
    ja["reached"] = a.reached;
    ja["episodes_to_threshold"] = {{"median", json_number(a.median_episodes)},
                                   {"q25", json_number(a.q25_episodes)},
                                   {"q75", json_number(a.q75_episodes)}};
    ja["wall_seconds_to_threshold"] = {{"median", json_number(a.median_wall_seconds)},
                                       {"q25", json_number(a.q25_wall_seconds)},
                                       {"q75", json_number(a.q75_wall_seconds)}};
    ja["final_eval_mean"] = {{"mean", json_number(a.final_eval_mean)},
                             {"median", json_number(a.final_eval_median)},
                             {"std", json_number(a.final_eval_std)}};
    json per = json::array();
    for (const SeedSummary& sd : a.seeds) {
      json js;
      js["seed"] = sd.seed;
      js["episodes_to_threshold"] = sd.episodes_to_threshold ? json(*sd.episodes_to_threshold) : json(nullptr);
      js["steps_to_threshold"] = sd.steps_to_threshold ? json(*sd.steps_to_threshold) : json(nullptr);
      js["wall_seconds_to_threshold"] =
          sd.wall_seconds_to_threshold ? json_number(*sd.wall_seconds_to_threshold) : json(nullptr);
      js["final_eval_mean"] = json_number(sd.final_eval_mean);
      js["episodes"] = sd.episodes;
      js["wall_seconds"] = json_number(sd.wall_seconds);
      per.push_back(js);
    }
    ja["per_seed"] = per;
    j["algorithms"].push_back(ja);
  }
  return j;
}

namespace detail {
inline std::string fmt(double v, const char* f = "%.1f") {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return v > 0 ? "never" : "-inf";
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}
}  // namespace detail

/// A fixed-width table, one line per algorithm.
inline std::string summary_table(const Summary& s) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-10s %6s %8s  %-22s %-24s %s\n", "algorithm", "seeds", "reached",
                ("episodes to " + detail::fmt(s.threshold, "%g") + " [IQR]").c_str(), "wall s to threshold [IQR]",
                "final eval mean ± std");
  out += line;
  for (const AlgorithmSummary& a : s.algorithms) {
    const std::string eps =
        detail::fmt(a.median_episodes) + " [" + detail::fmt(a.q25_episodes) + ", " + detail::fmt(a.q75_episodes) + "]";
    const std::string secs = detail::fmt(a.median_wall_seconds) + " [" + detail::fmt(a.q25_wall_seconds) + ", " +
                             detail::fmt(a.q75_wall_seconds) + "]";
    const std::string fin = detail::fmt(a.final_eval_mean) + " ± " + detail::fmt(a.final_eval_std);
    std::snprintf(line, sizeof(line), "%-10s %6zu %8zu  %-22s %-24s %s\n", a.algorithm.c_str(), a.seeds.size(),
                  a.reached, eps.c_str(), secs.c_str(), fin.c_str());
    out += line;
  }
  return out;
}

}  // namespace pggpm::apps
