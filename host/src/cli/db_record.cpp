// strapcal host — the records the commands write to the calibration database (db_record.hpp).
#include "cli/db_record.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <ctime>

#include "io/error.hpp"
#include "io/files.hpp"
#include "sc/host_version.hpp"

namespace sc::cli {

void add_db_options(CLI::App *cmd, DbOptions &o) {
  cmd->add_option("--db", o.url,
                  "record this run in the calibration database: sqlite:PATH or "
                  "postgresql://USER@HOST:PORT/DB (default: $STRAPCAL_DB; docs/db.md)");
  cmd->add_option("--station", o.station, "station name in the record (default: the hostname)");
  cmd->add_flag("--db-required", o.required,
                "fail (and write nothing) when the run cannot be recorded; by default a "
                "database failure is a warning");
}

std::string station_name(const DbOptions &o) {
  if (!o.station.empty()) return o.station;
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0 || host[0] == 0) return "unknown";
  return host;
}

std::string input_sha256(const std::string &path) {
  std::error_code ec;
  if (!std::filesystem::is_directory(path, ec)) return sc::sha256_file_hex(path);
  std::vector<std::string> files;
  for (const auto &e : std::filesystem::directory_iterator(path, ec))
    if (e.is_regular_file(ec) && e.path().filename().string().rfind('.', 0) != 0)
      files.push_back(e.path().string());
  if (ec) throw sc::Error(sc::ErrorCode::Io, path + ": cannot list the directory: " + ec.message());
  if (files.empty()) throw sc::Error(path + ": a directory without files");
  std::sort(files.begin(), files.end());
  std::string s;
  for (const auto &f : files) s += (s.empty() ? "" : "+") + sc::sha256_file_hex(f);
  return s;
}

std::string inputs_sha256(const std::vector<std::string> &inputs) {
  std::string s;
  for (const auto &in : inputs) s += (s.empty() ? "" : "+") + input_sha256(in);
  return s;
}

sc::db::RunRecord fit_record(const sc::fit::FitResult &r, const std::string &serial,
                             const std::vector<std::string> &inputs, const nlohmann::json &fit) {
  sc::db::RunRecord rec;
  rec.kind = "fit";
  rec.serial = serial;
  rec.session_sha256 = inputs_sha256(inputs);
  rec.method = sc::fit::method_name(r.method);
  for (const auto &e : r.entries) {
    sc::db::ParamValue p;
    p.name = e.name;
    p.unit = e.unit;
    p.value = e.value;
    p.fitted = e.fitted;
    if (e.fitted) p.sigma = e.sigma;
    rec.params.push_back(p);
  }
  nlohmann::json st = fit;
  st.erase("pose_g_err_mps2");
  st.erase("motion_dir_err_deg");
  st["warnings"] = r.warnings;
  st["calibrated_range_degc"] = {{"t_min", r.params.t_min_degc},
                                 {"t_max", r.params.t_max_degc},
                                 {"t_ref", r.params.t_ref_degc}};
  st["gravity_mps2"] = r.g_mps2;
  // The parameters' covariance, per estimation stage (the params rows hold each 1-sigma).
  nlohmann::json cv = nlohmann::json::array();
  for (const auto &b : r.covariance)
    cv.push_back({{"stage", b.stage}, {"names", b.names}, {"matrix_row_major", b.cov}});
  st["covariance"] = cv;
  rec.stats = st;
  return rec;
}

std::int64_t record_run(const DbOptions &o, sc::db::RunRecord rec) {
  const std::string url = sc::db::url_from(o.url);
  if (url.empty()) {
    if (o.required) throw sc::Error("--db-required without --db URL or STRAPCAL_DB");
    return 0;
  }
  if (rec.token.empty()) rec.token = sc::db::make_token();
  if (rec.tool.empty()) rec.tool = std::string("strapcal ") + sc::kToolVersion;
  if (rec.station.empty()) rec.station = station_name(o);
  if (rec.unix_time == 0) rec.unix_time = static_cast<std::int64_t>(std::time(nullptr));
  if (rec.time_utc.empty()) rec.time_utc = sc::db::utc_text(rec.unix_time);
  try {
    sc::db::Database db(url);
    const std::int64_t id = db.insert(rec);
    std::printf("recorded as run %lld in %s\n", static_cast<long long>(id),
                sc::db::redact_url(url).c_str());
    return id;
  } catch (const sc::Error &e) {
    if (o.required) throw;
    std::fprintf(stderr, "strapcal: warning: not recorded in the database: %s\n", e.what());
    return 0;
  }
}

void record_fit(const DbOptions &o, const sc::fit::FitResult &r, const std::string &serial,
                const std::vector<std::string> &inputs, const sc::ParamsFile &f) {
  if (sc::db::url_from(o.url).empty() && !o.required) return;
  const nlohmann::json fit = f.extra.contains("fit") ? f.extra["fit"] : nlohmann::json::object();
  sc::db::RunRecord rec = fit_record(r, serial, inputs, fit);
  rec.unix_time = r.params.cal_id;
  record_run(o, rec);
}

void record_check(const DbOptions &o, const sc::ParamsFile &pf,
                  const std::vector<std::string> &inputs, const nlohmann::json &stats) {
  if (sc::db::url_from(o.url).empty() && !o.required) return;
  sc::db::RunRecord rec;
  rec.kind = "check";
  rec.serial = sc::serial_string(pf.params);
  rec.session_sha256 = inputs_sha256(inputs);
  rec.method = "check";
  rec.stats = stats;
  rec.stats["params_cal_id"] = pf.params.cal_id;
  record_run(o, rec);
}

}  // namespace sc::cli
