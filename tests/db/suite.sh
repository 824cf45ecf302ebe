#!/usr/bin/env bash
# The database suite, the same on every back end: schema migrations and the refusal of a newer
# schema; 8 processes writing 100 records each at once (nothing lost, nothing duplicated, every
# record complete); a writer killed inside its transaction (no partial record left); BENCH
# db_insert_ms. Usage: suite.sh WRITER sqlite|postgresql [bench]
#   postgresql: on a throwaway server (pg_server.sh; exit 77 when its binaries are absent).
set -euo pipefail
W=$1 BACKEND=$2 MODE=${3:-test}
HERE=$(cd "$(dirname "$0")" && pwd)
if [ "$BACKEND" = postgresql ] && [ -z "${PGURL:-}" ]; then
  exec bash "$HERE/pg_server.sh" bash "$HERE/suite.sh" "$W" postgresql "$MODE"
fi
T=$(mktemp -d)
if [ "$BACKEND" = sqlite ]; then
  URL=sqlite:$T/a.db SCHEMA_URL=sqlite:$T/b.db
else
  URL=$PGURL SCHEMA_URL=$PGURL2
fi
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$T"
}
trap cleanup EXIT

if [ "$MODE" = bench ]; then
  "$W" "$URL" bench 200
  exit 0
fi

"$W" "$SCHEMA_URL" schema

# The writers start on an empty database: they race on the migration too (one migrates, the
# others wait for it and find it done).
for w in 0 1 2 3 4 5 6 7; do
  "$W" "$URL" write "$w" 100 &
  pids+=($!)
done
rc=0
for p in "${pids[@]}"; do wait "$p" || rc=1; done
pids=()
[ $rc = 0 ] || { echo "FAIL: a concurrent writer failed"; exit 1; }
"$W" "$URL" verify 8 100

# A writer killed mid-transaction: every row of its record is written but not committed.
"$W" "$URL" hang killed-token "$T/ready" &
hp=$!
pids=($hp)
for _ in $(seq 1 600); do [ -e "$T/ready" ] && break; sleep 0.1; done
[ -e "$T/ready" ] || { echo "FAIL: the hanging writer never reached its commit"; exit 1; }
kill -9 "$hp"
wait "$hp" 2>/dev/null || true
pids=()
"$W" "$URL" absent killed-token
# The database still takes writes after the kill (no lock left behind), and nothing was lost.
"$W" "$URL" write 8 100
"$W" "$URL" verify 9 100
echo "suite passed on $URL"
