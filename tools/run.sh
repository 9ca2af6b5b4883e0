#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Set up a fresh Debian machine (Debian packages + the plotting virtualenv), build the
# release preset and run the main job: the paper's comparison, PGGPM against DDPG on
# Pendulum-v1 over several seeds. Leaves episodes.csv, config.json, summary.json and the
# learning-curve plot (PNG + SVG) in out/pendulum/, and prints the summary table.
# Extra arguments go to train_pendulum (see `train_pendulum --help`).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh --python
cmake --preset release
cmake --build --preset release --target train_pendulum
build/release/apps/train_pendulum/train_pendulum "$@"
