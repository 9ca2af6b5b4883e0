// SPDX-License-Identifier: MIT
#pragma once
// An experiment's run directory and the rules for taking it over. The directory (locked
// by RunDirectory, run_directory.hpp) holds
//   config.json                    the resolved configuration, written first
//   runs/<stem>.csv                each run's rows as its episodes end (run_csv.hpp)
//   checkpoints/<stem>.ckpt        each run's state (checkpoint.hpp)
//   policies/<stem>.pggpm          each finished run's actor (nn::FrozenPolicy record)
//   episodes.csv, summary.json     the finished runs' tidy CSV and summary
//   learning_curves.png/.svg       the plot (plot.hpp)
// and nothing else. It must be empty, or (resume) hold a run of the same configuration
// (config.json byte for byte), or (overwrite) a previous run whose outputs are removed;
// anything foreign is refused before anything is removed. Errors are
// std::invalid_argument naming the directory and the rule.

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "pggpm/experiment/run_directory.hpp"
#include "pggpm/io/file.hpp"

namespace pggpm::experiment {

/// The files of a run directory (see above).
inline const OutputLayout& output_layout() {
  static const OutputLayout layout{{"config.json", "episodes.csv", "summary.json", "learning_curves.png",
                                    "learning_curves.svg"},
                                   {{"policies", {".pggpm"}}, {"runs", {".csv"}}, {"checkpoints", {".ckpt"}}}};
  return layout;
}

/// The first key whose value differs between two configurations (JSON objects).
inline std::string first_difference(const nlohmann::json& stored, const nlohmann::json& now) {
  for (auto it = now.begin(); it != now.end(); ++it)
    if (!stored.contains(it.key()) || stored[it.key()] != it.value())
      return "'" + it.key() + "' is " + (stored.contains(it.key()) ? stored[it.key()].dump() : "missing") + " there, " +
             it.value().dump() + " now";
  for (auto it = stored.begin(); it != stored.end(); ++it)
    if (!now.contains(it.key())) return "'" + it.key() + "' is not a setting of this build";
  return "the files differ";
}

/// Makes `dir` ready for the configuration `config_text` (config.json's bytes; a JSON
/// object): empty, a resumable run of the same configuration (`resume`), or a previous
/// run whose outputs `overwrite` removes. `program` names the writer in messages.
inline void prepare_directory(const RunDirectory& dir, const std::string& config_text, bool resume, bool overwrite,
                              const std::string& program) {
  const auto& layout = output_layout();
  // Killed before its first file was renamed into place: no run yet, a fresh directory.
  if (!path_exists(dir.file("config.json")) && layout.holds_only_temporaries(dir)) layout.remove_temporaries(dir);
  if (!dir.entries().empty()) {
    if (resume) {
      if (!path_exists(dir.file("config.json")))
        throw std::invalid_argument("--resume: '" + dir.path() + "' holds no config.json (not a " + program + " run)");
      const std::string stored = io::read_file(dir.file("config.json"), std::size_t{1} << 20);
      if (stored != config_text) {
        nlohmann::json old;
        try {
          old = nlohmann::json::parse(stored);
        } catch (const nlohmann::json::exception&) {
          throw std::invalid_argument("--resume: '" + dir.file("config.json") + "' is not valid JSON");
        }
        throw std::invalid_argument("--resume: the run in '" + dir.path() + "' has a different configuration: " +
                                    first_difference(old, nlohmann::json::parse(config_text)));
      }
      const auto foreign = layout.foreign_entries(dir);
      if (!foreign.empty())
        throw std::invalid_argument("--resume: '" + dir.path() + "' holds '" + foreign.front() +
                                    "', which is not an output of " + program);
      layout.remove_temporaries(dir);
    } else if (overwrite) {
      layout.remove_outputs(dir);
    } else {
      throw std::invalid_argument("output directory '" + dir.path() +
                                  "' is not empty: --resume continues the run in it, --overwrite replaces it");
    }
  }
  if (!path_exists(dir.file("config.json"))) io::write_file_atomic(dir.file("config.json"), config_text);
  for (const auto& folder : layout.folders) make_directories(dir.file(folder.name));
}

}  // namespace pggpm::experiment
