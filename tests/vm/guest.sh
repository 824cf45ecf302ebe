#!/usr/bin/env bash
# Runs INSIDE the VM (tests/vm/run.sh): Debian's kernel with vcan, can-isotp, i2c-dev, i2c-stub.
# Each check prints "CHECK <name> PASS|FAIL" to guest.log; `result` holds the failure count.
# Usage: guest.sh SRC BUILD LOGDIR VENV
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=guest_lib.sh
source "$here/guest_lib.sh" "$@"

setup_kernel() {
  modprobe vcan && ip link add dev vcan0 type vcan && ip link set vcan0 up && modprobe can-isotp &&
    modprobe i2c-dev && modprobe i2c-stub chip_addr=0x68 && ip -details link show vcan0
}
check kernel_modules setup_kernel
i2cbus=$(i2cdetect -l | awk '/stub/ {sub("i2c-", "", $1); print $1; exit}')
echo "i2c-stub is /dev/i2c-$i2cbus"

make_material

start_device() {  # start_device STREAM-MODE
  "$dev" --can vcan0 --flash "$tmp/flash.bin" --secret-file "$tmp/key.hex" --stream "$1" \
    --session "$tmp/rest.csv" --quiet &
  devpid=$!
  # Ready when it answers a read (the guest is slow under TCG: do not race its start-up).
  for _ in $(seq 40); do "$tool" read --port can:vcan0 >/dev/null 2>&1 && return 0; sleep 0.5; done
  echo "the device did not come up on vcan0"
}
stop_device() { kill "$devpid" 2>/dev/null; wait "$devpid" 2>/dev/null; }

# 1. The flash / verify / reset cycle over the kernel's ISO-TP (host) and the firmware's own
#    ISO-TP on CAN_RAW (device), captured with candump for the frame-by-frame check.
start_device off
candump -L -r 4000000 vcan0 >"$tmp/capture.log" &
dumppid=$!
sleep 0.5
flash_cycle() {
  "$tool" flash "$tmp/p.bin" --port can:vcan0 --key-file "$tmp/key.hex" --stats &&
    "$tool" read --port can:vcan0 --image-out "$tmp/back.bin" && cmp "$tmp/p.bin" "$tmp/back.bin"
}
check can_flash_verify_reset flash_cycle
sleep 0.5
kill "$dumppid"; wait "$dumppid" 2>/dev/null
cp "$tmp/capture.log" "$logs/candump.log"
check candump_frames /usr/bin/python3 "$src/tests/vm/check_candump.py" "$tmp/capture.log"

# 2. Refusals: wrong key, invalid image; the old parameters stay.
/usr/bin/python3 - "$tmp/p.bin" "$tmp/bad.bin" <<'PY'
import sys
b = bytearray(open(sys.argv[1], 'rb').read()); b[60] ^= 0x01
open(sys.argv[2], 'wb').write(b)
PY
check can_wrong_key_refused expect_fail "security access denied" \
  "$tool" flash "$tmp/p.bin" --port can:vcan0 --key-file "$tmp/wrong.hex"
check can_invalid_image_refused expect_fail "" \
  "$tool" flash "$tmp/bad.bin" --port can:vcan0 --key-file "$tmp/key.hex"
still_old() { "$tool" read --port can:vcan0 --image-out "$tmp/back2.bin" && cmp "$tmp/p.bin" "$tmp/back2.bin"; }
check can_old_parameters_kept still_old
stop_device

# 3. A raw UDS request with isotpsend, answered to isotprecv (ReadDataByIdentifier F195).
start_device off
raw_uds() {
  timeout 5 isotprecv -s 7E0 -d 7E8 -p CC vcan0 >"$tmp/recv.txt" &
  local rp=$!
  sleep 0.3
  echo "22 F1 95" | isotpsend -s 7E0 -d 7E8 -p CC:CC vcan0
  wait "$rp"
  cat "$tmp/recv.txt"
  # 62 F1 95 then the ASCII "strapcal-fw"
  grep -qi "^62 F1 95 73 74 72 61 70 63 61 6C 2D 66 77" "$tmp/recv.txt"
}
check isotpsend_isotprecv_raw_uds raw_uds

# 4. udsoncan + can-isotp (PyPI): a client nobody here wrote; and proof it fails when broken.
check udsoncan_interop "$venv/bin/python" "$src/tests/vm/uds_interop.py" --secret-file "$tmp/key.hex" --image "$tmp/p.bin"
stop_device; start_device off
# The wrong key must be refused as a wrong key (0x35), not for a delay still running (0x37).
check udsoncan_detects_broken_key expect_fail "STEP security_access FAIL NRC 0x35" \
  "$venv/bin/python" "$src/tests/vm/uds_interop.py" --secret-file "$tmp/key.hex" --image "$tmp/p.bin" --break key
stop_device; start_device off
# The wrong key above was the last one checked before this restart: the device now runs the
# ISO 14229-1 power-up delay (10 s, no seed; docs/protocol.md); the client waits it out.
check udsoncan_detects_broken_did expect_fail "STEP read_image FAIL" \
  "$venv/bin/python" "$src/tests/vm/uds_interop.py" --secret-file "$tmp/key.hex" --image "$tmp/p.bin" --break did
stop_device

# 5. Record and zero-rate over CAN with the sample stream on.
start_device both
record_can() {
  "$tool" record --port can:vcan0 --duration 2 --out "$tmp/rec.csv" &&
    n=$(grep -vc '^#' "$tmp/rec.csv") && echo "$n rows" && [ "$n" -ge 300 ]
}
check can_record record_can
check can_zero_rate "$tool" zero --port can:vcan0 --key-file "$tmp/key.hex" --lat 45 --duration 4
stop_device

# 6. I2C: every register write and read strapcal issues for a flash, replayed through the host's
#    i2c-dev backend onto i2c-stub and checked byte by byte with i2cget / i2cset.
if [ -x "$build/tests/vm_i2c_replay" ] && [ -n "$i2cbus" ]; then
  check i2c_stub_block_transfers /usr/bin/python3 "$src/tests/vm/i2c_check.py" "$build" "$tmp" "$i2cbus" "$dev"
else
  echo "CHECK i2c_stub_block_transfers FAIL (no i2c-stub bus or no replay tool)"; fails=$((fails + 1))
fi

# 7. libgpiod paths: this kernel has no GPIO simulator, so the error handling is what is tested.
check gpio_no_such_chip expect_fail "no GPIO chip gpiochip7" \
  "$tool" flash "$tmp/p.bin" --port can:vcan0 --key-file "$tmp/key.hex" --reset-gpio gpiochip7:3
check gpio_bad_spec expect_fail "expected CHIP:LINE" \
  "$tool" flash "$tmp/p.bin" --port can:vcan0 --key-file "$tmp/key.hex" --reset-gpio nonsense

# 8. Transport errors are one clear line.
check can_no_interface expect_fail "no CAN interface can9" "$tool" read --port can:can9
check can_no_response expect_fail "no response from" "$tool" read --port can:vcan0
