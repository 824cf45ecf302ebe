// strapcal host — the PostgreSQL back end of the calibration database (db.hpp), over libpq:
// text arguments and results (PQexecParams), one connection per Database. A process that dies
// inside a transaction leaves nothing: the server rolls back a transaction whose connection
// went away.
#include <libpq-fe.h>

#include <string>

#include "db/db_backends.hpp"
#include "io/error.hpp"

namespace sc::db {
namespace {

class PgConnection final : public Connection {
 public:
  explicit PgConnection(const std::string &uri) : shown_(redact_url(uri)) {
    // A server that does not answer fails within this many seconds unless the URI says
    // otherwise (expand_dbname: the URI's own keywords come later and win).
    const char *keys[] = {"connect_timeout", "dbname", nullptr};
    const char *vals[] = {"10", uri.c_str(), nullptr};
    pg_ = PQconnectdbParams(keys, vals, 1);
    if (pg_ == nullptr || PQstatus(pg_) != CONNECTION_OK) {
      const std::string msg = pg_ ? PQerrorMessage(pg_) : "out of memory";
      PQfinish(pg_);
      pg_ = nullptr;
      throw sc::Error(sc::ErrorCode::Io, "database " + shown_ + ": cannot connect: " + trim(msg));
    }
    // Notices (e.g. "relation already exists, skipping") are not for the user.
    PQsetNoticeProcessor(
        pg_, [](void *, const char *) {}, nullptr);
  }
  ~PgConnection() override { PQfinish(pg_); }
  PgConnection(const PgConnection &) = delete;
  PgConnection &operator=(const PgConnection &) = delete;

  void exec(const std::string &sql) override {
    PGresult *res = PQexec(pg_, sql.c_str());
    check(res);
    PQclear(res);
  }

  std::vector<Row> query(const std::string &sql, const std::vector<Value> &args) override {
    std::vector<const char *> vals;
    vals.reserve(args.size());
    for (const auto &a : args) vals.push_back(a ? a->c_str() : nullptr);
    PGresult *res = PQexecParams(pg_, sql.c_str(), static_cast<int>(vals.size()), nullptr,
                                 vals.data(), nullptr, nullptr, 0);
    check(res);
    std::vector<Row> rows;
    const int n = PQntuples(res), m = PQnfields(res);
    for (int i = 0; i < n; ++i) {
      Row r;
      for (int c = 0; c < m; ++c) {
        if (PQgetisnull(res, i, c))
          r.emplace_back();
        else
          r.emplace_back(std::string(PQgetvalue(res, i, c)));
      }
      rows.push_back(std::move(r));
    }
    PQclear(res);
    return rows;
  }

  void begin_write() override { exec("BEGIN"); }
  void commit() override { exec("COMMIT"); }
  void rollback() noexcept override {
    if (PQtransactionStatus(pg_) != PQTRANS_IDLE) PQclear(PQexec(pg_, "ROLLBACK"));
  }
  std::string dialect() const override { return "postgresql"; }

 private:
  static std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    for (auto &ch : s)
      if (ch == '\n') ch = ' ';
    return s;
  }
  void check(PGresult *res) {
    const auto st = res ? PQresultStatus(res) : PGRES_FATAL_ERROR;
    if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) return;
    const std::string msg = trim(res ? PQresultErrorMessage(res) : PQerrorMessage(pg_));
    PQclear(res);
    const bool gone = PQstatus(pg_) != CONNECTION_OK;
    throw sc::Error(sc::ErrorCode::Io,
                    "database " + shown_ + (gone ? ": connection lost: " : ": ") + msg);
  }
  std::string shown_;
  PGconn *pg_ = nullptr;
};

}  // namespace

std::unique_ptr<Connection> connect_postgresql(const std::string &uri) {
  return std::make_unique<PgConnection>(uri);
}

}  // namespace sc::db
