# SPDX-License-Identifier: MIT
"""pggpm's C++ environments as `gymnasium.Env` classes, registered on import of `pggpm`
as ``pggpm/Pendulum-v1``, ``pggpm/MountainCarContinuous-v0`` and
``pggpm/LunarLanderContinuous-v3``.

They are the library's gymnasium-exact ports (include/pggpm/envs/): under float64 actions
``pggpm/Pendulum-v1`` gives gymnasium's ``Pendulum-v1`` observations and rewards bit for
bit (python/tests/test_envs.py checks seeds 0-99). Observations are float32 arrays, as
gymnasium's. Differences from gymnasium's classes:

* the episode's time limit is inside the environment too (``truncated`` at 200 / 1000
  steps even without gymnasium's TimeLimit wrapper, which ``gymnasium.make`` still adds);
* a non-finite action raises ValueError instead of poisoning the state;
* a float32 action is used as its exact float64 value (gymnasium's Pendulum computes the
  torque term in float32 then: states differ by a few 1e-9, data/reference/README.md);
* nothing renders (``render_mode`` must be None).
"""

from __future__ import annotations

import math

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _arrays, _core


class _CoreEnv(gymnasium.Env):
    """What every pggpm environment shares: the step through the C++ core."""

    metadata = {"render_modes": [], "render_fps": 50}

    def __init__(self, core, render_mode):
        if render_mode is not None:
            raise ValueError(f"pggpm environments do not render: render_mode must be None, got {render_mode!r}")
        self.render_mode = None
        self._core = core
        self._step = core.step

    def step(self, action):
        observation, reward, terminated, truncated = self._step(action)
        return observation, reward, terminated, truncated, {}

    def save_state(self) -> bytes:
        """The environment's whole state (its generator included) as a pggpm record."""
        return self._core.save()

    def load_state(self, record: bytes) -> None:
        """Restores save_state()'s record exactly."""
        self._core.load(bytes(record))


class PendulumEnv(_CoreEnv):
    """gymnasium 1.4.0 ``Pendulum-v1`` (include/pggpm/envs/pendulum.hpp)."""

    def __init__(self, render_mode=None, g: float = 10.0):
        super().__init__(_core.Pendulum(_arrays.finite_float(g, "g")), render_mode)
        high = np.array([1.0, 1.0, 8.0], dtype=np.float32)
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)
        self.action_space = spaces.Box(-2.0, 2.0, shape=(1,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        seed = _arrays.seed(seed)
        super().reset(seed=seed)
        x_init = y_init = None
        if options:
            unknown = set(options) - {"x_init", "y_init"}
            if unknown:
                raise ValueError(f"unknown reset option(s) {sorted(unknown)}: Pendulum-v1 takes x_init and y_init")
            x_init = None if options.get("x_init") is None else float(options["x_init"])
            y_init = None if options.get("y_init") is None else float(options["y_init"])
        return self._core.reset(seed, x_init, y_init), {}


class MountainCarContinuousEnv(_CoreEnv):
    """gymnasium 1.4.0 ``MountainCarContinuous-v0`` (include/pggpm/envs/mountain_car.hpp),
    bit for bit for float32 and float64 action arrays alike (gymnasium's arithmetic differs
    between the two; a list is read as float64)."""

    def __init__(self, render_mode=None):
        super().__init__(_core.MountainCarContinuous(), render_mode)
        self.observation_space = spaces.Box(np.array([-1.2, -0.07], dtype=np.float32),
                                            np.array([0.6, 0.07], dtype=np.float32), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        seed = _arrays.seed(seed)
        super().reset(seed=seed)
        low = high = None
        if options:
            unknown = set(options) - {"low", "high"}
            if unknown:
                raise ValueError(f"unknown reset option(s) {sorted(unknown)}: MountainCarContinuous-v0 takes low "
                                 "and high")
            low = None if options.get("low") is None else float(options["low"])
            high = None if options.get("high") is None else float(options["high"])
        return self._core.reset(seed, low, high), {}


class LunarLanderContinuousEnv(_CoreEnv):
    """gymnasium 1.4.0 ``LunarLanderContinuous-v3`` on Box2D 2.4 (include/pggpm/envs/lunar_lander.hpp)."""

    metadata = {"render_modes": [], "render_fps": 50}

    def __init__(self, render_mode=None, gravity: float = -10.0):
        if not _core.has_box2d:
            raise RuntimeError("this pggpm build has no Box2D environments (built without Box2D 2.4)")
        super().__init__(_core.LunarLander(_arrays.finite_float(gravity, "gravity")), render_mode)
        low = np.array([-2.5, -2.5, -10.0, -10.0, -2 * math.pi, -10.0, 0.0, 0.0], dtype=np.float32)
        high = np.array([2.5, 2.5, 10.0, 10.0, 2 * math.pi, 10.0, 1.0, 1.0], dtype=np.float32)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        seed = _arrays.seed(seed)
        super().reset(seed=seed)
        if options:
            raise ValueError(f"LunarLanderContinuous-v3 takes no reset options, got {sorted(options)}")
        return self._core.reset(seed), {}


def register() -> None:
    """Registers the environments with gymnasium (done on `import pggpm`)."""
    specs = [("pggpm/Pendulum-v1", "PendulumEnv", "PendulumVectorEnv", 200),
             ("pggpm/MountainCarContinuous-v0", "MountainCarContinuousEnv", "MountainCarVectorEnv", 999)]
    if _core.has_box2d:
        specs.append(("pggpm/LunarLanderContinuous-v3", "LunarLanderContinuousEnv", "LunarLanderVectorEnv", 1000))
    for env_id, cls, vector_cls, steps in specs:
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(id=env_id, entry_point=f"pggpm.envs:{cls}",
                           vector_entry_point=f"pggpm.vector:{vector_cls}", max_episode_steps=steps)
