#!/usr/bin/env bash
# K2 / G2 through the CLI: simulate a unit with K2 (--acc-k2), fit it (K2 in the parameter file
# with its uncertainty), check it on a second session (the line of what it leaves without
# K2 and G2), export it (the PX4 note and warning on what the file cannot carry); bad values of
# --acc-k2 are refused before anything is written.
set -euo pipefail
tool=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$tool" simulate -o "$dir/s.csv" --seed 21 --acc-k2 1.0 --save-truth "$dir/t.json" -q
"$tool" simulate -o "$dir/s2.csv" --seed 22 --truth "$dir/t.json" --acc-k2 1.0 -q
"$tool" fit "$dir/s.csv" --out "$dir/p.json" --lat 45 -q
python3 - "$dir/t.json" "$dir/p.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
p = json.load(open(sys.argv[2]))
def find(j, key):
    if isinstance(j, dict):
        for k, v in j.items():
            if k == key:
                return v
            r = find(v, key)
            if r is not None:
                return r
    return None
tk = find(t, "k2_s2_per_m")
pk = find(p, "k2_s2_per_m")
assert tk is not None and pk is not None, (tk, pk)
assert all(abs(x - 1e-3 / 9.80665) < 1e-12 for x in tk), tk
# within 5 sigma of 0.05 mg/g^2 (the test_fit_k2 sigmas are below 0.2 mg/g^2)
assert all(abs(a - b) < 5 * 0.2e-3 / 9.80665 for a, b in zip(pk, tk)), (pk, tk)
assert "acc.k2.x" in json.dumps(p), "no acc.k2 entry in the uncertainty"
PY
"$tool" check "$dir/p.json" "$dir/s2.csv" --lat 45 > "$dir/check.txt"
grep -q "^without K2 and G2: gravity magnitude rms" "$dir/check.txt" || { cat "$dir/check.txt"; exit 1; }
"$tool" export "$dir/p.json" --format px4 -o "$dir/p.params" 2> "$dir/px4.err"
grep -q "^warning: PX4 has no accelerometer nonlinearity term" "$dir/px4.err" || { cat "$dir/px4.err"; exit 1; }
grep -q "^# NOTE: PX4 has no accelerometer nonlinearity term" "$dir/p.params"
if "$tool" simulate -o "$dir/bad.csv" --acc-k2 lots -q 2> "$dir/bad.err"; then
  echo "--acc-k2 lots accepted"; exit 1
fi
grep -q "acc-k2 must be" "$dir/bad.err"
test ! -e "$dir/bad.csv"
# G2 and the image: the firmware applies every term, so `fit --image` writes the fitted G2 into
# the image, without a warning, and the image decodes to it (to the format's LSB). 30 (deg/h)/g^2
# per term is a MEMS part's; a G2 beyond the image's limits (its format, (C4): sc_cal_validate) fails the
# image with a clear error instead of leaving G2 out.
"$tool" simulate -o "$dir/g.csv" --seed 23 --gyr-g2 30 --save-truth "$dir/gt.json" -q
"$tool" fit "$dir/g.csv" --out "$dir/gp.json" --image "$dir/gp.bin" --lat 45 -q 2> "$dir/g.err"
"$tool" image decode "$dir/gp.bin" -o "$dir/gd.json" 2>/dev/null
python3 - "$dir/gp.json" "$dir/gd.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
d = json.load(open(sys.argv[2]))
g2 = p["gyroscope"]["g_sens2_rad_s_per_mps2sq"]
assert any(abs(x) > 0 for row in g2 for x in row), "G2 not fitted: the test needs a fitted G2"
assert not any("G2 is not in the image" in w for w in p.get("warnings", [])), p["warnings"]
gd = d["gyroscope"]["g_sens2_rad_s_per_mps2sq"]
lsb = 2.0 ** -47
for rp, rd in zip(g2, gd):
    for x, y in zip(rp, rd):
        assert abs(x - y) <= lsb, (x, y)
PY
if grep -q "G2 is not in the image" "$dir/g.err"; then cat "$dir/g.err"; exit 1; fi

# A 20-bit part: its counts go beyond the int16 full scale, so the default saturation threshold
# (32767) would flag every large sample; the fit turns detection off for it and says so.
"$tool" simulate -o "$dir/w.csv" --seed 24 --acc-bits 20 --gyr-bits 20 -q
"$tool" fit "$dir/w.csv" --out "$dir/wp.json" --lat 45 -q
python3 - "$dir/wp.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
assert p["accelerometer"]["sat_counts"] == 0, p["accelerometer"]["sat_counts"]
assert any(w.startswith("saturation: accelerometer counts reach") for w in p["warnings"]), p["warnings"]
PY
"$tool" fit "$dir/s.csv" --out "$dir/p16.json" --lat 45 -q
python3 -c "import json,sys; p=json.load(open(sys.argv[1])); assert p['accelerometer']['sat_counts'] == 32767" "$dir/p16.json"
echo "K2 through simulate, fit, check and export ok; G2 kept out of the image; wide parts ok"
