// strapcal host — the SQLite back end of the calibration database (db.hpp): the SQLite C
// library, one file, WAL journal so that readers do not block the writer, and a busy timeout
// so that several processes writing to one file wait for each other instead of failing.
#include <sqlite3.h>

#include <string>

#include "db/db_backends.hpp"
#include "io/error.hpp"

namespace sc::db {
namespace {

// How long a writer waits for another process's write lock before it gives up.
constexpr int kBusyTimeoutMs = 60000;
// Between two tries of switching a new file to WAL (SqliteConnection::set_wal).
constexpr int kWalRetryMs = 10;

class SqliteConnection final : public Connection {
 public:
  explicit SqliteConnection(const std::string &path) : path_(path) {
    const int rc =
        sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
    if (rc != SQLITE_OK) {
      const std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close(db_);
      db_ = nullptr;
      throw sc::Error(sc::ErrorCode::Io, "database sqlite:" + path + ": cannot open: " + msg);
    }
    sqlite3_busy_timeout(db_, kBusyTimeoutMs);
    exec("PRAGMA foreign_keys = ON");
    // WAL: a committed transaction is durable after a crash of the writer, and an interrupted
    // one is rolled back on the next open (https://sqlite.org/wal.html).
    set_wal();
  }
  ~SqliteConnection() override { sqlite3_close(db_); }
  SqliteConnection(const SqliteConnection &) = delete;
  SqliteConnection &operator=(const SqliteConnection &) = delete;

  void exec(const std::string &sql) override {
    char *err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : sqlite3_errmsg(db_);
      sqlite3_free(err);
      fail(msg);
    }
  }

  std::vector<Row> query(const std::string &sql, const std::vector<Value> &args) override {
    sqlite3_stmt *st = nullptr;
    // `$N` arguments are SQLite's `?N` (numbered parameters).
    std::string q = sql;
    for (std::size_t i = 0; i < q.size(); ++i)
      if (q[i] == '$' && i + 1 < q.size() && q[i + 1] >= '0' && q[i + 1] <= '9') q[i] = '?';
    if (sqlite3_prepare_v2(db_, q.c_str(), -1, &st, nullptr) != SQLITE_OK)
      fail(sqlite3_errmsg(db_));
    for (std::size_t i = 0; i < args.size(); ++i) {
      const int k = static_cast<int>(i + 1);
      const int rc = args[i] ? sqlite3_bind_text(st, k, args[i]->c_str(), -1, SQLITE_TRANSIENT)
                             : sqlite3_bind_null(st, k);
      if (rc != SQLITE_OK) {
        sqlite3_finalize(st);
        fail(sqlite3_errmsg(db_));
      }
    }
    std::vector<Row> rows;
    for (;;) {
      const int rc = sqlite3_step(st);
      if (rc == SQLITE_DONE) break;
      if (rc != SQLITE_ROW) {
        const std::string msg = sqlite3_errmsg(db_);
        sqlite3_finalize(st);
        fail(msg);
      }
      Row r;
      const int n = sqlite3_column_count(st);
      for (int c = 0; c < n; ++c) {
        if (sqlite3_column_type(st, c) == SQLITE_NULL) {
          r.emplace_back();
        } else if (sqlite3_column_type(st, c) == SQLITE_FLOAT) {
          r.emplace_back(format_double(sqlite3_column_double(st, c)));
        } else {
          const auto *t = reinterpret_cast<const char *>(sqlite3_column_text(st, c));
          r.emplace_back(std::string(t ? t : ""));
        }
      }
      rows.push_back(std::move(r));
    }
    sqlite3_finalize(st);
    return rows;
  }

  void begin_write() override { exec("BEGIN IMMEDIATE"); }
  void commit() override { exec("COMMIT"); }
  void rollback() noexcept override {
    if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  std::string dialect() const override { return "sqlite"; }

 private:
  // Switching a file to WAL takes its exclusive lock. Processes opening a new file at once
  // each hold a shared lock while they ask for it, and SQLite answers that with SQLITE_BUSY at
  // once instead of calling the busy handler (waiting could deadlock): retry, each try after
  // releasing the lock, for up to the busy timeout.
  void set_wal() {
    for (int waited_ms = 0;; waited_ms += kWalRetryMs) {
      const int rc = sqlite3_exec(db_, "PRAGMA journal_mode = WAL", nullptr, nullptr, nullptr);
      if (rc == SQLITE_OK) return;
      if ((rc & 0xff) != SQLITE_BUSY || waited_ms >= kBusyTimeoutMs)
        fail(std::string("setting the WAL journal: ") + sqlite3_errmsg(db_));
      sqlite3_sleep(kWalRetryMs);
    }
  }

  [[noreturn]] void fail(const std::string &msg) {
    throw sc::Error(sc::ErrorCode::Io, "database sqlite:" + path_ + ": " + msg);
  }
  std::string path_;
  sqlite3 *db_ = nullptr;
};

}  // namespace

std::unique_ptr<Connection> connect_sqlite(const std::string &path) {
  if (path.empty()) throw sc::Error("database URL sqlite: names no file (sqlite:PATH)");
  return std::make_unique<SqliteConnection>(path);
}

}  // namespace sc::db
