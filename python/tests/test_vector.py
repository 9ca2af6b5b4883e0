# SPDX-License-Identifier: MIT
"""The vectorised environments: N environments in one C++ call equal N single ones
(seeds s + i, gymnasium's NEXT_STEP autoreset), whatever the number of threads."""

import gymnasium
import numpy as np
import pytest

import pggpm
from pggpm.vector import LunarLanderVectorEnv, MountainCarVectorEnv, PendulumVectorEnv

CASES = [("pggpm/Pendulum-v1", PendulumVectorEnv, 250), ("pggpm/MountainCarContinuous-v0", MountainCarVectorEnv, 1100)]
if pggpm._core.has_box2d:
    CASES.append(("pggpm/LunarLanderContinuous-v3", LunarLanderVectorEnv, 300))


def single_rollout(env_id, seed, actions):
    env = gymnasium.make(env_id).unwrapped
    obs, _ = env.reset(seed=seed)
    out, done = [], False
    for a in actions:  # NEXT_STEP autoreset by hand
        if done:
            obs, _ = env.reset()
            out.append((obs, 0.0, False, False))
            done = False
            continue
        obs, r, te, tr, _ = env.step(a)
        out.append((obs, r, te, tr))
        done = te or tr
    return out


@pytest.mark.parametrize("env_id,cls,steps", CASES)
@pytest.mark.parametrize("threads", [1, 2])
def test_vector_env_equals_single_envs(env_id, cls, steps, threads):
    n = 5
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1.5, 1.5, size=(steps, n, cls(1).single_action_space.shape[0]))
    vec = cls(n, threads=threads)
    obs, _ = vec.reset(seed=40)
    assert obs.shape == (n, vec.single_observation_space.shape[0]) and obs.dtype == np.float32
    got = [vec.step(actions[t]) for t in range(steps)]
    for i in range(n):
        want = single_rollout(env_id, 40 + i, actions[:, i])
        for t in range(steps):
            np.testing.assert_array_equal(got[t][0][i], want[t][0])
            assert (got[t][1][i], got[t][2][i], got[t][3][i]) == want[t][1:]
    assert any(got[t][3].any() or got[t][2].any() for t in range(steps))  # an episode ended in the window


def test_make_vec_uses_the_vector_entry_point():
    vec = gymnasium.make_vec("pggpm/Pendulum-v1", num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(vec.unwrapped, PendulumVectorEnv) and vec.num_envs == 3
    obs, _ = vec.reset(seed=0)
    np.testing.assert_array_equal(obs[1], gymnasium.make("Pendulum-v1").reset(seed=1)[0])
