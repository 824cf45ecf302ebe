#!/usr/bin/env bash
# Runs a command against a throwaway PostgreSQL server: initdb + pg_ctl in a temporary
# directory, a free port on 127.0.0.1, as an unprivileged user (runuser -u postgres when run as
# root: initdb refuses root). The command gets PGURL (database "postgres") and PGURL2 (an extra
# empty database "sc_schema") in the environment; the server is stopped and removed afterwards.
# Without the server binaries: exit 77 (ctest SKIP) outside CI, fail under CI=true.
# Usage: pg_server.sh COMMAND...
set -euo pipefail
BIN=${SC_PG_BIN:-$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n1)}
if [ -z "$BIN" ] || [ ! -x "$BIN/initdb" ] || [ ! -x "$BIN/pg_ctl" ]; then
  if [ "${CI:-}" = true ]; then
    echo "FAIL: PostgreSQL server binaries not found (install the Debian package postgresql)"
    exit 1
  fi
  echo "SKIP: PostgreSQL server binaries not found (scripts/deps.sh test installs postgresql)"
  exit 77
fi
D=$(mktemp -d /tmp/sc-pg.XXXXXX)
as=()
if [ "$(id -u)" = 0 ]; then
  chown postgres "$D"
  as=(runuser -u postgres --)
fi
PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
stop() {
  "${as[@]}" "$BIN/pg_ctl" -D "$D/db" -m immediate -w stop >/dev/null 2>&1 || true
  rm -rf "$D"
}
trap stop EXIT
"${as[@]}" "$BIN/initdb" -D "$D/db" -A trust -U sc >"$D/initdb.log" 2>&1 ||
  { cat "$D/initdb.log"; exit 1; }
"${as[@]}" "$BIN/pg_ctl" -D "$D/db" -o "-p $PORT -k $D -c listen_addresses=127.0.0.1" \
  -l "$D/log" -w start >/dev/null || { cat "$D/log"; exit 1; }
"$BIN/createdb" -h 127.0.0.1 -p "$PORT" -U sc sc_schema
export PGURL="postgresql://sc@127.0.0.1:$PORT/postgres"
export PGURL2="postgresql://sc@127.0.0.1:$PORT/sc_schema"
"$@"
