// strapcal batch — fit every session of a directory in parallel (one `strapcal fit` process per
// session, at most --jobs at a time; each fit stays single-threaded), record each in the
// database, write a lot report and judge every unit against limits. docs/db.md, "Batch".
#include <dirent.h>
#include <fcntl.h>
#include <fnmatch.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "cli/command.hpp"
#include "cli/db_record.hpp"
#include "db/db.hpp"
#include "fit/param_id.hpp"
#include "io/error.hpp"
#include "io/files.hpp"
#include "io/params_json.hpp"
#include "report/lot_report.hpp"

namespace {

using nlohmann::json;

struct Opts {
  std::string dir, out, limits, report, db, station, lat, g, alt, temp_order;
  int jobs = 0;
};

// Every scalar of the model, in a fixed order (fit/param_id.hpp names).
std::vector<sc::fit::ParamId> all_ids() {
  using P = sc::fit::ParamId;
  std::vector<P> ids;
  for (auto t : {P::Triad::Acc, P::Triad::Gyr}) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) ids.push_back({t, P::Kind::Bias, i, j});
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) ids.push_back({t, P::Kind::Matrix, i, j});
    for (int i = 0; i < 3; ++i)
      for (int j = 1; j <= 2; ++j) ids.push_back({t, P::Kind::ScaleTc, i, j});
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) ids.push_back({P::Triad::Gyr, P::Kind::GSens, i, j});
  for (int i = 0; i < 3; ++i) ids.push_back({P::Triad::Acc, P::Kind::AccK2, i, 0});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < SC_GSENS2_TERMS; ++j) ids.push_back({P::Triad::Gyr, P::Kind::GSens2, i, j});
  return ids;
}

// The units the fit gives its entries (fit/fit.cpp).
std::string unit_of(const sc::fit::ParamId &id) {
  using P = sc::fit::ParamId;
  static const char *pw[4] = {"", "/degC", "/degC^2", "/degC^3"};
  switch (id.kind) {
    case P::Kind::Bias:
      return std::string(id.triad == P::Triad::Acc ? "m/s^2" : "rad/s") + pw[id.j];
    case P::Kind::Matrix: return "1";
    case P::Kind::ScaleTc: return std::string("1") + pw[id.j];
    case P::Kind::AccK2: return "1/(m/s^2)";
    case P::Kind::GSens2: return "(rad/s)/(m/s^2)^2";
    case P::Kind::GSens: break;
  }
  return "(rad/s)/(m/s^2)";
}

const std::vector<std::string> kResidualKeys = {
    "gravity_magnitude_rms_after_mps2", "gravity_magnitude_max_after_mps2",
    "gravity_direction_rms_after_deg",  "gravity_direction_max_after_deg",
    "rest_rate_rms_after_dph",          "rest_rate_max_after_dph"};

// One limit: |x| <= abs_max, min <= x <= max (each optional).
struct Bound {
  double abs_max = NAN, min = NAN, max = NAN;
};
struct Limits {
  std::vector<std::pair<std::string, Bound>> params;     // fnmatch pattern
  std::vector<std::pair<std::string, Bound>> residuals;  // key of kResidualKeys
};

Bound read_bound(const std::string &file, const std::string &key, const json &j) {
  if (!j.is_object()) throw sc::Error(file + ": \"" + key + "\" must be an object");
  Bound b;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!it.value().is_number())
      throw sc::Error(file + ": \"" + key + "\"." + it.key() + " must be a number");
    const double v = it.value().get<double>();
    if (it.key() == "abs_max")
      b.abs_max = v;
    else if (it.key() == "min")
      b.min = v;
    else if (it.key() == "max")
      b.max = v;
    else
      throw sc::Error(file + ": \"" + key + "\": unknown bound \"" + it.key() +
                      "\" (abs_max, min, max)");
  }
  return b;
}

Limits load_limits(const std::string &file) {
  Limits L;
  if (file.empty()) return L;
  json j;
  try {
    j = json::parse(sc::read_file_text(file));
  } catch (const json::exception &e) {
    throw sc::Error(file + ": not JSON: " + e.what());
  }
  if (!j.is_object()) throw sc::Error(file + ": must be a JSON object");
  const auto ids = all_ids();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() != "params" && it.key() != "residuals")
      throw sc::Error(file + ": unknown section \"" + it.key() + "\" (params, residuals)");
    if (!it.value().is_object()) throw sc::Error(file + ": \"" + it.key() + "\" must be an object");
  }
  if (j.contains("params"))
    for (auto it = j["params"].begin(); it != j["params"].end(); ++it) {
      bool any = false;
      for (const auto &id : ids) any = any || fnmatch(it.key().c_str(), id.name().c_str(), 0) == 0;
      if (!any)
        throw sc::Error(file + ": params pattern \"" + it.key() +
                        "\" matches no parameter (names as in `strapcal db history --json`, "
                        "e.g. acc.bias.*.c0)");
      L.params.emplace_back(it.key(), read_bound(file, it.key(), it.value()));
    }
  if (j.contains("residuals"))
    for (auto it = j["residuals"].begin(); it != j["residuals"].end(); ++it) {
      if (std::find(kResidualKeys.begin(), kResidualKeys.end(), it.key()) == kResidualKeys.end())
        throw sc::Error(file + ": unknown residual \"" + it.key() + "\"");
      L.residuals.emplace_back(it.key(), read_bound(file, it.key(), it.value()));
    }
  return L;
}

