# SPDX-License-Identifier: MIT
"""Shared fixtures of the Python package's tests. The C++ side of the cross-checks is
tests/python/python_reference.cpp, built by the test preset's build (build/test) that
tools/test.sh makes before it runs this suite; PGGPM_PYTHON_REFERENCE names another build's program."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cpp_reference():
    path = pathlib.Path(os.environ.get("PGGPM_PYTHON_REFERENCE",
                                       REPO / "build/test/tests/python/pggpm_python_reference"))
    if not path.is_file():
        pytest.fail(f"{path} is missing: build it with `cmake --build --preset test --target "
                    f"pggpm_python_reference` (tools/test.sh does) or set PGGPM_PYTHON_REFERENCE")

    def run(*args):
        result = subprocess.run([str(path), *map(str, args)], capture_output=True, text=True)
        assert result.returncode == 0, result.stderr
    return run


@pytest.fixture(scope="session")
def train_pendulum():
    """The C++ app (built by the test preset, as the reference program), which pggpm.train
    must match row for row."""
    path = pathlib.Path(os.environ.get("PGGPM_TRAIN_PENDULUM",
                                       REPO / "build/test/apps/train_pendulum/train_pendulum"))
    if not path.is_file():
        pytest.fail(f"{path} is missing: build it with `cmake --build --preset test --target train_pendulum` "
                    f"(tools/test.sh does) or set PGGPM_TRAIN_PENDULUM")

    def run(*args):
        result = subprocess.run([str(path), *map(str, args)], capture_output=True, text=True)
        assert result.returncode == 0, result.stderr
        return result
    return run
