#!/bin/sh
# Run every libFuzzer harness for a bounded time, print its number of executions, fail on a crash.
#   tests/fuzz/run.sh [seconds per harness, default 30] [build dir, default build/fuzz]
# (the two arguments may come in either order: a number is the time, anything else the dir)
# Build first: cmake --preset fuzz && cmake --build --preset fuzz
# The firmware harnesses run for the given time; the host file readers' harnesses (tests/fuzz/host)
# for SC_FUZZ_HOST_SECONDS each (default 12: the CI's fuzz stage stays short). SC_FUZZ_SET=host
# or fw runs only those; SC_FUZZ_JOBS sets how many run side by side (default: the cores).
# Every input runs under ASan + UBSan with -rss_limit_mb=512 (libFuzzer's malloc limit is the
# same: one allocation above 512 MB is a finding) and -timeout=10 s, so a memory bomb or a hang
# fails as a crash does. The `fuzz-long` build target is a campaign: one process (SC_FUZZ_JOBS=1)
# at nice 19, the host harnesses one after the other (docs/fuzz.md).
# New inputs go to a temporary directory; the committed corpus (tests/fuzz/corpus/<name>) is
# only read. A crashing input is kept as $OUT/<name>-crash-* and the script exits non-zero.
# Prints "FUZZ <name> <N> executions ..." per harness and, when the host harnesses ran,
# "BENCH fuzz_harnesses_host <n>" and "BENCH fuzz_host_execs <total>".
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
host_secs=${SC_FUZZ_HOST_SECONDS:-12}
if [ "$secs" -lt 1 ] || [ "$host_secs" -lt 1 ]; then
  echo "run.sh: seconds must be at least 1" >&2
  exit 2
fi
out=$(mktemp -d "${TMPDIR:-/tmp}/sc-fuzz.XXXXXX")
jobs=${SC_FUZZ_JOBS:-$(nproc 2>/dev/null || echo 1)}
fw_names="isotp_rx uds i2c image wire dronecan"
host_names="ulog dataflash mcap ros1 cdr db3 session_csv columns imutk params_json image_host"
case ${SC_FUZZ_SET:-all} in
  all) names="$fw_names $host_names" ;;
  fw) names=$fw_names; host_names="" ;;
  host) names=$host_names ;;
  *) echo "run.sh: SC_FUZZ_SET must be all, fw or host" >&2; exit 2 ;;
esac
for name in $names; do
  bin="$build/tests/fuzz/fuzz_$name"
  if [ ! -x "$bin" ]; then
    echo "run.sh: $bin not built (cmake --preset fuzz && cmake --build --preset fuzz)" >&2
    exit 2
  fi
done
is_host() { case " $host_names " in *" $1 "*) return 0 ;; esac; return 1; }
run_one() {  # run_one NAME: fuzz it, leave its exit status in $out/NAME.rc
  t=$secs
  if is_host "$1"; then t=$host_secs; fi
  mkdir -p "$out/$1"
  "$build/tests/fuzz/fuzz_$1" -max_total_time="$t" -timeout=10 -rss_limit_mb=512 \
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
host_n=0
host_execs=0
for name in $names; do
  log="$out/$name.log"
  rc=$(cat "$out/$name.rc")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  t=$secs
  if is_host "$name"; then
    t=$host_secs
    host_n=$((host_n + 1))
    host_execs=$((host_execs + ${execs:-0}))
  fi
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -n 1)
  if [ "$rc" -ne 0 ]; then
    echo "FUZZ $name FAILED (exit $rc) after ${execs:-?} executions; log $log"
    grep -m 5 -E "ERROR|SUMMARY|runtime error|deadly signal|out-of-memory|timeout|not an sc::Error" "$log"
    ls "$out/$name-"* 2>/dev/null
    status=1
  else
    echo "FUZZ $name ${execs:-?} executions in ${t} s, peak RSS ${rss:-?} MB, no crash"
  fi
done
if [ -n "$host_names" ]; then
  echo "BENCH fuzz_harnesses_host $host_n"
  echo "BENCH fuzz_host_execs $host_execs"
fi
[ $status -eq 0 ] && rm -rf "$out"
exit $status
