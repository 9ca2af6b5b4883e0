# SPDX-License-Identifier: MIT
"""Shared fixtures of the Python package's tests. The C++ side of the cross-checks is
tests/python/python_reference.cpp, built by the test preset's build (build/test) that
tools/test.sh makes before it runs this suite; PGGPM_PYTHON_REFERENCE names another build's program."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def program(variable: str, default: str, target: str):
    """A runner of the test build's program `default` (or the one $`variable` names) that
    fails the test when the program is missing or exits non-zero."""
    path = pathlib.Path(os.environ.get(variable, REPO / default))
    if not path.is_file():
        pytest.fail(f"{path} is missing: build it with `cmake --build --preset test --target {target}` "
                    f"(tools/test.sh does) or set {variable}")

    def run(*args):
        result = subprocess.run([str(path), *map(str, args)], capture_output=True, text=True)
        assert result.returncode == 0, result.stderr
        return result
    return run


@pytest.fixture(scope="session")
def cpp_reference():
    return program("PGGPM_PYTHON_REFERENCE", "build/test/tests/python/pggpm_python_reference",
                   "pggpm_python_reference")


@pytest.fixture(scope="session")
def train_pendulum():
    """The C++ app, which pggpm.train must match row for row."""
    return program("PGGPM_TRAIN_PENDULUM", "build/test/apps/train_pendulum/train_pendulum", "train_pendulum")
