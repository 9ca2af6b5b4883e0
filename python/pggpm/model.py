# SPDX-License-Identifier: MIT
"""The transition-and-reward model of Algorithm 2 on NumPy arrays: `TransitionRewardGP`
(include/pggpm/gp/transition_reward_gp.hpp, docs/spec.md §4.8), a transition GP for s'
(or Δs = s' − s) and a reward GP, both on x = [s; a]. Its records are the C++ model's."""

from __future__ import annotations

import numpy as np

from . import _arrays, _core
from .gp import core_config

_SCALINGS = ("none", "bounds", "statistics")


def _bounds(value, name, size):
    if value is None:
        return []
    return [float(v) for v in _arrays.vector(value, name, size)]


class TransitionRewardGP:
    """``transition`` and ``reward`` are dicts of SparseOnlineGP keyword arguments (the
    paper's defaults: length-scale 7, budget 1000 and length-scale 4, budget 800);
    ``target`` is "delta" (Δs, prior mean 0: "no change" far from the data) or
    "next_state" (the paper); scalings "none", "bounds" (with the *_low/*_high bounds)
    or "statistics" (frozen at the first fit)."""

    def __init__(self, state_dim: int, action_dim: int, *, transition: dict | None = None,
                 reward: dict | None = None, target: str = "delta", input_scaling: str = "none",
                 input_low=None, input_high=None, target_scaling: str = "none", target_low=None, target_high=None,
                 reward_low: float = -1.0, reward_high: float = 1.0):
        state_dim = _arrays.positive_int(state_dim, "state_dim", 1, 100000)
        action_dim = _arrays.positive_int(action_dim, "action_dim", 1, 100000)
        d = state_dim + action_dim
        transition = {"length_scales": 7.0, "budget": 1000, **(transition or {})}
        reward = {"length_scales": 4.0, "budget": 800, **(reward or {})}
        for name, value in (("input_scaling", input_scaling), ("target_scaling", target_scaling)):
            if value not in _SCALINGS:
                raise ValueError(f"{name} must be one of {'|'.join(_SCALINGS)}, got {value!r}")
        if input_scaling == "bounds" and (input_low is None or input_high is None):
            raise ValueError("input_scaling 'bounds' needs input_low and input_high")
        if target_scaling == "bounds" and (target_low is None or target_high is None):
            raise ValueError("target_scaling 'bounds' needs target_low and target_high")
        self._model = _core.TransitionRewardGP(
            core_config(d, **transition), core_config(d, **reward), target, input_scaling,
            _bounds(input_low, "input_low", d), _bounds(input_high, "input_high", d), target_scaling,
            _bounds(target_low, "target_low", state_dim), _bounds(target_high, "target_high", state_dim),
            _arrays.finite_float(reward_low, "reward_low"), _arrays.finite_float(reward_high, "reward_high"),
            state_dim, action_dim)

    state_dim = property(lambda self: self._model.state_dim)
    action_dim = property(lambda self: self._model.action_dim)
    transition_size = property(lambda self: self._model.transition_size, doc="transition GP basis points")
    reward_size = property(lambda self: self._model.reward_size, doc="reward GP basis points")

    def fit(self, states, actions, rewards, next_states) -> None:
        """Adds the transitions (rows) in order; freezes "statistics" scalings on this batch first."""
        S = _arrays.batch(states, "states", self.state_dim)
        A = _arrays.batch(actions, "actions", self.action_dim)
        N = _arrays.batch(next_states, "next_states", self.state_dim)
        R = _arrays.vector(rewards, "rewards", S.shape[0])
        if not (S.shape[0] == A.shape[0] == N.shape[0]):
            raise ValueError(f"states, actions and next_states differ in rows ({S.shape[0]}, {A.shape[0]}, "
                             f"{N.shape[0]})")
        if self._model.fit(S, A, R, N):
            raise RuntimeError("TransitionRewardGP: an automatic refactorisation failed; reset() or load() the model")

    def predict(self, states, actions):
        """Next-state mean and latent variance (n, S) each, reward mean and latent variance (n,) each."""
        S = _arrays.batch(states, "states", self.state_dim)
        A = _arrays.batch(actions, "actions", self.action_dim)
        if S.shape[0] != A.shape[0]:
            raise ValueError(f"{S.shape[0]} states but {A.shape[0]} actions")
        return self._model.predict(S, A)

    def reset(self) -> None:
        self._model.reset()

    def save(self) -> bytes:
        """The learned state as the C++ model's record."""
        return self._model.save()

    def load(self, record) -> None:
        """Restores a record of a model with the same target and scaling choices."""
        if not isinstance(record, (bytes, bytearray, memoryview)):
            raise TypeError(f"record must be bytes, got {type(record).__name__}")
        self._model.load(bytes(record))
