#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The ablation of PGGPM's defaults (docs/ablation.md): train_pendulum's default PGGPM
# with one component changed per row, plus plain DDPG and DDPG at PGGPM's update ratio,
# each over the same seeds; prints a Markdown table (episodes to an evaluation mean
# ≥ −200 and the final evaluation mean) and leaves every run in <out>/<row>/.
#   bash tools/ablation.sh [--seeds 0-19] [--episodes 30] [--out out/ablation] [--rows a,b]
#                          [--table-only]   (the table of the runs already in <out>)
# Needs a release build (cmake --preset release && cmake --build --preset release
# --target train_pendulum); TRAIN_PENDULUM overrides the binary.
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=0-19 episodes=30 out=out/ablation only="" table_only=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    --episodes) episodes="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --rows) only="$2"; shift 2 ;;
    --table-only) table_only=1; shift ;;
    *) echo "ablation: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
tp="${TRAIN_PENDULUM:-build/release/apps/train_pendulum/train_pendulum}"
[[ $table_only == 1 || -x "$tp" ]] || { echo "ablation: no train_pendulum at '$tp' (build the release preset first)" >&2; exit 2; }

# name | flags added to train_pendulum's defaults
rows=(
  "default|--algo pggpm"
  "no_lr_decay|--algo pggpm --final_learning_rate_fraction 1"
  "analytic_reward|--algo pggpm --known_reward true"
  "paper_reward_kernel|--algo pggpm --reward_length_scales 4"
  "horizon_10|--algo pggpm --horizon 10"
  "horizon_1|--algo pggpm --horizon 1"
  "horizon_schedule_1_to_20|--algo pggpm --horizon 1 --max_horizon 20 --horizon_schedule_fits 5"
  "variance_gate_1e-3|--algo pggpm --max_variance 1e-3"
  "no_planning|--algo pggpm --model_planning_updates 0"
  "value_expansion_3|--algo pggpm --value_expansion_horizon 3"
  "learned_hyperparameters|--algo pggpm --learn_hyperparameters true"
  "update_ratio_1|--algo pggpm --model_updates_per_step 1 --model_planning_updates 0"
  "ddpg|--algo ddpg"
  "ddpg_matched|--algo ddpg_matched"
)
mkdir -p "$out"
for row in "${rows[@]}"; do
  name="${row%%|*}" flags="${row#*|}"
  if [[ $table_only == 1 || (-n "$only" && ",$only," != *",$name,"*) ]]; then continue; fi
  echo "ablation: $name: train_pendulum $flags --seeds $seeds --episodes $episodes" >&2
  rm -rf "${out:?}/$name"
  # shellcheck disable=SC2086
  "$tp" $flags --seeds "$seeds" --episodes "$episodes" --plot false --out "$out/$name" > "$out/$name.log" 2>&1 ||
    { echo "ablation: $name failed (see $out/$name.log)" >&2; exit 1; }
  printf '%s\n' "$flags" > "$out/$name.flags"
done
python3 - "$out" "${rows[@]}" <<'PY'
import json, os, sys
out, rows = sys.argv[1], sys.argv[2:]
print("| row | flags | reached | median episodes [IQR] | per seed | final eval mean ± std | updates / real step |")
print("|---|---|---|---|---|---|---|")
for row in rows:
    name, flags = row.split("|", 1)
    path = os.path.join(out, name, "summary.json")
    if not os.path.exists(path):
        continue
    a = json.load(open(path))["algorithms"][0]
    e = {k: (v if isinstance(v, (int, float)) else float("inf")) for k, v in a["episodes_to_threshold"].items()}
    per = " ".join(str(s["episodes_to_threshold"]) if s["episodes_to_threshold"] is not None else "never"
                   for s in a["per_seed"])
    f = a["final_eval_mean"]
    print(f"| {name} | `{flags}` | {a['reached']}/{len(a['per_seed'])} | {e['median']:.1f} [{e['q25']:.1f}, {e['q75']:.1f}] "
          f"| {per} | {f['mean']:.1f} ± {f['std']:.1f} | {a['updates_per_real_step']:.2f} |")
PY
