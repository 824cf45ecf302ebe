#!/usr/bin/env bash
# Runs INSIDE the VM (tests/vm/run.sh BUILD guest_dronecan.sh): the device's DroneCAN node beside
# UDS on vcan0, against the Python DroneCAN stack (tests/vm/dronecan_interop.py).
# Each check prints "CHECK <name> PASS|FAIL" to guest.log; `result` holds the failure count.
# Usage: guest_dronecan.sh SRC BUILD LOGDIR VENV
set -u
src=$1 build=$2 logs=$3 venv=$4
log="$logs/guest.log"
exec >"$log" 2>&1
tool="$build/host/strapcal"
dev="$build/firmware/port/linux/strapcal-device"
tmp=$(mktemp -d)
fails=0
t0=$(date +%s)
finish() { echo "$fails" >"$logs/result"; echo "guest: $fails failed, $(( $(date +%s) - t0 )) s"; }
trap finish EXIT

modprobe vcan && ip link add dev vcan0 type vcan && ip link set vcan0 up && modprobe can-isotp ||
  { echo "CHECK kernel_modules FAIL"; fails=1; exit 1; }
echo "CHECK kernel_modules PASS"

echo 00112233445566778899aabbccddeeff >"$tmp/key.hex"
"$tool" image encode "$src/tests/data/params_example.json" -o "$tmp/p.bin" >/dev/null
"$tool" simulate --truth "$src/tests/data/params_example.json" --plan static --duration 60 \
  --rate 200 --seed 3 -q --out "$tmp/rest.csv"

# The device: UDS (ISO-TP on 0x7E0/0x7E8), the compensated stream, and DroneCAN with a
# dynamically allocated node id. restart.sh [SPEED] (re)starts it: a power cycle, on the same
# flash file; the interop script calls it too.
cat >"$tmp/restart.sh" <<SH
#!/bin/bash
[ -f $tmp/dev.pid ] && kill \$(cat $tmp/dev.pid) 2>/dev/null && sleep 0.5
$dev --can vcan0 --flash $tmp/flash.bin --secret-file $tmp/key.hex --stream compensated \\
  --session $tmp/rest.csv --dronecan 0 --rawimu-rate 200 --speed \${1:-1} --quiet </dev/null >/dev/null 2>&1 &
echo \$! >$tmp/dev.pid
for i in \$(seq 40); do $tool read --port can:vcan0 >/dev/null 2>&1 && exit 0; sleep 0.5; done
echo "the device did not come up on vcan0"; exit 1
SH
chmod +x "$tmp/restart.sh"
stop_device() { kill "$(cat "$tmp/dev.pid")" 2>/dev/null; sleep 0.3; }
"$tmp/restart.sh" 1 && "$tool" flash "$tmp/p.bin" --port can:vcan0 --key-file "$tmp/key.hex" &&
  echo "CHECK image_flashed PASS" || { echo "CHECK image_flashed FAIL"; fails=$((fails + 1)); }

"$venv/bin/python" "$src/tests/vm/dronecan_interop.py" --iface vcan0 --image "$tmp/p.bin" \
  --secret-file "$tmp/key.hex" \
  --flash-cmd "$tool flash $tmp/p.bin --port can:vcan0 --key-file $tmp/key.hex" \
  --restart-cmd "$tmp/restart.sh 1" --bench-cmd "$tmp/restart.sh {speed}" >"$tmp/interop.out" 2>&1
rc=$?
cat "$tmp/interop.out"
while read -r _ name res _; do
  echo "CHECK dronecan_$name $res"
  [ "$res" = PASS ] || fails=$((fails + 1))
done < <(grep '^STEP ' "$tmp/interop.out")
[ "$rc" = 0 ] || { echo "CHECK dronecan_interop_exit FAIL (rc $rc)"; fails=$((fails + 1)); }
grep '^BENCH ' "$tmp/interop.out" >"$logs/bench.txt"
stop_device
