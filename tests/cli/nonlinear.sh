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
echo "K2 through simulate, fit, check and export ok"
