#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Resume soak (a benchmark run, not a test): one long PGGPM run with checkpoints, killed
# with SIGKILL at random moments and resumed each time, against the same run left alone.
#   tools/soak_resume.sh [EPISODES [EVERY [KILLS [MAX_DELAY [SEED]]]]] [-- FLAG...]
#     EPISODES   length of the run                          (default 1000)
#     EVERY      --checkpoint_every                         (default 10)
#     KILLS      SIGKILLs before the killed copy may finish (default 10)
#     MAX_DELAY  each kill comes after a uniform 1..MAX_DELAY seconds of running (default 240)
#     SEED       seeds the kill times (bash's RANDOM)       (default 1)
#     FLAG...    further train_pendulum flags for both copies (e.g. smaller networks)
# Both copies run at the same time (one core each) from build/release's train_pendulum
# (built first if needed), into build/soak_resume/{uninterrupted,killed}. Passes when the
# killed copy's episodes.csv (without wall_seconds), summary.json (without its wall times
# and thread count), config.json and policies are byte-identical to the uninterrupted ones.
set -euo pipefail
cd "$(dirname "$0")/.."
positional=()
while (( $# )) && [[ $1 != -- ]]; do positional+=("$1"); shift; done
(( $# )) && shift  # the "--"
episodes=${positional[0]:-1000} every=${positional[1]:-10} kills=${positional[2]:-10}
max_delay=${positional[3]:-240} RANDOM=${positional[4]:-1}
exe=build/release/apps/train_pendulum/train_pendulum
[[ -x $exe ]] || { cmake --preset release >/dev/null && cmake --build --preset release --target train_pendulum; }
out=$PWD/build/soak_resume
rm -rf "$out"
mkdir -p "$out"
args=(--algo pggpm --seeds 0 --episodes "$episodes" --checkpoint_every "$every" --jobs 1 --plot false "$@")
start=$(date +%s)

"$exe" "${args[@]}" --out "$out/uninterrupted" >"$out/uninterrupted.log" 2>&1 &
reference=$!

killed=0 resumes=0
resume=()
while true; do
  "$exe" "${args[@]}" "${resume[@]}" --out "$out/killed" >>"$out/killed.log" 2>&1 &
  pid=$!
  resume=(--resume)
  if (( killed >= kills )); then
    wait "$pid" || { echo "soak_resume: the last resume failed (see $out/killed.log)" >&2; exit 1; }
    break
  fi
  delay=$(( 1 + RANDOM % max_delay ))
  for (( t = 0; t < delay; ++t )); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 1
  done
  if kill -KILL "$pid" 2>/dev/null; then
    wait "$pid" 2>/dev/null || true
    killed=$(( killed + 1 ))
    done_ckpt=$(grep -o 'resumed after episode [0-9]*' "$out/killed.log" | tail -n 1 || true)
    echo "soak_resume: kill $killed after ${delay} s (${done_ckpt:-no resume yet})"
  else
    wait "$pid" || { echo "soak_resume: a resumed copy failed (see $out/killed.log)" >&2; exit 1; }
    break  # finished before the kill
  fi
  resumes=$(( resumes + 1 ))
done
wait "$reference" || { echo "soak_resume: the uninterrupted run failed (see $out/uninterrupted.log)" >&2; exit 1; }

# The same comparison as the resume ctest case (tests/apps/check_train_pendulum.cmake).
same=1
cmake -DMODE=compare -DA="$out/uninterrupted" -DB="$out/killed" -P tests/apps/check_train_pendulum.cmake || same=0
cmp -s "$out/uninterrupted/config.json" "$out/killed/config.json" || { echo "config.json differs"; same=0; }
rows=$(( $(wc -l <"$out/uninterrupted/episodes.csv") - 1 ))
echo "soak_resume: $episodes episodes, checkpoint every $every, $killed kills at random moments," \
     "$(grep -c 'resumed after episode' "$out/killed.log" || true) resumes from a checkpoint; $rows result rows;" \
     "$(( $(date +%s) - start )) s"
if (( same )); then
  echo "soak_resume: identical to the uninterrupted run (CSV without wall_seconds, summary, config, policies)"
else
  echo "soak_resume: DIFFERENT from the uninterrupted run" >&2
  exit 1
fi
