#!/usr/bin/env bash
# Installs the build to a temporary prefix, checks the documentation is there, then configures,
# builds and runs a small consumer project that uses find_package(strapcal) to link the core.
# Usage: run.sh BUILD_DIR C_COMPILER GENERATOR
set -euo pipefail
build=$1 cc=$2 gen=$3
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log"
for f in share/doc/strapcal/strapcal-help.txt share/doc/strapcal/README.md bin/strapcal \
  lib/cmake/strapcal/strapcalConfig.cmake include/sc/comp.h include/sc/crc32c.h; do
  [ -f "$tmp/prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
grep -q "^==== strapcal fit" "$tmp/prefix/share/doc/strapcal/strapcal-help.txt" ||
  { echo "strapcal-help.txt lacks the fit command's help"; exit 1; }
cmake -S "$here/consumer" -B "$tmp/consumer" -G "$gen" -DCMAKE_C_COMPILER="$cc" \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" >"$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" >"$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/consumer/consumer"
