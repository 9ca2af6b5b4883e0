# SPDX-License-Identifier: MIT
"""`pggpm.train`: the library's experiment (include/pggpm/experiment/run.hpp), configured
by a dict whose keys are those of train_pendulum's JSON config and config.json
(include/pggpm/experiment/settings.hpp; `train_pendulum --help` lists them), writing the
same run directory: config.json, runs/*.csv, checkpoints/, policies/*.pggpm, episodes.csv
and summary.json, whose contents it returns.

    summary = pggpm.train({"env": "pendulum", "algo": "pggpm", "seeds": "0-4"}, out="out/p")

Keys left out take the environment's defaults (those of `train_pendulum --env <env>`).
A key that is unknown, or a value of the wrong type or out of range, raises ValueError
naming it, before anything is written. Ctrl-C stops every run after its episode and
checkpoints it (KeyboardInterrupt); `resume=True` continues from there."""

from __future__ import annotations

import json
import math
import os

from . import _arrays, _core
from .progress import Display


def _json_value(key: str, value):
    """`value` as JSON holds it: infinities as "inf"/"-inf" (what config.json writes),
    NumPy scalars and arrays as Python numbers and lists; NaN refused."""
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        value = value.tolist()  # NumPy scalars and arrays
    if isinstance(value, (list, tuple)):
        return [_json_value(key, v) for v in value]
    if isinstance(value, float):
        if math.isnan(value):
            raise ValueError(f"config key '{key}': NaN is not a value")
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
    return value


def config_text(config) -> str:
    """The JSON text of a config dict (the text config.json and `--config` files hold)."""
    if config is None:
        config = {}
    if not isinstance(config, dict):
        raise TypeError(f"config must be a dict of config.json's keys, got {type(config).__name__}")
    for key in config:
        if not isinstance(key, str):
            raise TypeError(f"config keys must be strings, got {key!r}")
    try:
        return json.dumps({k: _json_value(k, v) for k, v in config.items()})
    except TypeError as error:
        raise TypeError(f"config: {error}") from None


def train(config=None, *, out, jobs: int = 0, checkpoint_every: int = 0, resume: bool = False,
          overwrite: bool = False, progress=True) -> dict:
    """Runs the experiment `config` describes into the directory `out` and returns its
    summary (summary.json's contents, plus "failed": the runs that failed, each with its
    cause, while the others finished). `jobs`: runs in parallel (0: one per core);
    `checkpoint_every`: a checkpoint every N episodes (0: only when interrupted);
    `resume`: continue the run in `out` (the same configuration) from its checkpoints;
    `overwrite`: remove a previous run's outputs in `out` first. `progress`: True draws
    the progress (progress.Display), False draws nothing, or a callable (text, final)."""
    text = config_text(config)
    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out must be a path, got {type(out).__name__}")
    jobs = _arrays.positive_int(jobs, "jobs", low=0)
    checkpoint_every = _arrays.positive_int(checkpoint_every, "checkpoint_every", low=0)
    for name, value in (("resume", resume), ("overwrite", overwrite)):
        if not isinstance(value, bool):
            raise TypeError(f"{name} must be True or False, got {type(value).__name__}")
    display = None
    if progress is True:
        display = Display()
    elif progress is not False and progress is not None:
        if not callable(progress):
            raise TypeError(f"progress must be True, False or a callable (text, final), got {type(progress).__name__}")
        display = progress
    try:
        return _core.train(text, os.fspath(out), jobs, checkpoint_every, resume, overwrite, display)
    finally:
        if isinstance(display, Display):
            display.close()
