#!/usr/bin/env bash
# Issue 27 items 6, 7 and 9 from the command line. `fit DIR` on a rosbag2 directory (made by
# csv_to_db3.py from a simulated session) fits and writes like `import DIR` reads, its JSON
# naming the bag's files by their SHA-256; a cut ArduPilot log's error names --allow-truncated;
# `fit --method faces --truth` compares each term with its own truth.
# Usage: defects27_cli.sh STRAPCAL DATA_REAL
set -euo pipefail
S=$1 DATA=$2
here=$(cd "$(dirname "$0")" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fail() { echo "FAIL: $*"; exit 1; }

# Item 6.
"$S" simulate -q -o s.csv --seed 5
python3 "$here/csv_to_db3.py" s.csv bag
"$S" import bag --out imp.csv > imp.txt || fail "import bag: $(cat imp.txt)"
"$S" fit bag -q --lat 45 -o bag.json --report bag.html > fit.txt 2> fit.err ||
  fail "fit DIR: exit $?: $(cat fit.err)"
grep -q "wrote bag.json" fit.txt && [ -s bag.json ] && [ -s bag.html ] || fail "fit DIR wrote nothing"
python3 - <<'PY'
import hashlib, json, os
j = json.load(open("bag.json"))
inp = j["provenance"]["inputs"]
assert len(inp) == 1 and inp[0]["file"] == "bag", inp
want = "+".join(hashlib.sha256(open(os.path.join("bag", f), "rb").read()).hexdigest()
                for f in sorted(os.listdir("bag")))
assert inp[0]["sha256"] == want, (inp[0]["sha256"], want)
print("fit DIR: inputs", inp)
PY
"$S" fit bag -q --lat 45 -o bagdb.json --serial B1 --db "sqlite:$T/b.db" --db-required > /dev/null ||
  fail "fit DIR --db"
"$S" check bag.json bag --lat 45 > chk.txt || fail "check DIR: $(cat chk.txt)"

# Item 7: the reader says how to read a cut log.
BIN=$DATA/ardupilot_pymavlink_testbin/test.BIN
head -c 40000 "$BIN" > cut.BIN
for args in "--list" "--out cut.csv"; do
  set +e
  "$S" import cut.BIN $args > /dev/null 2> cut.err
  rc=$?
  set -e
  [ $rc = 1 ] || fail "import cut.BIN $args: exit $rc"
  grep -q "truncated.*--allow-truncated" cut.err || fail "no --allow-truncated in: $(cat cut.err)"
done
"$S" import cut.BIN --list --allow-truncated > /dev/null || fail "--allow-truncated did not help"

# Item 9: the truth comparison of the six-face fit, term by term.
"$S" simulate -q -o faces.csv --plan faces --seed 3 --save-truth truth.json
"$S" fit faces.csv -q --method faces --truth truth.json -o f.json > faces.txt
python3 - <<'PY'
import json
z = json.load(open("f.json"))["fit"]["truth_error_over_sigma"]
assert "acc.m.0.0" in z and "gyr.g_sens.1.2" in z, sorted(z)
worst = max(abs(v) for v in z.values())
# Compared with the accelerometer x bias, the scale terms (~1) were thousands of sigma off.
assert worst < 6, {k: v for k, v in z.items() if abs(v) >= 6}
print("faces --truth: %d terms, largest %.2f sigma" % (len(z), worst))
PY
echo "defects27_cli passed"
