#!/usr/bin/env bash
# strapcal's test command (README "Quick start", line 2; CI runs exactly this via .ci/run).
# Installs what it needs, then: host build with gcc + all tests (including the VM stage, label
# vm); a clang build, checked by clang-tidy as it compiles, with the tests under ASan+UBSan; the
# Cortex-M4 build with its flash/RAM budgets and its tests under QEMU; the libFuzzer harnesses
# for a bounded time; cppcheck and clang-format. Any failure stops the run with a non-zero exit.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
stage() { printf '\n===== %s (%ds)\n' "$*" $(($(date +%s) - start)); }
jobs=$(nproc)

stage "dependencies"
bash scripts/deps.sh test

stage "host (gcc): build and test"
cmake --preset host >/dev/null
cmake --build --preset host -j"$jobs"
# The README-command test (e2e) runs in this checkout when it has nothing uncommitted (then it
# is HEAD, as a fresh clone would be) instead of building the tool again in a clone.
SC_E2E_REUSE_BUILD=1 ctest --preset host -j"$jobs"

stage "host (clang, clang-tidy): build, tests under ASan + UBSan"
cmake --preset host-asan >/dev/null
cmake --build --preset host-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --preset host-asan -j"$jobs"

stage "cortex-m4: build, size against the budgets, tests under qemu-system-arm"
cmake --preset cortex-m4 >/dev/null
cmake --build --preset cortex-m4 -j"$jobs"
arm-none-eabi-size build/cortex-m4/firmware/port/cortex-m4/strapcal-fw.elf
ctest --preset cortex-m4 -j"$jobs"

if [ -f tests/fuzz/CMakeLists.txt ]; then
  stage "fuzz: libFuzzer harnesses (ASan + UBSan)"
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j"$jobs"
  bash tests/fuzz/run.sh build/fuzz "${SC_FUZZ_SECONDS:-30}"
fi

stage "static checks"
bash scripts/lint.sh build/host

stage "all stages passed"
