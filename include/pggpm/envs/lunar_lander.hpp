// SPDX-License-Identifier: MIT
#pragma once
// gymnasium 1.4.0 `LunarLander(continuous=True)` (`make("LunarLander-v3", continuous=True)`,
// i.e. LunarLanderContinuous-v3 with its 1000-step TimeLimit) on Box2D 2.4.1. It follows
// the environment contract of envs/environment.hpp. This header does not include Box2D:
// the environment is compiled into `pggpm::box2d_envs` (src/envs/lunar_lander.cpp), the one
// pggpm target that links Box2D; the header-only core never needs it.
//
// The world, in gymnasium's units (world = pixels / 30, W = 20, H = 40/3):
//   a new b2World (gravity (0, g)) per reset; terrain of 11 chunks whose 12 heights are
//   drawn U(0, H/2), heights 3..7 set to the helipad's H/4, smoothed as
//   0.33·(h[i−1] + h[i] + h[i+1]) (h[−1] = h[11]) and laid as 10 two-sided edges plus the
//   edge (0,0)–(W,0); the lander (a six-sided polygon, density 5, friction 0.1) at
//   (W/2, H) pushed by a force U(−1000, 1000)² applied before the first Box2D step; two
//   legs (boxes, density 1) on motorised revolute joints with limits; contacts reported by
//   a contact listener (a leg touching sets its contact flag, the lander body touching
//   ends the game).
// step(a), in gymnasium's order:
//   a = clip(a, −1, 1); two dispersion draws U(−1, 1)/30 every step (engines on or off);
//   main engine if a0 > 0 at power (clip(a0, 0, 1) + 1)/2 ∈ [0.5, 1], side engines if
//   |a1| > 0.5 at power clip(|a1|, 0.5, 1) (left for a1 < 0), each an impulse at gymnasium's
//   points (including its side-engine lever arm of 17/30, which makes the side torque depend
//   on the attitude); world.Step(1/50, 180, 60);
//   state = [(x − 10)/10, (y − (H/4 + 18/30))/(H/2), vx·10/50, vy·(H/2)/50, angle,
//            20·ω/50, left leg contact, right leg contact]   (double, from Box2D's floats)
//   observation = state rounded to float32 (held as double);
//   shaping = −100·|(s0, s1)| − 100·|(s2, s3)| − 100·|s4| + 10·s6 + 10·s7,
//   reward = shaping − previous shaping (0 on the first step, which reset() takes)
//            − 0.3·main power − 0.03·side power;
//   then, in this order: game over or |s0| ≥ 1 → terminated, reward = −100; the lander
//   asleep (Box2D put it to rest) → terminated, reward = +100 (so rest wins);
//   truncated = (elapsed steps ≥ 1000), reported apart from terminated.
// reset() returns the observation of step([0, 0]), as gymnasium does: one Box2D step and
// one pair of dispersion draws happen inside it, and it does not count as an elapsed step.
//
// Seeding. The generator is pggpm::Pcg64 (gymnasium's np_random, bit for bit), drawn in
// gymnasium's order: the 12 terrain heights, the force (x then y), then two dispersions
// per step. reset(seed) re-seeds it; reset() continues its stream. A new LunarLander holds
// Pcg64(kDefaultSeed = 0), so an unseeded first reset equals reset(0). A seed therefore
// gives gymnasium's terrain and initial force exactly (tested against recorded gymnasium
// for seeds 0–199: data/reference/lunar_lander_resets.csv).
//
// Fidelity. gymnasium 1.4.0 runs on Box2D 2.3 (the `box2d` 2.3.10 wheel); this port runs on
// Box2D 2.4.1, whose revolute joints enforce their limits differently (predictive, not
// stateful). The legs start 0.35 rad outside their limits, so reset's step already gives
// an angular velocity up to 2.4e-4 (observation units) away from gymnasium's; until a leg
// next meets its limit (about step 15) every observation stays within 1e-4 (2.4e-5
// measured), then the free flight drifts smoothly (at most 0.03 before the first contact
// in the recorded episodes) and after a contact the runs agree statistically: gymnasium's
// heuristic scores the same over seeds 0-99 (data/reference/README.md has the figures).
//
// Not ported: wind and turbulence (gymnasium's enable_wind, off by default; their draws use
// NumPy's `integers`, which pggpm::Pcg64 does not reproduce), rendering and particles
// (which gymnasium creates only when rendering), the discrete action space.
//
// Model rollouts (envs/environment.hpp's optional hooks). The lander has no
// reward(obs, action): its reward is a difference of shapings, so it depends on the
// observation after the step. It offers
//   transition_reward(s, a, s'): shaping(s') − shaping(s) − engine_cost(a), or −100 when
//     s' is off the screen: the reward as far as the observations determine it (a crash
//     of the body and coming to rest, ±100, do not show in them);
//   project_observation: the two contact flags rounded to 0 or 1, the only values they
//     take (gymnasium's observation-space box bounds nothing: real angles pass ±2π);
//   terminal_observation: |s0| ≥ 1 (the lander has left the screen), the part of the
//     termination rule the observation determines (a crash of the body and rest do not
//     show in it).
// `shaping(state)` and `engine_cost(action)` are public for whoever wants to compose a
// reward from predicted next observations.
//
// Allocation. reset() builds a Box2D world and allocates (11 mallocs); step() allocates
// nothing in pggpm's code, but Box2D's block allocator takes a chunk when the first
// contact of an episode appears (one malloc per episode, counted over 20 heuristic
// landings). The action history kept for save/load is reserved for kMaxEpisodeSteps
// actions and grows only when an episode is stepped past its time limit.
//
// Checkpoints. save() writes the generator state before the episode's reset, the actions
// since it and the current generator; load() rebuilds the world by replaying them, which
// reproduces it bit for bit (Box2D is deterministic on one binary) and checks that the
// generator ends where the saved one is.
//
// Errors (PGGPM_ENSURE, pggpm::Error by default): gravity outside (−12, 0), a NaN or
// infinite action (the state is untouched), step() before reset(), a corrupt or mismatched
// checkpoint.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "pggpm/core/fp.hpp"
#include "pggpm/core/rng.hpp"
#include "pggpm/envs/environment.hpp"
#include "pggpm/envs/step_result.hpp"
#include "pggpm/io/binary.hpp"

