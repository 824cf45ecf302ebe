#!/usr/bin/env bash
# ROS bag readers (host/src/io/ros_*; docs/formats.md, "ROS bags"). The bags are written by the
# independent Python libraries (rosbags: rosbag2 .db3; mcap + mcap-ros2-support: MCAP) in a venv
# in WORK, and what strapcal reads is compared with what those libraries read back.
#   run_ros.sh ref    TOOL WORK   .db3 (one file, a directory, split in two, big-endian CDR, zero
#                                 stamps), MCAP (zstd, lz4, uncompressed) and ROS 1 bags (none,
#                                 bz2, lz4 chunks) against the libraries;
#                                 --list, --topic, --temp-topic; import -> inspect and inspect BAG
#   run_ros.sh errors TOOL WORK   truncated and corrupt bags: one error naming the offset and the
#                                 record (or row), exit 1, nothing written; wrong options
#   run_ros.sh devid  TOOL WORK DATA   no PyPI: the device ids of a real PX4 ULog (DATA is
#                                 tests/data/real) reach the session CSV, the fit's JSON and
#                                 `export --format px4` (CAL_ACCi_ID, CAL_GYROi_ID, TC_Ai_ID,
#                                 TC_Gi_ID) without id options
#   run_ros.sh bench  TOOL WORK   BENCH import_rosbag_mb_per_s on a generated MCAP of >= 100 MB
#                                 (ROS_BENCH_MB to try a smaller one), ours and mcap-ros2-support
# Without PyPI: exit 77 (ctest SKIP) outside CI, exit 1 under CI=true.
set -euo pipefail
mode=$1 tool=$2 work=$3 data=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"

venv() {
  local v="$work/venv"
  py="$v/bin/python"
  no_ref() {
    if [ "${CI:-}" = "true" ]; then
      echo "FAIL: $1 (CI=true: rosbags and mcap-ros2-support are required)" >&2
      exit 1
    fi
    echo "SKIP: $1 (not under CI: reported as skipped, not passed)" >&2
    exit 77
  }
  if ! "$py" -c "import rosbags, mcap_ros2, mcap, zstandard, lz4, numpy" 2>/dev/null; then
    rm -rf "$v"
    python3 -m venv "$v" >"$work/venv.log" 2>&1 || no_ref "python3 -m venv failed; see $work/venv.log"
    "$v/bin/pip" install --disable-pip-version-check -q rosbags mcap mcap-ros2-support zstandard \
      lz4 numpy >>"$work/venv.log" 2>&1 ||
      no_ref "pip could not install rosbags/mcap-ros2-support; see $work/venv.log"
  fi
  gen="$py $here/ros_bags.py"
}

# expect_error CMD... : exit status 1, stderr matching $pattern, no $out file.
expect_error() {
  local rc=0
  "$@" 2>"$work/err.txt" >/dev/null || rc=$?
  [ "$rc" = 1 ] || { echo "expected exit 1, got $rc: $*"; cat "$work/err.txt"; exit 1; }
  grep -Eq -e "$pattern" "$work/err.txt" || { echo "error does not match /$pattern/:"; cat "$work/err.txt"; exit 1; }
  [ ! -e "$out" ] || { echo "$out was written despite the error"; exit 1; }
}

# imp KIND BAG [options]: import, then the cross-check with the library.
imp() {
  local kind=$1 bag=$2
  shift 2
  rm -f "$work/o.csv"
  "$tool" import "$bag" "$@" --out "$work/o.csv" > "$work/imp.txt"
  $gen check "$kind" "$bag" "$work/o.csv" "$@"
}

