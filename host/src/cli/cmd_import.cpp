// strapcal import IN --out S.csv [session input options] — read a recording in a logger's own
// layout (importers/import.hpp, docs/formats.md "Import") and write it as a session CSV, saying
// what was detected. Nothing is written when the input has a problem.
#include <cstdio>

#include "cli/command.hpp"
#include "cli/session_input.hpp"
#include "io/error.hpp"
#include "importers/import.hpp"
#include "importers/log_import.hpp"
#include "io/session_csv.hpp"
#include "sc/host_version.hpp"

namespace {

struct Opts {
  std::string in, out, acc_file, gyr_file;
  sc::cli::SessionInput input;
  bool quiet = false, list = false;
};

void run_log(const Opts &o) {
  const sc::LogOptions lo = o.input.log_options();
  if (o.list) {
    std::fputs(sc::printable(sc::list_log(o.in, lo), true).c_str(), stdout);
    return;
  }
  if (o.out.empty()) throw sc::Error("--out is required (or --list)");
  std::string summary;
  const sc::Session s = sc::read_log_session(o.in, lo, &summary);
  std::string comment = std::string("strapcal ") + sc::kToolVersion + " import of " + o.in;
  std::string opts;
  if (!o.input.topic.empty()) opts += " --topic " + o.input.topic;
  if (o.input.instance >= 0) opts += " --instance " + std::to_string(o.input.instance);
  if (o.input.device_id >= 0) opts += " --device-id " + std::to_string(o.input.device_id);
  if (o.input.allow_truncated) opts += " --allow-truncated";
  if (!o.input.temp_topic.empty()) opts += " --temp-topic " + o.input.temp_topic;
  if (o.input.max_gap_s > 0) opts += " --max-gap-s " + std::to_string(o.input.max_gap_s);
  if (!opts.empty()) comment += " with" + opts;
  comment += "\n" + summary.substr(0, summary.size() - 1);
  sc::write_session_csv(o.out, s, comment);
  if (!o.quiet) std::fputs(sc::printable(summary, true).c_str(), stdout);
  std::printf("wrote %s (%zu samples)\n", o.out.c_str(), s.samples.size());
}

// The imu_tk pair (--acc/--gyr): counts converted as detected (or by --encoding/--bits).
void run_imutk(const Opts &o) {
  if (o.acc_file.empty() || o.gyr_file.empty())
    throw sc::Error("--acc and --gyr go together (the imu_tk two-file format)");
  if (!o.in.empty()) throw sc::Error("give either the input file or --acc/--gyr, not both");
  if (o.out.empty()) throw sc::Error("--out is required");
  if (o.out == o.acc_file || o.out == o.gyr_file)
    throw sc::Error("--out must not be an input file");
  std::string summary;
  const sc::Session s = sc::cli::load_imutk(o.acc_file, o.gyr_file, o.input, &summary);
  std::string comment = std::string("strapcal ") + sc::kToolVersion + " import of " + o.acc_file +
                        " and " + o.gyr_file + " (imu_tk pair)";
  comment += "\n" + summary.substr(0, summary.size() - 1);
  sc::write_session_csv(o.out, s, comment);
  if (!o.quiet) std::fputs(summary.c_str(), stdout);
  std::printf("wrote %s (%zu samples)\n", o.out.c_str(), s.samples.size());
}

void run(const Opts &o) {
  if (!o.acc_file.empty() || !o.gyr_file.empty()) return run_imutk(o);
  if (o.in.empty()) throw sc::Error("no input: give the recording or --acc FILE --gyr FILE");
  if (o.out == o.in) throw sc::Error("--out must not be the input file");
  if (sc::detect_log_format(o.in) != sc::LogFormat::None) return run_log(o);
  if (o.list) throw sc::Error("--list: " + o.in + " is not an autopilot log (ULog, DataFlash)");
  if (o.out.empty()) throw sc::Error("--out is required");
  sc::ImportReport rep;
  const sc::Session s = sc::import_session_file(o.in, o.input.import_options(), &rep);
  const std::string summary = sc::describe_import(s, rep);
  std::string comment = std::string("strapcal ") + sc::kToolVersion + " import of " + o.in;
  std::string opts;
  if (!o.input.columns.empty()) opts += " --columns " + o.input.columns;
  if (o.input.rate_hz > 0) opts += " --rate " + std::to_string(o.input.rate_hz);
  if (o.input.skip_lines >= 0) opts += " --skip-lines " + std::to_string(o.input.skip_lines);
  if (o.input.encoding != "auto") opts += " --encoding " + o.input.encoding;
  if (o.input.bits > 0) opts += " --bits " + std::to_string(o.input.bits);
  if (o.input.max_gap_s > 0) opts += " --max-gap-s " + std::to_string(o.input.max_gap_s);
  if (!opts.empty()) comment += " with" + opts;
  // The summary's lines go in as comments (what was detected travels with the data).
  comment += "\n" + summary.substr(0, summary.size() - 1);
  sc::write_session_csv(o.out, s, comment);
  if (!o.quiet) std::fputs(summary.c_str(), stdout);
  std::printf("wrote %s (%zu samples)\n", o.out.c_str(), s.samples.size());
}

const sc::cli::Registrar reg{
    "import", [](CLI::App &app) {
      static Opts o;
      auto *cmd = app.add_subcommand(
          "import", "Read a recording in a logger's layout and write it as a session CSV");
      cmd->add_option(
             "input", o.in,
             "the recording (text: any separator, header or none; or a PX4 ULog or ArduPilot "
             "DataFlash log, or a ROS 2 bag: .db3, .mcap or a rosbag2 directory)")
          ->check(CLI::ExistingPath);
      cmd->add_option("--acc", o.acc_file,
                      "imu_tk accelerometer file (t x y z, counts; with --gyr, instead of the "
                      "input)")
          ->check(CLI::ExistingFile);
      cmd->add_option("--gyr", o.gyr_file, "imu_tk gyroscope file (t x y z, counts)")
          ->check(CLI::ExistingFile);
      cmd->add_option("-o,--out", o.out,
                      "session CSV to write (docs/formats.md); required "
                      "unless --list");
      cmd->add_flag("--list", o.list,
                    "autopilot log: list its IMU topics/records, instances, device ids, sample "
                    "counts, rates and temperature; nothing is written");
      sc::cli::add_session_input_options(cmd, o.input);
      cmd->add_flag("-q,--quiet", o.quiet, "print only the last line");
      cmd->callback([] { run(o); });
    }};

}  // namespace
