#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Cross-builds the core test suites for ARM64 (Debian's aarch64-linux-gnu-g++, googletest
# built from Debian's sources with the same compiler) and runs them under qemu-aarch64.
#   tools/test_arm64.sh            build dir build/arm64 (PGGPM_ARM64_BUILD to change it)
# What runs: the kernels and networks (nn: the NEON branch of nn/detail/matvec.hpp,
# FrozenPolicy, MLP), the environments (the gymnasium Pendulum replay, PCG64 seeding),
# the GP, core and io. The apps, benchmarks and RL suites stay on x86-64 (time box).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=${PGGPM_ARM64_BUILD:-build/arm64}
toolchain=$root/cmake/toolchains/aarch64-linux-gnu.cmake
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
start=$(date +%s)

gtest_prefix=$root/$build/googletest
if [[ ! -f $gtest_prefix/lib/cmake/GTest/GTestConfig.cmake ]]; then
  cmake -S /usr/src/googletest -B "$build/googletest-build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_TOOLCHAIN_FILE="$toolchain" "${launcher[@]}" -DBUILD_GMOCK=OFF -DINSTALL_GTEST=ON \
        -DCMAKE_INSTALL_PREFIX="$gtest_prefix" >/dev/null
  cmake --build "$build/googletest-build" -j2
  cmake --install "$build/googletest-build" >/dev/null
fi

cmake -S . -B "$build/pggpm" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE="$toolchain" \
      "${launcher[@]}" -DGTest_DIR="$gtest_prefix/lib/cmake/GTest" \
      -DPGGPM_BUILD_APPS=OFF -DPGGPM_BUILD_BENCHMARKS=OFF -DPGGPM_INSTALL=OFF -DPGGPM_NATIVE=OFF >/dev/null
# Every googletest program of these folders (Ninja's per-directory targets).
folders=(core io envs gp nn)
dir_targets=()
for f in "${folders[@]}"; do dir_targets+=("tests/$f/all"); done
cmake --build "$build/pggpm" -j2 --target "${dir_targets[@]}"
echo "test_arm64: built in $(( $(date +%s) - start )) s"
fail=0
for f in "${folders[@]}"; do
  for exe in $(find "$build/pggpm/tests/$f" -maxdepth 1 -name 'test_*' -type f -perm -u+x | sort); do
    t=$(basename "$exe")
    t0=$(date +%s)
    if qemu-aarch64 -L /usr/aarch64-linux-gnu "$exe" --gtest_brief=1 >"$build/$t.log" 2>&1; then
      echo "test_arm64: $t passed: $(grep -o '[0-9]* tests\? from' "$build/$t.log" | head -n1 | cut -d' ' -f1) cases ($(( $(date +%s) - t0 )) s)"
    else
      echo "test_arm64: $t FAILED ($(( $(date +%s) - t0 )) s):"; tail -n 40 "$build/$t.log"; fail=1
    fi
  done
done
echo "test_arm64: finished in $(( $(date +%s) - start )) s"
exit $fail
