// SPDX-License-Identifier: MIT
#pragma once
// The comparison tools' tidy CSV: one row per (algorithm, seed, episode), a fixed column
// order, numbers printed with "%.17g" (round-trip exact; NaN as "nan", infinities as
// "inf"/"-inf", which pandas and numpy read back). Rows are sorted by (algorithm, seed,
// episode) before writing, so the file does not depend on the order in which parallel
// runs finished. write_tidy_csv() writes a temporary file and renames it into place: a
// reader never sees a half-written file.

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "pggpm/io/file.hpp"

namespace pggpm::experiment {

/// One row of the tidy CSV. NaN where a value does not apply (losses before learning,
/// model errors without a model).
struct EpisodeRow {
  std::string algorithm;  ///< "pggpm", "ddpg", "ddpg_r10", ... (no commas or quotes)
  std::uint64_t seed = 0;
  std::uint64_t episode = 0;            ///< 1-based
  std::uint64_t env_steps = 0;          ///< cumulative real steps
  std::uint64_t imaginary_samples = 0;  ///< cumulative imagined transitions
  std::int64_t transition_basis = 0;    ///< transition GP basis size
  std::int64_t reward_basis = 0;        ///< reward GP basis size
  double train_return = std::numeric_limits<double>::quiet_NaN();
  double eval_mean = std::numeric_limits<double>::quiet_NaN();
  double eval_std = std::numeric_limits<double>::quiet_NaN();
  /// Return of the deterministic policy from the hanging start (θ = π, θ̇ = 0).
  double eval_hanging = std::numeric_limits<double>::quiet_NaN();
  double critic_loss = std::numeric_limits<double>::quiet_NaN();
  double actor_loss = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t updates = 0;                                                ///< cumulative agent updates
  double model_observation_mse = std::numeric_limits<double>::quiet_NaN();  ///< held-out one-step error
  double model_reward_mse = std::numeric_limits<double>::quiet_NaN();
  double wall_seconds = 0;  ///< since the start of the run
};

/// The header, in the fixed column order.
inline const std::vector<std::string>& tidy_csv_columns() {
  static const std::vector<std::string> columns = {
      "algorithm",        "seed",         "episode",      "env_steps", "imaginary_samples",
      "transition_basis", "reward_basis", "train_return", "eval_mean", "eval_std",
      "eval_hanging",     "critic_loss",  "actor_loss",   "updates",   "model_observation_mse",
      "model_reward_mse", "wall_seconds"};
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
    throw std::invalid_argument("tidy CSV: algorithm name '" + r.algorithm +
                                "' is empty or contains , \" or a newline");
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
  d(r.eval_hanging);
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

namespace detail {
inline std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',') out.emplace_back();
    else out.back() += c;
  }
  return out;
}
inline std::uint64_t parse_unsigned(const std::string& f, const char* column) {
  if (f.empty() || f.size() > 20 || f.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument(std::string("tidy CSV: ") + column + " '" + f + "' is not a non-negative integer");
  errno = 0;
  const unsigned long long v = std::strtoull(f.c_str(), nullptr, 10);
  if (errno == ERANGE) throw std::invalid_argument(std::string("tidy CSV: ") + column + " '" + f + "' is too large");
  return v;
}
inline std::int64_t parse_signed(const std::string& f, const char* column) {
  const bool negative = !f.empty() && f[0] == '-';
  const std::uint64_t m = parse_unsigned(negative ? f.substr(1) : f, column);
  if (m > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    throw std::invalid_argument(std::string("tidy CSV: ") + column + " '" + f + "' is out of range");
  return negative ? -static_cast<std::int64_t>(m) : static_cast<std::int64_t>(m);
}
inline double parse_number(const std::string& f, const char* column) {
  if (f == "nan") return std::numeric_limits<double>::quiet_NaN();
  if (f == "inf") return std::numeric_limits<double>::infinity();
  if (f == "-inf") return -std::numeric_limits<double>::infinity();
  char* end = nullptr;
  const double v = f.empty() ? 0.0 : std::strtod(f.c_str(), &end);
  if (f.empty() || end != f.c_str() + f.size() || !std::isfinite(v))
    throw std::invalid_argument(std::string("tidy CSV: ") + column + " '" + f + "' is not a number");
  return v;
}
}  // namespace detail

/// Reads back one line written by format_row() (without its newline): the exact values
/// ("%.17g" round-trips). Throws std::invalid_argument naming the bad column.
inline EpisodeRow parse_row(const std::string& line) {
  const std::vector<std::string> f = detail::split_fields(line);
  if (f.size() != tidy_csv_columns().size())
    throw std::invalid_argument("tidy CSV: a row has " + std::to_string(f.size()) + " columns, expected " +
                                std::to_string(tidy_csv_columns().size()));
  EpisodeRow r;
  if (f[0].empty() || f[0].find('"') != std::string::npos)
    throw std::invalid_argument("tidy CSV: bad algorithm name '" + f[0] + "'");
  r.algorithm = f[0];
  r.seed = detail::parse_unsigned(f[1], "seed");
  r.episode = detail::parse_unsigned(f[2], "episode");
  r.env_steps = detail::parse_unsigned(f[3], "env_steps");
  r.imaginary_samples = detail::parse_unsigned(f[4], "imaginary_samples");
  r.transition_basis = detail::parse_signed(f[5], "transition_basis");
  r.reward_basis = detail::parse_signed(f[6], "reward_basis");
  r.train_return = detail::parse_number(f[7], "train_return");
  r.eval_mean = detail::parse_number(f[8], "eval_mean");
  r.eval_std = detail::parse_number(f[9], "eval_std");
  r.eval_hanging = detail::parse_number(f[10], "eval_hanging");
  r.critic_loss = detail::parse_number(f[11], "critic_loss");
  r.actor_loss = detail::parse_number(f[12], "actor_loss");
  r.updates = detail::parse_unsigned(f[13], "updates");
  r.model_observation_mse = detail::parse_number(f[14], "model_observation_mse");
  r.model_reward_mse = detail::parse_number(f[15], "model_reward_mse");
  r.wall_seconds = detail::parse_number(f[16], "wall_seconds");
  return r;
}

/// The header line (with its newline).
inline std::string tidy_csv_header() {
  std::string out;
  const auto& cols = tidy_csv_columns();
  for (std::size_t k = 0; k < cols.size(); ++k) out += (k ? "," : "") + cols[k];
  return out + '\n';
}

/// The whole file as text (header + sorted rows).
inline std::string tidy_csv_text(const std::vector<EpisodeRow>& rows) {
  std::string out = tidy_csv_header();
  for (const EpisodeRow& r : sorted_rows(rows)) out += format_row(r);
  return out;
}

/// Writes `path` atomically (temporary file + rename). Throws pggpm::Error on I/O failure.
inline void write_tidy_csv(const std::string& path, const std::vector<EpisodeRow>& rows) {
  io::write_file_atomic(path, tidy_csv_text(rows));
}

}  // namespace pggpm::experiment
