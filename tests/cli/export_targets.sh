#!/usr/bin/env bash
# strapcal export as the readers take it (issue 29 item 4, docs/export.md): the QGroundControl
# .params file carries --sysid/--compid in every row (QGC refuses a file whose Vehicle-Id is not
# the vehicle's MAV_SYS_ID); the ArduPilot file names every IMU slot the board needs
# calibrated and warns when ids or slots are missing; OpenVINS gets its noise under imu0: and
# VINS-Fusion its top-level keys, each parsed back here with a YAML reader.
set -euo pipefail
tool=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
fail() { echo "FAIL: $*" >&2; exit 1; }
"$tool" export --help > help.txt
grep -q "openvins" help.txt || fail "export --help does not list openvins"
grep -q "vins-fusion" help.txt || fail "export --help does not list vins-fusion"
grep -q -- "--sysid" help.txt || fail "export --help does not list --sysid"

"$tool" simulate -q -o static.csv --plan static --duration 120 --rate 100 --seed 5 \
  --save-truth truth.json
"$tool" allan static.csv --out allan.csv --params truth.json > /dev/null

# QGroundControl: every parameter row starts with the given ids; the header says why.
"$tool" export truth.json --format px4 --sysid 42 --compid 1 --acc-id 11 --gyro-id 12 \
  -o px4.params 2> px4.err
rows=$(grep -vc '^#' px4.params)
[ "$rows" -gt 20 ] || fail "px4: only $rows rows"
[ "$(grep -v '^#' px4.params | grep -c '^42	1	')" -eq "$rows" ] ||
  fail "px4: a row without Vehicle-Id 42 / Component-Id 1"
grep -q "MAV_SYS_ID is 42" px4.params || fail "px4: the header does not name the vehicle id"
"$tool" export truth.json --format px4 -o px4d.params 2> /dev/null
grep -q "^1	1	CAL_ACC0_XOFF	" px4d.params || fail "px4: default ids are not 1 1"
for bad in "--sysid 0" "--sysid 256" "--compid 300"; do
  # shellcheck disable=SC2086
  if "$tool" export truth.json --format px4 $bad -o bad.params 2> err.txt; then
    fail "px4 $bad accepted"
  fi
  [ ! -e bad.params ] || fail "a refused export ($bad) left a file"
done
if "$tool" export truth.json --format ardupilot --sysid 3 -o bad.parm 2> err.txt; then
  fail "--sysid accepted for ardupilot"
fi
grep -q "apply to --format px4" err.txt || fail "unclear: $(cat err.txt)"

# ArduPilot: every slot the board has is listed; slots not in the file are warned about.
"$tool" export truth.json --format ardupilot --ap-imus 3 --instance 2 --acc-id 11 \
  --gyro-id 12 -o ap.parm 2> ap.err
for k in 1 2 3; do
  grep -q "^#  IMU $k: INS_ACC" ap.parm || fail "ardupilot: slot $k not listed"
done
grep -q "^#  IMU 2: INS_ACC2_ID, INS_ACC2OFFS_\*, INS_ACC2SCAL_\*, INS_GYR2_ID: in this file$" \
  ap.parm || fail "ardupilot: slot 2 not marked as in the file"
grep -q "^#  IMU 1: INS_ACC_ID, .*: NOT in this file$" ap.parm || fail "ardupilot: slot 1 not marked"
grep -q "^warning: the board has 3 IMUs .*PreArm: 3D Accel calibration needed" ap.err ||
  fail "ardupilot: no warning for the other slots: $(cat ap.err)"
grep -q "^INS_ACC2_ID,11$" ap.parm || fail "ardupilot: INS_ACC2_ID not written"
"$tool" export truth.json --format ardupilot -o ap1.parm 2> ap1.err
grep -q "^warning: device ids not given .*PreArm: 3D Accel calibration needed" ap1.err ||
  fail "ardupilot: no arming warning without ids: $(cat ap1.err)"
