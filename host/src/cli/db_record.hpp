// strapcal host — the `--db URL` option of the commands and the record each run writes to the
// calibration database (db/db.hpp, docs/db.md). The database is a record, not a gate: when it
// cannot be reached or refuses the record, the command prints a warning and its own outputs are
// still written, unless --db-required (then the command fails and writes nothing).
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "db/db.hpp"
#include "fit/fit.hpp"
#include "io/params_json.hpp"

namespace sc::cli {

struct DbOptions {
  std::string url;      // --db (else STRAPCAL_DB); empty: no record
  std::string station;  // --station (else the hostname)
  bool required = false;
};
void add_db_options(CLI::App *cmd, DbOptions &o);

// The station name: --station, else the hostname.
std::string station_name(const DbOptions &o);

// SHA-256 of an input: a file's, or for a directory (a ROS 2 bag: metadata.yaml and its
// storage files) those of its regular files in name order, joined by '+'.
std::string input_sha256(const std::string &path);
// input_sha256 of each input, joined by '+' (the imu_tk pair).
std::string inputs_sha256(const std::vector<std::string> &inputs);

// The record of a fit: every entry with its sigma, the statistics of the "fit" section without
// the per-pose tables, the warnings.
sc::db::RunRecord fit_record(const sc::fit::FitResult &r, const std::string &serial,
                             const std::vector<std::string> &inputs, const nlohmann::json &fit);

// Fills token, tool, station and time when empty and stores the record when a URL is set.
// Returns the run id, or 0 when nothing was recorded (no URL, or a failure that only warned).
std::int64_t record_run(const DbOptions &o, sc::db::RunRecord rec);

// `strapcal fit`: records the fit that produced the parameter file f.
void record_fit(const DbOptions &o, const sc::fit::FitResult &r, const std::string &serial,
                const std::vector<std::string> &inputs, const sc::ParamsFile &f);

// `strapcal check`: records the check of parameter file pf on a session (its figures in stats).
void record_check(const DbOptions &o, const sc::ParamsFile &pf,
                  const std::vector<std::string> &inputs, const nlohmann::json &stats);

}  // namespace sc::cli
