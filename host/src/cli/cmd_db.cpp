// strapcal db — the calibration database of the units (db/db.hpp, docs/db.md): a unit's
// history, the latest fit against its history, and the repeatability of its parameters.
#include <cmath>
#include <cstdio>
#include <string>

#include "cli/command.hpp"
#include "db/analysis.hpp"
#include "db/db.hpp"
#include "io/error.hpp"

namespace {

using nlohmann::json;

struct Opts {
  std::string url, serial;
  bool json_out = false;
  double sigma = 4;
  std::size_t top = 3;
};

std::vector<sc::db::RunRecord> fits_of(const Opts &o, std::size_t at_least) {
  const std::string url = sc::db::url_from(o.url);
  if (url.empty()) throw sc::Error("no database: give --db URL or set STRAPCAL_DB");
  sc::db::Database db(url);
  auto runs = db.runs(o.serial, "fit");
  if (runs.size() < at_least)
    throw sc::Error("serial \"" + o.serial + "\" has " + std::to_string(runs.size()) +
                    " recorded fit(s) in " + sc::db::redact_url(url) + "; this needs " +
                    std::to_string(at_least));
  return runs;
}

json change_json(const sc::db::ParamChange &c) {
  return {{"name", c.name},
          {"unit", c.unit},
          {"from", c.from},
          {"to", c.to},
          {"sigma", c.sigma_combined},
          {"z", c.z}};
}

json run_json(const sc::db::RunRecord &r) {
  json params = json::array();
  for (const auto &p : r.params)
    params.push_back({{"name", p.name},
                      {"unit", p.unit},
                      {"value", p.value},
                      {"sigma", p.sigma ? json(*p.sigma) : json(nullptr)},
                      {"fitted", p.fitted}});
  return {{"id", r.id},       {"time_utc", r.time_utc}, {"station", r.station},
          {"tool", r.tool},   {"method", r.method},     {"session_sha256", r.session_sha256},
          {"params", params}, {"stats", r.stats}};
}

void history(const Opts &o) {
  const auto runs = fits_of(o, 1);
  json out = {{"serial", o.serial}, {"runs", json::array()}};
  if (!o.json_out)
    std::printf("serial %s: %zu fit(s); change = (this - previous) / combined sigma\n",
                o.serial.c_str(), runs.size());
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto &r = runs[k];
    json j = run_json(r);
    std::vector<sc::db::ParamChange> ch;
    if (k > 0) ch = sc::db::changes(runs[k - 1], r);
    j["changes"] = json::array();
    for (const auto &c : ch) j["changes"].push_back(change_json(c));
    out["runs"].push_back(j);
    if (o.json_out) continue;
    std::printf("\nrun %lld  %s  station %s  %s  %s  session %.12s\n", static_cast<long long>(r.id),
                r.time_utc.c_str(), r.station.c_str(), r.tool.c_str(), r.method.c_str(),
                r.session_sha256.c_str());
    if (k == 0) {
      std::printf("  first fit of this unit (%zu parameters)\n", r.params.size());
      continue;
    }
    for (std::size_t i = 0; i < ch.size() && i < o.top; ++i)
      std::printf("  %-22s %+.6g -> %+.6g %s  change %+.2f sigma\n", ch[i].name.c_str(), ch[i].from,
                  ch[i].to, ch[i].unit.c_str(), ch[i].z);
  }
  if (o.json_out) std::printf("%s\n", out.dump(2).c_str());
}

