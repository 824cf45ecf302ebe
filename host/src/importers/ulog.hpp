// strapcal host — PX4 ULog reader (docs/formats.md, "Autopilot logs"). Hand-written from the
// format's documentation (docs.px4.io, "ULog File Format"): no ULog reader is packaged for C++
// in Debian, and the format is small.
//
// What is read: the 16-byte header (magic "ULog" 01 12 35, version, start time); the flag bits
// (incompatible flags other than DATA_APPENDED are refused; appended offsets followed); the
// definitions (FORMAT with nested formats, arrays and padding fields; INFO, INFO_MULTIPLE,
// PARAMETER, PARAMETER_DEFAULT skipped after their size is checked) and the data section
// (ADD_LOGGED_MSG, REMOVE_LOGGED_MSG, DATA, LOGGING, LOGGING_TAGGED, SYNC, DROPOUT). Data of the
// IMU topics (sensor_accel, sensor_gyro, sensor_combined) is decoded, every other subscription
// only counted. A trailing padding field missing from a DATA message is accepted, as the format
// allows.
//
// Errors: every problem is one sc::Error "<file>: byte <offset>: <message type>: <problem>":
// a message running past the end of the file (truncated), an unknown message type, a FORMAT
// with an unknown type or a size that does not add up, DATA for a msg_id never subscribed,
// DATA shorter than its format. A log cut inside its last message can be read up to that
// message with allow_truncated (the summary says how many bytes were dropped).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sc::ulog {

// "ULog" 0x01 0x12 0x35: the first 7 bytes of every ULog file.
bool has_magic(const std::uint8_t *data, std::size_t size);

// One subscription (topic and multi_id) of an IMU topic, decoded.
struct ImuSeries {
  std::string topic;                // sensor_accel, sensor_gyro or sensor_combined
  int instance = 0;                 // multi_id
  std::vector<std::uint64_t> t_us;  // timestamp_sample if the format has it, else timestamp
  // sensor_accel (m/s^2) / sensor_gyro (rad/s): x, y, z in a[]; sensor_combined: gyro_rad in
  // a[], accelerometer_m_s2 in b[] (timed at t_us + accelerometer_timestamp_relative, tb_us).
  std::vector<float> a[3], b[3];
  std::vector<std::int64_t> tb_us;
  std::vector<float> temp_degc;  // empty: the format has no temperature field
  std::uint32_t device_id = 0;   // last device_id seen (0: none in the format)
  bool device_id_changed = false;
};

// A subscription of any topic, for the listing.
struct TopicCount {
  std::string topic;
  int instance = 0;
  std::size_t messages = 0;
  std::uint64_t first_us = 0, last_us = 0;  // timestamps (first field), if it is a uint64
};

struct Log {
  std::string name;
  std::uint64_t start_us = 0;
  int version = 0;
  std::vector<ImuSeries> imu;               // in order of subscription
  std::vector<TopicCount> topics;           // every subscription, in order
  std::size_t dropouts = 0;                 // DROPOUT messages
  double dropout_s = 0;                     // their total duration
  std::size_t appended_parts = 0;           // appended data sections followed
  std::size_t truncated_bytes = 0;          // bytes of a cut last message skipped (allow_truncated)
  std::map<std::string, std::string> info;  // INFO strings (sys_name, ver_hw, ...)
};

// Parses a ULog held in memory; `name` prefixes every message.
Log parse(const std::uint8_t *data, std::size_t size, const std::string &name,
          bool allow_truncated);

}  // namespace sc::ulog
