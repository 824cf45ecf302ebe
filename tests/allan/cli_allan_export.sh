#!/bin/sh
# End to end through the tool (tests/allan/stage.cmake): simulate a static session, run
# `strapcal allan` (CSV + SVG plot), then `strapcal export` to Kalibr, PX4 and ArduPilot, and
# check the outputs; bad input must fail with a message and write nothing.
#   cli_allan_export.sh STRAPCAL WORKDIR
set -eu
sc=$1 work=$2
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$sc" simulate -q -o static.csv --plan static --duration 300 --rate 100 --seed 5 \
  --save-truth truth.json
"$sc" allan static.csv --out allan.csv --plot allan.svg --params truth.json > allan.txt
cat allan.txt
grep -q '^# strapcal-allan/1' allan.csv || fail "allan.csv has no magic line"
[ "$(grep -c '^adev,gyr_z,' allan.csv)" -ge 8 ] || fail "too few taus for gyr_z"
grep -q '^term,acc_x,random_walk,m/s^2/sqrt(Hz),1,0,0,[0-9.e-]*,nan,[0-9.e-]*,[0-9.e-]*,1,' allan.csv ||
  fail "acc_x random walk not found in SI units"
grep -q '<svg' allan.svg || fail "allan.svg is not an SVG"

"$sc" export truth.json --format kalibr --allan allan.csv -o imu.yaml
for k in accelerometer_noise_density accelerometer_random_walk gyroscope_noise_density \
         gyroscope_random_walk update_rate; do
  grep -q "^$k: [0-9]" imu.yaml || fail "imu.yaml lacks $k"
done
grep -q '^update_rate: 100 ' imu.yaml || fail "update_rate is not 100"

"$sc" export truth.json --format px4 --session static.csv -o px4.params
grep -q "^1	1	CAL_ACC0_XSCALE	" px4.params || fail "px4: no CAL_ACC0_XSCALE"
grep -q "^1	1	TC_G0_X3_2	" px4.params || fail "px4: no TC_G0_X3_2"
grep -q "^#  session static.csv" px4.params || fail "px4: no session residual"
"$sc" export truth.json --format ardupilot -o ap.parm
grep -q "^INS_TCAL1_GYR3_Z," ap.parm || fail "ardupilot: no INS_TCAL1_GYR3_Z"
grep -q "no gyro scale" ap.parm || fail "ardupilot: does not say it has no gyro scale"

# Bad input: an lsb-only Allan CSV cannot make a Kalibr file; a missing --allan is an error.
"$sc" allan static.csv --out allan_lsb.csv > /dev/null
if "$sc" export truth.json --format kalibr --allan allan_lsb.csv -o bad.yaml 2> err.txt; then
  fail "kalibr export from lsb curves succeeded"
fi
grep -q "Kalibr needs" err.txt || fail "unclear error: $(cat err.txt)"
[ ! -e bad.yaml ] || fail "a failed export left a file"
if "$sc" export truth.json --format kalibr 2> err.txt; then fail "kalibr without --allan succeeded"; fi
grep -q "needs --allan" err.txt || fail "unclear error: $(cat err.txt)"
echo "OK"
