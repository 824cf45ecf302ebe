// strapcal host — ROS messages of an IMU recording, decoded by hand: sensor_msgs/Imu and
// sensor_msgs/Temperature in ROS 2's CDR (rosbag2 .db3 and MCAP) and in ROS 1's serialization
// (ROS 1 bags). Hand-written because the only packaged decoders need a ROS installation
// (rclcpp / roscpp and their generated type support, not in Debian bookworm), and two fixed
// message types are small. docs/formats.md, "ROS bags".
//
// CDR (OMG CDR as ROS 2's rmw implementations write it, XCDR version 1): a 4-byte encapsulation
// header (00 00: big-endian, 00 01: little-endian; the options bytes are ignored), then the
// fields in order, each primitive aligned to its own size (up to 8) counted from the byte after
// the encapsulation header; a string is a uint32 length that includes the terminating NUL, then
// the bytes. Other encapsulations (parameter lists, XCDR2) are refused.
// ROS 1: little-endian, packed (no alignment); a string is a uint32 length without NUL; Header
// has a uint32 seq before the stamp.
//
// sensor_msgs/Imu: Header header (stamp: int32 sec, uint32 nanosec; string frame_id),
// Quaternion orientation (x, y, z, w), float64[9] orientation_covariance, Vector3
// angular_velocity, float64[9] angular_velocity_covariance, Vector3 linear_acceleration,
// float64[9] linear_acceleration_covariance. sensor_msgs/Temperature: Header header, float64
// temperature (degC), float64 variance.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace sc::ros {

struct ImuMsg {
  std::int64_t stamp_ns = 0;  // header.stamp
  std::int64_t recv_ns = 0;   // the recorder's receive time (bag timestamp, MCAP log_time)
  double orientation[4] = {0, 0, 0, 1};  // x, y, z, w
  double orientation_cov[9] = {0};
  double gyr_rad_s[3] = {0, 0, 0};
  double gyr_cov[9] = {0};
  double acc_mps2[3] = {0, 0, 0};
  double acc_cov[9] = {0};
};

struct TempMsg {
  std::int64_t stamp_ns = 0;
  std::int64_t recv_ns = 0;
  double temp_degc = 0;
  double variance = 0;
};

// The type names as the bag formats spell them.
bool is_imu_type(const std::string &type);          // sensor_msgs/msg/Imu, sensor_msgs/Imu
bool is_temperature_type(const std::string &type);  // sensor_msgs/msg/Temperature, .../Temperature

// Decoders; `where` prefixes every error (e.g. "bag.db3: messages row 12 (/imu)"), which then
// names the byte offset inside the message: "<where>: CDR byte 40: truncated (...)".
ImuMsg decode_imu_cdr(const std::uint8_t *data, std::size_t size, const std::string &where);
TempMsg decode_temperature_cdr(const std::uint8_t *data, std::size_t size,
                               const std::string &where);
ImuMsg decode_imu_ros1(const std::uint8_t *data, std::size_t size, const std::string &where);
TempMsg decode_temperature_ros1(const std::uint8_t *data, std::size_t size,
                                const std::string &where);

}  // namespace sc::ros
