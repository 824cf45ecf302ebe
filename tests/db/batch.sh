#!/usr/bin/env bash
# strapcal batch on a lot of simulated units: every session fitted (--jobs 2) and recorded,
# the lot report written, pass/fail against limits.json with the failing units listed and
# exit status 4; a session that cannot be fitted fails its unit, not the batch; a limits file
# that names no parameter is refused. With "bench": BENCH batch_units_per_hour on N default
# sessions. Usage: batch.sh STRAPCAL [bench N]
set -euo pipefail
S=$1 MODE=${2:-test} N=${3:-6}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fail() { echo "FAIL: $*"; exit 1; }
mkdir lot
if [ "$MODE" = bench ]; then
  for k in $(seq 1 "$N"); do "$S" simulate -q -o "lot/U$k.csv" --seed "$((100 + k))"; done
  "$S" batch lot -o out --db "sqlite:$T/lot.db" --jobs 2 --lat 45 > batch.txt
  python3 - <<'PY'
import re
t = open("batch.txt").read()
m = re.search(r"batch: (\d+) units in ([0-9.]+) s with 2 jobs", t)
n, s = int(m.group(1)), float(m.group(2))
print("BENCH batch_units_per_hour %.0f units/h" % (3600.0 * n / s))
PY
  exit 0
fi
for k in 1 2 3; do "$S" simulate -q -o "lot/B$k.csv" --seed "$((20 + k))"; done
printf 't_s,acc_x_lsb\nnot,a session\n' > lot/BAD.csv
cat > limits.json <<'J'
{"params": {"acc.bias.*.c0": {"abs_max": 2.0}, "gyr.m.0.0": {"min": 0.5, "max": 2.0}},
 "residuals": {"gravity_magnitude_rms_after_mps2": {"max": 0.05}}}
J
set +e
"$S" batch lot -o out --db "sqlite:$T/lot.db" --jobs 2 --limits limits.json --lat 45 \
  --report lot.html > b1.txt 2>&1
rc=$?
set -e
[ $rc = 4 ] || fail "a lot with an unfittable session: exit $rc, expected 4: $(cat b1.txt)"
grep -q "^FAIL BAD: not fitted" b1.txt || fail "BAD not listed: $(cat b1.txt)"
grep -q "3 pass, 1 fail" b1.txt || fail "$(cat b1.txt)"
for k in 1 2 3; do [ -s "out/B$k.json" ] || fail "no parameter set for B$k"; done
grep -q "<svg" lot.html && grep -q "B2" lot.html && grep -q "FAIL" lot.html || fail "lot report"
# Issue 27 item 10: the plots' x axis names the serials, the limits are drawn, terms held at 0 in
# every unit (acc.m above the diagonal) are not plotted, the M terms' axis reads ppm, not "1".
python3 - <<'PY'
h = open("lot.html").read()
assert h.count(">B2<") >= 3, ("serial B2 is not an axis label", h.count(">B2<"))
assert ">limit<" in h, "no limit line in the lot report"
assert "acc.m.0.1" not in h and "acc.m.1.0" in h, "an always-zero term is plotted"
assert "scale error, ppm" in h and "ylabel '1'" not in h, "the M terms' axis"
print("lot report: serials on x, limits drawn, always-zero terms left out")
PY
python3 - <<PY
import sqlite3
c = sqlite3.connect("$T/lot.db")
rows = c.execute("SELECT serial, count(*) FROM runs WHERE kind = 'fit' GROUP BY serial ORDER BY serial").fetchall()
assert rows == [("B1", 1), ("B2", 1), ("B3", 1)], rows
PY
rm lot/BAD.csv
"$S" batch lot -o out --db "sqlite:$T/lot.db" --jobs 2 --limits limits.json --lat 45 > b2.txt ||
  fail "a good lot failed: $(cat b2.txt)"
grep -q "3 pass, 0 fail" b2.txt || fail "$(cat b2.txt)"
# Limits no real unit meets: every unit fails, each with the bound it broke.
echo '{"params": {"acc.bias.x.c0": {"abs_max": 1e-9}}}' > tight.json
set +e
"$S" batch lot -o out --jobs 2 --limits tight.json --lat 45 > b3.txt
rc=$?
set -e
[ $rc = 4 ] || fail "tight limits: exit $rc"
[ "$(grep -c '^FAIL B[123]: |acc.bias.x.c0| = ' b3.txt)" = 3 ] || fail "$(cat b3.txt)"
# Issue 27 item 9: K2 and G2 are scalars of the model too (a limits pattern may name them).
echo '{"params": {"acc.k2.*": {"abs_max": 1}, "gyr.g_sens2.2.*": {"abs_max": 1}}}' > k2.json
"$S" batch lot -o out --jobs 2 --limits k2.json --lat 45 > b5.txt 2>&1 ||
  fail "limits on acc.k2.* / gyr.g_sens2.*: $(cat b5.txt)"
grep -q "3 pass, 0 fail" b5.txt || fail "$(cat b5.txt)"
echo '{"params": {"acc.k2.x": {"abs_max": -1}}}' > k2neg.json
set +e
"$S" batch lot -o out --jobs 2 --limits k2neg.json --lat 45 > b6.txt 2>&1
rc=$?
set -e
[ $rc = 4 ] && [ "$(grep -c '^FAIL B[123]: |acc.k2.x| = ' b6.txt)" = 3 ] || fail "acc.k2.x not judged: $(cat b6.txt)"
echo '{"params": {"acc.nothing.*": {"abs_max": 1}}}' > typo.json
set +e
"$S" batch lot -o out --limits typo.json > b4.txt 2>&1
rc=$?
set -e
[ $rc = 1 ] && grep -q 'matches no parameter' b4.txt || fail "typo in limits: exit $rc $(cat b4.txt)"
echo "batch passed"
