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

# The host's own DroneCAN port (strapcal --port dronecan:IFACE[,node=N]) against the node, at its
# fixed id 42 before the interop script changes it: read (discovery, then by id), a wrong node id
# and a missing interface refused in one line, zero (the field bias UDS then reads), record
# (RawIMU into a session CSV: 25 Hz, nothing missed, the replayed rest's gravity).
dcan_read() {
  "$tool" read --port dronecan:vcan0 >"$tmp/dr.txt" && cat "$tmp/dr.txt" &&
    grep -q '^name       org.strapcal.imu$' "$tmp/dr.txt" &&
    grep -Eq '^param 12 +field.zero_rate_duration_s' "$tmp/dr.txt" &&
    grep -Eq '^param  0 +uavcan.node_id +42 ' "$tmp/dr.txt" &&
    "$tool" read --port dronecan:vcan0,node=42,host=100 | grep -q '^node       42 on vcan0$'
}
check dronecan_host_read dcan_read
check dronecan_host_wrong_node expect_fail "DroneCAN node 41 did not answer GetNodeInfo on vcan0" \
  "$tool" read --port dronecan:vcan0,node=41
check dronecan_host_no_iface expect_fail "no CAN interface vcan9" "$tool" read --port dronecan:vcan9
dcan_zero() {
  "$tool" zero --port dronecan:vcan0 --lat 45 --duration 2 >"$tmp/dz.txt" && cat "$tmp/dz.txt" &&
    "$tool" read --port can:vcan0 >"$tmp/ur.txt" && grep '^field bias' "$tmp/ur.txt" &&
    [ "$(sed -n 's/^field bias stored: \([-0-9. ]*\) deg.*/\1/p' "$tmp/dz.txt")" = \
      "$(sed -n 's/^field bias \([-0-9. ]*\) deg\/h$/\1/p' "$tmp/ur.txt")" ]
}
check dronecan_host_zero dcan_zero
dcan_record() {
  "$tool" record --port dronecan:vcan0 --duration 3 --out "$tmp/dc.csv" 2>&1 | tee "$tmp/drec.txt" &&
    grep -Eq '^recorded [0-9]+ samples at 25 Hz' "$tmp/drec.txt" && ! grep -q warning "$tmp/drec.txt" &&
    "$venv/bin/python" - "$tmp/dc.csv" <<'PY'
import csv, math, sys
rows = [r for r in csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#"))]
g = sum(math.sqrt(sum(float(r["acc_%s_mps2" % a]) ** 2 for a in "xyz")) for r in rows) / len(rows)
steps = {round((float(b["t_s"]) - float(a["t_s"])) * 1000) for a, b in zip(rows, rows[1:])}
print("%d rows, mean |acc| %.4f m/s^2, steps %s ms" % (len(rows), g, steps))
sys.exit(0 if len(rows) >= 60 and abs(g - 9.80) < 0.05 and steps == {40} else 1)
PY
}
check dronecan_host_record dcan_record

# candump of the whole exchange (-r: no drops on vcan); its 29-bit frames are kept in the logs.
stdbuf -oL candump -L -r 4000000 vcan0 >"$tmp/candump.log" 2>/dev/null &
dumppid=$!
"$venv/bin/python" "$src/tests/vm/dronecan_interop.py" --iface vcan0 --node 42 --image "$tmp/p.bin" \
  --candump-log "$tmp/candump.log" --secret-file "$tmp/key.hex" \
  --flash-cmd "$tool flash $tmp/p.bin --port can:vcan0 --key-file $tmp/key.hex" \
  --restart-cmd "$tmp/restart.sh 1" --bench-cmd "$tmp/restart.sh {speed}" >"$tmp/interop.out" 2>&1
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
