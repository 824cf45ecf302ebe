#!/usr/bin/env bash
# Issue 27 item 8 on the device simulator (no VM): `zero` right after a flash (the device's
# motion detector restarts at "moving") waits for the device to see the sensor still instead of
# refusing; `reversal` names the pose just measured ("pose 1 of 2 measured", not "2 of 2") and,
# when the sensor is never turned, says that the rotation is missing; a window longer than 10 s
# shows its progress on stderr (not a terminal: every 10 s).
# Usage: field_start.sh STRAPCAL STRAPCAL_DEVICE
set -euo pipefail
S=$1 DEV=$2
T=$(mktemp -d)
devpid=
cleanup() {
  [ -n "$devpid" ] && kill "$devpid" 2>/dev/null && wait "$devpid" 2>/dev/null
  rm -rf "$T"
}
trap cleanup EXIT
cd "$T"
fail() { echo "FAIL: $*"; exit 1; }
echo 5ca1ab1e0ddba11c0ffee0123456789a > key
"$S" simulate -q -o s1.csv --seed 71 --save-truth truth.json
"$S" simulate -q -o still.csv --plan static --duration 400 --seed 72 --truth truth.json
"$S" fit s1.csv -q --lat 45 --serial Z1 -o p.json --image p.bin > /dev/null
# start_device SPEED: the simulator replaying the still session (a power-up of the device).
start_device() {
  if [ -n "$devpid" ]; then kill "$devpid"; wait "$devpid" 2>/dev/null || true; fi
  rm -f "$T/bus.sock"
  "$DEV" --bus "sim:$T/bus.sock" --flash "$T/flash.bin" --secret-file key --session still.csv \
    --speed "$1" --quiet &
  devpid=$!
  for _ in $(seq 100); do [ -S "$T/bus.sock" ] && break; sleep 0.1; done
}
P=sim:$T/bus.sock
start_device 1
"$S" flash p.bin --port "$P" --key-file key > flash.txt 2>&1 || fail "flash: $(cat flash.txt)"
# Right after the flash (a reset), in real time: refused before with "keep the sensor still (and
# calibrated)". A window of 12 s shows its progress (not a terminal: at 10 s).
"$S" zero --port "$P" --key-file key --lat 45 --duration 12 > zero.txt 2> zero.err ||
  fail "zero right after a flash: $(cat zero.txt zero.err)"
grep -q "field bias stored" zero.txt || fail "zero: $(cat zero.txt zero.err)"
grep -q "^measuring pose 1 of 1: 10 s (window 12 s of device time)" zero.err ||
  fail "no progress line: $(cat zero.err)"
echo "zero after a flash: $(tr '\n' ' ' < zero.err)"
# Right after a power-up, 5x faster: a reversal whose sensor is never turned: the first pose is
# measured, then the device waits for the turn (60 s of device time) and aborts.
start_device 5
set +e
"$S" reversal --port "$P" --key-file key --lat 45 --duration 5 --yes > rev.txt 2> rev.err
rc=$?
set -e
[ $rc = 5 ] || fail "reversal without a turn: exit $rc: $(cat rev.txt rev.err)"
grep -q "pose 1 of 2 measured. Rotate the sensor by 180 deg" rev.err || fail "prompt: $(cat rev.err)"
grep -q "pose 2 of 2 measured" rev.err && fail "pose 2 announced before it was measured: $(cat rev.err)"
grep -q "the rotation is missing" rev.err || fail "the abort does not name the rotation: $(cat rev.err)"
echo "reversal: $(tail -1 rev.err)"
echo "field_start passed"
