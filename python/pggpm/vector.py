# SPDX-License-Identifier: MIT
"""N pggpm environments stepped in C++ in one call (`gymnasium.vector.VectorEnv`),
optionally on threads: ``gymnasium.make_vec("pggpm/Pendulum-v1", num_envs=256,
vectorization_mode="vector_entry_point", threads=2)`` or the classes below directly.

Autoreset follows gymnasium's default (NEXT_STEP): the step after an environment's
episode ended resets it, returns its first observation with reward 0 and neither flag,
and ignores that environment's action. ``reset(seed=s)`` seeds environment i with s + i.
Each environment is stepped by one thread, so the results do not depend on ``threads``.
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _arrays, _core
from .envs import LunarLanderContinuousEnv, MountainCarContinuousEnv, PendulumEnv


class _CoreVectorEnv(VectorEnv):
    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, single_env, core_class, num_envs, threads, max_episode_steps, render_mode):
        if render_mode is not None:
            raise ValueError(f"pggpm environments do not render: render_mode must be None, got {render_mode!r}")
        num_envs = _arrays.positive_int(num_envs, "num_envs", 1, 1_000_000)
        threads = _arrays.positive_int(threads, "threads", 1, 256)
        limit = single_env._core.max_episode_steps
        if max_episode_steps is not None and max_episode_steps != limit:
            raise ValueError(f"max_episode_steps is fixed at {limit} for this environment, got {max_episode_steps}")
        self.num_envs = num_envs
        self.render_mode = None
        self.single_observation_space = single_env.observation_space
        self.single_action_space = single_env.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._core = core_class(num_envs, threads)
        self._action_width = self.single_action_space.shape[0]

    @property
    def threads(self) -> int:
        return self._core.threads

    def reset(self, *, seed=None, options=None):
        if isinstance(seed, (list, tuple)):
            raise TypeError("seed must be one integer (environment i gets seed + i) or None")
        seed = _arrays.seed(seed)
        if seed is not None and seed + self.num_envs > 2**64:
            raise ValueError(f"seed + num_envs must not pass 2**64 (got seed {seed})")
        if options:
            raise ValueError(f"pggpm vector environments take no reset options, got {sorted(options)}")
        super().reset(seed=seed)
        return self._core.reset(seed), {}

    def step(self, actions):
        if not (type(actions) is np.ndarray and actions.dtype == np.float64 and actions.flags.c_contiguous):
            actions = _arrays.batch(actions, "actions", self._action_width, finite=False)
        observations, rewards, terminated, truncated = self._core.step(actions)
        return observations, rewards, terminated, truncated, {}


class PendulumVectorEnv(_CoreVectorEnv):
    def __init__(self, num_envs: int = 1, threads: int = 1, max_episode_steps=None, render_mode=None, g: float = 10.0):
        if g != 10.0:
            raise ValueError("the vectorised Pendulum has gymnasium's default g = 10")
        super().__init__(PendulumEnv(), _core.PendulumVector, num_envs, threads, max_episode_steps, render_mode)


class MountainCarVectorEnv(_CoreVectorEnv):
    """The actions are read as float64 (gymnasium's arithmetic for float64 action arrays)."""

    def __init__(self, num_envs: int = 1, threads: int = 1, max_episode_steps=None, render_mode=None):
        super().__init__(MountainCarContinuousEnv(), _core.MountainCarVector, num_envs, threads, max_episode_steps,
                         render_mode)


class LunarLanderVectorEnv(_CoreVectorEnv):
    def __init__(self, num_envs: int = 1, threads: int = 1, max_episode_steps=None, render_mode=None):
        super().__init__(LunarLanderContinuousEnv(), _core.LunarLanderVector, num_envs, threads, max_episode_steps,
                         render_mode)
