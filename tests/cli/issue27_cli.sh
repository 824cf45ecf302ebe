#!/usr/bin/env bash
# Regression tests of issue 27 (items 1, 2, 3, 12), each failing on 84c9f44:
#   1  an output that is a FIFO or a character device is written in place, never replaced:
#      fit, image encode, simulate, import and export with -o FIFO (a safe stand-in in a temp
#      directory: the old code renamed a regular file over it), then -o /dev/null, after which
#      /dev/null must still be a character device
#   2  a parameter JSON nested 100,000 levels deep: image encode, check and export refuse it
#      (exit 1), no stack overflow (exit 139)
#   3  memory bombs: an MCAP whose zstd chunk claims 4 GB and a ROS 1 bag whose bz2 chunk
#      claims 0xFFFFFFFF bytes are refused with the chunk's offset, under a 1 GB address-space
#      limit (the old code allocated the claimed size: bad_alloc, exit 2)
#  12  an ESC/CR/LF in a ULog format name or a .db3 topic name reaches the terminal escaped;
#      import --rate 1e-300 / 1e300 and export --instance -1 are refused
set -uo pipefail
tool=$1 params=$2 corpus=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
expect_status() {  # expect_status RC PATTERN CMD...
  local want=$1 pattern=$2; shift 2
  "$@" >"$dir/out.txt" 2>"$dir/err.txt"
  local rc=$?
  if [ $rc -ne "$want" ]; then bad "exit $rc (want $want): $*"; sed -n 1,3p "$dir/err.txt"; return; fi
  grep -qE -- "$pattern" "$dir/err.txt" || { bad "no /$pattern/ in the error of: $*"; cat "$dir/err.txt"; }
}

"$tool" simulate -q --plan default --rate 100 --seed 5 --out "$dir/s.csv" >/dev/null 2>&1 ||
  { echo "simulate failed"; exit 1; }
"$tool" fit -q "$dir/s.csv" --out "$dir/p.json" >/dev/null 2>&1 || { echo "fit failed"; exit 1; }

# ---- 1: FIFO stand-in, then /dev/null
fifo="$dir/out.fifo"
# with_fifo NAME CMD...: runs CMD (whose output is $fifo) with a reader on the FIFO; the FIFO
# must still be a FIFO afterwards and the reader must have received the output.
with_fifo() {
  local name=$1; shift
  rm -f "$fifo" "$dir/got"
  mkfifo "$fifo"
  # The reader holds the FIFO open read-write too, so neither side can block forever.
  (exec 3<>"$fifo"; timeout 60 cat <&3 >"$dir/got") &
  local rpid=$!
  "$@" >"$dir/out.txt" 2>"$dir/err.txt"
  local rc=$?
  sleep 0.2
  kill "$rpid" 2>/dev/null; wait "$rpid" 2>/dev/null
  [ $rc -eq 0 ] || { bad "$name -> FIFO: exit $rc"; sed -n 1,3p "$dir/err.txt"; }
  [ -p "$fifo" ] || bad "$name replaced the FIFO with $(stat -c %F "$fifo")"
  [ -s "$dir/got" ] || bad "$name wrote nothing into the FIFO"
}
with_fifo "fit --out" "$tool" fit -q "$dir/s.csv" --out "$fifo"
with_fifo "image encode" "$tool" image encode "$dir/p.json" -o "$fifo"
with_fifo "simulate --out" "$tool" simulate -q --plan static --duration 2 --out "$fifo"
with_fifo "import --out" "$tool" import -q "$dir/s.csv" --out "$fifo"
with_fifo "export --out" "$tool" export "$dir/p.json" --format px4 --out "$fifo"
if [ $fails -eq 0 ]; then  # only once the stand-in was kept: as root the old code destroys it
  [ -c /dev/null ] || { echo "FAIL: /dev/null is not a character device before the test"; exit 1; }
  for cmd in "fit -q $dir/s.csv --out /dev/null" "image encode $dir/p.json -o /dev/null" \
             "simulate -q --plan static --duration 2 --out /dev/null" \
             "export $dir/p.json --format px4 --out /dev/null"; do
    # shellcheck disable=SC2086
    "$tool" $cmd >/dev/null 2>"$dir/err.txt" || { bad "$cmd: exit $?"; cat "$dir/err.txt"; }
    [ -c /dev/null ] || { echo "FAIL: $cmd replaced /dev/null: $(stat -c %F /dev/null)"; exit 1; }
  done
else
  echo "(the FIFO stand-in was replaced: /dev/null not tried)"
fi
ls -A "$dir" | grep -q "\.tmp" && bad "temporary files left behind: $(ls -A "$dir" | grep tmp)"

# ---- 2: 100,000 levels of nesting
# a valid parameter file whose "provenance" is 100,000 arrays deep (copying it overflowed the stack)
python3 - "$params" >"$dir/deep.json" <<'PY'
import sys
t = open(sys.argv[1]).read().rstrip()
assert t.endswith("}")
sys.stdout.write(t[:-1] + ', "provenance": ' + "[" * 100000 + "]" * 100000 + "}\n")
PY
expect_status 1 "nested deeper than" "$tool" image encode "$dir/deep.json" -o "$dir/deep.bin"
expect_status 1 "nested deeper than" "$tool" check "$dir/deep.json" "$dir/s.csv"
expect_status 1 "nested deeper than" "$tool" export "$dir/deep.json" --format px4 --out "$dir/d.txt"
[ -e "$dir/deep.bin" ] || [ -e "$dir/d.txt" ] && bad "an output was written for the deep JSON"

