#!/usr/bin/env bash
# Autopilot log readers (host/src/io/ulog.*, dataflash.*, log_import.*; docs/formats.md).
#   run_logs.sh errors TOOL DATA WORK   no PyPI needed: --list and import -> inspect on the real
#                                       logs; truncated and corrupt logs give one error naming
#                                       the byte offset and record, exit 1, nothing written
#   run_logs.sh ref    TOOL DATA WORK   every reader against pyulog / pymavlink (venv in WORK)
#                                       on the real logs and on generated ones
#   run_logs.sh bench  TOOL DATA WORK   BENCH import_ulog_mb_per_s, import_dataflash_mb_per_s on
#                                       generated logs of >= 100 MB, ours and the Python reader
# DATA is tests/data/real. Without PyPI: exit 77 (ctest SKIP) outside CI, exit 1 under CI=true.
set -euo pipefail
mode=$1 tool=$2 data=$3 work=$4
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"
gen="python3 $here/gen_logs.py"
ulogs="px4_pyulog_samples/sample.ulg px4_pyulog_samples/sample_log_small.ulg
  px4_pyulog_samples/sample_appended_multiple.ulg px4_roboto_test_ulg/test.ulg"
bin=ardupilot_pymavlink_testbin/test.BIN

venv() {
  local v="$work/venv"
  py="$v/bin/python"
  no_ref() {
    if [ "${CI:-}" = "true" ]; then
      echo "FAIL: $1 (CI=true: the pyulog/pymavlink references are required)" >&2
      exit 1
    fi
    echo "SKIP: $1 (not under CI: reported as skipped, not passed)" >&2
    exit 77
  }
  if ! "$py" -c "import pyulog, pymavlink, numpy" 2>/dev/null; then
    rm -rf "$v"
    python3 -m venv "$v" >"$work/venv.log" 2>&1 || no_ref "python3 -m venv failed; see $work/venv.log"
    "$v/bin/pip" install --disable-pip-version-check -q pyulog pymavlink numpy \
      >>"$work/venv.log" 2>&1 || no_ref "pip could not install pyulog/pymavlink; see $work/venv.log"
  fi
}

# expect_error CMD... : exit status 1, stderr matching $pattern, no $out file.
expect_error() {
  local rc=0
  "$@" 2>"$work/err.txt" >/dev/null || rc=$?
  [ "$rc" = 1 ] || { echo "expected exit 1, got $rc: $*"; cat "$work/err.txt"; exit 1; }
  grep -Eq "$pattern" "$work/err.txt" || { echo "error does not match /$pattern/:"; cat "$work/err.txt"; exit 1; }
  [ ! -e "$out" ] || { echo "$out was written despite the error"; exit 1; }
}