ref() {
  venv
  local w="$work/ref"
  rm -rf "$w" && mkdir -p "$w"
  $gen write db3 "$w/b" 20
  $gen write db3 "$w/split" 10 --split --big-endian
  $gen write db3 "$w/zero" 5 --zero-stamps
  $gen write db3 "$w/mdir" 5 --mcap-storage
  $gen write mcap "$w/z.mcap" 20 --compression zstd
  $gen write mcap "$w/l.mcap" 10 --compression lz4
  $gen write mcap "$w/n.mcap" 5 --compression none --zero-stamps
  for c in none bz2 lz4; do $gen write bag1 "$w/r_$c.bag" 10 --compression $c; done
  $gen write bag1 "$w/r_zero.bag" 5 --zero-stamps
  "$tool" import "$w/b" --list > "$w/list.txt"
  cat "$w/list.txt"
  grep -q "ROS 2 bag (SQLite3 .db3), 4 topics" "$w/list.txt"
  grep -Eq "/imu \(sensor_msgs/msg/Imu, cdr\): 4000 messages, rate 200.0 Hz" "$w/list.txt"
  grep -Eq "/imu_temp \(sensor_msgs/msg/Temperature, cdr\): 200 messages.*temperature 25" "$w/list.txt"
  grep -q "/chatter (std_msgs/msg/String, cdr): 80 messages" "$w/list.txt"
  "$tool" import "$w/z.mcap" --list > "$w/list.txt"
  grep -q "MCAP (profile ros2), 4 topics" "$w/list.txt"
  grep -q "/imu2 (sensor_msgs/msg/Imu, cdr): 1000 messages" "$w/list.txt"
  # Two Imu topics: --topic is required, and the error lists them.
  out="$w/never.csv"
  pattern="b: 2 sensor_msgs/Imu topics \(/imu, /imu2\): choose one with --topic"
  expect_error "$tool" import "$w/b" --out "$out"
  for bag in "$w/b" "$w/b/b.db3" "$w/split"; do
    imp db3 "$bag" --topic /imu
    grep -q "timed by header.stamp" "$work/imp.txt"
    imp db3 "$bag" --topic /imu --temp-topic /imu_temp
    grep -Eq "temperature: /imu_temp \(200 readings\).* [0-9]+ IMU samples before the first reading left out" "$work/imp.txt" ||
      grep -Eq "temperature: /imu_temp \(100 readings\)" "$work/imp.txt"
    imp db3 "$bag" --topic /imu2
  done
  grep -q "2 files" "$work/imp.txt"
  # A rosbag2 directory with the MCAP storage, read back by rosbags' rosbag2 reader.
  "$tool" import "$w/mdir" --list | grep -q "MCAP.*4 topics"
  imp db3 "$w/mdir" --topic /imu --temp-topic /imu_temp
  imp db3 "$w/zero" --topic /imu --temp-topic /imu_temp
  grep -q "timed by the bag's receive times (every header.stamp is zero)" "$work/imp.txt"
  grep -q "nearest earlier reading by receive time" "$work/imp.txt"
  for bag in "$w/z.mcap" "$w/l.mcap" "$w/n.mcap"; do
    imp mcap "$bag" --topic /imu
    imp mcap "$bag" --topic /imu --temp-topic /imu_temp
    imp mcap "$bag" --topic /imu2
  done
  "$tool" import "$w/r_bz2.bag" --list > "$w/list.txt"
  grep -q "ROS 1 bag (format 2.0), 4 topics" "$w/list.txt"
  grep -q "/imu (sensor_msgs/Imu, ros1): 2000 messages" "$w/list.txt"
  for bag in "$w/r_none.bag" "$w/r_bz2.bag" "$w/r_lz4.bag" "$w/r_zero.bag"; do
    imp bag1 "$bag" --topic /imu
    imp bag1 "$bag" --topic /imu --temp-topic /imu_temp
    imp bag1 "$bag" --topic /imu2
  done
  imp bag1 "$w/r_zero.bag" --topic /imu --temp-topic /imu_temp
  grep -q "timed by the bag's receive times (every header.stamp is zero)" "$work/imp.txt"
  # import -> inspect, and the bag directly through the shared session loading: the same figures.
  "$tool" import "$w/z.mcap" --topic /imu --temp-topic /imu_temp --out "$w/s.csv" -q >/dev/null
  "$tool" inspect "$w/s.csv" > "$w/insp.txt"
  "$tool" inspect "$w/z.mcap" --topic /imu --temp-topic /imu_temp > "$w/insp2.txt"
  diff <(sed "s|$w/s.csv|BAG|g" "$w/insp.txt") <(sed "s|$w/z.mcap|BAG|g" "$w/insp2.txt")
  echo "ref: all passed"
}

