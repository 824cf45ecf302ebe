#!/usr/bin/env bash
# strapcal's main job (README "Quick start", line 1): from a fresh clone to a calibrated,
# flashed and verified sensor, on the device simulator over the local socket bus (no hardware).
#   1. simulate a factory thermal session of a unit with realistic errors;
#   2. fit it (strapcal fit --report --image);
#   3. flash the image to strapcal-device (strapcal flash, with the device's key);
#   4. record the device's compensated stream of a fresh validation session (strapcal record);
#   5. check it (strapcal check), before vs after;
#   6. run the in-field zero-rate routine (strapcal zero) on the sensor at rest;
#   7. print the before/after table and where the files are.
# Options (environment): SC_DEMO_OUT (default out/demo), SC_DEMO_SEED (default 2026),
# SC_PORT (default sim:<out>/bus.sock; e.g. can:can0 or i2c:/dev/i2c-1@0x68 for real hardware:
# then no simulator is started and the sensor must be present), SC_KEY_FILE (device secret).
set -euo pipefail
cd "$(dirname "$0")/.."
t_start=$(date +%s)
bash scripts/deps.sh build
cmake --preset host >/dev/null
cmake --build --preset host -j"$(nproc)" --target strapcal strapcal-device >/dev/null
t_built=$(date +%s)
tool=$PWD/build/host/host/strapcal
device=$PWD/build/host/firmware/port/linux/strapcal-device
out=$(mkdir -p "${SC_DEMO_OUT:-out/demo}" && cd "${SC_DEMO_OUT:-out/demo}" && pwd)
seed=${SC_DEMO_SEED:-2026}
lat=45
port=${SC_PORT:-sim:$out/bus.sock}
key=${SC_KEY_FILE:-$out/device.key}
[ -f "$key" ] || echo 5ca1ab1e0ddba11c0ffee0123456789a >"$key"
speed=5  # the simulator replays its sensor 5x faster than real time
devpid=
cleanup() { [ -n "$devpid" ] && kill "$devpid" 2>/dev/null && wait "$devpid" 2>/dev/null; true; }
trap cleanup EXIT
start_device() {  # start_device SESSION.csv: (re)start the simulated sensor replaying SESSION
  [ "${port%%:*}" = sim ] || return 0
  cleanup
  "$device" --bus "$port" --flash "$out/device-flash.bin" --secret-file "$key" \
    --session "$1" --speed "$speed" --quiet &
  devpid=$!
  for _ in $(seq 50); do [ -S "${port#sim:}" ] && break; sleep 0.1; done
}
say() { printf '\n== %s\n' "$*"; }

say "1. simulate a factory thermal session (seed $seed)"
"$tool" simulate --plan thermal --seed "$seed" --lat "$lat" --out "$out/factory.csv" \
  --save-truth "$out/truth.json"
say "2. fit the full model"
"$tool" fit "$out/factory.csv" --lat "$lat" --serial "SIM-$seed" --out "$out/params.json" \
  --image "$out/params.bin" --report "$out/report.html" --truth "$out/truth.json" -q \
  | tee "$out/fit.log"
say "3. flash the image to the sensor ($port)"
"$tool" simulate --truth "$out/truth.json" --seed $((seed + 1)) --lat "$lat" -q \
  --out "$out/validation.csv"
start_device "$out/validation.csv"
"$tool" flash "$out/params.bin" --port "$port" --key-file "$key" --any-serial
say "4. record the compensated stream of a fresh validation session"
start_device "$out/validation.csv"  # restart: the replay begins with the session's first sample
len_s=$(awk -F, '!/^#/ && NR > 1 {t = $1} END {printf "%d", t}' "$out/validation.csv")
"$tool" record --port "$port" --duration "$(( len_s / speed - 1 ))" --out "$out/recorded.csv" \
  --also-raw "$out/recorded-raw.csv"
say "5. check: raw (nominal sensitivity) vs the device's compensated output"
python3 scripts/demo_table.py identity "$out/params.json" "$out/identity.json"
"$tool" check "$out/params.json" "$out/recorded-raw.csv" | tee "$out/check-raw.log" | tail -8
"$tool" check "$out/identity.json" "$out/recorded.csv" >"$out/check-device.log"
say "6. in-field zero-rate routine (sensor at rest on the vehicle)"
"$tool" simulate --truth "$out/truth.json" --plan static --duration 120 --seed $((seed + 2)) \
  --lat "$lat" -q --out "$out/rest.csv"
start_device "$out/rest.csv"
sleep 1
"$tool" zero --port "$port" --key-file "$key" --lat "$lat" --duration 20 | tee "$out/zero.log"
cleanup
devpid=
say "before / after"
python3 scripts/demo_table.py table "$out" | tee "$out/table.txt"
t_end=$(date +%s)
cat <<EOF2

report      $out/report.html
parameters  $out/params.json (fitted, with uncertainties)   image $out/params.bin
truth       $out/truth.json (the simulated unit)            sessions $out/*.csv
demo took $((t_end - t_built)) s after the build ($((t_built - t_start)) s to build)
EOF2
