#!/usr/bin/env bash
# --db on the device operations, on the device simulator over the local socket bus: flash and
# read record what the device holds afterwards (its serial, the image read back); `db check`
# compares the image read from the device with the one last flashed for its serial (the same:
# no flag; another image flashed since without --db: flagged, exit status 4); flashing an image
# fitted for another serial is refused (nothing changed) unless --force; zero --db records the
# routine and the field bias read back.
# Usage: device_db.sh STRAPCAL STRAPCAL_DEVICE
set -euo pipefail
S=$1 DEV=$2
T=$(mktemp -d)
devpid=
cleanup() {
  [ -n "$devpid" ] && kill "$devpid" 2>/dev/null && wait "$devpid" 2>/dev/null
  if [ -n "${KEEP:-}" ]; then echo "kept $T"; else rm -rf "$T"; fi
}
trap cleanup EXIT
cd "$T"
fail() { echo "FAIL: $*"; exit 1; }
DB=sqlite:$T/dev.db
echo 5ca1ab1e0ddba11c0ffee0123456789a > key
"$S" simulate -q -o s1.csv --seed 61 --save-truth truth.json
"$S" simulate -q -o s2.csv --seed 62 --truth truth.json
"$S" fit s1.csv -q --lat 45 --serial DEV1 -o p1.json --image p1.bin --db "$DB" > /dev/null
"$S" fit s2.csv -q --lat 45 --serial DEV1 -o p2.json --image p2.bin --db "$DB" > /dev/null
"$S" fit s2.csv -q --lat 45 --serial DEV2 -o other.json --image other.bin > /dev/null
"$DEV" --bus "sim:$T/bus.sock" --flash "$T/flash.bin" --secret-file key --session s1.csv \
  --quiet &
devpid=$!
for _ in $(seq 100); do [ -S "$T/bus.sock" ] && break; sleep 0.1; done
P=sim:$T/bus.sock

"$S" flash p1.bin --port "$P" --key-file key --db "$DB" > flash.txt || fail "$(cat flash.txt)"
grep -q "recorded as run" flash.txt || fail "flash --db did not record: $(cat flash.txt)"
"$S" read --port "$P" --db "$DB" > read.txt
grep -q "recorded as run" read.txt || fail "read --db did not record"
# --sigma 100: this test is about the image; the two fits' changes are cli_db.sh's.
"$S" db check DEV1 --db "$DB" --sigma 100 --json > c1.json || fail "db check flagged: $(cat c1.json)"
python3 - <<PY
import json, sqlite3
c = json.load(open("c1.json"))
assert c["device_image"]["checked"] and c["device_image"]["same"], c
db = sqlite3.connect("$T/dev.db")
img = open("p1.bin", "rb").read().hex()
rows = db.execute("SELECT kind, image_hex FROM runs WHERE serial = 'DEV1' AND kind IN ('flash', 'read') ORDER BY id").fetchall()
assert [k for k, _ in rows] == ["flash", "read"], rows
assert all(h == img for _, h in rows), "the recorded image is not the one flashed"
PY
# Another unit's image: refused, the device keeps p1.
set +e
"$S" flash other.bin --port "$P" --key-file key > other.txt 2>&1
rc=$?
set -e
[ $rc != 0 ] && grep -q 'the image is for serial "DEV2" but the device is "DEV1"' other.txt ||
  fail "another serial's image: exit $rc $(cat other.txt)"
# p2 flashed without --db, then read with --db: the device no longer holds the recorded image.
"$S" flash p2.bin --port "$P" --key-file key > /dev/null
"$S" read --port "$P" --db "$DB" > /dev/null
set +e
"$S" db check DEV1 --db "$DB" --sigma 100 > c2.txt
rc=$?
set -e
[ $rc = 4 ] && grep -q "DIFFERS FROM the one flashed" c2.txt || fail "exit $rc: $(cat c2.txt)"
"$S" flash other.bin --port "$P" --key-file key --force > /dev/null || fail "--force refused"
# zero --db on a sensor at rest (a static session replayed 5x faster): the routine's bias and the
# field bias read back afterwards are recorded, and agree.
kill "$devpid"
wait "$devpid" 2>/dev/null || true
rm -f "$T/bus.sock"
"$S" simulate -q -o still.csv --plan static --duration 120 --seed 63 --truth truth.json
"$DEV" --bus "sim:$T/bus.sock" --flash "$T/flash.bin" --secret-file key --session still.csv \
  --speed 5 --quiet &
devpid=$!
for _ in $(seq 100); do [ -S "$T/bus.sock" ] && break; sleep 0.1; done
"$S" zero --port "$P" --key-file key --lat 45 --duration 10 --db "$DB" > zero.txt 2>&1 ||
  fail "zero: $(cat zero.txt)"
python3 - <<PY
import json, sqlite3
db = sqlite3.connect("$T/dev.db")
rows = db.execute("SELECT serial, stats_json FROM runs WHERE kind = 'zero'").fetchall()
assert len(rows) == 1 and rows[0][0] == "DEV2", rows
st = json.loads(rows[0][1])
assert st["committed"] == 1 and st["routine_bias_rad_s"] == st["field_bias_rad_s"], st
PY
echo "device_db passed"
