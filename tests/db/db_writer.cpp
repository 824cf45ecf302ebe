// strapcal tests — a writer and checker of the calibration database (host/src/db), run by
// suite.sh against SQLite and a throwaway PostgreSQL server:
//   db_writer URL write ID N         N records (tokens "w<ID>-<i>", serial "W<ID>"), one each
//   db_writer URL verify WRITERS N   every record of `write` there exactly once and complete
//   db_writer URL hang TOKEN READY   a record inside its transaction: all rows written, READY
//                                    created, then sleeps until killed (never commits)
//   db_writer URL absent TOKEN       no run with TOKEN, and no parameter without its run
//   db_writer URL schema             migrations from schema 1, and refusal of a newer schema
//                                    (the URL's database must be empty)
//   db_writer URL bench N            BENCH db_insert_ms_<dialect>: mean time of one insert
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "db/db.hpp"
#include "io/error.hpp"

namespace {

constexpr int kParams = 49;  // as many as a full fit records (fit/fit.cpp)

sc::db::RunRecord record(const std::string &token, const std::string &serial, int k) {
  sc::db::RunRecord r;
  r.token = token;
  r.kind = "fit";
  r.serial = serial;
  r.session_sha256 = std::string(64, 'a');
  r.tool = "strapcal test";
  r.station = "db_writer";
  r.unix_time = 1800000000 + k;
  r.time_utc = sc::db::utc_text(r.unix_time);
  r.method = "scalar";
  r.stats = {{"k", k}};
  for (int i = 0; i < kParams; ++i)
    r.params.push_back({"p" + std::to_string(100 + i), "1", 0.001 * k + i, 1e-4 * (i + 1), true});
  return r;
}

long count(sc::db::Connection &c, const std::string &sql, const std::vector<sc::db::Value> &a) {
  return std::stol(c.query(sql, a).at(0).at(0).value_or("0"));
}

int fail(const std::string &m) {
  std::fprintf(stderr, "db_writer: FAIL: %s\n", m.c_str());
  return 1;
}

int schema(const std::string &url) {
  {
    sc::db::Database v1(url, 1);
    if (v1.schema_version() != 1) return fail("not at schema 1 after migrate(1)");
    // A record written by a schema-1 tool (no image_hex column yet).
    v1.insert(record("schema1-record", "S1", 1));
  }
  {
    sc::db::Database cur(url);  // migrates 1 -> current
    if (cur.schema_version() != sc::db::kSchemaVersion) return fail("not migrated to current");
    const auto runs = cur.runs("S1");
    if (runs.size() != 1 || runs[0].params.size() != kParams || !runs[0].image_hex.empty())
      return fail("the schema-1 record did not survive the migration");
    if (count(cur.connection(), "SELECT count(*) FROM schema_version", {}) !=
        sc::db::kSchemaVersion)
      return fail("schema_version does not list every migration");
    auto rec = record("schema2-record", "S1", 2);
    rec.image_hex = "00ff";
    cur.insert(rec);
    if (cur.runs("S1").back().image_hex != "00ff") return fail("image_hex not stored");
    // A newer tool's database: refused, with the version named, and nothing written.
    cur.connection().query(
        "INSERT INTO schema_version (version, applied_utc, tool) VALUES "
        "($1, 'later', 'strapcal future')",
        {std::to_string(sc::db::kSchemaVersion + 7)});
  }
  try {
    sc::db::Database newer(url);
    return fail("a database of a newer schema was opened");
  } catch (const sc::Error &e) {
    const std::string m = e.what();
    if (e.code() != sc::ErrorCode::BadInput ||
        m.find("schema version " + std::to_string(sc::db::kSchemaVersion + 7)) ==
            std::string::npos ||
        m.find("newer") == std::string::npos)
      return fail(std::string("unclear refusal: ") + m);
    std::printf("refused as expected: %s\n", m.c_str());
  }
  std::printf("schema: migrated 1 -> %d, newer refused\n", sc::db::kSchemaVersion);
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 3) return fail("usage: db_writer URL MODE ...");
  const std::string url = argv[1], mode = argv[2];
  try {
    if (mode == "schema") return schema(url);
    sc::db::Database db(url);
    if (mode == "write" && argc == 5) {
      const std::string id = argv[3];
      const int n = std::atoi(argv[4]);
      for (int i = 0; i < n; ++i)
        db.insert(record("w" + id + "-" + std::to_string(i), "W" + id, i));
      return 0;
    }
    if (mode == "verify" && argc == 5) {
      const long writers = std::atol(argv[3]), n = std::atol(argv[4]);
      auto &c = db.connection();
      const long runs = count(c, "SELECT count(*) FROM runs WHERE token LIKE 'w%'", {});
      const long distinct =
          count(c, "SELECT count(DISTINCT token) FROM runs WHERE token LIKE 'w%'", {});
      const long incomplete = count(c,
                                    "SELECT count(*) FROM runs r WHERE r.n_params <> (SELECT "
                                    "count(*) FROM params p WHERE p.run_id = r.id)",
                                    {});
      std::printf("runs %ld (expected %ld), distinct tokens %ld, incomplete %ld\n", runs,
                  writers * n, distinct, incomplete);
      for (long w = 0; w < writers; ++w) {
        const auto got = db.runs("W" + std::to_string(w));
        if (static_cast<long>(got.size()) != n)
          return fail("writer " + std::to_string(w) + ": " + std::to_string(got.size()) +
                      " records, expected " + std::to_string(n));
        for (long i = 0; i < n; ++i)
          if (got[static_cast<std::size_t>(i)].token !=
                  "w" + std::to_string(w) + "-" + std::to_string(i) ||
              got[static_cast<std::size_t>(i)].params.size() != kParams)
            return fail("writer " + std::to_string(w) + " record " + std::to_string(i) +
                        " wrong or incomplete");
      }
      return runs == writers * n && distinct == runs && incomplete == 0
                 ? 0
                 : fail("lost or duplicated records");
    }
    if (mode == "hang" && argc == 5) {
      const std::string ready = argv[4];
      db.insert(record(argv[3], "HANG", 0), [&] {
        std::FILE *f = std::fopen(ready.c_str(), "w");
        if (f) std::fclose(f);
        for (;;) pause();  // killed here, inside the transaction
      });
      return fail("the hanging writer returned");
    }
    if (mode == "absent" && argc == 4) {
      auto &c = db.connection();
      const long runs =
          count(c, "SELECT count(*) FROM runs WHERE token = $1", {std::string(argv[3])});
      const long orphans = count(c,
                                 "SELECT count(*) FROM params p WHERE NOT EXISTS (SELECT 1 FROM "
                                 "runs r WHERE r.id = p.run_id)",
                                 {});
      std::printf("killed writer: runs %ld, orphan parameters %ld\n", runs, orphans);
      return runs == 0 && orphans == 0 ? 0 : fail("a partial record was left behind");
    }
    if (mode == "bench" && argc == 4) {
      const int n = std::atoi(argv[3]);
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < n; ++i) db.insert(record("bench-" + sc::db::make_token(), "BENCH", i));
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      std::printf("BENCH db_insert_ms_%s %.3f ms\n", db.connection().dialect().c_str(), ms / n);
      return 0;
    }
  } catch (const sc::Error &e) {
    return fail(e.what());
  }
  return fail("bad arguments for mode " + mode);
}
