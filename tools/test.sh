#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Set up a fresh Debian machine, build everything (release preset) and run the whole
# test suite: the C++ suite (ctest), then the Python package built into .venv and its
# pytest suite (python/tests; its C++ cross-checks use this release build). This is the
# README's test command and what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh --python
cmake --preset release
cmake --build --preset release
ctest --preset release
.venv/bin/pip install --quiet --disable-pip-version-check --no-build-isolation .
PGGPM_PYTHON_REFERENCE="$PWD/build/release/tests/python/pggpm_python_reference" \
  .venv/bin/python -m pytest -q -p no:cacheprovider python/tests