void judge(const std::string &what, double x, const Bound &b, std::vector<std::string> &fail) {
  char buf[200];
  if (!std::isnan(b.abs_max) && !(std::abs(x) <= b.abs_max)) {
    std::snprintf(buf, sizeof buf, "|%s| = %.4g > %.4g", what.c_str(), std::abs(x), b.abs_max);
    fail.push_back(buf);
  }
  if (!std::isnan(b.min) && !(x >= b.min)) {
    std::snprintf(buf, sizeof buf, "%s = %.4g < %.4g", what.c_str(), x, b.min);
    fail.push_back(buf);
  }
  if (!std::isnan(b.max) && !(x <= b.max)) {
    std::snprintf(buf, sizeof buf, "%s = %.4g > %.4g", what.c_str(), x, b.max);
    fail.push_back(buf);
  }
}

std::vector<std::string> sessions_in(const std::string &dir) {
  DIR *d = opendir(dir.c_str());
  if (!d) throw sc::Error(sc::ErrorCode::Io, dir + ": cannot open the directory");
  std::vector<std::string> out;
  while (const dirent *e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.size() > 4 && n.compare(n.size() - 4, 4, ".csv") == 0 && n[0] != '.') {
      struct stat st {};
      if (stat((dir + "/" + n).c_str(), &st) == 0 && S_ISREG(st.st_mode)) out.push_back(n);
    }
  }
  closedir(d);
  std::sort(out.begin(), out.end());
  if (out.empty()) throw sc::Error(dir + ": no session (*.csv) in the directory");
  return out;
}

std::string self_exe() {
  char b[4096];
  const ssize_t n = readlink("/proc/self/exe", b, sizeof b - 1);
  if (n <= 0) throw sc::Error(sc::ErrorCode::Internal, "cannot find the strapcal executable");
  return std::string(b, static_cast<std::size_t>(n));
}

