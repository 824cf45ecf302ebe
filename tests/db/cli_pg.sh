#!/usr/bin/env bash
# The CLI against a PostgreSQL server (started by pg_server.sh): two stations' fits of one unit
# and a batch with two jobs recorded in one database, read back by `db history`; a server that
# does not answer is a warning for `fit` and exit status 6 with --db-required.
# Usage: pg_server.sh bash cli_pg.sh STRAPCAL   (PGURL from pg_server.sh)
set -euo pipefail
S=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fail() { echo "FAIL: $*"; exit 1; }
"$S" simulate -q -o s1.csv --seed 71 --save-truth truth.json
"$S" simulate -q -o s2.csv --seed 72 --truth truth.json
"$S" fit s1.csv -q --lat 45 --serial P1 -o p1.json --db "$PGURL" --station line1 > /dev/null
STRAPCAL_DB=$PGURL "$S" fit s2.csv -q --lat 45 --serial P1 -o p2.json --station line2 > /dev/null
mkdir lot
for k in 1 2 3 4; do "$S" simulate -q -o "lot/L$k.csv" --seed "$((80 + k))"; done
"$S" batch lot -o out --db "$PGURL" --jobs 2 --lat 45 --station line3 > batch.txt ||
  fail "$(cat batch.txt)"
"$S" db history P1 --db "$PGURL" --json > h.json
"$S" db history L3 --db "$PGURL" --json > l3.json
python3 - <<'PY'
import json
h = json.load(open("h.json"))
assert [r["station"] for r in h["runs"]] == ["line1", "line2"], h["runs"]
assert len(h["runs"][1]["changes"]) >= 30
l3 = json.load(open("l3.json"))
assert len(l3["runs"]) == 1 and l3["runs"][0]["station"] == "line3", l3
PY
# Nothing listens on port 1 of the loopback.
"$S" fit s1.csv -q --lat 45 --serial P1 -o gate.json --db postgresql://sc@127.0.0.1:1/postgres \
  > /dev/null 2> gate.err || fail "an unreachable server failed the fit"
grep -q "warning: not recorded in the database: database postgresql://sc@127.0.0.1:1/postgres: cannot connect" gate.err ||
  fail "$(cat gate.err)"
[ -s gate.json ] || fail "output not written"
set +e
"$S" fit s1.csv -q --lat 45 --serial P1 -o req.json --db postgresql://sc@127.0.0.1:1/postgres \
  --db-required > /dev/null 2>&1
rc=$?
set -e
[ $rc = 6 ] && [ ! -e req.json ] || fail "--db-required: exit $rc"
echo "cli_pg passed"
