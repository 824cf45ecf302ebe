#!/usr/bin/env bash
# Static checks: cppcheck of firmware/ and common/, and clang-format over the whole tree.
# Usage: scripts/lint.sh [BUILD_DIR] (unused; kept for the callers)
set -euo pipefail
cd "$(dirname "$0")/.."
c_sources=$(git ls-files 'common/*.c' 'firmware/*.c')
echo "== cppcheck"
# missingIncludeSystem: cppcheck is not given the toolchain's system headers on purpose.
# unusedFunction: the core's API is used by other targets, which cppcheck does not see here.
cppcheck --quiet --std=c99 --enable=warning,style,performance,portability --error-exitcode=1 \
  --inline-suppr --suppress=missingIncludeSystem --suppress=unusedFunction \
  -I common/include -I firmware/core/include -I firmware/port/cortex-m4 -I firmware/port/linux \
  $c_sources
# clang-tidy runs once, in the host-asan build (SC_CLANG_TIDY: CMAKE_C_CLANG_TIDY on common/ and
# firmware/; SC_CLANG_TIDY_CXX adds the host's C++, not yet clean), where a finding fails it.
echo "== clang-format"
git ls-files '*.c' '*.h' '*.cpp' '*.hpp' | xargs clang-format --dry-run --Werror
echo "lint ok"
