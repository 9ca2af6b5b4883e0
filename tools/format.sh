#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Formats every tracked C++ file with clang-format-14 and the repository's .clang-format.
#   tools/format.sh           rewrite the files in place
#   tools/format.sh --check   change nothing; list the files that would change, exit 1 if any
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=${CLANG_FORMAT:-clang-format-14}
command -v "$clang_format" >/dev/null || { echo "format: $clang_format not found (tools/setup.sh installs it)" >&2; exit 2; }

mapfile -t files < <(git ls-files -- '*.hpp' '*.cpp' '*.h' '*.cc')
(( ${#files[@]} )) || exit 0

case "${1:-}" in
  "")
    "$clang_format" -i -- "${files[@]}"
    ;;
  --check)
    unformatted=()
    for f in "${files[@]}"; do
      if ! "$clang_format" --dry-run --Werror "$f" >/dev/null 2>&1; then unformatted+=("$f"); fi
    done
    if (( ${#unformatted[@]} )); then
      printf 'format: not formatted: %s\n' "${unformatted[@]}" >&2
      echo "format: ${#unformatted[@]} of ${#files[@]} files differ from .clang-format; run tools/format.sh" >&2
      exit 1
    fi
    echo "format: ${#files[@]} files formatted"
    ;;
  *)
    echo "usage: tools/format.sh [--check]" >&2
    exit 2
    ;;
esac
