# SPDX-License-Identifier: MIT
"""Bad input from Python raises TypeError or ValueError with a message that names the
problem, never crashes, and leaves the object usable. One row per case."""

import os
import tempfile

import gymnasium
import numpy as np
import pytest

import pggpm
from pggpm.vector import PendulumVectorEnv


def pendulum():
    env = gymnasium.make("pggpm/Pendulum-v1").unwrapped
    env.reset(seed=0)
    return env


def gp():
    return pggpm.SparseOnlineGP(3, 1, 3, length_scales=1.0, budget=20)


def train(config, **options):
    """pggpm.train into a fresh directory (refused before anything is written)."""
    out = options.pop("out", os.path.join(tempfile.mkdtemp(), "out"))
    return pggpm.train(config, out=out, progress=False, **options)


def finished():
    """A directory holding a finished run (one DDPG episode)."""
    out = os.path.join(tempfile.mkdtemp(), "run")
    pggpm.train({"algo": "ddpg", "seeds": "0", "episodes": 1}, out=out, progress=False)
    return out


def occupied():
    """A directory holding a file that is not a run's."""
    out = tempfile.mkdtemp()
    with open(os.path.join(out, "notes.txt"), "w") as f:
        f.write("mine")
    return out


# (name, call, exception, message pattern)
CASES = [
    ("action with NaN", lambda: pendulum().step(np.array([np.nan])), ValueError, "finite"),
    ("action with infinity", lambda: pendulum().step(np.array([np.inf], dtype=np.float32)), ValueError, "finite"),
    ("action of the wrong size", lambda: pendulum().step(np.zeros(2)), ValueError, r"shape \(1,\)"),
    ("action of strings", lambda: pendulum().step(["left"]), TypeError, "real numbers"),
    ("action None", lambda: pendulum().step(None), TypeError, "real numbers"),
    ("complex action", lambda: pendulum().step(np.array([1j])), TypeError, "real numbers"),
    ("negative seed", lambda: pendulum().reset(seed=-1), ValueError, r"\[0, 2\*\*64\)"),
    ("seed of 2**64", lambda: pendulum().reset(seed=2**64), ValueError, r"\[0, 2\*\*64\)"),
    ("float seed", lambda: pendulum().reset(seed=1.5), TypeError, "integer"),
    ("unknown reset option", lambda: pendulum().reset(options={"theta": 1}), ValueError, "unknown reset option"),
    ("NaN reset option", lambda: pendulum().reset(options={"x_init": float("nan")}), ValueError, "x_init"),
    ("render mode", lambda: gymnasium.make("pggpm/Pendulum-v1", render_mode="human"), ValueError, "render"),
    ("vector actions of the wrong shape", lambda: PendulumVectorEnv(4).step(np.zeros((3, 1))), ValueError,
     r"shape \(4, 1\)"),
    ("vector action with NaN", lambda: PendulumVectorEnv(2).step(np.array([[0.0], [np.nan]])), ValueError,
     "action 1"),
    ("vector of zero environments", lambda: PendulumVectorEnv(0), ValueError, "num_envs"),
    ("GP input of the wrong size", lambda: gp().add(np.zeros(3), np.zeros(3)), ValueError, r"x must have shape \(4,\)"),
    ("GP target with NaN", lambda: gp().add(np.zeros(4), [0, np.nan, 0]), ValueError, "non-finite"),
    ("GP target too large", lambda: gp().add(np.zeros(4), [0, 1e200, 0]), ValueError, "target"),
    ("GP batch rows differ", lambda: gp().add_batch(np.zeros((5, 4)), np.zeros((4, 3))), ValueError, "rows"),
    ("GP predict of a 3-D array", lambda: gp().predict(np.zeros((2, 2, 4))), ValueError, r"shape \(n, 4\)"),
    ("GP string input", lambda: gp().predict("abc"), TypeError, "real numbers"),
    ("GP budget 0", lambda: pggpm.SparseOnlineGP(3, 1, budget=0), ValueError, "budget"),
    ("GP budget that cannot fit", lambda: pggpm.SparseOnlineGP(3, 1, budget=10**9), ValueError, "budget"),
    ("GP negative length-scale", lambda: pggpm.SparseOnlineGP(3, 1, length_scales=[-1.0]), ValueError,
     "length_scales"),
    ("GP length-scales of the wrong count", lambda: pggpm.SparseOnlineGP(3, 1, length_scales=[1.0, 2.0]),
     ValueError, "1 or 4 entries"),
    ("GP NaN noise", lambda: pggpm.SparseOnlineGP(3, 1, noise_variance=float("nan")), ValueError, "noise_variance"),
    ("GP unknown mode", lambda: pggpm.SparseOnlineGP(3, 1, mode="fast"), ValueError, "robust|paper"),
    ("GP record that is not one", lambda: pggpm.SparseOnlineGP.load(b"not a record at all, clearly"), ValueError,
     "GP model"),
    ("GP record truncated", lambda: pggpm.SparseOnlineGP.load(gp().save()[:-9]), ValueError, "GP model"),
    ("GP record of a policy's type", lambda: pggpm.FrozenPolicy.load(gp().save()), ValueError, "not a policy"),
    ("hyper-parameters of one point", lambda: pggpm.fit_hyperparameters(np.zeros((1, 4)), np.zeros((1, 3))),
     ValueError, "at least 2"),
    ("train: unknown key", lambda: train({"horizn": 3}), ValueError, "unknown key 'horizn'"),
    ("train: fraction for an integer", lambda: train({"episodes": 2.5}), ValueError, "'episodes': expected an integer"),
    ("train: string for a number", lambda: train({"gamma": "high"}), ValueError, "'gamma': expected a number"),
    ("train: NaN", lambda: train({"gamma": float("nan")}), ValueError, "'gamma': NaN"),
    ("train: unknown environment", lambda: train({"env": "cartpole"}), ValueError, "unknown environment 'cartpole'"),
    ("train: unknown enum name", lambda: train({"exploration.noise": "pink"}), ValueError, "gaussian|ou"),
    ("train: a value out of range", lambda: train({"gamma": 2.0}), ValueError, "gamma"),
    ("train: config not a dict", lambda: train([("episodes", 2)]), TypeError, "dict"),
    ("train: a key not a string", lambda: train({1: 2}), TypeError, "strings"),
    ("train: negative jobs", lambda: train({}, jobs=-1), ValueError, "jobs"),
    ("train: progress not callable", lambda: pggpm.train({}, out=tempfile.mkdtemp(), progress=3), TypeError,
     "progress"),
    ("train: an occupied directory", lambda: train({"episodes": 1}, out=occupied()), ValueError, "is not empty"),
    ("train: resume with another configuration",
     lambda: train({"algo": "ddpg", "seeds": "0", "episodes": 2}, out=finished(), resume=True), ValueError,
     "different configuration"),
    ("train: resume and overwrite", lambda: train({}, resume=True, overwrite=True), ValueError, "exclude"),
]

@pytest.mark.parametrize("name,call,exception,pattern", CASES, ids=[c[0] for c in CASES])
def test_bad_input_is_refused_with_a_message(name, call, exception, pattern):
    with pytest.raises(exception, match=pattern):
        call()


def test_refused_calls_leave_the_objects_usable():
    env = pendulum()
    before = env.save_state()
    with pytest.raises(ValueError):
        env.step(np.array([np.nan]))
    assert env.save_state() == before
    model = gp()
    model.add(np.ones(4), np.ones(3))
    record = model.save()
    with pytest.raises(ValueError):
        model.add_batch(np.ones((3, 4)), np.array([[0, 0, 0], [0, np.inf, 0], [0, 0, 0]]))
    assert model.save() == record  # a refused batch adds nothing


def test_policy_observation_of_the_wrong_size(cpp_reference, tmp_path):
    cpp_reference("policy-make", 1, tmp_path / "p.pggpm")
    policy = pggpm.FrozenPolicy.load(tmp_path / "p.pggpm")
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        policy.act(np.zeros(4, dtype=np.float32))
    with pytest.raises(ValueError, match="non-finite"):
        policy.act(np.array([0, np.nan, 0]))
