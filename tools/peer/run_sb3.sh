#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs tools/peer/sb3_ddpg_pendulum.py in its own virtualenv (.venv-peer at the repository
# root, made from tools/peer/requirements-sb3.txt on first use; several GB).
#   bash tools/peer/run_sb3.sh learn --seeds 0,1,2,3,4,5,6,7,8,9 --noise_sigma 0.1 --out out/sb3_ddpg
#   bash tools/peer/run_sb3.sh record    # re-records data/reference/sb3_ddpg_update.csv
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
venv="$root/.venv-peer"
if [[ ! -x "$venv/bin/python" ]]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet -r "$root/tools/peer/requirements-sb3.txt"
fi
cd "$root"
exec "$venv/bin/python" tools/peer/sb3_ddpg_pendulum.py "$@"