errors() {
  venv
  local w="$work/err" cut size f
  rm -rf "$w" && mkdir -p "$w"
  $gen write db3 "$w/b" 5
  $gen write mcap "$w/z.mcap" 5 --compression zstd
  $gen write mcap "$w/n.mcap" 5 --compression none
  out="$w/never.csv"
  # Truncated .db3: refused before SQLite reads it, with the file's size as the offset.
  f="$w/b/b.db3"
  size=$(stat -c %s "$f")
  for cut in 100 4096 $((size / 3)) $((size / 2 + 7)) $((size - 1)); do
    head -c "$cut" "$f" > "$w/cut.db3"
    pattern="cut.db3: byte $cut: SQLite (header|database): truncated"
    expect_error "$tool" import "$w/cut.db3" --topic /imu --out "$out"
  done
  # Corrupt .db3: a message's CDR cut short, a bad encapsulation, a broken page, a topic table
  # that is not rosbag2's.
  python3 - "$f" "$w" <<'PY'
import shutil, sqlite3, sys
src, w = sys.argv[1], sys.argv[2]
for name, sql in [("short", "UPDATE messages SET data = substr(data, 1, 100) WHERE id = 7"),
                  ("encap", "UPDATE messages SET data = X'00030000' || substr(data, 5) WHERE id = 9"),
                  ("notopics", "ALTER TABLE topics RENAME TO t2")]:
    shutil.copy(src, "%s/%s.db3" % (w, name))
    c = sqlite3.connect("%s/%s.db3" % (w, name))
    c.execute(sql)
    c.commit()
    c.close()
c = sqlite3.connect(src)
root = c.execute("SELECT rootpage FROM sqlite_master WHERE name = 'messages'").fetchone()[0]
c.close()
d = bytearray(open(src, "rb").read())
page = int.from_bytes(d[16:18], "big")
d[(root - 1) * page] = 0x77                 # the messages table's root page: no b-tree page type
open(w + "/page.db3", "wb").write(d)
PY
  pattern="short.db3: messages row id 7 \(/imu\): CDR byte [0-9]+: truncated: .*needs 8 bytes"
  expect_error "$tool" import "$w/short.db3" --topic /imu --out "$out"
  pattern="encap.db3: messages row id 9 \(/imu\): CDR byte 0: encapsulation 00 03"
  expect_error "$tool" import "$w/encap.db3" --topic /imu --out "$out"
  pattern="notopics.db3: SQLite: table topics: no such table: topics"
  expect_error "$tool" import "$w/notopics.db3" --topic /imu --out "$out"
  pattern="page.db3: SQLite: table (topics|messages).*(malformed|corrupt)"
  expect_error "$tool" import "$w/page.db3" --topic /imu --out "$out"
  # Truncated MCAP at several offsets (compressed chunks and plain ones).
  for f in "$w/z.mcap" "$w/n.mcap"; do
    size=$(stat -c %s "$f")
    for cut in 8 20 100 1000 $((size / 3)) $((size / 2 + 7)) $((size - 9)) $((size - 1)); do
      head -c "$cut" "$f" > "$w/cut.mcap"
      pattern="cut.mcap: byte [0-9]+: .*(truncated|no closing MCAP magic)"
      expect_error "$tool" import "$w/cut.mcap" --topic /imu --out "$out"
    done
  done
  # Corrupt MCAP: a flipped byte inside a zstd chunk's data, and inside an uncompressed chunk
  # (the CRC), and an unknown compression.
  python3 - "$w" <<'PY'
import sys
w = sys.argv[1]
for src, dst in [("z.mcap", "zflip.mcap"), ("n.mcap", "nflip.mcap")]:
    d = bytearray(open("%s/%s" % (w, src), "rb").read())
    i = d.find(bytes([0x06]) , 8)
    while True:                              # the first Chunk record (opcode 06, sane length)
        n = int.from_bytes(d[i + 1:i + 9], "little")
        if 0 < n < len(d):
            break
        i = d.find(bytes([0x06]), i + 1)
    d[i + 9 + 200] ^= 0x5a
    open("%s/%s" % (w, dst), "wb").write(d)
d = bytearray(open(w + "/z.mcap", "rb").read())
j = d.find(b"zstd")
d[j:j + 4] = b"zzzz"
open(w + "/comp.mcap", "wb").write(d)
PY
  pattern="zflip.mcap: byte [0-9]+: Chunk: (zstd|CRC)"
  expect_error "$tool" import "$w/zflip.mcap" --topic /imu --out "$out"
  pattern="nflip.mcap: byte [0-9]+: Chunk: CRC of the uncompressed records does not match"
  expect_error "$tool" import "$w/nflip.mcap" --topic /imu --out "$out"
  pattern="comp.mcap: byte [0-9]+: Chunk: compression \"zzzz\""
  expect_error "$tool" import "$w/comp.mcap" --topic /imu --out "$out"
  # ROS 1: cut at several offsets, a bz2 chunk with a flipped byte.
  $gen write bag1 "$w/r.bag" 5 --compression bz2
  $gen write bag1 "$w/rn.bag" 5 --compression none
  for f in "$w/r.bag" "$w/rn.bag"; do
    size=$(stat -c %s "$f")
    for cut in 20 100 5000 $((size / 3)) $((size / 2 + 7)) $((size - 1)); do
      head -c "$cut" "$f" > "$w/cut.bag"
      pattern="cut.bag: byte [0-9]+: .*truncated"
      expect_error "$tool" import "$w/cut.bag" --topic /imu --out "$out"
    done
  done
  python3 - "$w" <<'PY'
import sys
w = sys.argv[1]
d = bytearray(open(w + "/r.bag", "rb").read())
i = d.find(b"compression=bz2")
d[i + 300] ^= 0x5a
open(w + "/rflip.bag", "wb").write(d)
PY
  pattern="rflip.bag: byte [0-9]+: chunk: bz2"
  expect_error "$tool" import "$w/rflip.bag" --topic /imu --out "$out"
  # Options.
  pattern="--topic /nope: no such topic \(sensor_msgs/Imu topics: /imu, /imu2\)"
  expect_error "$tool" import "$w/b" --topic /nope --out "$out"
  pattern="--topic /imu_temp is of type sensor_msgs/msg/Temperature"
  expect_error "$tool" import "$w/z.mcap" --topic /imu_temp --out "$out"
  pattern="--temp-topic /imu2 is of type sensor_msgs/msg/Imu"
  expect_error "$tool" import "$w/z.mcap" --topic /imu --temp-topic /imu2 --out "$out"
  pattern="--instance and --device-id apply to ULog and DataFlash"
  expect_error "$tool" import "$w/b" --topic /imu --instance 1 --out "$out"
  pattern="apply to text files"
  expect_error "$tool" import "$w/b" --rate 100 --out "$out"
  # The commands that read sessions fail the same way on a bad bag.
  pattern="short.db3: messages row id 7"
  expect_error "$tool" allan "$w/short.db3" --topic /imu --out "$out"
  echo "errors: all passed"
}