grep -q "the board has" ap1.err && fail "ardupilot: a one-IMU export warns about other slots"
grep -q "^#  IMU 1: .*: in this file, except the ids$" ap1.parm || fail "ardupilot: ids not said"
if "$tool" export truth.json --format ardupilot --ap-imus 1 --instance 2 -o bad.parm \
  2> err.txt; then fail "--ap-imus below the slot accepted"; fi
[ ! -e bad.parm ] || fail "a refused export left a file"

# OpenVINS and VINS-Fusion, parsed back (PyYAML when present; else a strict line check).
"$tool" export truth.json --format kalibr --allan allan.csv -o kalibr.yaml
"$tool" export truth.json --format openvins --allan allan.csv --rostopic /imu/data -o ov.yaml
"$tool" export truth.json --format vins-fusion --allan allan.csv --g 9.806 -o vf.yaml
head -n 1 ov.yaml | grep -qx "%YAML:1.0" || fail "openvins: no %YAML:1.0 directive first"
head -n 1 vf.yaml | grep -qx "%YAML:1.0" || fail "vins-fusion: no %YAML:1.0 directive first"
python3 - kalibr.yaml ov.yaml vf.yaml <<'PY'
import re, sys
def load(path):
    """The subset the files use: '%YAML' directive, comments, key: value, one nested block."""
    out, block = {}, None
    for line in open(path):
        line = line.split("#", 1)[0].rstrip()
        if not line or line.startswith("%YAML"):
            continue
        m = re.match(r"^( *)([A-Za-z_0-9]+):\s*(.*)$", line)
        assert m, (path, line)
        ind, key, val = m.groups()
        if not ind:
            if val == "":
                block = out.setdefault(key, {})
            else:
                block = None
                out[key] = val.strip('"')
        else:
            assert block is not None, (path, line)
            block[key] = val.strip('"')
    return out
k, ov, vf = (load(p) for p in sys.argv[1:])
terms = ["accelerometer_noise_density", "accelerometer_random_walk", "gyroscope_noise_density",
         "gyroscope_random_walk"]
assert set(terms) <= set(ov["imu0"]), ov
for t in terms:
    assert float(ov["imu0"][t]) == float(k[t]) > 0, (t, ov["imu0"][t], k[t])
    assert t not in ov, "openvins: a flat noise key " + t
assert ov["imu0"]["rostopic"] == "/imu/data", ov
assert float(ov["imu0"]["update_rate"]) == 100
pairs = {"acc_n": terms[0], "acc_w": terms[1], "gyr_n": terms[2], "gyr_w": terms[3]}
for v, t in pairs.items():
    assert float(vf[v]) == float(k[t]), (v, vf[v], k[t])
assert float(vf["g_norm"]) == 9.806 and vf["imu"] == "1" and vf["imu_topic"] == "/imu0", vf
try:
    import yaml  # a second reader, when installed
    for p in sys.argv[2:]:
        text = open(p).read().split("\n", 1)[1]
        d = yaml.safe_load(text)
        assert d, p
    assert yaml.safe_load(open(sys.argv[2]).read().split("\n", 1)[1])["imu0"]["gyroscope_random_walk"] > 0
    print("PyYAML reads both files")
except ImportError:
    print("PyYAML not installed: checked with the line reader only")
PY
# g_norm defaults to the fit's local gravity; a parameter set without one needs --g.
if "$tool" export truth.json --format vins-fusion --allan allan.csv -o vf2.yaml 2> err.txt; then
  grep -q "^g_norm: 9\.8" vf2.yaml || fail "vins-fusion: g_norm from the truth file is not 9.8.."
else
  grep -q "give --g" err.txt || fail "unclear: $(cat err.txt)"
  [ ! -e vf2.yaml ] || fail "a refused export left a file"
fi
if "$tool" export truth.json --format vins-fusion --allan allan.csv --g 12 -o bad.yaml \
  2> err.txt; then fail "g_norm 12 accepted"; fi
[ ! -e bad.yaml ] || fail "a refused export left a file"
echo "export targets ok"
