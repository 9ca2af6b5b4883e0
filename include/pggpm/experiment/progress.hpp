// SPDX-License-Identifier: MIT
#pragma once
// Progress of several concurrent runs. On a terminal (isatty) one status line is redrawn
// in place with '\r' showing every active run (with one job: one live line per run); a
// run's final line is printed permanently when it finishes. Otherwise (a file, a pipe,
// CI logs) one plain line per reported episode. Thread-safe; the output stream is the
// caller's (stderr by default), or a function that draws the lines itself (a sink:
// pggpm.train's display in a terminal or a notebook, python/pggpm/progress.py).

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <string>

namespace pggpm::experiment {

/// What a run reports after each episode.
struct ProgressState {
  std::string run;              ///< e.g. "pggpm/seed 3"
  std::uint64_t episode = 0;    ///< episodes done
  std::uint64_t episodes = 0;   ///< episodes planned
  std::uint64_t env_steps = 0;  ///< real steps done
  std::uint64_t max_steps = 0;  ///< real steps planned (0: the run is bounded by episodes)
  double train_return = NAN;
  double eval_mean = NAN;
  long long basis = -1;  ///< transition GP basis size; < 0: no model
  double elapsed_seconds = 0;
};

namespace detail {
inline std::string seconds_text(double s) {
  if (!(s >= 0) || std::isinf(s)) return "?";
  char b[32];
  const long long t = static_cast<long long>(std::llround(s));
  if (t >= 3600) std::snprintf(b, sizeof(b), "%lldh%02lldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(b, sizeof(b), "%lldm%02llds", t / 60, t % 60);
  else std::snprintf(b, sizeof(b), "%llds", t);
  return b;
}
}  // namespace detail

/// "pggpm/seed 3  ep 4/30  return -812.3  eval -401.2  basis 57  2m05s  ~13m left", or
/// with a step budget "pggpm/seed 0  ep 41 step 20000/300000  return ...".
inline std::string format_progress(const ProgressState& p) {
  char b[320];
  double left = NAN;
  std::string where;
  if (p.max_steps > 0) {
    if (p.env_steps > 0 && p.max_steps >= p.env_steps)
      left = p.elapsed_seconds / static_cast<double>(p.env_steps) * static_cast<double>(p.max_steps - p.env_steps);
    where =
        "ep " + std::to_string(p.episode) + " step " + std::to_string(p.env_steps) + "/" + std::to_string(p.max_steps);
  } else {
    if (p.episode > 0 && p.episodes >= p.episode)
      left = p.elapsed_seconds / static_cast<double>(p.episode) * static_cast<double>(p.episodes - p.episode);
    where = "ep " + std::to_string(p.episode) + "/" + std::to_string(p.episodes);
  }
  std::string basis = p.basis >= 0 ? "  basis " + std::to_string(p.basis) : "";
  std::snprintf(b, sizeof(b), "%s  %s  return %.1f  eval %.1f%s  %s  ~%s left", p.run.c_str(), where.c_str(),
                p.train_return, p.eval_mean, basis.c_str(), detail::seconds_text(p.elapsed_seconds).c_str(),
                detail::seconds_text(left).c_str());
  return b;
}

class ProgressPrinter {
 public:
  /// Receives the lines instead of a stream: the live status of every active run (one
  /// line, to be redrawn in place) with `final` false; a finished run's line and messages,
  /// to be kept, with `final` true. Called under the printer's lock, from the runs' threads.
  using Sink = std::function<void(const std::string& text, bool final)>;

  /// `live` defaults to whether `out` is a terminal.
  explicit ProgressPrinter(std::FILE* out = stderr, int live = -1)
      : out_(out), live_(live < 0 ? ::isatty(::fileno(out)) != 0 : live != 0) {}
  /// Every line to `sink` (live).
  explicit ProgressPrinter(Sink sink) : out_(nullptr), live_(true), sink_(std::move(sink)) {}

  bool live() const { return live_; }

  /// Reports an episode of a run.
  void update(const ProgressState& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string text = format_progress(p);
    if (!live_) {
      // A step-budgeted run has hundreds of episodes: a plain log gets the evaluated ones.
      if (p.max_steps > 0 && std::isnan(p.eval_mean)) return;
      std::fprintf(out_, "%s\n", text.c_str());
      std::fflush(out_);
      return;
    }
    active_[p.run] = text;
    redraw();
  }

  /// A run finished: its last line stays on screen (live) or is printed (plain).
  void finish(const std::string& run, const std::string& final_text) {
    std::lock_guard<std::mutex> lock(mutex_);
    active_.erase(run);
    if (live_) clear_line();
    put(final_text);
    if (live_) redraw();
  }

  /// A plain message (clears the live line first).
  void message(const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (live_) clear_line();
    put(text);
    if (live_) redraw();
  }

 private:
  void clear_line() {
    if (sink_) return;  // the sink redraws its own line
    if (width_ > 0) std::fprintf(out_, "\r%*s\r", static_cast<int>(width_), "");
    width_ = 0;
  }
  void redraw() {
    if (active_.empty()) return;
    std::string line;
    for (const auto& [run, text] : active_) line += (line.empty() ? "" : " | ") + text;
    if (sink_) return sink_(line, false);
    clear_line();
    std::fprintf(out_, "\r%s", line.c_str());
    width_ = line.size();
    std::fflush(out_);
  }

  /// A line that stays.
  void put(const std::string& text) {
    if (sink_) return sink_(text, true);
    std::fprintf(out_, "%s\n", text.c_str());
    std::fflush(out_);
  }

  std::FILE* out_;
  bool live_;
  Sink sink_;
  std::mutex mutex_;
  std::map<std::string, std::string> active_;
  std::size_t width_ = 0;
};

}  // namespace pggpm::experiment
