// strapcal host — the session input options shared by every command that reads a session
// (import, fit, check, allan, inspect): the file's layout (--columns, --rate, --skip-lines), its
// count encoding (--encoding, --bits) and the gap limit (--max-gap-s). importers/import.hpp has the
// rules; docs/formats.md, "Import", documents them.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "importers/import.hpp"
#include "importers/log_import.hpp"
#include "io/session.hpp"

namespace sc::cli {

struct SessionInput {
  std::string columns;  // --columns, as given
  double rate_hz = 0;
  long skip_lines = -1;
  std::string encoding = "auto";
  int bits = 0;
  double max_gap_s = 0;
  // Autopilot logs (importers/log_import.hpp): which IMU, and whether a cut last record is
  // accepted.
  std::string topic;
  int instance = -1;
  long long device_id = -1;
  bool allow_truncated = false;
  std::string temp_topic;  // ROS bags: the sensor_msgs/Temperature topic
  bool any_log_option() const;
  sc::LogOptions log_options() const;
  // Any layout or encoding option given (the native reader takes none of them; --max-gap-s
  // applies to both readers).
  bool any_import_option() const;
  sc::ImportOptions import_options() const;
};

// Adds the options to a subcommand.
void add_session_input_options(CLI::App *cmd, SessionInput &in);

// Reads a session: an autopilot log (PX4 ULog, ArduPilot DataFlash: detected by its first
// bytes) through importers/log_import.hpp; else the session CSV reader when no import option is
// given (the native format), else the importer. *summary (if given) receives what was read and
// detected: layout, counts, time quality (lines ending in '\n').
sc::Session load_session(const std::string &path, const SessionInput &in,
                         std::string *summary = nullptr);

// Reads the imu_tk pair (io/session_csv.hpp) with the count encoding of --encoding/--bits or
// detected (an offset-binary pair as published needs no option); *summary as load_session.
sc::Session load_imutk(const std::string &acc_path, const std::string &gyr_path,
                       const SessionInput &in, std::string *summary = nullptr);

}  // namespace sc::cli
