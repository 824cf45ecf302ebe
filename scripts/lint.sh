#!/usr/bin/env bash
# Static checks of firmware/ and common/: cppcheck, clang-tidy (on the host build's compile
# database), and clang-format over the whole tree. Usage: scripts/lint.sh BUILD_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/host}
c_sources=$(git ls-files 'common/*.c' 'firmware/*.c')
echo "== cppcheck"
# missingIncludeSystem: cppcheck is not given the toolchain's system headers on purpose.
# unusedFunction: the core's API is used by other targets, which cppcheck does not see here.
cppcheck --quiet --std=c99 --enable=warning,style,performance,portability --error-exitcode=1 \
  --inline-suppr --suppress=missingIncludeSystem --suppress=unusedFunction \
  -I common/include -I firmware/core/include -I firmware/port/cortex-m4 -I firmware/port/linux \
  $c_sources
echo "== clang-tidy"
# The Cortex-M4 port needs the ARM toolchain's headers and inline assembly: it is checked by
# cppcheck and -Werror in its own build, and excluded from clang-tidy's host compile database.
tidy_sources=$(echo "$c_sources" | grep -v '^firmware/port/cortex-m4/' || true)
clang-tidy --quiet -p "$build" $tidy_sources 2>&1 | grep -v "warnings generated" || true
clang-tidy --quiet -p "$build" $tidy_sources >/dev/null 2>&1 || {
  echo "clang-tidy found problems (above)"; exit 1; }
echo "== clang-format"
git ls-files '*.c' '*.h' '*.cpp' '*.hpp' | xargs clang-format --dry-run --Werror
echo "lint ok"
