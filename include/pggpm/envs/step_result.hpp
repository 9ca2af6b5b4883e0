// SPDX-License-Identifier: MIT
#pragma once
// What one environment step returns (gymnasium's (obs, reward, terminated, truncated)
// without the info dict).
//
// `terminated` and `truncated` are kept apart, as gymnasium does: `terminated` means the
// MDP reached a terminal state (no bootstrapping past it); `truncated` means the episode
// was cut by a time limit (the next state is an ordinary state, so a learner must still
// bootstrap through it). An episode is over when either is true.

namespace pggpm::envs {

template <class Observation>
struct StepResult {
  Observation observation;  ///< observation after the step
  double reward = 0.0;      ///< reward of the transition (computed as the reference does)
  bool terminated = false;  ///< reached a terminal state of the MDP
  bool truncated = false;   ///< cut by the time limit (not a terminal state)

  /// The episode is over (terminated or truncated): call reset() before stepping again
  /// if the reference environment would.
  bool done() const { return terminated || truncated; }
};

}  // namespace pggpm::envs
