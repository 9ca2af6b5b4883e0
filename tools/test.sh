#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Set up a fresh Debian machine, build everything (release preset) and run the whole
# test suite. This is the README's test command and what CI runs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake --preset release
cmake --build --preset release
ctest --preset release
