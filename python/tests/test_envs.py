# SPDX-License-Identifier: MIT
"""The gymnasium environments: gymnasium's env checker, exactness against gymnasium's own
Pendulum-v1, the episode's end, and state records."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pggpm

ENV_IDS = ["pggpm/Pendulum-v1", "pggpm/MountainCarContinuous-v0"] + (["pggpm/LunarLanderContinuous-v3"] if pggpm._core.has_box2d else [])


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_passes(env_id):
    env = gymnasium.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    check_env(env, skip_render_check=True)


def test_pendulum_equals_gymnasium_bit_for_bit_on_seeds_0_to_99():
    ours, reference = gymnasium.make("pggpm/Pendulum-v1"), gymnasium.make("Pendulum-v1")
    rng = np.random.default_rng(1234)
    for seed in range(100):
        o1, _ = ours.reset(seed=seed)
        o2, _ = reference.reset(seed=seed)
        assert o1.dtype == o2.dtype == np.float32
        np.testing.assert_array_equal(o1, o2)
        for _ in range(200):
            action = rng.uniform(-3.0, 3.0, size=1)  # float64, a third of them out of bounds
            r1, r2 = ours.step(action), reference.step(action)
            np.testing.assert_array_equal(r1[0], r2[0])
            assert r1[1] == r2[1] and r1[2] == r2[2] and r1[3] == r2[3]
        assert r1[3] and r2[3]  # both truncated at 200


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_mountain_car_equals_gymnasium_bit_for_bit_on_seeds_0_to_99(dtype):
    ours, reference = gymnasium.make("pggpm/MountainCarContinuous-v0"), gymnasium.make("MountainCarContinuous-v0")
    rng = np.random.default_rng(99)
    ends = 0
    for seed in range(100):
        o1, _ = ours.reset(seed=seed)
        o2, _ = reference.reset(seed=seed)
        np.testing.assert_array_equal(o1, o2)
        # pumping energy with noise (it reaches the goal on some seeds), a fifth beyond the bounds
        for t in range(999):
            push = np.sign(o2[1]) if o2[1] != 0 else 1.0
            action = np.array([push * rng.uniform(0.5, 1.25) + rng.normal(0, 0.3)], dtype=dtype)
            r1, r2 = ours.step(action), reference.step(action)
            np.testing.assert_array_equal(r1[0], r2[0])
            assert r1[1] == r2[1] and r1[2] == r2[2] and r1[3] == r2[3]
            o2 = r2[0]
            if r2[2] or r2[3]:
                ends += r2[2]
                break
    assert ends > 10  # termination at the goal is covered, not only truncation


def test_pendulum_unseeded_resets_continue_the_stream_like_gymnasium():
    ours, reference = gymnasium.make("pggpm/Pendulum-v1"), gymnasium.make("Pendulum-v1")
    ours.reset(seed=7)
    reference.reset(seed=7)
    for _ in range(5):
        np.testing.assert_array_equal(ours.reset()[0], reference.reset()[0])


def test_pendulum_reset_options_match_gymnasium():
    ours, reference = gymnasium.make("pggpm/Pendulum-v1"), gymnasium.make("Pendulum-v1")
    options = {"x_init": 0.5, "y_init": 0.25}
    np.testing.assert_array_equal(ours.reset(seed=3, options=options)[0], reference.reset(seed=3, options=options)[0])


def test_float32_and_list_actions_are_accepted():
    env = gymnasium.make("pggpm/Pendulum-v1").unwrapped
    env.reset(seed=0)
    a = env.step(np.array([0.5], dtype=np.float32))[0]
    env.reset(seed=0)
    b = env.step([0.5])[0]
    np.testing.assert_array_equal(a, b)


def test_state_records_restore_the_episode():
    env = gymnasium.make("pggpm/Pendulum-v1").unwrapped
    env.reset(seed=11)
    env.step(np.array([1.0]))
    record = env.save_state()
    after = [env.step(np.array([-0.5]))[0] for _ in range(3)]
    env.load_state(record)
    np.testing.assert_array_equal(np.stack(after), np.stack([env.step(np.array([-0.5]))[0] for _ in range(3)]))


@pytest.mark.skipif(not pggpm._core.has_box2d, reason="built without Box2D")
def test_lunar_lander_terminates_when_it_comes_down_unpowered():
    env = gymnasium.make("pggpm/LunarLanderContinuous-v3").unwrapped
    env.reset(seed=0)
    for step in range(1, 1001):  # no thrust: it falls and lands or crashes
        _, _, terminated, truncated, _ = env.step(np.zeros(2))
        if terminated or truncated:
            break
    assert terminated and step < 1000
