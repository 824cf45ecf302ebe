#!/usr/bin/env bash
# CLI test of rate-table sessions: simulate --plan rate-table writes the table columns and the
# geometry, fit chooses the rate-table method by itself (and says so), the report carries the
# "Rate table against hand turns" section, and check on a SECOND session of the same unit (other
# noise seed, same truth) shows the gyro scale and cross-axis errors shrinking.
set -euo pipefail
S="$1"
D="$(mktemp -d)"
trap 'rm -rf "$D"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$S" simulate --plan rate-table --seed 4 -o "$D/a.csv" --save-truth "$D/truth.json" -q
grep -q '^# table_axis_elevation_deg = 90' "$D/a.csv" || fail "no geometry comment"
head -20 "$D/a.csv" | grep -q 'table_rate_dps,table_axis_x,table_axis_y,table_axis_z' ||
  fail "no table columns"
# The same unit, another noise seed: the truth file makes the unit, the seed the noise.
"$S" simulate --plan rate-table --seed 5 --truth "$D/truth.json" -o "$D/b.csv" -q

"$S" fit "$D/a.csv" -o "$D/p.json" --truth "$D/truth.json" --report "$D/r.html" \
  --acc-lsb 0.0047884033203125 --gyr-lsb 0.001065264436031695 > "$D/fit.txt" 2>&1 ||
  { cat "$D/fit.txt"; fail "fit failed"; }
grep -q "rate-table method" "$D/fit.txt" || { cat "$D/fit.txt"; fail "fit does not say rate-table"; }
grep -q 'Rate table against hand turns' "$D/r.html" || fail "report lacks the comparison"

"$S" check "$D/p.json" "$D/b.csv" > "$D/check.txt" 2>&1 || { cat "$D/check.txt"; fail "check failed"; }
cat "$D/check.txt" | grep "rate table"
line=$(grep '^rate table:' "$D/check.txt") || fail "check prints no rate-table line"
python3 - "$line" <<'PY' || fail "check: the table errors do not shrink"
import re, sys
v = [float(x) for x in re.findall(r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?", sys.argv[1])]
pairs, sb, sa, smax, xb, xa, xmax = v[:7]
assert pairs >= 20, v
assert sa < 50 and sa * 10 < sb, v     # scale: a few ppm left of several thousand
assert xa < 0.3 and xa * 5 < xb, v     # cross-axis: the 8 mrad fixture misalignment removed
PY
echo PASS
