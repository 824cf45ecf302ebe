#!/usr/bin/env bash
# Issue 27 items 4 and 5. A database edited outside strapcal (text where a number or JSON is
# stored) is refused by `db history|check|repeatability` with one line naming the row and the
# column (bad input, exit 1), never "internal error: stod". A SQLite database that does not
# persist (sqlite::memory:, sqlite:) is refused instead of "recorded as run 1"; when
# --db-required fails, stdout does not claim outputs that were never written.
# Usage: db_defects.sh STRAPCAL
set -euo pipefail
S=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T"
fail() { echo "FAIL: $*"; exit 1; }

"$S" simulate -q -o s1.csv --seed 21 --save-truth truth.json
for k in 1 2 3; do
  "$S" fit s1.csv -q --lat 45 --serial U7 -o p$k.json --db "sqlite:$T/good.db" > /dev/null
done
"$S" db repeatability U7 --db "sqlite:$T/good.db" > /dev/null || fail "the good database"

# expect_bad SQL WHAT: the corruption SQL applied to a copy; every db command refuses it with
# exit 1 and a message containing WHAT.
expect_bad() {
  local sql=$1 what=$2
  cp good.db bad.db
  python3 -c "import sqlite3,sys; c = sqlite3.connect('bad.db'); c.executescript(sys.argv[1]); c.commit()" "$sql"
  for cmd in history check repeatability; do
    set +e
    "$S" db $cmd U7 --db "sqlite:$T/bad.db" > out.txt 2> err.txt
    rc=$?
    set -e
    [ $rc = 1 ] || fail "db $cmd after \"$sql\": exit $rc, expected 1 (bad input): $(cat err.txt)"
    [ "$(wc -l < err.txt)" = 1 ] || fail "db $cmd: not one line: $(cat err.txt)"
    grep -q "internal error\|stod\|stoll\|stoi\|parse_error" err.txt && fail "db $cmd: $(cat err.txt)"
    grep -qF "$what" err.txt || fail "db $cmd after \"$sql\": no \"$what\" in: $(cat err.txt)"
  done
  echo "refused: $(cat err.txt)"
}
expect_bad "UPDATE params SET value = 'abc' WHERE run_id = 2 AND name = 'acc.bias.x.c0'" \
  'params row of run 2 ("acc.bias.x.c0"), column value: "abc" is not a finite number'
expect_bad "UPDATE params SET sigma = '1e-3x' WHERE run_id = 1 AND name = 'gyr.bias.y.c0'" \
  'params row of run 1 ("gyr.bias.y.c0"), column sigma: "1e-3x"'
expect_bad "UPDATE params SET value = 'nan' WHERE run_id = 3 AND name = 'acc.bias.x.c0'" \
  'params row of run 3 ("acc.bias.x.c0"), column value: "nan" is not a finite number'
expect_bad "UPDATE runs SET unix_time = 'yesterday' WHERE id = 2" \
  'runs row 2, column unix_time: "yesterday" is not an integer'
expect_bad "UPDATE runs SET n_params = 'many' WHERE id = 3" \
  'runs row 3, column n_params: "many" is not an integer'
expect_bad "UPDATE runs SET stats_json = '{\"broken\": ' WHERE id = 1" \
  'runs row 1, column stats_json: "{"broken": " is not a JSON object'

# Item 5: a database that keeps nothing.
for url in "sqlite::memory:" "sqlite:"; do
  set +e
  "$S" fit s1.csv -q --lat 45 --serial U7 -o mem.json --db "$url" --db-required > mem.txt 2> mem.err
  rc=$?
  set -e
  [ $rc = 1 ] || fail "--db $url --db-required: exit $rc, expected 1: $(cat mem.txt mem.err)"
  grep -q "recorded as run" mem.txt && fail "--db $url claims a record: $(cat mem.txt)"
  grep -q "keeps nothing after strapcal exits" mem.err || fail "--db $url: $(cat mem.err)"
  grep -q "wrote" mem.txt && fail "--db-required failed but stdout says: $(grep wrote mem.txt)"
  [ ! -e mem.json ] || fail "--db $url --db-required wrote mem.json"
  # Without --db-required: a warning, and the output is written (and announced).
  "$S" fit s1.csv -q --lat 45 --serial U7 -o mem.json --db "$url" > mem.txt 2> mem.err
  grep -q "warning: not recorded in the database.*keeps nothing" mem.err || fail "$(cat mem.err)"
  grep -q "wrote mem.json" mem.txt && [ -s mem.json ] || fail "no output without --db-required"
  rm -f mem.json
done
# --db-required failing on an unreachable database: no "wrote" for outputs that do not exist.
set +e
"$S" fit s1.csv -q --lat 45 --serial U7 -o req.json --report req.html \
  --db sqlite:/nonexistent-dir/x.db --db-required > req.txt 2> req.err
rc=$?
set -e
[ $rc = 6 ] || fail "unreachable database with --db-required: exit $rc"
grep -q "wrote" req.txt && fail "stdout claims outputs after the failure: $(grep wrote req.txt)"
[ ! -e req.json ] && [ ! -e req.html ] || fail "outputs written after the failure"
echo "db_defects passed"