namespace pggpm::envs {

/// The lander's Box2D bodies as the last reset/step left them (Box2D's floats, widened).
struct LunarLanderBodies {
  double x = 0.0, y = 0.0;    ///< lander position (world units)
  double vx = 0.0, vy = 0.0;  ///< lander linear velocity
  double angle = 0.0;         ///< lander angle (rad)
  double angular_velocity = 0.0;
  bool awake = false;                 ///< Box2D has not put the lander to sleep
  bool game_over = false;             ///< the lander body has touched the ground
  std::array<bool, 2> leg_contact{};  ///< left (gymnasium's legs[0]) and right leg touching
  std::array<double, 2> leg_angle{};  ///< leg body angles (rad)
};

namespace detail {
/// gymnasium's engine powers of an action (clipped to [−1, 1] first): the main engine at
/// (clip(a0, 0, 1) + 1)/2 ∈ [0.5, 1] when a0 > 0, a side engine at clip(|a1|, 0.5, 1) when
/// |a1| > 0.5; 0 when off.
inline void lunar_lander_engine_powers(double a0, double a1, double& main_power, double& side_power) {
  a0 = std::min(std::max(a0, -1.0), 1.0);
  a1 = std::min(std::max(a1, -1.0), 1.0);
  main_power = a0 > 0.0 ? (std::min(a0, 1.0) + 1.0) * 0.5 : 0.0;
  side_power = std::abs(a1) > 0.5 ? std::min(std::max(std::abs(a1), 0.5), 1.0) : 0.0;
}

/// gymnasium's shaping of an 8-value state, in its order of operations (products rounded
/// before they are added, never fused).
inline double lunar_lander_shaping(const double* s) {
  using fp::round_product;
  const double position = std::sqrt(round_product(s[0] * s[0]) + round_product(s[1] * s[1]));
  const double velocity = std::sqrt(round_product(s[2] * s[2]) + round_product(s[3] * s[3]));
  return ((round_product(-100 * position) - round_product(100 * velocity)) - round_product(100 * std::abs(s[4])) +
          round_product(10 * s[6])) +
         round_product(10 * s[7]);
}
}  // namespace detail

// The compiled part (src/envs/lunar_lander.cpp) exchanges only plain doubles with this
// header: everything that touches Eigen types is inline here, so the library and its
// users may be compiled with different vector widths (Eigen's alignment of an 8-double
// vector depends on -march) without disagreeing about a layout.
class LunarLander {
 public:
  static constexpr int kObservationDim = 8;
  static constexpr int kActionDim = 2;
  static constexpr int kMaxEpisodeSteps = 1000;  // gymnasium's registered max_episode_steps

