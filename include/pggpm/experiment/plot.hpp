// SPDX-License-Identifier: MIT
#pragma once
// The learning-curve plot of a run directory: tools/plot_learning_curves.py (numpy and
// matplotlib, tools/requirements.txt) reads episodes.csv and writes
// learning_curves.png and .svg, median and IQR over seeds, with the threshold drawn.
// plot_arguments() is its command line; run_program() runs a command without a shell.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "pggpm/experiment/tidy_csv.hpp"

namespace pggpm::experiment {

/// {python, script, <out>/episodes.csv, --out, <out>/learning_curves, --threshold, t}
/// and, when `steps_bin` > 0 (episodes of different lengths), real steps on the x axis
/// binned by `steps_bin`, titled "<title>: evaluation return, median and IQR over seeds".
inline std::vector<std::string> plot_arguments(const std::string& python, const std::string& script,
                                               const std::string& out, double threshold, std::int64_t steps_bin = 0,
                                               const std::string& title = "") {
  std::vector<std::string> args = {python,
                                   script,
                                   out + "/episodes.csv",
                                   "--out",
                                   out + "/learning_curves",
                                   "--threshold",
                                   format_number(threshold)};
  if (steps_bin > 0) {
    for (const std::string& a :
         {std::string("--x"), std::string("steps"), std::string("--bin"), std::to_string(steps_bin),
          std::string("--title"), title + ": evaluation return, median and IQR over seeds"})
      args.push_back(a);
  }
  return args;
}

/// Runs argv (no shell); returns the exit status, or -1 if it could not start.
inline int run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// `s` in single quotes for a POSIX shell.
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Plot {
  bool ran = false;     ///< false: no python or script found; `command` says how to draw it
  int status = 0;       ///< the script's exit status (run_program)
  std::string command;  ///< the script and its arguments, shell-quoted
};

/// Draws the curves of the run directory `out` with <source_dir>/tools/plot_learning_curves.py
/// through <source_dir>/.venv/bin/python when both are there (plot_arguments() for the rest).
inline Plot plot_learning_curves(const std::string& source_dir, const std::string& out, double threshold,
                                 std::int64_t steps_bin = 0, const std::string& title = "") {
  const std::string script = source_dir + "/tools/plot_learning_curves.py", python = source_dir + "/.venv/bin/python";
  const std::vector<std::string> args = plot_arguments(python, script, out, threshold, steps_bin, title);
  Plot p;
  for (std::size_t i = 1; i < args.size(); ++i) p.command += (i > 1 ? " " : "") + shell_quote(args[i]);
  if (source_dir.empty() || ::access(python.c_str(), X_OK) != 0 || ::access(script.c_str(), R_OK) != 0) return p;
  p.ran = true;
  p.status = run_program(args);
  return p;
}

}  // namespace pggpm::experiment