devid() {
  local w="$work/devid" log="$data/px4_roboto_test_ulg/test.ulg" acc gyr
  rm -rf "$w" && mkdir -p "$w"
  # The ids as the listing shows them (decimal before the hex).
  "$tool" import "$log" --list > "$w/list.txt"
  # Instance 1 of this log: accelerometer and gyro with different ids (instance 0 is one chip).
  acc=$(sed -n 's/^  sensor_accel instance 1: .*device id \([0-9]*\) (0x.*/\1/p' "$w/list.txt")
  gyr=$(sed -n 's/^  sensor_gyro instance 1: .*device id \([0-9]*\) (0x.*/\1/p' "$w/list.txt")
  [ -n "$acc" ] && [ -n "$gyr" ] && [ "$acc" != 0 ] && [ "$gyr" != 0 ] ||
    { cat "$w/list.txt"; echo "FAIL: no device ids in the listing"; exit 1; }
  [ "$acc" != "$gyr" ] || { echo "FAIL: the test needs different accel and gyro ids"; exit 1; }
  "$tool" import "$log" --instance 1 --out "$w/u.csv" -q >/dev/null
  grep -qx "# device_id_acc = $acc" "$w/u.csv" || { echo "FAIL: u.csv: no device_id_acc $acc"; exit 1; }
  grep -qx "# device_id_gyr = $gyr" "$w/u.csv" || { echo "FAIL: u.csv: no device_id_gyr $gyr"; exit 1; }
  # The flight log is no calibration session: a simulated one carries the ULog's id lines into
  # the fit (the session CSV reader takes them from any session).
  "$tool" simulate -q --plan default --rate 100 --seed 5 --out "$w/s.csv" >/dev/null
  { grep -x "# device_id_.*" "$w/u.csv"; cat "$w/s.csv"; } > "$w/s_ids.csv"
  "$tool" fit -q "$w/s_ids.csv" --out "$w/p.json" >/dev/null
  "$tool" fit -q "$w/s.csv" --out "$w/p0.json" >/dev/null
  python3 - "$w/p.json" "$acc" "$gyr" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["provenance"]
assert p.get("device_id_acc") == int(sys.argv[2]), p
assert p.get("device_id_gyr") == int(sys.argv[3]), p
PY
  # export without options: the ids from the fit's JSON.
  "$tool" export "$w/p.json" --format px4 --instance 1 -o "$w/a.params" >/dev/null 2>"$w/warn.txt"
  for want in "CAL_ACC1_ID	$acc" "CAL_GYRO1_ID	$gyr" "TC_A1_ID	$acc" "TC_G1_ID	$gyr"; do
    grep -q "^1	1	$want	6\$" "$w/a.params" || { echo "FAIL: a.params: no $want"; cat "$w/a.params"; exit 1; }
  done
  grep -q "# device ids from $w/p.json (the fit's session, read from a PX4 ULog)" "$w/a.params"
  # Without ids in the JSON, from --session (the imported ULog); an option wins over both.
  "$tool" export "$w/p0.json" --format px4 --session "$w/u.csv" -o "$w/b.params" >/dev/null 2>&1
  grep -q "^1	1	CAL_ACC0_ID	$acc	6\$" "$w/b.params"
  grep -q "^1	1	TC_G0_ID	$gyr	6\$" "$w/b.params"
  "$tool" export "$w/p.json" --format px4 --acc-id 77 -o "$w/c.params" >/dev/null 2>&1
  grep -q "^1	1	CAL_ACC0_ID	77	6\$" "$w/c.params"
  grep -q "^1	1	CAL_GYRO0_ID	$gyr	6\$" "$w/c.params"
  # ... and a session without ids gives a file without them (and the export's warning).
  "$tool" export "$w/p0.json" --format px4 -o "$w/d.params" >/dev/null 2>"$w/warn.txt"
  ! grep -q "^1	1	CAL_ACC0_ID" "$w/d.params" || { echo "FAIL: d.params has an id"; exit 1; }
  grep -q "^# NOTE: no accelerometer device id" "$w/d.params"
  echo "devid: all passed (acc $acc, gyro $gyr)"
}