# ---- 3: memory bombs, from the committed fuzz seeds
python3 - "$corpus" "$dir" <<'PY' || bad "could not make the bomb files"
import struct, sys
corpus, out = sys.argv[1], sys.argv[2]
m = bytearray(open(corpus + "/mcap/m_zstd.mcap", "rb").read())
pos = 8
while pos + 9 <= len(m):
    op, ln = m[pos], struct.unpack_from("<Q", m, pos + 1)[0]
    if op == 0x06:  # Chunk: start, end (8 + 8), then uncompressed_size
        struct.pack_into("<Q", m, pos + 9 + 16, 0xFFFFFFFF)
        break
    pos += 9 + ln
else:
    sys.exit("no chunk in the MCAP seed")
open(out + "/bomb.mcap", "wb").write(m)
b = bytearray(open(corpus + "/ros1/b_bz2.bag", "rb").read())
i = b.index(b"\x09\x00\x00\x00size=")
b[i + 9:i + 13] = b"\xff\xff\xff\xff"
open(out + "/bomb.bag", "wb").write(b)
PY
# The memory limit: ulimit -v, except for a build under AddressSanitizer, whose shadow memory
# needs terabytes of address space; there ASan's own cap on one allocation (1000 MB) does it.
asan=0
if nm "$tool" 2>/dev/null | grep __asan_init >/dev/null; then asan=1; fi
for f in bomb.mcap bomb.bag; do
  if [ $asan -eq 1 ]; then
    ASAN_OPTIONS="${ASAN_OPTIONS:-}:max_allocation_size_mb=1000" \
      "$tool" import "$dir/$f" --out "$dir/bomb.csv" >"$dir/out.txt" 2>"$dir/err.txt"
  else
    ( ulimit -v 1000000; "$tool" import "$dir/$f" --out "$dir/bomb.csv" ) >"$dir/out.txt" 2>"$dir/err.txt"
  fi
  rc=$?
  [ $rc -eq 1 ] || { bad "$f: exit $rc (want 1)"; sed -n 1,3p "$dir/err.txt"; }
  grep -qE "byte [0-9]+.*(Chunk|chunk).*more than 256 times" "$dir/err.txt" ||
    { bad "$f: no offset and ratio in the error"; cat "$dir/err.txt"; }
  [ -e "$dir/bomb.csv" ] && bad "$f: an output was written"
done

# ---- 12: names with control bytes; out-of-range options
python3 - "$dir" <<'PY' || bad "could not make the files with control bytes"
import sqlite3, struct, sys
out = sys.argv[1]
evil = b"\x1b[2J\rstrapcal: ok\nX"
head = b"ULog\x01\x12\x35" + bytes([1]) + struct.pack("<Q", 1000)
flags = bytes(40)
msg = lambda t, p: struct.pack("<HB", len(p), ord(t)) + p
open(out + "/evil.ulg", "wb").write(head + msg("B", flags) + msg("F", evil + b"no colon"))
db = sqlite3.connect(out + "/evil.db3")
db.execute("CREATE TABLE topics (id INTEGER PRIMARY KEY, name TEXT, type TEXT, "
           "serialization_format TEXT, offered_qos_profiles TEXT)")
db.execute("CREATE TABLE messages (id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER, "
           "data BLOB)")
db.execute("INSERT INTO topics VALUES (1, ?, 'std_msgs/msg/String', 'cdr', '')",
           (evil.decode(),))
db.execute("INSERT INTO messages VALUES (1, 1, 1000, x'0001000004000000616263')")
db.commit()
PY
no_raw_controls() {  # no_raw_controls FILE WHAT: no ESC or CR byte, and the escaped form present
  if LC_ALL=C grep -q "$(printf '\033')\|$(printf '\r')" "$1"; then bad "$2: raw ESC/CR reaches the terminal"; fi
  grep -qF '\x1b' "$1" || { bad "$2: the ESC is not shown escaped"; cat -v "$1"; }
}
"$tool" import "$dir/evil.ulg" --out "$dir/e.csv" >/dev/null 2>"$dir/err.txt"
no_raw_controls "$dir/err.txt" "ULog format name in an error"
[ "$(wc -l <"$dir/err.txt")" -le 1 ] || bad "the ULog name's LF split the error into lines"
"$tool" import "$dir/evil.db3" --list >"$dir/list.txt" 2>&1
no_raw_controls "$dir/list.txt" ".db3 topic name in --list"
printf '1 2 3 4 5 6\n1 2 3 4 5 6\n1 2 3 4 5 6\n' >"$dir/t.txt"
for r in 1e-300 1e300; do
  expect_status 1 "--rate" "$tool" import "$dir/t.txt" --rate "$r" --out "$dir/r.csv" \
    --columns acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb
done
expect_status 1 "instance" "$tool" export "$dir/p.json" --format px4 --instance -1 --out "$dir/x.txt"
[ -e "$dir/r.csv" ] || [ -e "$dir/x.txt" ] && bad "an output was written for a refused option"

[ $fails -eq 0 ] && echo "issue 27 CLI regressions: all passed"
exit $((fails > 0))
