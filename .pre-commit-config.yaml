# Hooks that call the repository's own scripts: nothing is downloaded at hook time.
#   pip install pre-commit && pre-commit install         (once per clone)
#   pre-commit run --all-files                           (what CI's checks cover)
#   pre-commit run --hook-stage manual clang-tidy        (slow: the whole tree, on demand)
repos:
  - repo: local
    hooks:
      - id: clang-format
        name: clang-format (tools/format.sh --check)
        entry: tools/format.sh --check
        language: system
        types_or: [c++, c]
        pass_filenames: false
      - id: spdx
        name: SPDX licence lines (tools/spdx.sh --check)
        entry: tools/spdx.sh --check
        language: system
        pass_filenames: false
      - id: clang-tidy
        name: clang-tidy (tools/tidy.sh)
        entry: tools/tidy.sh
        language: system
        types_or: [c++]
        stages: [manual]
