#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs tools/peer/sb3_ddpg_pendulum.py in its own virtualenv (.venv-peer at the repository
# root, made from tools/peer/requirements-sb3.txt on first use and brought up to date when
# that file changes; several GB).
#   bash tools/peer/run_sb3.sh learn --seeds 0-59 --noise_sigma 0.1 --out out/sb3_ddpg
#   bash tools/peer/run_sb3.sh compare --sb3_csv out/sb3_ddpg_to_threshold.csv --ours_dir /tmp/ddpg_sb3_settings
#   bash tools/peer/run_sb3.sh record    # re-records data/reference/sb3_ddpg_update.csv
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
venv="$root/.venv-peer"
requirements="$root/tools/peer/requirements-sb3.txt"
[[ -x "$venv/bin/python" ]] || python3 -m venv "$venv"
if ! cmp -s "$requirements" "$venv/requirements-sb3.txt"; then
  "$venv/bin/pip" install --quiet -r "$requirements"
  cp "$requirements" "$venv/requirements-sb3.txt"
fi
cd "$root"
# The pggpm Python package too (learn --env pggpm/Pendulum-v1), built in its own tree.
"$venv/bin/pip" install --quiet --disable-pip-version-check -C build-dir=build/python-peer "$root"
exec "$venv/bin/python" tools/peer/sb3_ddpg_pendulum.py "$@"
