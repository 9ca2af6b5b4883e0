#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs what pggpm needs on a Debian 12 machine (only what is missing).
#   tools/setup.sh            C++ toolchain and libraries (build + tests)
#   tools/setup.sh --python   also a virtualenv in .venv with tools/requirements.txt (plots,
#                             fixtures, the Python package's build and tests)
#   tools/setup.sh --fuzz     also clang 14 and its libFuzzer runtime (tools/fuzz.sh)
# As root it runs apt-get itself; otherwise it prints the exact command to run and stops.
set -euo pipefail
cd "$(dirname "$0")/.."

# One package a line, so that additions merge cleanly.
packages=(
  g++
  cmake
  ninja-build
  pkg-config
  libeigen3-dev
  liblbfgspp-dev      # gp/hyperparameter_fit.hpp (header-only L-BFGS-B)
  libbox2d-dev
  googletest
  libgtest-dev
  libbenchmark-dev
  libcli11-dev
  nlohmann-json3-dev
  clang-14            # .ci/run: the Clang build and ThreadSanitizer
  libclang-rt-14-dev  # Clang's sanitizer and libFuzzer runtimes
  clang-format-14     # tools/format.sh
  clang-tidy-14       # tools/tidy.sh
  gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-user qemu-system-arm g++-aarch64-linux-gnu  # docs/deployment.md
)
want_python=0
for arg in "$@"; do
  case "$arg" in
    --python) want_python=1; packages+=(python3 python3-venv python3-pip python3-dev) ;;
    --fuzz) packages+=(clang-14 libclang-rt-14-dev) ;;  # tools/fuzz.sh
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# A python3 outside Debian's (pyenv, conda) that already has venv and its C headers (the
# Python package's build needs Python.h) is fine too.
if (( want_python )) && command -v python3 >/dev/null && python3 -c 'import venv, ensurepip, os, sysconfig
assert os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h"))' 2>/dev/null; then
  filtered=()
  for p in "${missing[@]}"; do [[ "$p" == python3* ]] || filtered+=("$p"); done
  missing=("${filtered[@]+"${filtered[@]}"}")
fi

if (( ${#missing[@]} )); then
  cmd="apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${missing[*]}"
  if [[ $(id -u) -eq 0 ]]; then
    echo "setup: installing ${missing[*]}"
    bash -c "$cmd"
  else
    echo "setup: missing Debian packages: ${missing[*]}" >&2
    echo "setup: run as root:  sudo bash -c '$cmd'" >&2
    exit 1
  fi
fi

if (( want_python )); then
  if [[ ! -x .venv/bin/python ]] || ! cmp -s tools/requirements.txt .venv/.requirements.txt; then
    echo "setup: creating .venv from tools/requirements.txt"
    python3 -m venv .venv
    .venv/bin/pip install --quiet --disable-pip-version-check -r tools/requirements.txt
    cp tools/requirements.txt .venv/.requirements.txt
  fi
fi
