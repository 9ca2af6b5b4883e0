#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Adds or checks the SPDX licence line at the top of every tracked source file:
#   // SPDX-License-Identifier: MIT   C++ (.hpp .cpp .h .cc)
#   #  SPDX-License-Identifier: MIT   CMake, shell, Python (after a #! line if there is one)
#   tools/spdx.sh           add the line where it is missing
#   tools/spdx.sh --check   change nothing; list the files without it, exit 1 if any
set -euo pipefail
cd "$(dirname "$0")/.."
readonly id="SPDX-License-Identifier: MIT"

mode=add
case "${1:-}" in
  "") ;;
  --check) mode=check ;;
  *) echo "usage: tools/spdx.sh [--check]" >&2; exit 2 ;;
esac

# comment_for <path>: the comment leader for that file's language, or nothing.
comment_for() {
  case "$1" in
    *.hpp | *.cpp | *.h | *.cc) echo "//" ;;
    CMakeLists.txt | */CMakeLists.txt | *.cmake | *.cmake.in | *.sh | *.py | .ci/run) echo "#" ;;
  esac
}

missing=()
checked=0
while IFS= read -r f; do
  leader=$(comment_for "$f")
  [[ -n "$leader" && -f "$f" ]] || continue
  checked=$((checked + 1))
  line="$leader $id"
  first=$(head -n 1 -- "$f")
  if [[ "$first" == "#!"* ]]; then
    # The line goes right after the interpreter line.
    [[ "$(sed -n 2p -- "$f")" == "$line" ]] && continue
  else
    [[ "$first" == "$line" ]] && continue
  fi
  missing+=("$f")
  if [[ $mode == add ]]; then
    tmp=$(mktemp "$f.spdx.XXXXXX")
    if [[ "$first" == "#!"* ]]; then
      { printf '%s\n%s\n' "$first" "$line"; tail -n +2 -- "$f"; } > "$tmp"
    else
      { printf '%s\n' "$line"; cat -- "$f"; } > "$tmp"
    fi
    chmod --reference="$f" "$tmp"
    mv -- "$tmp" "$f"
  fi
done < <(git ls-files)

if [[ $mode == check ]]; then
  if (( ${#missing[@]} )); then
    printf 'spdx: no licence line at the top: %s\n' "${missing[@]}" >&2
    echo "spdx: ${#missing[@]} of $checked files lack it; run tools/spdx.sh" >&2
    exit 1
  fi
  echo "spdx: $checked files carry the licence line"
else
  echo "spdx: added the licence line to ${#missing[@]} of $checked files"
fi