errors() {
  # --list and import -> inspect on every real log.
  for f in $ulogs; do
    "$tool" import "$data/$f" --list > "$work/list.txt"
    grep -q "PX4 ULog" "$work/list.txt" || { cat "$work/list.txt"; exit 1; }
  done
  "$tool" import "$data/px4_pyulog_samples/sample_log_small.ulg" --list > "$work/list.txt"
  cat "$work/list.txt"
  grep -Eq "sensor_gyro instance 2: 6 samples.*device id" "$work/list.txt"
  grep -q "sensor_combined instance 0" "$work/list.txt"
  "$tool" import "$data/$bin" --list --allow-truncated > "$work/list.txt"
  cat "$work/list.txt"
  grep -q "IMU instance 0: 45 samples" "$work/list.txt"
  grep -q "IMU2 instance 1: 45 samples" "$work/list.txt"
  "$tool" import "$data/px4_pyulog_samples/sample.ulg" --out "$work/s.csv" > "$work/imp.txt"
  grep -q "sensor_combined" "$work/imp.txt"
  "$tool" inspect "$work/s.csv" > "$work/insp.txt"
  # ... and the log directly through the shared session loading.
  "$tool" inspect "$data/px4_pyulog_samples/sample.ulg" > "$work/insp2.txt"
  # The same figures (the CSV keeps every value exactly); only the file name differs.
  diff <(sed "s|$work/s.csv|LOG|g" "$work/insp.txt") \
    <(sed "s|$data/px4_pyulog_samples/sample.ulg|LOG|g" "$work/insp2.txt")
  "$tool" import "$data/$bin" --allow-truncated --instance 1 --out "$work/b.csv" | tail -1 |
    grep -q "(45 samples)"

  # Truncated logs: the real ones cut at several offsets; generated logs too.
  $gen ulog "$work/g.ulg" 0.3
  $gen df "$work/g.bin" 0.3 --isb
  out="$work/never.csv"
  for f in "$data/px4_roboto_test_ulg/test.ulg" "$work/g.ulg"; do
    size=$(stat -c %s "$f")
    for cut in 10 17 100 1000 $((size / 3)) $((size / 2 + 7)) $((size - 1)); do
      head -c "$cut" "$f" > "$work/cut.ulg"
      pattern="cut.ulg: byte [0-9]+: .*truncated"
      expect_error "$tool" import "$work/cut.ulg" --out "$out"
    done
  done
  for f in "$data/$bin" "$work/g.bin"; do
    size=$(stat -c %s "$f")
    for cut in 2 50 1000 $((size / 3)) $((size / 2 + 7)) $((size - 1)); do
      head -c "$cut" "$f" > "$work/cut.bin"
      pattern="cut.bin: byte [0-9]+: .*truncated"
      # Two bytes are not recognised as a log: the text importer refuses them.
      [ "$cut" -ge 3 ] || pattern="cut.bin:1: no rows of numbers"
      expect_error "$tool" import "$work/cut.bin" --out "$out"
    done
  done
  # The same cut log is read up to the cut record with --allow-truncated (the summary says so).
  head -c 200000 "$work/g.bin" > "$work/cut.bin"
  "$tool" import "$work/cut.bin" --allow-truncated --out "$work/t.csv" | grep -q "truncated: the last"

  # Corrupt: a flipped byte in a FMT record (the length, a format character, a label, the type
  # byte of the IMU's FMT) and in the record stream.
  python3 - "$work/g.bin" "$work" <<'PY'
import sys
src, work = sys.argv[1], sys.argv[2]
d = bytearray(open(src, "rb").read())
i = d.find(b"IMU\0")            # the IMU FMT's name; the record starts 5 bytes before it
fmt = i - 5
cases = {"len": fmt + 4, "char": i + 4 + 2, "label": i + 4 + 16 + 10, "sync": 89 * 6 + 1}
for name, at in cases.items():
    e = bytearray(d)
    e[at] ^= {"len": 0x04, "char": 0x20, "label": 0x0f, "sync": 0xff}[name]
    open("%s/flip_%s.bin" % (work, name), "wb").write(e)
PY
  pattern="flip_len.bin: byte [0-9]+: FMT of type 130 \(\"IMU\"\): length"
  expect_error "$tool" import "$work/flip_len.bin" --out "$out"
  pattern="flip_char.bin: byte [0-9]+: FMT of type 130 \(\"IMU\"\): unknown format character"
  expect_error "$tool" import "$work/flip_char.bin" --out "$out"
  pattern="flip_label.bin: byte [0-9]+: FMT of type 130 \(\"IMU\"\): no GyrX"
  expect_error "$tool" import "$work/flip_label.bin" --out "$out"
  pattern="flip_sync.bin: byte [0-9]+: (record header: no A3 95|type [0-9]+: no FMT)"
  expect_error "$tool" import "$work/flip_sync.bin" --out "$out"
  # ULog: a flipped type name in a FORMAT, a flipped message type byte in the data.
  python3 - "$work/g.ulg" "$work" <<'PY'
import sys
src, work = sys.argv[1], sys.argv[2]
d = bytearray(open(src, "rb").read())
i = d.find(b"float x;")
e = bytearray(d); e[i] ^= 0x01            # "float" -> "glat"-like: unknown type
open(work + "/flip_fmt.ulg", "wb").write(e)
j = d.find(b"logging started") + len(b"logging started")   # the first DATA message after it
e = bytearray(d); e[j + 2] = 0x7a          # its message type -> 'z'
open(work + "/flip_type.ulg", "wb").write(e)
PY
  pattern="flip_fmt.ulg: byte [0-9]+: ADD_LOGGED_MSG: no FORMAT for \"glo"
  expect_error "$tool" import "$work/flip_fmt.ulg" --out "$out"
  pattern="flip_type.ulg: byte [0-9]+: message type 0x7a: unknown message type"
  expect_error "$tool" import "$work/flip_type.ulg" --out "$out"
  # fit/check/allan take the same log: a bad one fails the same way.
  pattern="flip_type.ulg: byte [0-9]+: message type 0x7a"
  expect_error "$tool" allan "$work/flip_type.ulg" --out "$out"
  # Options that do not apply.
  pattern="apply to text files"
  expect_error "$tool" import "$work/g.ulg" --rate 100 --out "$out"
  pattern="no sensor_accel or sensor_gyro with device id 12345"
  expect_error "$tool" import "$work/g.ulg" --device-id 12345 --out "$out"
  echo "errors: all passed"
}