void check(const Opts &o) {
  const auto runs = fits_of(o, 2);
  const auto &prev = runs[runs.size() - 2];
  const auto &last = runs.back();
  const auto ch = sc::db::changes(prev, last);
  json flagged = json::array();
  for (const auto &c : ch)
    if (std::abs(c.z) > o.sigma) flagged.push_back(change_json(c));
  // The image on the device (the latest `read --db`) against the latest one flashed to it.
  sc::db::Database db(sc::db::url_from(o.url));
  const auto flashes = db.runs(o.serial, "flash"), reads = db.runs(o.serial, "read");
  json image = {{"checked", false}};
  if (!flashes.empty() && !reads.empty() && reads.back().unix_time >= flashes.back().unix_time) {
    const bool same = reads.back().image_hex == flashes.back().image_hex;
    image = {{"checked", true},
             {"same", same},
             {"flash_run", flashes.back().id},
             {"read_run", reads.back().id}};
    if (!same)
      flagged.push_back({{"name", "device image"},
                         {"z", nullptr},
                         {"note", "the image read back differs from the one flashed"}});
  }
  if (o.json_out) {
    json out = {{"serial", o.serial},     {"latest", last.id},    {"previous", prev.id},
                {"limit_sigma", o.sigma}, {"flagged", flagged},   {"ok", flagged.empty()},
                {"compared", ch.size()},  {"device_image", image}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf(
        "serial %s: run %lld (%s) against run %lld (%s): %zu parameters, limit %.3g sigma\n",
        o.serial.c_str(), static_cast<long long>(last.id), last.time_utc.c_str(),
        static_cast<long long>(prev.id), prev.time_utc.c_str(), ch.size(), o.sigma);
    for (const auto &c : flagged)
      if (c["z"].is_number())
        std::printf("  CHANGED %-22s %+.6g -> %+.6g %s  %+.2f sigma\n",
                    c["name"].get<std::string>().c_str(), c["from"].get<double>(),
                    c["to"].get<double>(), c["unit"].get<std::string>().c_str(),
                    c["z"].get<double>());
    if (image["checked"].get<bool>())
      std::printf("  device image (read, run %lld) %s the one flashed (run %lld)\n",
                  static_cast<long long>(image["read_run"].get<std::int64_t>()),
                  image["same"].get<bool>() ? "is" : "DIFFERS FROM",
                  static_cast<long long>(image["flash_run"].get<std::int64_t>()));
    if (flagged.empty())
      std::printf("  no parameter moved beyond %.3g sigma (largest: %s %+.2f sigma)\n", o.sigma,
                  ch.empty() ? "-" : ch[0].name.c_str(), ch.empty() ? 0.0 : ch[0].z);
    else
      std::printf(
          "%zu flag(s) at %.3g sigma: the unit changed (shock, aging), one of the fits is "
          "wrong, or the device holds another image\n",
          flagged.size(), o.sigma);
  }
  if (!flagged.empty()) sc::cli::exit_status() = sc::exit_status(sc::ErrorCode::Rejected);
}

void repeatability(const Opts &o) {
  const auto runs = fits_of(o, 3);
  const auto rep = sc::db::repeatability(runs);
  const double med = sc::db::median_ratio(rep);
  if (o.json_out) {
    json ps = json::array();
    for (const auto &r : rep)
      ps.push_back({{"name", r.name},
                    {"unit", r.unit},
                    {"n", r.n},
                    {"mean", r.mean},
                    {"scatter", r.scatter},
                    {"rms_sigma", r.rms_sigma},
                    {"ratio", r.ratio}});
    json out = {{"serial", o.serial}, {"runs", runs.size()}, {"median_ratio", med}, {"params", ps}};
    std::printf("%s\n", out.dump(2).c_str());
    return;
  }
  std::printf("serial %s: %zu fits; ratio = run-to-run scatter / rms fitted sigma\n",
              o.serial.c_str(), runs.size());
  std::printf("%-22s %14s %12s %12s %8s\n", "parameter", "mean", "scatter", "rms sigma", "ratio");
  for (const auto &r : rep)
    std::printf("%-22s %14.6g %12.4g %12.4g %8.2f  %s\n", r.name.c_str(), r.mean, r.scatter,
                r.rms_sigma, r.ratio, r.unit.c_str());
  std::printf(
      "median ratio %.2f over %zu parameters (about 1: the sigmas describe the "
      "run-to-run spread; well above 1: not repeatable, or sigmas too small)\n",
      med, rep.size());
}

const sc::cli::Registrar reg{
    "db", [](CLI::App &app) {
      static Opts o;
      auto *db = app.add_subcommand("db",
                                    "The calibration database: history, check and "
                                    "repeatability of a unit (docs/db.md)");
      db->require_subcommand(1);
      auto common = [](CLI::App *c) {
        c->add_option("serial", o.serial, "the unit's serial")->required();
        c->add_option("--db", o.url, "sqlite:PATH or postgresql://... (default: $STRAPCAL_DB)");
        c->add_flag("--json", o.json_out, "print JSON");
      };
      auto *h = db->add_subcommand("history", "Every fit of a unit with the changes between fits");
      common(h);
      h->add_option("--top", o.top, "changes printed per run (text)")->capture_default_str();
      h->callback([] { history(o); });
      auto *c = db->add_subcommand(
          "check",
          "The latest fit of a unit against the one before: flag parameters that moved "
          "beyond N combined sigma (exit status 4 when any did)");
      common(c);
      c->add_option("--sigma", o.sigma, "limit in combined sigma")->capture_default_str();
      c->callback([] {
        if (!(o.sigma > 0 && std::isfinite(o.sigma)))
          throw sc::Error("--sigma must be a positive number");
        check(o);
      });
      auto *r = db->add_subcommand(
          "repeatability",
          "Scatter of each parameter over a unit's fits against its fitted sigma (>= 3 fits)");
      common(r);
      r->callback([] { repeatability(o); });
    }};

}  // namespace
