#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs clang-tidy-14 with the repository's .clang-tidy over our translation units (tests,
# apps, benchmarks and the one-file-per-header check, so every public header is covered).
#   tools/tidy.sh                 all of them
#   tools/tidy.sh <file.cpp...>   only these (what the pre-commit hook passes)
# It reads build/clang/compile_commands.json, configuring the clang preset first if that is
# missing; nothing needs to be built. Exit 1 if any check fires.
set -euo pipefail
cd "$(dirname "$0")/.."
clang_tidy=${CLANG_TIDY:-clang-tidy-14}
command -v "$clang_tidy" >/dev/null || { echo "tidy: $clang_tidy not found (tools/setup.sh installs it)" >&2; exit 2; }
build=build/clang
[[ -f $build/compile_commands.json ]] || cmake --preset clang >/dev/null

# The translation units the compile database knows (generated header checks included).
mapfile -t units < <(python3 - "$build/compile_commands.json" "$@" <<'PY'
import json, os, sys
db, wanted = sys.argv[1], [os.path.abspath(p) for p in sys.argv[2:]]
files = sorted({os.path.abspath(os.path.join(e["directory"], e["file"])) for e in json.load(open(db))})
if wanted:
    # A public header is checked through its generated one-include translation unit.
    root, build = os.getcwd(), os.path.dirname(os.path.abspath(db))
    inc = os.path.join(root, "include") + os.sep
    wanted = [os.path.join(build, "pggpm_headers_selfcontained", p[len(inc):-4] + ".cpp")
              if p.startswith(inc) and p.endswith(".hpp") else p for p in wanted]
    files = [f for f in files if f in wanted]
print("\n".join(files))
PY
)
(( ${#units[@]} )) && [[ -n "${units[0]}" ]] || { echo "tidy: nothing to check"; exit 0; }

log=$build/tidy.log
printf '%s\n' "${units[@]}" | xargs -P "$(nproc)" -n 1 "$clang_tidy" -p "$build" --quiet >"$log" 2>&1 || true
grep -v -E '^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$|^Suppressed [0-9]+ warnings|^Use -header-filter' \
  "$log" || true
if grep -q -E '(warning|error):' "$log"; then
  echo "tidy: checks fired (see above, or $log)" >&2
  exit 1
fi
echo "tidy: ${#units[@]} translation units clean"
