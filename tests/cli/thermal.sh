#!/usr/bin/env bash
# strapcal fit --thermal as a user runs it: a multi-position session at room temperature and a
# heating/cooling ramp of the same unit give a calibration that `strapcal check` finds far
# better on a third, multi-temperature session than the session's own (exit 0, JSON names what
# each input determined); a ramp alone gives its curves and no parameter set; a session with
# poses given as a ramp, --image with a ramp alone and --temp-order with --thermal are refused
# and write nothing; the real 70-minute ramp of tests/data/real is read through --columns.
set -euo pipefail
tool=$1
real=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$tool" simulate --seed 21 --save-truth "$dir/truth.json" -q -o "$dir/poses.csv"
"$tool" simulate --truth "$dir/truth.json" --plan ramp-cycle --ramp 1.5 --soak 300 --rate 10 \
  --seed 22 -q -o "$dir/ramp.csv"
"$tool" simulate --truth "$dir/truth.json" --plan thermal --rate 50 --seed 23 -q -o "$dir/held.csv"

"$tool" fit "$dir/poses.csv" --thermal "$dir/ramp.csv" --lat 45 -o "$dir/joint.json" \
  --image "$dir/joint.bin" > "$dir/joint.txt"
grep -q "^thermal ramps: 1" "$dir/joint.txt"
grep -q "check on the ramps" "$dir/joint.txt"
"$tool" fit "$dir/poses.csv" --lat 45 -o "$dir/alone.json" -q > /dev/null
python3 - "$dir/joint.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
t = j["thermal"]
assert t["schema"] == "strapcal-thermal/1"
assert t["determined_by"]["ramps"].startswith("bias temperature terms")
assert t["acc_order"] >= 1 and t["gyr_order"] >= 1, (t["acc_order"], t["gyr_order"])
# The bias temperature terms are in the set, with their sigmas.
c = j["gyroscope"]["bias_rad_s"][1][1]
assert c != 0, c
# The calibration range covers the ramp.
assert j["temperature"]["t_min_degc"] < -15 and j["temperature"]["t_max_degc"] > 65, j["temperature"]
for r in t["check_on_ramps"]:
    assert r["gyr_spread_rms_rad_s"]["with"] < 0.2 * r["gyr_spread_rms_rad_s"]["without"], r
PY
rate() { "$tool" check "$1" "$dir/held.csv" --lat 45 | awk '/gyro rate at rest rms/ {print $8}'; }
j=$(rate "$dir/joint.json")
a=$(rate "$dir/alone.json")
echo "held-out thermal session, gyro rate at rest rms: joint $j deg/h, session alone $a deg/h"
python3 -c "import sys; j, a = float(sys.argv[1]), float(sys.argv[2]); assert j < 0.2 * a, (j, a)" "$j" "$a"

# A ramp alone: its curves, no parameter set.
"$tool" fit --thermal "$dir/ramp.csv" -o "$dir/ramp.json" > "$dir/ramp.txt"
grep -q "a ramp alone gives the change of the biases" "$dir/ramp.txt"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['schema']=='strapcal-thermal/1'; assert len(j['legs'])>=3" "$dir/ramp.json"

# Refusals write nothing.
set +e
"$tool" fit --thermal "$dir/ramp.csv" -o "$dir/x.json" --image "$dir/x.bin" > /dev/null 2>&1
[ $? -eq 1 ] || { echo "--image with a ramp alone was not refused"; exit 1; }
"$tool" fit "$dir/poses.csv" --thermal "$dir/poses.csv" -o "$dir/x.json" > "$dir/err.txt" 2>&1
rc=$?
set -e
[ $rc -eq 3 ] || { echo "a session with poses taken as a ramp (exit $rc)"; cat "$dir/err.txt"; exit 1; }
grep -q "not a single-orientation ramp" "$dir/err.txt"
set +e
"$tool" fit "$dir/poses.csv" --thermal "$dir/ramp.csv" --temp-order 2 -o "$dir/x.json" > /dev/null 2>&1
rc=$?
set -e
[ $rc -eq 1 ] || { echo "--temp-order with --thermal accepted (exit $rc)"; exit 1; }
[ ! -e "$dir/x.json" ] && [ ! -e "$dir/x.bin" ] || { echo "a refused run wrote output"; exit 1; }

# A ramp given as the session: refused, with the hint to give it with --thermal.
set +e
"$tool" fit "$dir/ramp.csv" -o "$dir/x.json" > "$dir/err.txt" 2>&1
rc=$?
set -e
[ $rc -eq 3 ] || { echo "a ramp fitted as a multi-position session (exit $rc)"; exit 1; }
grep -q "a thermal ramp? give it with --thermal" "$dir/err.txt"

# The real ramp, read through the session input options.
"$tool" fit --thermal "$real/tofupilot_thermal/imu_raw_data.csv" \
  --columns t_us,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,-,temp_degc \
  -o "$dir/real.json" > "$dir/real.txt"
grep -q "legs: 2 heating, 2 cooling" "$dir/real.txt"
grep -q "hysteresis" "$dir/real.txt"
echo "thermal CLI: ok"
