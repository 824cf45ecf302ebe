// strapcal host — the database schema and its migrations (db.hpp, docs/db.md "Schema").
//
// Migration N turns a schema-(N-1) database into a schema-N one; a database records every
// migration applied in schema_version. Migrations are only ever appended: a released one is
// never edited, since databases in the field were made by it.
#include <ctime>
#include <string>
#include <vector>

#include "db/db.hpp"
#include "db/db_backends.hpp"
#include "io/error.hpp"
#include "sc/host_version.hpp"

namespace sc::db {
namespace {

struct Migration {
  int version;
  const char *sql;  // "{ID}": the dialect's auto-increment primary key
};

const std::vector<Migration> &migrations() {
  static const std::vector<Migration> m = {
      {1,
       "CREATE TABLE runs ("
       " id {ID},"
       " token TEXT NOT NULL UNIQUE,"
       " kind TEXT NOT NULL,"
       " serial TEXT NOT NULL,"
       " session_sha256 TEXT NOT NULL,"
       " tool TEXT NOT NULL,"
       " station TEXT NOT NULL,"
       " time_utc TEXT NOT NULL,"
       " unix_time BIGINT NOT NULL,"
       " method TEXT NOT NULL,"
       " n_params INTEGER NOT NULL,"
       " stats_json TEXT NOT NULL);"
       "CREATE TABLE params ("
       " run_id BIGINT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,"
       " name TEXT NOT NULL,"
       " unit TEXT NOT NULL,"
       " value DOUBLE PRECISION NOT NULL,"
       " sigma DOUBLE PRECISION,"
       " fitted INTEGER NOT NULL,"
       " PRIMARY KEY (run_id, name));"},
      // The image a device operation wrote or read back, and the index the per-unit queries
      // (history, check, repeatability) use.
      {2,
       "ALTER TABLE runs ADD COLUMN image_hex TEXT NOT NULL DEFAULT '';"
       "CREATE INDEX runs_by_serial ON runs (serial, kind, unix_time);"},
  };
  return m;
}

std::string dialect_sql(const Connection &c, std::string sql) {
  const std::string id =
      c.dialect() == "sqlite" ? "INTEGER PRIMARY KEY AUTOINCREMENT" : "BIGSERIAL PRIMARY KEY";
  for (std::size_t p; (p = sql.find("{ID}")) != std::string::npos;) sql.replace(p, 4, id);
  return sql;
}

bool has_version_table(Connection &c) {
  const auto rows = c.dialect() == "sqlite"
                        ? c.query(
                              "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND "
                              "name = 'schema_version'",
                              {})
                        : c.query(
                              "SELECT count(*) FROM pg_catalog.pg_tables WHERE schemaname = "
                              "current_schema() AND tablename = 'schema_version'",
                              {});
  return !rows.empty() && rows[0][0] && *rows[0][0] != "0";
}

int version_in(Connection &c) {
  if (!has_version_table(c)) return 0;
  const auto rows = c.query("SELECT MAX(version) FROM schema_version", {});
  return rows.empty() || !rows[0][0]
             ? 0
             : static_cast<int>(cell_int(rows[0][0], "schema_version, column version"));
}

void refuse_newer(int v) {
  if (v > kSchemaVersion)
    throw sc::Error("the database has schema version " + std::to_string(v) +
                    ", newer than this strapcal's (" + std::to_string(kSchemaVersion) +
                    "): use a newer strapcal; nothing was written");
}

}  // namespace

int read_schema_version(Connection &c) { return version_in(c); }

void migrate(Connection &c, int target) {
  if (target < 1 || target > kSchemaVersion)
    throw sc::Error(sc::ErrorCode::Internal,
                    "schema version " + std::to_string(target) + " is not one this strapcal knows");
  // Up to date (the common case): no write lock taken.
  const int seen = version_in(c);
  refuse_newer(seen);
  if (seen >= target) return;
  c.begin_write();
  try {
    // Several stations may open a fresh server at once: one migrates, the others wait and
    // then find it done (SQLite: BEGIN IMMEDIATE already serialises the writers).
    if (c.dialect() == "postgresql") c.query("SELECT pg_advisory_xact_lock(7312016)", {});
    c.exec(
        "CREATE TABLE IF NOT EXISTS schema_version (version INTEGER PRIMARY KEY, "
        "applied_utc TEXT NOT NULL, tool TEXT NOT NULL)");
    const int v = version_in(c);
    refuse_newer(v);
    for (const auto &m : migrations()) {
      if (m.version <= v || m.version > target) continue;
      c.exec(dialect_sql(c, m.sql));
      const auto now = static_cast<std::int64_t>(std::time(nullptr));
      c.query("INSERT INTO schema_version (version, applied_utc, tool) VALUES ($1, $2, $3)",
              {std::to_string(m.version), utc_text(now), std::string("strapcal ") + kToolVersion});
    }
    c.commit();
  } catch (...) {
    c.rollback();
    throw;
  }
}

}  // namespace sc::db
