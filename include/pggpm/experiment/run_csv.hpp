// SPDX-License-Identifier: MIT
#pragma once
// A run's own CSV, runs/<stem>.csv: the tidy header (tidy_csv.hpp), then one row per
// episode appended as the episode ends (whole rows, synced: LineAppender), so a kill
// keeps every finished episode. On resume the rows of the checkpointed episodes are read
// back (exact: "%.17g" round-trips) and the file is rewritten to hold exactly them before
// the run continues.
//
//   RunCsv csv(path, "pggpm", 3);
//   std::vector<EpisodeRow> rows = csv.read(checkpoint.episodes);   // resume
//   csv.start(rows);                                                // header + rows
//   csv.append(episode_row("pggpm", 3, record, NAN, seconds));      // after each episode

#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "pggpm/experiment/run_directory.hpp"
#include "pggpm/experiment/tidy_csv.hpp"
#include "pggpm/io/file.hpp"
#include "pggpm/rl/training_loop.hpp"

namespace pggpm::experiment {

/// The CSV row of one episode of a run labelled `algorithm`.
inline EpisodeRow episode_row(const std::string& algorithm, std::uint64_t seed, const rl::EpisodeRecord& r,
                              double eval_fixed_start, double wall_seconds) {
  EpisodeRow row;
  row.algorithm = algorithm;
  row.eval_hanging = eval_fixed_start;
  row.seed = seed;
  row.episode = r.episode;
  row.env_steps = r.env_steps;
  row.imaginary_samples = r.imaginary_samples;
  row.transition_basis = r.transition_basis;
  row.reward_basis = r.reward_basis;
  row.train_return = r.train_return;
  row.eval_mean = r.evaluation.mean;
  row.eval_std = r.evaluation.stddev;
  row.critic_loss = r.critic_loss;
  row.actor_loss = r.actor_loss;
  row.updates = r.updates;
  row.model_observation_mse = r.model_observation_mse;
  row.model_reward_mse = r.model_reward_mse;
  row.wall_seconds = wall_seconds;
  return row;
}

class RunCsv {
 public:
  /// The CSV of the run labelled `algorithm` with `seed` (the rows it reads must be its).
  RunCsv(std::string path, std::string algorithm, std::uint64_t seed)
      : path_(std::move(path)), algorithm_(std::move(algorithm)), seed_(seed) {}

  const std::string& path() const { return path_; }

  /// The first `episodes` rows written by an earlier process; with `up_to`, every
  /// complete row, at most `episodes` (a finished run that a step budget ended early).
  /// Throws std::runtime_error naming the file when a row is missing or not the run's.
  std::vector<EpisodeRow> read(std::uint64_t episodes, bool up_to = false) const {
    const std::string text = io::read_file(path_, std::size_t{1} << 30);
    const std::string header = tidy_csv_header();
    if (text.compare(0, header.size(), header) != 0)
      throw std::runtime_error("'" + path_ + "' does not start with the tidy CSV header");
    std::vector<EpisodeRow> rows;
    std::size_t at = header.size();
    while (rows.size() < episodes) {
      const std::size_t end = text.find('\n', at);
      if (end == std::string::npos && up_to && !rows.empty()) break;
      if (end == std::string::npos)
        throw std::runtime_error("'" + path_ + "' has " + std::to_string(rows.size()) +
                                 " complete rows, the checkpoint " + std::to_string(episodes));
      EpisodeRow r = parse_row(text.substr(at, end - at));
      if (r.algorithm != algorithm_ || r.seed != seed_ || r.episode != rows.size() + 1)
        throw std::runtime_error("'" + path_ + "': row " + std::to_string(rows.size() + 1) + " is not " + algorithm_ +
                                 "/seed " + std::to_string(seed_) + " episode " + std::to_string(rows.size() + 1));
      rows.push_back(std::move(r));
      at = end + 1;
    }
    return rows;
  }

  /// Rewrites the file (atomically) to the header and `rows`, then opens it for append().
  void start(const std::vector<EpisodeRow>& rows) {
    std::string text = tidy_csv_header();
    for (const EpisodeRow& row : rows) text += format_row(row);
    io::write_file_atomic(path_, text);
    out_ = std::make_unique<LineAppender>(path_);
  }

  /// Appends one row, durably (after start()).
  void append(const EpisodeRow& row) {
    if (!out_) throw std::logic_error("RunCsv::append before start");
    out_->append(format_row(row));
  }

 private:
  std::string path_, algorithm_;
  std::uint64_t seed_;
  std::unique_ptr<LineAppender> out_;
};

}  // namespace pggpm::experiment