  // gymnasium's constants (lunar_lander.py).
  static constexpr double kFps = 50.0;
  static constexpr double kScale = 30.0;
  static constexpr double kMainEnginePower = 13.0;
  static constexpr double kSideEnginePower = 0.6;
  static constexpr double kInitialRandom = 1000.0;
  static constexpr double kViewportW = 600.0;
  static constexpr double kViewportH = 400.0;
  static constexpr int kChunks = 11;
  static constexpr double kDefaultGravity = -10.0;
  /// The seed of the generator of a new (never seeded) LunarLander.
  static constexpr std::uint64_t kDefaultSeed = 0;

  using Observation = Eigen::Matrix<double, kObservationDim, 1>;  ///< float32-rounded state
  using Action = Eigen::Matrix<double, kActionDim, 1>;            ///< (main, side), clipped to [−1, 1]
  using Result = StepResult<Observation>;

  /// gravity must lie in (−12, 0), as gymnasium asserts.
  explicit LunarLander(double gravity = kDefaultGravity);
  ~LunarLander();
  LunarLander(LunarLander&&) noexcept;
  LunarLander& operator=(LunarLander&&) noexcept;
  LunarLander(const LunarLander&) = delete;
  LunarLander& operator=(const LunarLander&) = delete;

  /// Starts an episode (gymnasium's reset(seed=seed)) in a new Box2D world. Returns the
  /// observation after reset's internal step([0, 0]).
  Observation reset(std::optional<std::uint64_t> seed = std::nullopt) {
    reset_world(seed.has_value(), seed.value_or(0));
    return observation();
  }

  /// One transition (gymnasium's step plus TimeLimit). Throws on a NaN or infinite action,
  /// leaving everything untouched. Stepping on after termination or past the time limit
  /// is allowed, as in gymnasium (a crashed lander keeps its game-over flag).
  Result step(const Action& action) {
    const Outcome o = step_world(action(0), action(1));
    return Result{observation(), o.reward, o.terminated, o.truncated};
  }

  Action action_low() const { return Action::Constant(-1.0); }
  Action action_high() const { return Action::Constant(1.0); }

  /// Steps since the last reset() (reset's internal step not counted).
  int elapsed_steps() const { return elapsed_steps_; }
  double gravity() const { return gravity_; }
  const Pcg64& rng() const { return rng_; }

  /// The observation of the current state (what the last reset/step returned).
  Observation observation() const {
    Observation o;
    for (int i = 0; i < kObservationDim; ++i) o(i) = fp::round_to_float32(state_[static_cast<std::size_t>(i)]);
    return o;
  }
  /// gymnasium's 8-value `state` before its float32 cast (the reward is computed from it).
  Observation state() const { return Eigen::Map<const Observation>(state_.data()); }
  /// The shaping of the current state (gymnasium's prev_shaping after the last step).
  double current_shaping() const { return prev_shaping_; }
  /// The 12 terrain heights as drawn by the last reset (before the helipad overwrite).
  const std::array<double, kChunks + 1>& terrain_draws() const { return terrain_draws_; }
  /// The 11 terrain vertex heights (smoothed, helipad included) of the last reset.
  const std::array<double, kChunks>& terrain_heights() const { return terrain_heights_; }
  /// The force applied to the lander by the last reset (x, y).
  const std::array<double, 2>& initial_force() const { return initial_force_; }
  /// The dispersion pair drawn by the last step (already divided by 30).
  const std::array<double, 2>& last_dispersion() const { return dispersion_; }
  /// The Box2D bodies now. Requires a reset.
  LunarLanderBodies bodies() const;

