# SPDX-License-Identifier: MIT
"""pggpm from Python: the library's gymnasium-exact environments (registered with
gymnasium on import), its sparse online GP on NumPy arrays, its trained policies and its
experiment (`train`).
The library itself is C++ (include/pggpm/); this package is its binding (docs/python.md).

    import gymnasium, pggpm
    env = gymnasium.make("pggpm/Pendulum-v1")
    gp = pggpm.SparseOnlineGP(state_dim=3, action_dim=1, length_scales=[0.8, 0.8, 3, 3])
    summary = pggpm.train({"algo": "pggpm", "seeds": "0-4"}, out="out/pendulum")
"""

from . import _core, progress
from .envs import LunarLanderContinuousEnv, MountainCarContinuousEnv, PendulumEnv, register
from .gp import SparseOnlineGP, fit_hyperparameters
from .model import TransitionRewardGP
from .policy import FrozenPolicy
from .train import train

__version__ = _core.__version__

register()

__all__ = ["FrozenPolicy", "LunarLanderContinuousEnv", "MountainCarContinuousEnv", "PendulumEnv", "SparseOnlineGP", "TransitionRewardGP",
           "fit_hyperparameters", "train",
           "__version__"]
