#!/usr/bin/env bash
# The database from the command line, on simulated sessions: `fit --db` and STRAPCAL_DB record
# every run; `db history` / `db check` see the changes between fits in combined sigma (a unit
# whose accelerometer bias was shifted by many sigma is flagged, exit status 4; repeated
# sessions of one truth are not); `check --db` records too; the database is a record, not a
# gate (an unreachable database, a record that fails validation: warning, outputs written;
# --db-required: exit status of the error, nothing written); a database of a newer schema is
# refused with a message naming it. Usage: cli_db.sh STRAPCAL
set -euo pipefail
S=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fail() { echo "FAIL: $*"; exit 1; }
DB=sqlite:$T/cal.db

"$S" simulate -q -o s1.csv --seed 11 --save-truth truth.json
"$S" simulate -q -o s2.csv --seed 12 --truth truth.json
"$S" simulate -q -o s3.csv --seed 13 --truth truth.json
# The same unit after a shock: the accelerometer x bias moved by 0.05 m/s^2 (~5 mg), far more
# than its fitted sigma (a few 1e-4 m/s^2).
python3 - <<'PY'
import json
d = json.load(open("truth.json"))
d["accelerometer"]["bias_mps2"][0][0] += 0.05
json.dump(d, open("shocked.json", "w"))
PY
"$S" simulate -q -o s4.csv --seed 14 --truth shocked.json

"$S" fit s1.csv -q --lat 45 --serial U1 -o p1.json --db "$DB" --station bench-a > fit1.txt
grep -q "recorded as run 1 in $DB" fit1.txt || fail "fit --db did not say it recorded: $(cat fit1.txt)"
STRAPCAL_DB=$DB "$S" fit s2.csv -q --lat 45 --serial U1 -o p2.json > fit2.txt
grep -q "recorded as run 2" fit2.txt || fail "STRAPCAL_DB was not used"

"$S" db history U1 --db "$DB" > hist.txt
grep -q "serial U1: 2 fit(s)" hist.txt || fail "history: $(cat hist.txt)"
"$S" db history U1 --db "$DB" --json > hist.json
python3 - <<'PY'
import json
h = json.load(open("hist.json"))
runs = h["runs"]
assert len(runs) == 2, runs
assert runs[0]["station"] == "bench-a", runs[0]["station"]
assert len(runs[0]["session_sha256"]) == 64
assert len(runs[0]["params"]) >= 40, len(runs[0]["params"])
fitted = [p for p in runs[0]["params"] if p["fitted"]]
assert all(p["sigma"] > 0 for p in fitted)
ch = runs[1]["changes"]
assert len(ch) >= 30, len(ch)
worst = max(abs(c["z"]) for c in ch)
# Two sessions of one truth: the changes are noise in units of their combined sigma.
assert worst < 4.5, ("largest change of one truth", worst)
print("history ok: %d changes, largest %.2f sigma" % (len(ch), worst))
PY
"$S" db check U1 --db "$DB" > chk.txt || fail "db check flagged one truth: $(cat chk.txt)"
grep -q "no parameter moved beyond 4 sigma" chk.txt || fail "db check: $(cat chk.txt)"

"$S" fit s4.csv -q --lat 45 --serial U1 -o p4.json --db "$DB" > /dev/null
set +e
"$S" db check U1 --db "$DB" --json > chk4.json
rc=$?
set -e
[ $rc = 4 ] || fail "db check after the shift: exit $rc, expected 4"
python3 - <<'PY'
import json
c = json.load(open("chk4.json"))
names = [f["name"] for f in c["flagged"]]
assert not c["ok"] and "acc.bias.x.c0" in names, c
z = [f["z"] for f in c["flagged"] if f["name"] == "acc.bias.x.c0"][0]
assert z > 20, z
print("shift flagged: acc.bias.x.c0 %+.1f sigma; flagged %s" % (z, names))
PY
"$S" db check U1 --db "$DB" --sigma 1e9 > /dev/null || fail "--sigma 1e9 still flagged"

# check --db: recorded as a check of U1's parameters on another session.
"$S" check p1.json s3.csv --db "$DB" > check.txt
grep -q "recorded as run" check.txt || fail "check --db did not record"
python3 - <<PY
import sqlite3
c = sqlite3.connect("$T/cal.db")
kinds = c.execute("SELECT kind, count(*) FROM runs WHERE serial = 'U1' GROUP BY kind ORDER BY kind").fetchall()
assert kinds == [("check", 1), ("fit", 3)], kinds
n = c.execute("SELECT count(*) FROM runs r WHERE n_params <> (SELECT count(*) FROM params p WHERE p.run_id = r.id)").fetchone()[0]
assert n == 0, n
PY

# A record, not a gate.
"$S" fit s1.csv -q --lat 45 --serial U1 -o gate.json --db sqlite:/nonexistent-dir/x.db \
  > gate.txt 2> gate.err || fail "an unreachable database failed the fit"
grep -q "warning: not recorded in the database" gate.err || fail "no warning: $(cat gate.err)"
[ -s gate.json ] || fail "the fit's output was not written"
set +e
"$S" fit s1.csv -q --lat 45 --serial U1 -o req.json --report req.html \
  --db sqlite:/nonexistent-dir/x.db --db-required > /dev/null 2> req.err
rc=$?
set -e
[ $rc = 6 ] || fail "--db-required on an unreachable database: exit $rc, expected 6 (I/O)"
[ ! -e req.json ] && [ ! -e req.html ] || fail "--db-required wrote outputs after the failure"
"$S" fit s1.csv -q --lat 45 -o noserial.json --db "$DB" > /dev/null 2> noserial.err
grep -q "serial must be" noserial.err || fail "no validation warning: $(cat noserial.err)"
[ -s noserial.json ] || fail "output not written after a refused record"

# A database of a newer schema.
cp cal.db newer.db
python3 -c "import sqlite3; c = sqlite3.connect('newer.db'); c.execute(\"INSERT INTO schema_version VALUES (99, 'later', 'strapcal future')\"); c.commit()"
set +e
"$S" fit s1.csv -q --lat 45 --serial U1 -o newer.json --db sqlite:$T/newer.db --db-required \
  > /dev/null 2> newer.err
rc=$?
"$S" db history U1 --db sqlite:$T/newer.db > /dev/null 2> newer2.err
rc2=$?
set -e
[ $rc = 1 ] && [ $rc2 = 1 ] || fail "newer schema: exit $rc / $rc2, expected 1"
grep -q "schema version 99, newer than this strapcal" newer.err || fail "$(cat newer.err)"
[ ! -e newer.json ] || fail "output written after the refusal"
python3 -c "import sqlite3; assert sqlite3.connect('newer.db').execute('SELECT count(*) FROM runs').fetchone()[0] == 4"
echo "cli_db passed"
