// strapcal host — the calibration database above the back ends (db.hpp): URLs, records, their
// validation, the transaction that stores one, and the per-unit queries.
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <set>

#include "db/db.hpp"
#include "db/db_backends.hpp"
#include "io/error.hpp"

namespace sc::db {

std::string format_double(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

namespace {

// The cell's text for a message: at most 40 characters, anything not printable as '?'.
std::string shown(const Value &v) {
  if (!v) return "NULL";
  std::string t;
  for (char ch : v->substr(0, 40)) t += (ch >= 0x20 && ch < 0x7f) ? ch : '?';
  return "\"" + t + (v->size() > 40 ? "...\"" : "\"");
}

[[noreturn]] void bad_cell(const Value &v, const std::string &where, const char *want) {
  throw sc::Error("database: " + where + ": " + shown(v) + " is not " + want +
                  " (the database was edited outside strapcal?); nothing was changed");
}

}  // namespace

std::int64_t cell_int(const Value &v, const std::string &where) {
  if (!v || v->empty()) bad_cell(v, where, "an integer");
  errno = 0;
  char *end = nullptr;
  const long long x = std::strtoll(v->c_str(), &end, 10);
  if (errno != 0 || end != v->c_str() + v->size()) bad_cell(v, where, "an integer");
  return x;
}

double cell_double(const Value &v, const std::string &where) {
  if (!v || v->empty()) bad_cell(v, where, "a number");
  errno = 0;
  char *end = nullptr;
  const double x = std::strtod(v->c_str(), &end);
  if (errno != 0 || end != v->c_str() + v->size() || !std::isfinite(x))
    bad_cell(v, where, "a finite number");
  return x;
}

nlohmann::json cell_json(const Value &v, const std::string &where) {
  if (!v) bad_cell(v, where, "a JSON object");
  auto j = nlohmann::json::parse(*v, nullptr, false);
  if (j.is_discarded() || !j.is_object()) bad_cell(v, where, "a JSON object");
  return j;
}

std::string redact_url(const std::string &url) {
  // postgresql://user:secret@host/db -> postgresql://user:***@host/db
  const auto scheme = url.find("://");
  const auto at = url.find('@');
  if (scheme == std::string::npos || at == std::string::npos || at < scheme) return url;
  const auto colon = url.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return url;
  return url.substr(0, colon + 1) + "***" + url.substr(at);
}

std::unique_ptr<Connection> connect(const std::string &url) {
  if (url.rfind("sqlite:", 0) == 0) {
    std::string path = url.substr(7);
    if (path.rfind("//", 0) == 0) path = path.substr(2);  // sqlite://PATH
    // SQLite opens ":memory:" and "" as databases that vanish when strapcal exits: a run
    // "recorded" there is kept nowhere.
    if (path.empty() || path == ":memory:")
      throw sc::Error("database URL \"" + url +
                      "\": an in-memory or temporary SQLite database keeps nothing after "
                      "strapcal exits; give a file (sqlite:PATH)");
    return connect_sqlite(path);
  }
  if (url.rfind("postgresql://", 0) == 0 || url.rfind("postgres://", 0) == 0)
    return connect_postgresql(url);
  throw sc::Error("database URL \"" + redact_url(url) +
                  "\": unknown scheme (sqlite:PATH or postgresql://USER@HOST:PORT/DB)");
}

std::string url_from(const std::string &option) {
  if (!option.empty()) return option;
  const char *e = std::getenv("STRAPCAL_DB");
  return e ? e : "";
}

bool valid_kind(const std::string &k) {
  static const std::set<std::string> kinds = {"fit", "check", "flash", "read", "zero", "reversal"};
  return kinds.count(k) > 0;
}

namespace {

bool is_hex(const std::string &s) {
  for (char ch : s)
    if (!std::isxdigit(static_cast<unsigned char>(ch)) ||
        std::isupper(static_cast<unsigned char>(ch)))
      return false;
  return true;
}

bool valid_sha(const std::string &s) {
  std::size_t start = 0;
  for (;;) {
    const auto plus = s.find('+', start);
    const std::string part = s.substr(start, plus == std::string::npos ? plus : plus - start);
    if (part.size() != 64 || !is_hex(part)) return false;
    if (plus == std::string::npos) return true;
    start = plus + 1;
  }
}

[[noreturn]] void invalid(const RunRecord &r, const std::string &what) {
  throw sc::Error("database record (" + r.kind + ", serial \"" + r.serial + "\"): " + what +
                  "; nothing was written");
}

}  // namespace

void validate(const RunRecord &r) {
  if (!valid_kind(r.kind)) invalid(r, "unknown kind \"" + r.kind + "\"");
  if (r.token.empty() || r.token.size() > 200) invalid(r, "no token");
  bool printable = !r.serial.empty() && r.serial.size() <= 16;
  for (char ch : r.serial) printable = printable && ch > 0x20 && ch < 0x7f;
  if (!printable)
    invalid(r, "the serial must be 1..16 printable ASCII characters without spaces (--serial)");
  const bool session_kind = r.kind == "fit" || r.kind == "check";
  if (session_kind || !r.session_sha256.empty())
    if (!valid_sha(r.session_sha256))
      invalid(r, "session_sha256 \"" + r.session_sha256 +
                     "\" is not 64 lowercase hex digits (two files: joined by '+')");
  if (r.tool.empty()) invalid(r, "no tool version");
  if (r.station.empty()) invalid(r, "no station");
  if (r.time_utc.empty() || r.unix_time <= 0) invalid(r, "no time");
  if (!r.stats.is_object()) invalid(r, "the statistics are not a JSON object");
  if (r.image_hex.size() % 2 != 0 || !is_hex(r.image_hex)) invalid(r, "image_hex is not hex");
  std::set<std::string> names;
  for (const auto &p : r.params) {
    if (p.name.empty()) invalid(r, "a parameter without a name");
    if (!names.insert(p.name).second) invalid(r, "parameter " + p.name + " twice");
    if (!std::isfinite(p.value)) invalid(r, "parameter " + p.name + " is not finite");
    if (p.sigma && !(std::isfinite(*p.sigma) && *p.sigma >= 0))
      invalid(r, "parameter " + p.name + ": sigma is not finite and >= 0");
    if (p.fitted && !p.sigma) invalid(r, "parameter " + p.name + " is fitted but has no sigma");
  }
}

std::string make_token() {
  static std::atomic<unsigned> counter{0};
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "unknown");
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  char b[400];
  std::snprintf(b, sizeof b, "%s-%ld-%lld.%09ld-%u", host, static_cast<long>(getpid()),
                static_cast<long long>(ts.tv_sec), ts.tv_nsec, counter.fetch_add(1));
  return b;
}

std::string utc_text(std::int64_t unix_time) {
  const std::time_t t = static_cast<std::time_t>(unix_time);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[40];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

Database::Database(const std::string &url) : Database(url, kSchemaVersion) {}

Database::Database(const std::string &url, int version) : url_(url), c_(connect(url)) {
  migrate(*c_, version);
  version_ = read_schema_version(*c_);
}

int Database::schema_version() { return read_schema_version(*c_); }

std::int64_t Database::insert(const RunRecord &r, const std::function<void()> &before_commit) {
  validate(r);
  const int v = version_;
  c_->begin_write();
  try {
    const auto seen = c_->query("SELECT id FROM runs WHERE token = $1", {r.token});
    if (!seen.empty()) {
      c_->rollback();
      return cell_int(seen[0][0], "runs row of token " + r.token + ", column id");
    }
    std::vector<Value> a = {r.token,       r.kind,
                            r.serial,      r.session_sha256,
                            r.tool,        r.station,
                            r.time_utc,    std::to_string(r.unix_time),
                            r.method,      std::to_string(r.params.size()),
                            r.stats.dump()};
    std::string sql =
        "INSERT INTO runs (token, kind, serial, session_sha256, tool, station, time_utc, "
        "unix_time, method, n_params, stats_json";
    std::string vals = "$1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11";
    if (v >= 2) {
      sql += ", image_hex";
      vals += ", $12";
      a.emplace_back(r.image_hex);
    }
    const auto id_rows = c_->query(sql + ") VALUES (" + vals + ") RETURNING id", a);
    const std::string id = *id_rows.at(0).at(0);
    // All parameters in one statement (one round trip to a server).
    if (!r.params.empty()) {
      std::string ps = "INSERT INTO params (run_id, name, unit, value, sigma, fitted) VALUES ";
      std::vector<Value> pa;
      for (std::size_t i = 0; i < r.params.size(); ++i) {
        const auto &p = r.params[i];
        const std::size_t k = 6 * i;
        char b[160];
        std::snprintf(b, sizeof b, "%s($%zu, $%zu, $%zu, $%zu, $%zu, $%zu)", i ? ", " : "", k + 1,
                      k + 2, k + 3, k + 4, k + 5, k + 6);
        ps += b;
        pa.emplace_back(id);
        pa.emplace_back(p.name);
        pa.emplace_back(p.unit);
        pa.emplace_back(format_double(p.value));
        pa.emplace_back(p.sigma ? Value(format_double(*p.sigma)) : Value());
        pa.emplace_back(std::string(p.fitted ? "1" : "0"));
      }
      c_->query(ps, pa);
    }
    if (before_commit) before_commit();
    c_->commit();
    return cell_int(id, "runs row just written, column id");
  } catch (...) {
    c_->rollback();
    throw;
  }
}

std::vector<RunRecord> Database::runs(const std::string &serial, const std::string &kind) {
  const bool v2 = version_ >= 2;
  const auto rows = c_->query(
      std::string("SELECT id, token, kind, serial, session_sha256, tool, station, time_utc, "
                  "unix_time, method, stats_json") +
          (v2 ? ", image_hex" : "") + ", n_params" +
          " FROM runs WHERE serial = $1 AND ($2 = '' OR kind = $2) ORDER BY unix_time, id",
      {serial, kind});
  std::vector<RunRecord> out;
  std::map<std::int64_t, std::size_t> at;
  for (const auto &row : rows) {
    RunRecord r;
    r.id = cell_int(row[0], "a runs row of serial " + serial + ", column id");
    const std::string where = "runs row " + std::to_string(r.id) + ", column ";
    r.token = *row[1];
    r.kind = *row[2];
    r.serial = *row[3];
    r.session_sha256 = *row[4];
    r.tool = *row[5];
    r.station = *row[6];
    r.time_utc = *row[7];
    r.unix_time = cell_int(row[8], where + "unix_time");
    r.method = *row[9];
    r.stats = cell_json(row[10], where + "stats_json");
    cell_int(row[v2 ? 12 : 11], where + "n_params");
    if (v2) r.image_hex = row[11].value_or("");
    at[r.id] = out.size();
    out.push_back(std::move(r));
  }
  if (out.empty()) return out;
  const auto prows = c_->query(
      "SELECT p.run_id, p.name, p.unit, p.value, p.sigma, p.fitted FROM params p JOIN runs r ON "
      "r.id = p.run_id WHERE r.serial = $1 AND ($2 = '' OR r.kind = $2) ORDER BY p.run_id, "
      "p.name",
      {serial, kind});
  for (const auto &row : prows) {
    const auto it =
        at.find(cell_int(row[0], "a params row of serial " + serial + ", column run_id"));
    if (it == at.end()) continue;  // a run committed between the two reads
    ParamValue p;
    p.name = *row[1];
    p.unit = *row[2];
    const std::string where = "params row of run " + *row[0] + " (" + shown(row[1]) + "), column ";
    p.value = cell_double(row[3], where + "value");
    if (row[4]) p.sigma = cell_double(row[4], where + "sigma");
    p.fitted = *row[5] == "1";
    out[it->second].params.push_back(p);
  }
  return out;
}

std::vector<std::string> Database::serials(const std::string &kind) {
  std::vector<std::string> out;
  for (const auto &row :
       c_->query("SELECT DISTINCT serial FROM runs WHERE kind = $1 ORDER BY serial", {kind}))
    out.push_back(*row[0]);
  return out;
}

}  // namespace sc::db
