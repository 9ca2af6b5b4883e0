// SPDX-License-Identifier: MIT
#pragma once
// train_pendulum's fault injection for its resume tests (tests/apps/check_train_pendulum.cmake),
// as experiment::Hooks read from the environment once per process.

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "pggpm/experiment/run.hpp"

namespace pggpm::apps::train_pendulum {

/// PGGPM_TEST_KILL_AFTER_CHECKPOINT=k SIGKILLs the process right after the k-th
/// checkpoint it writes; PGGPM_TEST_SIGINT_AFTER_EPISODE=k raises SIGINT after the k-th
/// episode it runs; PGGPM_TEST_FAIL_RUN=<algo>-seed<N> makes that run throw after its
/// first episode; PGGPM_TEST_KILL_AFTER_CONFIG=1 SIGKILLs it right after config.json is in place.
inline experiment::Hooks fault_injection_hooks() {
  static std::atomic<long long> checkpoints{0}, episodes{0};
  const auto count = [](const char* name) {
    const char* v = std::getenv(name);
    return v && *v ? std::atoll(v) : 0;
  };
  const long long kill_after = count("PGGPM_TEST_KILL_AFTER_CHECKPOINT");
  const long long sigint_after = count("PGGPM_TEST_SIGINT_AFTER_EPISODE");
  const long long kill_after_config = count("PGGPM_TEST_KILL_AFTER_CONFIG");
  const char* fail = std::getenv("PGGPM_TEST_FAIL_RUN");
  const std::string fail_run = fail ? fail : "";
  experiment::Hooks h;
  h.after_checkpoint = [kill_after](const experiment::RunSpec&) {
    if (checkpoints.fetch_add(1) + 1 == kill_after) ::raise(SIGKILL);
  };
  h.after_episode = [sigint_after, fail_run](const experiment::RunSpec& run, const pggpm::rl::EpisodeRecord& r) {
    if (episodes.fetch_add(1) + 1 == sigint_after) ::raise(SIGINT);
    if (!fail_run.empty() && experiment::run_stem(run) == fail_run)
      throw std::runtime_error("failure injected by PGGPM_TEST_FAIL_RUN after episode " + std::to_string(r.episode));
  };
  h.after_config = [kill_after_config] {
    if (kill_after_config == 1) ::raise(SIGKILL);
  };
  return h;
}

}  // namespace pggpm::apps::train_pendulum
