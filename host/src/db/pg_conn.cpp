// strapcal host — the PostgreSQL back end of the calibration database (db.hpp), over libpq:
// text arguments and results (PQexecParams), one connection per Database. A process that dies
// inside a transaction leaves nothing: the server rolls back a transaction whose connection
// went away.
//
// libpq is loaded (dlopen) by the first PostgreSQL connection, not linked: it brings some twenty
// shared libraries (Kerberos, LDAP, GnuTLS, ...) whose mapping and relocation were most of every
// other command's start-up (issue 30). Its header gives the functions' types; a missing library
// is a clear error naming it.
#include <dlfcn.h>
#include <libpq-fe.h>

#include <string>

#include "db/db_backends.hpp"
#include "io/error.hpp"

namespace sc::db {
namespace {

// The libpq functions used here, resolved once.
struct Pq {
  decltype(&PQconnectdbParams) connectdbParams = nullptr;
  decltype(&PQstatus) status = nullptr;
  decltype(&PQerrorMessage) errorMessage = nullptr;
  decltype(&PQfinish) finish = nullptr;
  decltype(&PQsetNoticeProcessor) setNoticeProcessor = nullptr;
  decltype(&PQexec) exec = nullptr;
  decltype(&PQexecParams) execParams = nullptr;
  decltype(&PQclear) clear = nullptr;
  decltype(&PQntuples) ntuples = nullptr;
  decltype(&PQnfields) nfields = nullptr;
  decltype(&PQgetisnull) getisnull = nullptr;
  decltype(&PQgetvalue) getvalue = nullptr;
  decltype(&PQtransactionStatus) transactionStatus = nullptr;
  decltype(&PQresultStatus) resultStatus = nullptr;
  decltype(&PQresultErrorMessage) resultErrorMessage = nullptr;
};

template <class F>
void resolve(void *lib, const char *name, F &f) {
  f = reinterpret_cast<F>(::dlsym(lib, name));
  if (!f)
    throw sc::Error(sc::ErrorCode::Io, std::string("PostgreSQL: libpq has no ") + name +
                                           " (an incompatible libpq.so.5)");
}

Pq load_pq() {
  void *lib = ::dlopen("libpq.so.5", RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    const char *why = ::dlerror();
    throw sc::Error(sc::ErrorCode::Io,
                    std::string("PostgreSQL: cannot load libpq.so.5 (") +
                        (why ? why : "not found") +
                        "); a postgresql:// database needs libpq (Debian: apt-get install libpq5)");
  }
  Pq p;  // the handle stays open for the process: the connections live until exit
  resolve(lib, "PQconnectdbParams", p.connectdbParams);
  resolve(lib, "PQstatus", p.status);
  resolve(lib, "PQerrorMessage", p.errorMessage);
  resolve(lib, "PQfinish", p.finish);
  resolve(lib, "PQsetNoticeProcessor", p.setNoticeProcessor);
  resolve(lib, "PQexec", p.exec);
  resolve(lib, "PQexecParams", p.execParams);
  resolve(lib, "PQclear", p.clear);
  resolve(lib, "PQntuples", p.ntuples);
  resolve(lib, "PQnfields", p.nfields);
  resolve(lib, "PQgetisnull", p.getisnull);
  resolve(lib, "PQgetvalue", p.getvalue);
  resolve(lib, "PQtransactionStatus", p.transactionStatus);
  resolve(lib, "PQresultStatus", p.resultStatus);
  resolve(lib, "PQresultErrorMessage", p.resultErrorMessage);
  return p;
}

const Pq &pq() {
  static const Pq p = load_pq();  // a failed load throws, and the next call tries again
  return p;
}

class PgConnection final : public Connection {
 public:
  explicit PgConnection(const std::string &uri) : pq_(pq()), shown_(redact_url(uri)) {
    // A server that does not answer fails within this many seconds unless the URI says
    // otherwise (expand_dbname: the URI's own keywords come later and win).
    const char *keys[] = {"connect_timeout", "dbname", nullptr};
    const char *vals[] = {"10", uri.c_str(), nullptr};
    pg_ = pq_.connectdbParams(keys, vals, 1);
    if (pg_ == nullptr || pq_.status(pg_) != CONNECTION_OK) {
      const std::string msg = pg_ ? pq_.errorMessage(pg_) : "out of memory";
      pq_.finish(pg_);
      pg_ = nullptr;
      throw sc::Error(sc::ErrorCode::Io, "database " + shown_ + ": cannot connect: " + trim(msg));
    }
    // Notices (e.g. "relation already exists, skipping") are not for the user.
    pq_.setNoticeProcessor(
        pg_, [](void *, const char *) {}, nullptr);
  }
  ~PgConnection() override { pq_.finish(pg_); }
  PgConnection(const PgConnection &) = delete;
  PgConnection &operator=(const PgConnection &) = delete;

  void exec(const std::string &sql) override {
    PGresult *res = pq_.exec(pg_, sql.c_str());
    check(res);
    pq_.clear(res);
  }

  std::vector<Row> query(const std::string &sql, const std::vector<Value> &args) override {
    std::vector<const char *> vals;
    vals.reserve(args.size());
    for (const auto &a : args) vals.push_back(a ? a->c_str() : nullptr);
    PGresult *res = pq_.execParams(pg_, sql.c_str(), static_cast<int>(vals.size()), nullptr,
                                   vals.data(), nullptr, nullptr, 0);
    check(res);
    std::vector<Row> rows;
    const int n = pq_.ntuples(res), m = pq_.nfields(res);
    for (int i = 0; i < n; ++i) {
      Row r;
      for (int c = 0; c < m; ++c) {
        if (pq_.getisnull(res, i, c))
          r.emplace_back();
        else
          r.emplace_back(std::string(pq_.getvalue(res, i, c)));
      }
      rows.push_back(std::move(r));
    }
    pq_.clear(res);
    return rows;
  }

  void begin_write() override { exec("BEGIN"); }
  void commit() override { exec("COMMIT"); }
  void rollback() noexcept override {
    if (pq_.transactionStatus(pg_) != PQTRANS_IDLE) pq_.clear(pq_.exec(pg_, "ROLLBACK"));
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
    const auto st = res ? pq_.resultStatus(res) : PGRES_FATAL_ERROR;
    if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) return;
    const std::string msg = trim(res ? pq_.resultErrorMessage(res) : pq_.errorMessage(pg_));
    pq_.clear(res);
    const bool gone = pq_.status(pg_) != CONNECTION_OK;
    throw sc::Error(sc::ErrorCode::Io,
                    "database " + shown_ + (gone ? ": connection lost: " : ": ") + msg);
  }
  const Pq &pq_;
  std::string shown_;
  PGconn *pg_ = nullptr;
};

}  // namespace

std::unique_ptr<Connection> connect_postgresql(const std::string &uri) {
  return std::make_unique<PgConnection>(uri);
}

}  // namespace sc::db
