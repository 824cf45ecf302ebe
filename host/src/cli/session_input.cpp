// strapcal host — shared session input options (session_input.hpp).
#include "cli/session_input.hpp"

#include "cli/args.hpp"
#include "io/error.hpp"
#include "io/session_csv.hpp"
#include "io/time_quality.hpp"

namespace sc::cli {
namespace {
constexpr double kImportRateMinHz = 0.1;
constexpr double kImportRateMaxHz = 100000.0;
}  // namespace

bool SessionInput::any_import_option() const {
  return !columns.empty() || rate_hz != 0 || skip_lines >= 0 || encoding != "auto" || bits != 0;
}

bool SessionInput::any_log_option() const {
  return !topic.empty() || instance >= 0 || device_id >= 0 || allow_truncated ||
         !temp_topic.empty();
}

sc::LogOptions SessionInput::log_options() const {
  if (any_import_option())
    throw sc::Error(
        "--columns, --rate, --skip-lines, --encoding and --bits apply to text files, not to "
        "autopilot logs");
  sc::LogOptions o;
  o.topic = topic;
  o.instance = instance;
  o.device_id = device_id;
  o.allow_truncated = allow_truncated;
  o.temp_topic = temp_topic;
  if (max_gap_s < 0) throw sc::Error("--max-gap-s must be positive");
  o.max_gap_s = max_gap_s;
  return o;
}

sc::ImportOptions SessionInput::import_options() const {
  if (any_log_option())
    throw sc::Error(
        "--topic, --temp-topic, --instance, --device-id and --allow-truncated apply to "
        "autopilot logs (PX4 ULog, ArduPilot DataFlash) and ROS bags, not to text files");
  sc::ImportOptions o;
  if (!columns.empty()) o.columns = sc::parse_column_list(columns);
  // Stated rates from a slow logger to the fastest MEMS output data rate (32 kHz), with margin:
  // 1e-300 Hz or 1e300 Hz would give times that mean nothing.
  if (rate_hz != 0) check_range("--rate", rate_hz, kImportRateMinHz, kImportRateMaxHz, "Hz");
  o.rate_hz = rate_hz;
  o.skip_lines = skip_lines;
  if (encoding == "auto")
    o.encoding = sc::EncodingChoice::Auto;
  else if (encoding == "twos")
    o.encoding = sc::EncodingChoice::Twos;
  else if (encoding == "offset")
    o.encoding = sc::EncodingChoice::Offset;
  else
    throw sc::Error("--encoding must be auto, twos or offset (got \"" + encoding + "\")");
  o.bits = bits;
  if (max_gap_s < 0) throw sc::Error("--max-gap-s must be positive");
  o.max_gap_s = max_gap_s;
  return o;
}

void add_session_input_options(CLI::App *cmd, SessionInput &in) {
  const char *g = "Session input (docs/formats.md, Import)";
  cmd->add_option("--columns", in.columns,
                  "the file's columns in order, with the session CSV's names (t_s, t_ms, t_us, "
                  "t_ns, acc_x_lsb|mps2|g, ..., gyr_z_lsb|rad_s|dps, temp_degc; - skips one), "
                  "comma separated")
      ->group(g);
  cmd->add_option("--rate", in.rate_hz,
                  "sample rate, Hz (0.1..100000), for a file without a time column")
      ->group(g);
  cmd->add_option("--skip-lines", in.skip_lines,
                  "lines to skip at the top (metadata) before the header or the data; default: "
                  "detected")
      ->group(g);
  cmd->add_option("--encoding", in.encoding,
                  "count encoding of lsb columns: auto (detected), twos (two's complement; with "
                  "--bits, values written unsigned are wrapped) or offset (offset binary)")
      ->check(CLI::IsMember({"auto", "twos", "offset"}))
      ->group(g);
  cmd->add_option("--bits", in.bits, "width of the counts, bits (offset: zero at 2^(bits-1))")
      ->check(CLI::Range(1, 32))
      ->group(g);
  cmd->add_option("--max-gap-s", in.max_gap_s,
                  "longest time gap accepted, s (default: the longer of 0.1 s and 5 median "
                  "steps)")
      ->group(g);
  const char *l = "Autopilot logs and ROS bags (docs/formats.md, Autopilot logs, ROS bags)";
  cmd->add_option("--topic", in.topic,
                  "ULog: sensor_accel (with sensor_gyro, the default) or sensor_combined; "
                  "DataFlash: IMU (default) or ISBD (batch sampler); ROS bag: the sensor_msgs/Imu "
                  "topic (default: the only one)")
      ->group(l);
  cmd->add_option("--instance", in.instance,
                  "IMU instance (ULog multi_id, DataFlash IMU/IMU2/"
                  "IMU3 = 0/1/2); default 0")
      ->check(CLI::Range(0, 255))
      ->group(l);
  cmd->add_option("--device-id", in.device_id,
                  "ULog: the instance whose sensor_accel or sensor_gyro has this device_id")
      ->check(CLI::Range(0LL, 4294967295LL))
      ->group(l);
  cmd->add_flag("--allow-truncated", in.allow_truncated,
                "read a log cut inside its last record up to that record (default: an error)")
      ->group(l);
  cmd->add_option("--temp-topic", in.temp_topic,
                  "ROS bag: the sensor_msgs/Temperature topic matched to the IMU samples by time "
                  "(nearest earlier reading); --topic picks the sensor_msgs/Imu topic")
      ->group(l);
}

namespace {

bool any_log_option_or_layout(const SessionInput &in) {
  return in.any_log_option() || !in.columns.empty() || in.rate_hz != 0 || in.skip_lines >= 0 ||
         in.max_gap_s != 0;
}

}  // namespace

sc::Session load_session(const std::string &path, const SessionInput &in, std::string *summary) {
  if (sc::detect_log_format(path) != sc::LogFormat::None)
    return sc::read_log_session(path, in.log_options(), summary);
  if (!in.any_import_option()) {
    sc::Session s = sc::read_session_csv(path, in.max_gap_s);
    if (summary)
      *summary = path + ": " + std::to_string(s.samples.size()) + " samples (session CSV)\n  " +
                 sc::describe(s.time) + "\n";
    return s;
  }
  sc::ImportReport rep;
  sc::Session s = sc::import_session_file(path, in.import_options(), &rep);
  if (summary) *summary = sc::describe_import(s, rep);
  return s;
}

sc::Session load_imutk(const std::string &acc_path, const std::string &gyr_path,
                       const SessionInput &in, std::string *summary) {
  if (any_log_option_or_layout(in))
    throw sc::Error(
        "--acc/--gyr (the imu_tk pair) take only --encoding and --bits of the session input "
        "options: the layout is fixed (t x y z, counts)");
  std::vector<std::size_t> lines;
  sc::Session s = sc::read_imutk(acc_path, gyr_path, &lines);
  sc::ImportOptions o = in.import_options();
  sc::convert_counts(s, o, lines, acc_path + " and " + gyr_path);
  if (summary)
    *summary = acc_path + ", " + gyr_path + ": " + std::to_string(s.samples.size()) +
               " samples (imu_tk pair)\n  " + sc::describe(s.time) +
               "\n  accelerometer counts: " + sc::describe_encoding(s.acc_encoding, s.acc_bits) +
               "\n  gyro counts: " + sc::describe_encoding(s.gyr_encoding, s.gyr_bits) + "\n";
  return s;
}

}  // namespace sc::cli