  /// Maps a predicted vector onto the valid observations: the contact flags rounded to 0
  /// or 1, the only values they take. The other entries are left alone: gymnasium's
  /// observation-space box is not a bound of real observations (the angle passes ±2π
  /// when the lander spins). NaN entries stay NaN.
  static void project_observation(Eigen::Ref<Observation> obs) {
    for (int i = 6; i < 8; ++i)
      if (!std::isnan(obs(i))) obs(i) = obs(i) >= 0.5 ? 1.0 : 0.0;
  }
  /// The reward of a transition as far as the observations determine it:
  /// shaping(s') − shaping(s) − engine_cost(a), or −100 when s' is off the screen
  /// (terminal_observation). Not in it: the −100 of a crash, the +100 of coming to rest.
  /// On real transitions it is step()'s reward up to the float32 rounding of the
  /// observations (tests/envs/test_lunar_lander.cpp).
  static double transition_reward(const Observation& s, const Action& a, const Observation& s_next) {
    if (terminal_observation(s_next)) return -100.0;
    return (shaping(s_next) - shaping(s)) - engine_cost(a);
  }
  /// True when the observation alone ends the episode: the lander has left the screen
  /// (|x| ≥ 1 in observation units, gymnasium's `abs(state[0]) >= 1.0`).
  static bool terminal_observation(const Observation& obs) { return std::abs(obs(0)) >= 1.0; }

  /// −100·|(s0, s1)| − 100·|(s2, s3)| − 100·|s4| + 10·s6 + 10·s7, in gymnasium's order.
  static double shaping(const Observation& state) { return detail::lunar_lander_shaping(state.data()); }
  /// The fuel cost of an action: 0.3·main power + 0.03·side power (powers as in step()).
  static double engine_cost(const Action& action) {
    double main_power, side_power;
    detail::lunar_lander_engine_powers(action(0), action(1), main_power, side_power);
    return fp::round_product(main_power * 0.30) + fp::round_product(side_power * 0.03);
  }
  /// gymnasium's `heuristic(env, s)` for the continuous lander, computed in float32 as
  /// NumPy 2 does on the float32 observation (NEP 50: a float32 scalar combined with a
  /// Python float stays float32), returned as double.
  static Action heuristic(const Observation& observation) {
    using fp::opaque;
    float s[kObservationDim];
    for (int i = 0; i < kObservationDim; ++i) s[i] = static_cast<float>(observation(i));
    float angle_targ = opaque(s[0] * 0.5f) + opaque(s[2] * 1.0f);
    if (angle_targ > 0.4f) angle_targ = 0.4f;
    if (angle_targ < -0.4f) angle_targ = -0.4f;
    const float hover_targ = opaque(0.55f * std::abs(s[0]));
    float angle_todo = opaque((angle_targ - s[4]) * 0.5f) - opaque(s[5] * 1.0f);
    float hover_todo = opaque((hover_targ - s[1]) * 0.5f) - opaque(s[3] * 0.5f);
    if (s[6] != 0.0f || s[7] != 0.0f) {
      angle_todo = 0.0f;
      hover_todo = -s[3] * 0.5f;
    }
    const float a0 = opaque(hover_todo * 20.0f) - 1.0f;
    const float a1 = -angle_todo * 20.0f;
    return Action(std::min(std::max(static_cast<double>(a0), -1.0), 1.0),
                  std::min(std::max(static_cast<double>(a1), -1.0), 1.0));
  }

  void save(io::BinaryWriter& w) const;
  void load(io::BinaryReader& r);

 private:
  struct World;  // the Box2D world, bodies and contact listener (src/envs/lunar_lander.cpp)
  struct Outcome {
    double reward;
    bool terminated;
    bool truncated;
  };

  void reset_world(bool seeded, std::uint64_t seed);
  Outcome step_world(double a0, double a1);
  void build_world();
  Outcome advance(double a0, double a1, bool first);

  double gravity_;
  std::unique_ptr<World> world_;
  Pcg64 rng_{kDefaultSeed};
  Pcg64 episode_rng_{kDefaultSeed};              // the generator as the last reset found it (after re-seeding)
  std::vector<std::array<double, 2>> actions_;   // the actions since the last reset, as given to step()
  std::array<double, kObservationDim> state_{};  // gymnasium's `state` after the last step
  double prev_shaping_ = 0.0;
  std::array<double, kChunks + 1> terrain_draws_{};
  std::array<double, kChunks> terrain_heights_{};
  std::array<double, 2> initial_force_{};
  std::array<double, 2> dispersion_{};
  int elapsed_steps_ = 0;
  bool has_state_ = false;
};

static_assert(is_environment_v<LunarLander>, "LunarLander must follow the environment contract");
static_assert(!has_known_reward_v<LunarLander>,
              "LunarLander's reward depends on the next state: it offers no static reward(obs, action)");
static_assert(has_transition_reward_v<LunarLander> && has_observation_projection_v<LunarLander> &&
                  has_terminal_observation_v<LunarLander>,
              "LunarLander provides the transition-reward, projection and terminal-observation hooks");

}  // namespace pggpm::envs