ref() {
  venv
  local args
  # Real logs, each instance and topic they hold.
  while read -r f args; do
    rm -f "$work/o.csv"
    # shellcheck disable=SC2086 # options split as written
    "$tool" import "$data/$f" $args --out "$work/o.csv" -q >/dev/null
    # shellcheck disable=SC2086
    "$py" "$here/ref_check.py" "${f##*.}" "$data/$f" "$work/o.csv" $args
  done <<LIST
px4_pyulog_samples/sample.ulg
px4_pyulog_samples/sample_appended_multiple.ulg
px4_pyulog_samples/sample_log_small.ulg --instance 0
px4_pyulog_samples/sample_log_small.ulg --instance 1
px4_pyulog_samples/sample_log_small.ulg --instance 2
px4_pyulog_samples/sample_log_small.ulg --topic sensor_combined --max-gap-s 1
px4_roboto_test_ulg/test.ulg
px4_roboto_test_ulg/test.ulg --instance 1
px4_roboto_test_ulg/test.ulg --topic sensor_combined
LIST
  for inst in 0 1; do
    "$tool" import "$data/$bin" --allow-truncated --instance $inst --out "$work/o.csv" -q >/dev/null
    "$py" "$here/ref_check.py" df "$data/$bin" "$work/o.csv" --instance $inst
  done
  # Generated logs: appended data and dropouts; DataFlash IMU with I and ISBH/ISBD.
  $gen ulog "$work/g.ulg" 3 --appended --dropouts
  $gen df "$work/g.bin" 3 --isb
  for inst in 0 1; do
    "$tool" import "$work/g.ulg" --instance $inst --out "$work/o.csv" > "$work/imp.txt"
    grep -q "appended data: 1 part" "$work/imp.txt"
    grep -q "logger dropouts" "$work/imp.txt"
    "$py" "$here/ref_check.py" ulog "$work/g.ulg" "$work/o.csv" --instance $inst
    "$tool" import "$work/g.bin" --instance $inst --out "$work/o.csv" -q >/dev/null
    "$py" "$here/ref_check.py" df "$work/g.bin" "$work/o.csv" --instance $inst
  done
  "$tool" import "$work/g.ulg" --device-id $((0x2A0110)) --out "$work/o.csv" | grep -q "instance 1"
  "$tool" import "$work/g.bin" --topic ISBD --out "$work/o.csv" -q >/dev/null
  "$py" "$here/ref_check.py" df "$work/g.bin" "$work/o.csv" --topic ISBD
  echo "ref: all passed"
}

bench() {
  venv
  local kind f mb ours theirs
  for kind in ulog df; do
    f="$work/bench.$kind"
    # LOG_BENCH_MB: a smaller log to try the script (the figures need >= 100).
    $gen "$kind" "$f" "${LOG_BENCH_MB:-100}" $([ "$kind" = df ] && echo --isb)
    mb=$(awk -v b="$(stat -c %s "$f")" 'BEGIN { printf "%.1f", b / 1e6 }')
    "$tool" import "$f" --list >/dev/null  # page cache warm for both
    # CPU time (user + system) of the whole command, as for the Python side.
    TIMEFORMAT='%U %S'
    { time "$tool" import "$f" --list >/dev/null; } 2>"$work/time.txt"
    ours=$(awk '{ print $1 + $2 }' "$work/time.txt")
    theirs=$("$py" "$here/ref_check.py" "bench-$kind" "$f" | awk '{ print $2 }')
    rm -f "$f"
    local name=import_ulog_mb_per_s ref=pyulog
    [ "$kind" = df ] && name=import_dataflash_mb_per_s ref=pymavlink
    awk -v n="$name" -v r="$ref" -v mb="$mb" -v o="$ours" -v t="$theirs" 'BEGIN {
      printf "%s: %s MB, CPU time: strapcal %.3f s, %s %.3f s\n", n, mb, o, r, t
      printf "BENCH %s %.1f MB/s\n", n, mb / o
      printf "BENCH %s_%s %.2f MB/s\n", n, r, mb / t
      printf "BENCH %s_ratio %.1f\n", n, t / o }'
  done
}

case "$mode" in
  errors) errors ;;
  ref) ref ;;
  bench) bench ;;
  *) echo "usage: run_logs.sh errors|ref|bench TOOL DATA WORK" >&2; exit 2 ;;
esac
