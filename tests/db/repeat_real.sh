#!/usr/bin/env bash
# strapcal db repeatability on real data: the five MPU-9150 sessions of tests/data/real/
# mikoff_mpu9150 are five different units (one rig, recorded together), fitted here under one
# serial on purpose. Their parameters differ from unit to unit by far more than one fit's sigma,
# so the ratio must be well above 1 (median > 3; measured 6.7, acc biases 9-105): the command
# tells "not repeatable" from noise on real recordings. No real unit in ../shared/data/real has
# several calibration sessions of its own (docs/db.md, "Repeatability"). Usage:
# repeat_real.sh STRAPCAL REAL_DIR
set -euo pipefail
S=$1 R=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
for k in 0 1 2 3 4; do
  "$S" import "$R/mikoff_mpu9150/imu$k.log" --out "imu$k.csv" --rate 100 \
    --columns acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_rad_s,gyr_y_rad_s,gyr_z_rad_s > /dev/null
  "$S" fit "imu$k.csv" -q --serial MPU9150-RIG -o "p$k.json" --db "sqlite:$T/r.db" > /dev/null
done
"$S" db repeatability MPU9150-RIG --db "sqlite:$T/r.db" | tail -n 1
"$S" db repeatability MPU9150-RIG --db "sqlite:$T/r.db" --json > rep.json
python3 - <<'PY'
import json
r = json.load(open("rep.json"))
assert r["runs"] == 5, r["runs"]
ratio = {p["name"]: p["ratio"] for p in r["params"]}
assert len(ratio) >= 15, ratio
# The median over the terms the units really differ in: the 9 g-sensitivity terms of these
# parts lie at or below one fit's sigma (ratios 0.5-1.2), so they say nothing of repeatability.
import statistics
core = [v for k, v in ratio.items() if not k.startswith("gyr.g_sens")]
assert statistics.median(core) > 3, (statistics.median(core), r["median_ratio"])
assert min(ratio["acc.bias.%s.c0" % a] for a in "xyz") > 3, ratio
print("five real units: median ratio %.2f" % r["median_ratio"])
PY
echo "repeat_real passed"
