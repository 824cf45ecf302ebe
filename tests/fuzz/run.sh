#!/bin/sh
# Run every libFuzzer harness for a bounded time, print its number of executions, fail on a crash.
#   tests/fuzz/run.sh [seconds per harness, default 30] [build dir, default build/fuzz]
# (the two arguments may come in either order: a number is the time, anything else the dir)
# Build first: cmake --preset fuzz && cmake --build --preset fuzz
# New inputs go to a temporary directory; the committed corpus (tests/fuzz/corpus/<name>) is
# only read. A crashing input is kept as $OUT/crash-* and the script exits non-zero.
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
secs=30
build=$root/build/fuzz
for arg in "$@"; do
  case $arg in
    '') ;;
    *[!0-9]*) build=$arg ;;
    *) secs=$arg ;;
  esac
done
if [ "$secs" -lt 1 ]; then echo "run.sh: seconds must be at least 1" >&2; exit 2; fi
out=$(mktemp -d "${TMPDIR:-/tmp}/sc-fuzz.XXXXXX")
# The harnesses run side by side, as many at a time as there are cores (SC_FUZZ_JOBS overrides):
# each still runs for the full time on one core.
jobs=${SC_FUZZ_JOBS:-$(nproc 2>/dev/null || echo 1)}
names="isotp_rx uds i2c image wire dronecan"
for name in $names; do
  bin="$build/tests/fuzz/fuzz_$name"
  if [ ! -x "$bin" ]; then
    echo "run.sh: $bin not built (cmake --preset fuzz && cmake --build --preset fuzz)" >&2
    exit 2
  fi
done
run_one() {  # run_one NAME: fuzz it, leave its exit status in $out/NAME.rc
  mkdir -p "$out/$1"
  "$build/tests/fuzz/fuzz_$1" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$out/$1-" "$out/$1" "$here/corpus/$1" \
    >"$out/$1.log" 2>&1
  echo $? >"$out/$1.rc"
}
running=0
for name in $names; do
  run_one "$name" &
  running=$((running + 1))
  if [ $running -ge "$jobs" ]; then
    wait
    running=0
  fi
done
wait
status=0
for name in $names; do
  log="$out/$name.log"
  rc=$(cat "$out/$name.rc")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  if [ "$rc" -ne 0 ]; then
    echo "FUZZ $name FAILED (exit $rc) after ${execs:-?} executions; log $log"
    grep -m 5 -E "ERROR|SUMMARY|runtime error|deadly signal" "$log"
    ls "$out/$name-"* 2>/dev/null
    status=1
  else
    echo "FUZZ $name ${execs:-?} executions in ${secs} s, no crash"
  fi
done
[ $status -eq 0 ] && rm -rf "$out"
exit $status
