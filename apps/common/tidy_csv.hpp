#pragma once
// The comparison tools' tidy CSV: one row per (algorithm, seed, episode), a fixed column
// order, numbers printed with "%.17g" (round-trip exact; NaN as "nan", infinities as
// "inf"/"-inf", which pandas and numpy read back). Rows are sorted by (algorithm, seed,
// episode) before writing, so the file does not depend on the order in which parallel
// runs finished. write_tidy_csv() writes a temporary file and renames it into place: a
// reader never sees a half-written file.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "pggpm/io/file.hpp"

namespace pggpm::apps {

/// One row of the tidy CSV. NaN where a value does not apply (losses before learning,
/// model errors without a model).
struct EpisodeRow {
  std::string algorithm;                 ///< "pggpm" or "ddpg" (no commas or quotes)
  std::uint64_t seed = 0;
  std::uint64_t episode = 0;             ///< 1-based
  std::uint64_t env_steps = 0;           ///< cumulative real steps
  std::uint64_t imaginary_samples = 0;   ///< cumulative imagined transitions
  std::int64_t transition_basis = 0;     ///< transition GP basis size
  std::int64_t reward_basis = 0;         ///< reward GP basis size
  double train_return = std::numeric_limits<double>::quiet_NaN();
  double eval_mean = std::numeric_limits<double>::quiet_NaN();
  double eval_std = std::numeric_limits<double>::quiet_NaN();
  double critic_loss = std::numeric_limits<double>::quiet_NaN();
  double actor_loss = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t updates = 0;             ///< cumulative agent updates
  double model_observation_mse = std::numeric_limits<double>::quiet_NaN();  ///< held-out one-step error
  double model_reward_mse = std::numeric_limits<double>::quiet_NaN();
  double wall_seconds = 0;               ///< since the start of the run
};

/// The header, in the fixed column order.
inline const std::vector<std::string>& tidy_csv_columns() {
  static const std::vector<std::string> columns = {
      "algorithm",   "seed",        "episode",    "env_steps", "imaginary_samples",     "transition_basis",
      "reward_basis", "train_return", "eval_mean", "eval_std",  "critic_loss",           "actor_loss",
      "updates",     "model_observation_mse", "model_reward_mse", "wall_seconds"};
  return columns;
}

/// "%.17g", with nan / inf / -inf spelled out.
inline std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

inline std::string format_row(const EpisodeRow& r) {
  if (r.algorithm.empty() || r.algorithm.find_first_of(",\"\n\r") != std::string::npos)
    throw std::invalid_argument("tidy CSV: algorithm name '" + r.algorithm + "' is empty or contains , \" or a newline");
  std::string s = r.algorithm;
  auto u = [&s](std::uint64_t v) { s += ',' + std::to_string(v); };
  auto i = [&s](std::int64_t v) { s += ',' + std::to_string(v); };
  auto d = [&s](double v) { s += ',' + format_number(v); };
  u(r.seed);
  u(r.episode);
  u(r.env_steps);
  u(r.imaginary_samples);
  i(r.transition_basis);
  i(r.reward_basis);
  d(r.train_return);
  d(r.eval_mean);
  d(r.eval_std);
  d(r.critic_loss);
  d(r.actor_loss);
  u(r.updates);
  d(r.model_observation_mse);
  d(r.model_reward_mse);
  d(r.wall_seconds);
  s += '\n';
  return s;
}

/// Rows sorted by (algorithm, seed, episode); a repeated key is an error.
inline std::vector<EpisodeRow> sorted_rows(std::vector<EpisodeRow> rows) {
  std::stable_sort(rows.begin(), rows.end(), [](const EpisodeRow& a, const EpisodeRow& b) {
    return std::tie(a.algorithm, a.seed, a.episode) < std::tie(b.algorithm, b.seed, b.episode);
  });
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (std::tie(rows[k].algorithm, rows[k].seed, rows[k].episode) ==
        std::tie(rows[k - 1].algorithm, rows[k - 1].seed, rows[k - 1].episode))
      throw std::invalid_argument("tidy CSV: two rows for " + rows[k].algorithm + " seed " +
                                  std::to_string(rows[k].seed) + " episode " + std::to_string(rows[k].episode));
  return rows;
}

/// The whole file as text (header + sorted rows).
inline std::string tidy_csv_text(const std::vector<EpisodeRow>& rows) {
  std::string out;
  const auto& cols = tidy_csv_columns();
  for (std::size_t k = 0; k < cols.size(); ++k) out += (k ? "," : "") + cols[k];
  out += '\n';
  for (const EpisodeRow& r : sorted_rows(rows)) out += format_row(r);
  return out;
}

/// Writes `path` atomically (temporary file + rename). Throws pggpm::Error on I/O failure.
inline void write_tidy_csv(const std::string& path, const std::vector<EpisodeRow>& rows) {
  io::write_file_atomic(path, tidy_csv_text(rows));
}

}  // namespace pggpm::apps
