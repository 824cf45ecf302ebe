#!/usr/bin/env bash
# strapcal db repeatability on the simulator: N sessions of one simulated unit (one truth,
# different noise seeds) fitted under one serial. With honest sigmas the run-to-run scatter of
# every parameter matches its fitted sigma: the median ratio over the parameters must lie in
# 0.7..1.4 (with N = 8 one ratio scatters by about 1/sqrt(2 (N - 1)) = 0.27; the median over
# ~40 parameters by far less). Too few fits is refused. Usage: repeat.sh STRAPCAL [N]
set -euo pipefail
S=$1 N=${2:-8}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fail() { echo "FAIL: $*"; exit 1; }
DB=sqlite:$T/rep.db
"$S" simulate -q -o s1.csv --seed 41 --save-truth truth.json
for k in $(seq 2 "$N"); do "$S" simulate -q -o "s$k.csv" --seed "$((40 + k))" --truth truth.json; done
fit() { "$S" fit "s$1.csv" -q --lat 45 --serial R1 -o "p$1.json" --db "$DB" > "fit$1.log"; }
fit 1
fit 2
set +e
"$S" db repeatability R1 --db "$DB" > few.txt 2>&1
rc=$?
set -e
[ $rc = 1 ] && grep -q "has 2 recorded fit(s)" few.txt || fail "2 fits: exit $rc $(cat few.txt)"
# Two fits at a time: the database takes concurrent writers.
for k in $(seq 3 2 "$N"); do
  fit "$k" &
  a=$!
  if [ "$((k + 1))" -le "$N" ]; then fit "$((k + 1))"; fi
  wait "$a"
done
"$S" db repeatability R1 --db "$DB" | tee rep.txt
"$S" db repeatability R1 --db "$DB" --json > rep.json
python3 - "$N" <<'PY'
import json, sys
n = int(sys.argv[1])
r = json.load(open("rep.json"))
assert r["runs"] == n, r["runs"]
ps = r["params"]
assert len(ps) >= 30, len(ps)
med = r["median_ratio"]
print("median ratio %.3f over %d parameters, %d fits" % (med, len(ps), n))
assert 0.7 <= med <= 1.4, med
PY
echo "repeat passed"
