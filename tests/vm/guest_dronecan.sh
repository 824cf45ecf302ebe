#!/usr/bin/env bash
# Runs INSIDE the VM (tests/vm/run.sh BUILD guest_dronecan.sh): the device's DroneCAN node beside
# UDS on vcan0, against the Python DroneCAN stack (tests/vm/dronecan_interop.py).
# Each check prints "CHECK <name> PASS|FAIL" to guest.log; `result` holds the failure count.
# Usage: guest_dronecan.sh SRC BUILD LOGDIR VENV
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=guest_lib.sh
source "$here/guest_lib.sh" "$@"

dcan_kernel() { modprobe vcan && ip link add dev vcan0 type vcan && ip link set vcan0 up && modprobe can-isotp; }
check kernel_modules dcan_kernel
make_material

# The device: UDS (ISO-TP on 0x7E0/0x7E8), the compensated stream, and DroneCAN with the fixed
# node id 42 until a saved uavcan.node_id overrides it. restart.sh [SPEED] (re)starts it: a power
# cycle, on the same flash file; the interop script calls it too.
cat >"$tmp/restart.sh" <<SH
#!/bin/bash
[ -f $tmp/dev.pid ] && kill \$(cat $tmp/dev.pid) 2>/dev/null && sleep 0.5
$dev --can vcan0 --flash $tmp/flash.bin --secret-file $tmp/key.hex --stream compensated \\
  --session $tmp/rest.csv --dronecan 42 --rawimu-rate 25 --speed \${1:-1} </dev/null >/dev/null 2>>$logs/device.log &
echo \$! >$tmp/dev.pid
for i in \$(seq 40); do $tool read --port can:vcan0 >/dev/null 2>&1 && exit 0; sleep 0.5; done
echo "the device did not come up on vcan0"; exit 1
SH
chmod +x "$tmp/restart.sh"
flash_image() { "$tmp/restart.sh" 1 && "$tool" flash "$tmp/p.bin" --port can:vcan0 --key-file "$tmp/key.hex"; }
check image_flashed flash_image

# candump of the whole exchange (-r: no drops on vcan); its 29-bit frames are kept in the logs.
stdbuf -oL candump -L -r 4000000 vcan0 >"$tmp/candump.log" 2>/dev/null &
dumppid=$!
"$venv/bin/python" "$src/tests/vm/dronecan_interop.py" --iface vcan0 --node 42 --image "$tmp/p.bin" \
  --candump-log "$tmp/candump.log" --secret-file "$tmp/key.hex" \
  --flash-cmd "$tool flash $tmp/p.bin --port can:vcan0 --key-file $tmp/key.hex" \
  --restart-cmd "$tmp/restart.sh 1" >"$tmp/interop.out" 2>&1
cp "$tmp/candump.log" "$logs/candump_full.log"
rc=$?
kill "$dumppid" 2>/dev/null
grep -E ' vcan0 [0-9A-F]{8}#' "$tmp/candump.log" | grep -v ' 0803EB' | head -20000 >"$logs/candump_dronecan.log"
cat "$tmp/interop.out"
while read -r _ name res _; do
  echo "CHECK dronecan_$name $res"
  [ "$res" = PASS ] || fails=$((fails + 1))
done < <(grep '^STEP ' "$tmp/interop.out")
[ "$rc" = 0 ] || { echo "CHECK dronecan_interop_exit FAIL (rc $rc)"; fails=$((fails + 1)); }
grep '^BENCH ' "$tmp/interop.out" >"$logs/bench.txt"
kill "$(cat "$tmp/dev.pid")" 2>/dev/null
