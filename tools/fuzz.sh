#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The libFuzzer targets in fuzz/ (every record loader and the JSON config) under
# AddressSanitizer + UndefinedBehaviorSanitizer, with clang 14:
#   tools/fuzz.sh [SECONDS_PER_TARGET]     default 15: seven targets, about 2 min (CI)
# Builds each fuzz/fuzz_*.cpp into build/fuzz/, starts its corpus from a valid input
# (the target writes it when PGGPM_FUZZ_SEED_DIR is set), fuzzes it for the given time
# and prints one line per target: executions, corpus size, verdict. A crash, a leak, a
# sanitizer report, an allocation above 1 GB or a loader throwing anything but its
# documented error fails the script (the reproducer is left in build/fuzz/).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-15}
bash tools/setup.sh --fuzz
out=build/fuzz
mkdir -p "$out"
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -Iinclude -Itests/support -isystem /usr/include/eigen3)
status=0
# Build the stale targets, as many at a time as there are cores.
stale=()
for src in fuzz/fuzz_*.cpp; do
  name=$(basename "$src" .cpp)
  if [[ ! -x "$out/$name" || "$src" -nt "$out/$name" || -n "$(find include fuzz tests/support -newer "$out/$name" -name '*.hpp' -print -quit)" ]]; then
    stale+=("$src")
  fi
done
build_one() {
  local name
  name=$(basename "$1" .cpp)
  echo "fuzz: building $name"
  rm -f "$out/$name.build-failed"
  clang++-14 "${flags[@]}" "$1" -o "$out/$name" || touch "$out/$name.build-failed"
}
for src in "${stale[@]}"; do
  while (( $(jobs -rp | wc -l) >= $(nproc) )); do wait -n || true; done
  build_one "$src" &
done
wait
if compgen -G "$out/*.build-failed" >/dev/null; then
  echo "fuzz: failed to build: $(cd "$out" && ls ./*.build-failed | sed 's|^./||; s|.build-failed$||' | tr '\n' ' ')" >&2
  exit 1
fi
printf "%-26s %12s %8s  %s\n" target executions corpus verdict
for src in fuzz/fuzz_*.cpp; do
  name=$(basename "$src" .cpp)
  corpus="$out/corpus/$name"
  mkdir -p "$corpus"
  PGGPM_FUZZ_SEED_DIR="$corpus" "$out/$name" -runs=0 "$corpus" >/dev/null 2>&1 || true
  log="$out/$name.log"
  verdict=ok
  if ! "$out/$name" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=2560 -malloc_limit_mb=1024 \
       -timeout=20 -artifact_prefix="$out/$name-" "$corpus" >"$log" 2>&1; then
    verdict="FAILED (see $log)"
    status=1
  fi
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  printf "%-26s %12s %8s  %s\n" "$name" "$execs" "$(ls "$corpus" | wc -l)" "$verdict"
  [[ $verdict == ok ]] || grep -m1 -E "ERROR|runtime error|terminate|deadly signal" "$log" || true
done
exit $status
