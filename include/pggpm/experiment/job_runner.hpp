// SPDX-License-Identifier: MIT
#pragma once
// Runs independent jobs (one per (config, seed) run) on up to N std::threads. Job i's
// result goes to slot i, whatever thread ran it and in whatever order jobs finished, so
// the outputs do not depend on the job count as long as each job is a pure function of
// its index. Jobs are handed out in index order. If jobs throw, the others still run to
// completion and the exception of the lowest-indexed failed job is rethrown after all
// threads have joined.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace pggpm::experiment {

/// std::thread::hardware_concurrency(), at least 1.
inline unsigned hardware_jobs() { return std::max(1u, std::thread::hardware_concurrency()); }

/// Calls job(i) for every i < count on min(jobs, count) threads; returns the results in
/// index order. jobs = 0 means hardware_jobs().
template <class Result>
std::vector<Result> run_jobs(std::size_t count, unsigned jobs, const std::function<Result(std::size_t)>& job) {
  if (jobs == 0) jobs = hardware_jobs();
  std::vector<Result> results(count);
  std::vector<std::exception_ptr> errors(count);
  std::atomic<std::size_t> next{0};
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count) return;
      try {
        results[i] = job(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const std::size_t threads = std::min<std::size_t>(jobs, count);
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return results;
}

}  // namespace pggpm::experiment
