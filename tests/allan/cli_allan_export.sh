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

grep -q "session has motions" allan.txt && fail "allan warns about motions on a static session"
grep -q "^# motion=" allan.csv && fail "a static session's Allan CSV has a motion line"

# Without device ids PX4 would reset the slot: written, but with a warning on stderr and in
# the file.
"$sc" export truth.json --format px4 --session static.csv -o px4.params 2> px4.err
grep -q "^1	1	CAL_ACC0_XSCALE	" px4.params || fail "px4: no CAL_ACC0_XSCALE"
grep -q "^1	1	TC_G0_X3_2	" px4.params || fail "px4: no TC_G0_X3_2"
grep -q "^#  session static.csv" px4.params || fail "px4: no session residual"
grep -q "^warning: no accelerometer device id" px4.err || fail "px4: no warning without ids"
grep -q "^1	1	CAL_ACC0_ID" px4.params &&
  fail "px4: an id was written that nobody gave"
grep -q "^# NOTE: no accelerometer device id" px4.params || fail "px4: no NOTE without ids"
# With ids, a slot and a driver rotation.
"$sc" export truth.json --format px4 --acc-id 2490378 --gyro-id 2490634 --instance 1 \
  --rotation ROTATION_YAW_90 -o px4b.params 2> px4b.err
for n in "CAL_ACC1_ID	2490378	6" "TC_A1_ID	2490378	6" "CAL_GYRO1_ID	2490634	6" \
         "TC_G1_ID	2490634	6" "TC_A_ENABLE	1	6" "CAL_GYRO1_ZOFF	"; do
  grep -q "^1	1	$n" px4b.params || fail "px4: no '$n'"
done
grep -q "CAL_ACC0" px4b.params && fail "px4: slot 1 export writes slot 0"
[ ! -s px4b.err ] || fail "px4: warnings although the ids were given: $(cat px4b.err)"
grep -q "^# driver (chip-to-board) rotation: ROTATION_YAW_90 / Yaw90 (2)" px4b.params ||
  fail "px4: rotation not stated"
"$sc" export truth.json --format ardupilot -o ap.parm 2> ap.err
grep -q "^INS_TCAL1_GYR3_Z," ap.parm || fail "ardupilot: no INS_TCAL1_GYR3_Z"
grep -q "no gyro scale" ap.parm || fail "ardupilot: does not say it has no gyro scale"
grep -q "^INS_GYR_CAL,0$" ap.parm || fail "ardupilot: INS_GYR_CAL 0 not written"
grep -q "^INS_GYROFFS_X," ap.parm || fail "ardupilot: no INS_GYROFFS_X"
"$sc" export truth.json --format ardupilot --instance 2 --acc-id 11 --gyro-id 12 \
  --rotation Yaw90Roll180 -o ap2.parm
for n in "INS_ACC2_ID,11" "INS_GYR2_ID,12" "INS_ACC2OFFS_X," "INS_ACC2SCAL_Z," "INS_GYR2OFFS_Y," \
         "INS_ACC2_CALTEMP," "INS_GYR2_CALTEMP," "INS_TCAL2_ENABLE,1" "INS_TCAL2_ACC3_Z,"; do
  grep -q "^$n" ap2.parm || fail "ardupilot: no '$n'"
done
grep -q "^INS_ACCOFFS\|^INS_TCAL1" ap2.parm && fail "ardupilot: IMU 2 export writes IMU 1"
"$sc" export truth.json --format ardupilot --ap-keep-gyro-cal -o ap3.parm 2> ap3.err
grep -q "^INS_GYR_CAL" ap3.parm && fail "ardupilot: INS_GYR_CAL written with --ap-keep-gyro-cal"
grep -q "^warning: INS_GYR_CAL is left as on the vehicle" ap3.err || fail "no keep-gyro-cal warning"
# Bad slot or rotation: an error, nothing written.
for bad in "--format px4 --instance 4" "--format ardupilot --instance 0" \
           "--format px4 --rotation Yaw91"; do
  # shellcheck disable=SC2086
  if "$sc" export truth.json $bad -o bad.params 2> err.txt; then fail "export $bad succeeded"; fi
  grep -q "slots\|rotation\|not in range" err.txt || fail "unclear error for $bad: $(cat err.txt)"
  [ ! -e bad.params ] || fail "a failed export ($bad) left a file"
done

# A calibration session (rests and turns): allan warns, the Kalibr export refuses it unless
# --force.
"$sc" simulate -q -o moving.csv --plan default --rate 50 --seed 6 --save-truth mtruth.json
"$sc" allan moving.csv --out mallan.csv --params mtruth.json > mallan.txt
grep -q "^warning: the session has motions" mallan.txt || fail "allan does not warn on motions"
grep -q "^# motion=" mallan.csv || fail "no motion line in the Allan CSV"
if "$sc" export mtruth.json --format kalibr --allan mallan.csv -o m.yaml 2> err.txt; then
  fail "kalibr export of a moving session succeeded"
fi
grep -q "had motions" err.txt || fail "unclear error: $(cat err.txt)"
[ ! -e m.yaml ] || fail "a refused kalibr export left a file"
"$sc" export mtruth.json --format kalibr --allan mallan.csv --force -o m.yaml 2> err.txt
grep -q "^# WARNING: written with --force" m.yaml || fail "forced kalibr file does not say so"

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