bench() {
  venv
  local f="$work/bench.mcap" mb ours theirs
  # LOG_BENCH_MB-like: ROS_BENCH_MB for a smaller bag to try the script (the figure needs >= 100).
  local mbwant=${ROS_BENCH_MB:-100}
  # About 430 bytes of MCAP per second of the plan is not it: one second is 200 /imu, 50 /imu2,
  # 10 /imu_temp messages, about 85 kB uncompressed.
  $gen write mcap "$f" "$(awk -v m="$mbwant" 'BEGIN { print int(m * 1e6 / 85000) + 1 }')" \
    --compression none
  mb=$(awk -v b="$(stat -c %s "$f")" 'BEGIN { printf "%.1f", b / 1e6 }')
  "$tool" import "$f" --list >/dev/null  # page cache warm for both
  TIMEFORMAT='%U %S'
  { time "$tool" import "$f" --list >/dev/null; } 2>"$work/time.txt"
  ours=$(awk '{ print $1 + $2 }' "$work/time.txt")
  theirs=$($gen bench-read mcap "$f" | awk '{ print $2 }')
  rm -f "$f"
  awk -v mb="$mb" -v o="$ours" -v t="$theirs" 'BEGIN {
    n = "import_rosbag_mb_per_s"
    printf "%s: MCAP (uncompressed chunks) %s MB, CPU time: strapcal %.3f s, mcap-ros2-support %.3f s\n", n, mb, o, t
    printf "BENCH %s %.1f MB/s\n", n, mb / o
    printf "BENCH %s_mcap_ros2 %.2f MB/s\n", n, mb / t
    printf "BENCH %s_ratio %.1f\n", n, t / o }'
}

case "$mode" in
  errors) errors ;;
  ref) ref ;;
  devid) devid ;;
  bench) bench ;;
  *) echo "usage: run_ros.sh errors|ref|devid|bench TOOL WORK [DATA]" >&2; exit 2 ;;
esac
