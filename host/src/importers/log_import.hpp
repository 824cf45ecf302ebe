// strapcal host — sessions from autopilot logs: PX4 ULog (importers/ulog.hpp) and ArduPilot
// DataFlash (importers/dataflash.hpp), detected by their magic bytes, so that `import`, `fit`,
// `check`, `allan` and `inspect` read them directly (docs/formats.md, "Autopilot logs").
//
// Which IMU a session is made of:
// - ULog: sensor_gyro and sensor_accel of one instance (multi_id; --instance N, default 0, or
//   --device-id ID of either), with their temperature; sensor_combined when the log has no
//   sensor_gyro/sensor_accel pair for the instance (or with --topic sensor_combined): no
//   temperature there (the session says "no temperature").
//   Pairing: the gyro's timestamps are the time base (timestamp_sample where the format has
//   it); the accelerometer is interpolated linearly between the two accel samples around each
//   gyro time. Gyro samples outside the accel's time span, or whose two accel neighbours are
//   more than 1.5 median accel steps apart (an accel gap), are left out, so that a gap of
//   either sensor shows as a gap of the session. Temperature: the gyro's when it has one that is
//   finite at every sample, else the accelerometer's (interpolated), else none.
//   sensor_combined: gyro_rad and accelerometer_m_s2 of the same message, timed by timestamp.
// - DataFlash: IMU (instance 0), IMU2 (1), IMU3 (2), or IMU records with an instance field I;
//   gyro, accel and T of one record, timed by TimeUS. With --topic ISBD: the batch sampler's
//   raw high-rate samples (ISBH/ISBD) of the instance, gyro time base and accel interpolated as
//   above, temperature interpolated from the IMU records of the instance.
// Times are made relative to the first sample (Session::t0_s keeps it, in s of the autopilot's
// boot clock); gaps follow io/time_quality.hpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/session.hpp"

namespace sc {

enum class LogFormat { None, ULog, DataFlash, RosBag };

// The format of a file from its first bytes (None: not an autopilot log). RosBag: a ROS 2 bag
// (.db3, .mcap, or a rosbag2 directory; importers/ros_import.hpp).
LogFormat detect_log_format(const std::string &path);

struct LogOptions {
  std::string topic;             // "" : automatic (see above)
  int instance = -1;             // < 0: 0, or the one with device_id
  long long device_id = -1;      // < 0: not given
  bool allow_truncated = false;  // read up to a cut last record instead of failing
  double max_gap_s = 0;          // <= 0: the default gap limit
  std::string temp_topic;        // ROS bags: the sensor_msgs/Temperature topic ("" : none)
};

// Reads the IMU session of a log; *summary (if given) receives what was read (lines ending in
// '\n'). Throws sc::Error naming the file, byte offset and record on a bad or truncated log.
Session read_log_session(const std::string &path, const LogOptions &o,
                         std::string *summary = nullptr);

// What a log holds: IMU topics or records, instances, device ids, sample counts, rates,
// temperature (lines ending in '\n').
std::string list_log(const std::string &path, const LogOptions &o);

// The same for a ULog or DataFlash log held in memory (`name` in messages; fuzzing, tests).
Session read_log_session_bytes(const std::vector<std::uint8_t> &bytes, const std::string &name,
                               const LogOptions &o, std::string *summary = nullptr);
std::string list_log_bytes(const std::vector<std::uint8_t> &bytes, const std::string &name,
                           const LogOptions &o);

}  // namespace sc
