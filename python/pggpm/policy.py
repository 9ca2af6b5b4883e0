# SPDX-License-Identifier: MIT
"""A trained policy: `FrozenPolicy.load(path)` reads the ``policies/<algo>-seed<N>.pggpm``
records that train_pendulum writes (include/pggpm/nn/frozen_policy.hpp), and ``act``
maps float32 observations to actions in the environment's units."""

from __future__ import annotations

import os

import numpy as np

from . import _arrays, _core

_MAX_RECORD_BYTES = 1 << 30


class FrozenPolicy:
    def __init__(self, core):
        self._policy = core

    @classmethod
    def load(cls, record) -> "FrozenPolicy":
        """From a "POLI" record (bytes) or the path of a file holding one."""
        if isinstance(record, (str, os.PathLike)):
            with open(record, "rb") as f:
                record = f.read(_MAX_RECORD_BYTES + 1)
            if len(record) > _MAX_RECORD_BYTES:
                raise ValueError(f"policy file is larger than {_MAX_RECORD_BYTES} bytes")
        if not isinstance(record, (bytes, bytearray, memoryview)):
            raise TypeError(f"record must be bytes or a path, got {type(record).__name__}")
        return cls(_core.FrozenPolicy.from_record(bytes(record)))

    observation_dim = property(lambda self: self._policy.observation_dim)
    action_dim = property(lambda self: self._policy.action_dim)

    def act(self, observations) -> np.ndarray:
        """π(observation): (observation_dim,) → (action_dim,), or a batch (n, observation_dim) → (n, action_dim)."""
        array = _arrays.real_array(observations, "observations", np.float32)
        if array.ndim == 1:
            array = _arrays.vector(array, "observation", self.observation_dim, np.float32)
        else:
            array = _arrays.batch(array, "observations", self.observation_dim, np.float32)
        return self._policy.act(array)
