#!/usr/bin/env bash
# Shared set-up of the VM guests (tests/vm/guest.sh, guest_dronecan.sh), sourced by them INSIDE
# the VM: arguments, the log, check/expect_fail, the result file, and the test material (a device
# secret, a parameter image, a static raw session). Each check prints "CHECK <name> PASS|FAIL" to
# guest.log; `result` holds the failure count.
# Usage (from a guest): source guest_lib.sh SRC BUILD LOGDIR VENV
set -u
src=$1 build=$2 logs=$3 venv=$4
log="$logs/guest.log"
exec >"$log" 2>&1
tool="$build/host/strapcal"
dev="$build/firmware/port/linux/strapcal-device"
tmp=$(mktemp -d)
fails=0
t0=$(date +%s)
check() {  # check NAME COMMAND...: runs the command, records PASS/FAIL with its output
  local name=$1; shift
  echo "---- $name"
  if "$@" >"$tmp/$name.out" 2>&1; then
    echo "CHECK $name PASS ($(( $(date +%s) - t0 )) s)"
  else
    echo "CHECK $name FAIL"; fails=$((fails + 1))
  fi
  sed 's/^/    /' "$tmp/$name.out" | tail -40
}
expect_fail() {  # expect_fail PATTERN COMMAND...: the command must fail and print PATTERN
  local pat=$1; shift
  if "$@" >"$tmp/ef.out" 2>&1; then echo "unexpectedly succeeded"; cat "$tmp/ef.out"; return 1; fi
  cat "$tmp/ef.out"
  grep -q -- "$pat" "$tmp/ef.out" || { echo "missing message: $pat"; return 1; }
}
finish() { echo "$fails" >"$logs/result"; echo "guest: $fails failed, $(( $(date +%s) - t0 )) s"; }
trap finish EXIT

make_material() {  # the device secret, a wrong one, the example image, a 60 s rest session
  echo 00112233445566778899aabbccddeeff >"$tmp/key.hex"
  echo ffeeddccbbaa99887766554433221100 >"$tmp/wrong.hex"
  "$tool" image encode "$src/tests/data/params_example.json" -o "$tmp/p.bin" >/dev/null
  # The replayed sensor is the unit the example parameters describe, so its compensated output
  # at rest is gravity and the Earth rate (the routines' gates check exactly that).
  "$tool" simulate --truth "$src/tests/data/params_example.json" --plan static --duration 60 \
    --rate 200 --seed 3 -q --out "$tmp/rest.csv"
}
