// strapcal host — the calibration database: one record per run (fit, check, batch fit, device
// operation) with the unit's serial, the session's SHA-256, the tool version, the station, the
// time, the parameters with their 1-sigma uncertainties and the run's statistics. docs/db.md.
//
// Two back ends behind one small interface (Connection): SQLite (`sqlite:PATH`, one file, no
// server; the SQLite C library) and PostgreSQL (`postgresql://...`, several stations writing to
// one server; libpq). Everything above the Connection (schema, migrations, records, queries)
// is written once and runs on both.
//
// Errors are sc::Error: a URL that cannot be opened or reached is ErrorCode::Io, a database of a
// newer schema or a record that fails validation is ErrorCode::BadInput.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace sc::db {

// The schema this tool writes (schema.cpp: the migrations 1..kSchemaVersion).
constexpr int kSchemaVersion = 2;

// One value of a SQL row or argument: text, or NULL.
using Value = std::optional<std::string>;
using Row = std::vector<Value>;

// The back end: statements with numbered arguments `$1`, `$2`, ... (text; the database converts
// them to the column's type), results as text.
class Connection {
 public:
  virtual ~Connection() = default;
  // One or more statements without arguments or results.
  virtual void exec(const std::string &sql) = 0;
  virtual std::vector<Row> query(const std::string &sql, const std::vector<Value> &args) = 0;
  // A write transaction: SQLite BEGIN IMMEDIATE (takes the write lock at once, waits for it up
  // to the busy timeout), PostgreSQL BEGIN.
  virtual void begin_write() = 0;
  virtual void commit() = 0;
  virtual void rollback() noexcept = 0;
  virtual std::string dialect() const = 0;  // "sqlite" or "postgresql"
};

// Opens `sqlite:PATH` or `postgresql://...` / `postgres://...` (a libpq connection URI).
std::unique_ptr<Connection> connect(const std::string &url);

// The URL without a password, for messages.
std::string redact_url(const std::string &url);

// One parameter of a run.
struct ParamValue {
  std::string name;  // e.g. "acc.bias.x.c0" (fit/param_id.hpp)
  std::string unit;
  double value = 0;
  std::optional<double> sigma;  // 1-sigma; empty: not fitted (held)
  bool fitted = true;
};

// What kinds of run are recorded.
bool valid_kind(const std::string &kind);  // fit check flash read zero reversal

struct RunRecord {
  std::int64_t id = 0;  // assigned by the database
  std::string token;    // unique per record: a retried insert is not recorded twice
  std::string kind = "fit";
  std::string serial;
  std::string session_sha256;  // lowercase hex; two files: "<acc>+<gyr>"; device ops: ""
  std::string tool;            // "strapcal 1.2.3"
  std::string station;         // hostname or --station
  std::string time_utc;        // "2026-12-18T00:01:02Z"
  std::int64_t unix_time = 0;
  std::string method;  // fit method; device ops: the port
  nlohmann::json stats = nlohmann::json::object();
  std::vector<ParamValue> params;
  std::string image_hex;  // schema 2: the image written or read back (hex), or ""
};

// Throws sc::Error (BadInput) naming the field when the record cannot be stored.
void validate(const RunRecord &r);

// A fresh token: hostname, process id, time and a counter.
std::string make_token();
// The current time as "YYYY-MM-DDTHH:MM:SSZ" and its unix seconds.
std::string utc_text(std::int64_t unix_time);

class Database {
 public:
  // Connects and brings the schema to kSchemaVersion (refusing a newer one).
  explicit Database(const std::string &url);
  // For tests: connects and migrates only up to `version` (<= kSchemaVersion).
  Database(const std::string &url, int version);

  int schema_version();  // read from the database
  const std::string &url() const { return url_; }
  Connection &connection() { return *c_; }

  // Validates and stores the record in one transaction (run row and parameters, or nothing).
  // `before_commit` (tests) runs inside the transaction after every row is written. Returns the
  // id; a record whose token is already stored is not stored again (its id is returned).
  std::int64_t insert(const RunRecord &r, const std::function<void()> &before_commit = {});

  // The runs of a unit of one kind ("" = every kind), oldest first, with their parameters.
  std::vector<RunRecord> runs(const std::string &serial, const std::string &kind = "fit");
  // Every serial with at least one run of `kind`.
  std::vector<std::string> serials(const std::string &kind = "fit");

 private:
  std::string url_;
  std::unique_ptr<Connection> c_;
  int version_ = 0;  // at open, after the migration
};

// Brings the schema of an open connection to `target` in one transaction (schema.cpp).
void migrate(Connection &c, int target);
// The schema version of a database (0 = empty).
int read_schema_version(Connection &c);

// The URL from --db, else the STRAPCAL_DB environment variable, else "".
std::string url_from(const std::string &option);

}  // namespace sc::db