// Starts `strapcal fit` on one session, its output into log; returns the pid.
pid_t start_fit(const std::string &exe, const std::vector<std::string> &args,
                const std::string &log) {
  const pid_t pid = fork();
  if (pid < 0) throw sc::Error(sc::ErrorCode::Internal, std::string("fork: ") + strerror(errno));
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    setenv("OMP_NUM_THREADS", "1", 1);  // one fit, one thread
    std::vector<char *> argv;
    argv.push_back(const_cast<char *>(exe.c_str()));
    for (const auto &a : args) argv.push_back(const_cast<char *>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

// The last line of the log that starts with "strapcal: " (the fit's error), or a fallback.
std::string error_of(const std::string &log, int status) {
  std::string last = "exit status " + std::to_string(status);
  try {
    const std::string t = sc::read_file_text(log);
    std::size_t p = 0;
    while (p < t.size()) {
      const auto e = t.find('\n', p);
      const std::string line = t.substr(p, e == std::string::npos ? e : e - p);
      if (line.rfind("strapcal: ", 0) == 0 && line.find("warning") == std::string::npos)
        last = line.substr(10);
      if (e == std::string::npos) break;
      p = e + 1;
    }
  } catch (const sc::Error &) {
  }
  return last;
}

void run(const Opts &o) {
  const Limits limits = load_limits(o.limits);
  const auto sessions = sessions_in(o.dir);
  const std::string url = sc::db::url_from(o.db);
  if (!url.empty()) sc::db::Database check_first(url);  // reachable, schema current
  if (mkdir(o.out.c_str(), 0755) != 0 && errno != EEXIST)
    throw sc::Error(sc::ErrorCode::Io, o.out + ": cannot create the directory");
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  const int jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1L, cores));
  const std::string exe = self_exe();
  const auto t0 = std::chrono::steady_clock::now();

  std::vector<int> status(sessions.size(), -1);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  auto stem = [&](std::size_t k) { return sessions[k].substr(0, sessions[k].size() - 4); };
  while (next < sessions.size() || !running.empty()) {
    while (next < sessions.size() && static_cast<int>(running.size()) < jobs) {
      const std::string s = stem(next);
      std::vector<std::string> a = {
          "fit", o.dir + "/" + sessions[next], "-o", o.out + "/" + s + ".json", "--serial", s,
          "-q"};
      if (!url.empty()) a.insert(a.end(), {"--db", url, "--db-required"});
      if (!o.station.empty()) a.insert(a.end(), {"--station", o.station});
      if (!o.lat.empty()) a.insert(a.end(), {"--lat", o.lat});
      if (!o.alt.empty()) a.insert(a.end(), {"--alt", o.alt});
      if (!o.g.empty()) a.insert(a.end(), {"--g", o.g});
      if (!o.temp_order.empty()) a.insert(a.end(), {"--temp-order", o.temp_order});
      running[start_fit(exe, a, o.out + "/" + s + ".log")] = next++;
    }
    int st = 0;
    const pid_t pid = waitpid(-1, &st, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw sc::Error(sc::ErrorCode::Internal, std::string("waitpid: ") + strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t k = it->second;
    running.erase(it);
    status[k] = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    std::printf("[%zu/%zu] %s: %s\n", k + 1, sessions.size(), sessions[k].c_str(),
                status[k] == 0 ? "fitted" : "FAILED");
    std::fflush(stdout);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  sc::report::LotInput lot;
  lot.source = o.dir;
  lot.limits = o.limits;
  const auto ids = all_ids();
  for (const auto &id : ids) {
    sc::report::LotParam lp{id.name(), unit_of(id)};
    for (const auto &pl : limits.params) {  // drawn in the lot report
      if (fnmatch(pl.first.c_str(), lp.name.c_str(), 0) != 0) continue;
      const Bound &b = pl.second;
      if (!std::isnan(b.abs_max)) {
        lp.limit_min = -b.abs_max;
        lp.limit_max = b.abs_max;
      }
      if (!std::isnan(b.min)) lp.limit_min = b.min;
      if (!std::isnan(b.max)) lp.limit_max = b.max;
    }
    lot.params.push_back(lp);
  }
  std::vector<std::string> failed;
  for (std::size_t k = 0; k < sessions.size(); ++k) {
    sc::report::LotUnit u;
    u.serial = stem(k);
    u.session = sessions[k];
    const std::string log = o.out + "/" + u.serial + ".log";
    if (status[k] != 0) {
      u.error = error_of(log, status[k]);
      u.failures.push_back("not fitted: " + u.error);
    } else {
      const sc::ParamsFile f = sc::load_params_file(o.out + "/" + u.serial + ".json");
      u.fitted = true;
      for (const auto &id : ids) u.values.push_back(id.in(f.params));
      const json res = f.extra.contains("fit") ? f.extra["fit"].value("residuals", json::object())
                                               : json::object();
      u.g_rms_after_mps2 = res.value("gravity_magnitude_rms_after_mps2", NAN);
      u.dir_rms_after_deg = res.value("gravity_direction_rms_after_deg", NAN);
      u.rest_rate_rms_after_dph = res.value("rest_rate_rms_after_dph", NAN);
      for (const auto &pl : limits.params)
        for (std::size_t i = 0; i < ids.size(); ++i)
          if (fnmatch(pl.first.c_str(), lot.params[i].name.c_str(), 0) == 0)
            judge(lot.params[i].name, u.values[i], pl.second, u.failures);
      for (const auto &rl : limits.residuals)
        judge(rl.first, res.value(rl.first, NAN), rl.second, u.failures);
    }
    if (!u.failures.empty()) failed.push_back(u.serial);
    lot.units.push_back(u);
  }
  if (!o.report.empty()) {
    sc::report::write_lot_report(o.report, lot);
    std::printf("wrote %s\n", o.report.c_str());
  }
  std::printf("batch: %zu units in %.2f s with %d jobs (%.0f units/hour); %zu pass, %zu fail\n",
              sessions.size(), secs, jobs, 3600.0 * static_cast<double>(sessions.size()) / secs,
              sessions.size() - failed.size(), failed.size());
  for (const auto &u : lot.units)
    if (!u.failures.empty()) {
      std::printf("FAIL %s:", u.serial.c_str());
      for (const auto &f : u.failures) std::printf(" %s;", f.c_str());
      std::printf("\n");
    }
  if (!failed.empty()) sc::cli::exit_status() = sc::exit_status(sc::ErrorCode::Rejected);
}

const sc::cli::Registrar reg{
    "batch", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "batch",
          "Fit every session (*.csv) of a directory in parallel, record each, write a lot "
          "report; exit status 4 when a unit fails (docs/db.md)");
      cmd->add_option("dir", o.dir,
                      "directory of sessions; the file name (without .csv) is "
                      "the unit's serial")
          ->required()
          ->check(CLI::ExistingDirectory);
      cmd->add_option("-o,--out", o.out, "directory for the parameter sets and fit logs")
          ->required();
      cmd->add_option("--db", o.db,
                      "record every fit: sqlite:PATH or postgresql://... "
                      "(default: $STRAPCAL_DB); a unit not recorded fails");
      cmd->add_option("--station", o.station, "station name in the records");
      cmd->add_option("--jobs", o.jobs, "fits at a time (default: the number of cores)")
          ->check(CLI::Range(1, 256));
      cmd->add_option("--limits", o.limits, "limits.json: pass/fail bounds (docs/db.md)")
          ->check(CLI::ExistingFile);
      cmd->add_option("--report", o.report, "write the lot report (HTML)");
      cmd->add_option("--lat", o.lat, "latitude, deg (passed to every fit)");
      cmd->add_option("--alt", o.alt, "height, m (passed to every fit)");
      cmd->add_option("--g", o.g, "local gravity, m/s^2 (passed to every fit)");
      cmd->add_option("--temp-order", o.temp_order, "passed to every fit");
      cmd->callback([] { run(o); });
    }};

}  // namespace
