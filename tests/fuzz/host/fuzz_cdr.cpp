// libFuzzer harness: one ROS message (host/src/importers/ros_msgs.cpp): the first byte picks the
// decoder (sensor_msgs Imu or Temperature, CDR (ROS 2) or ROS 1 serialization), the rest is
// the message.
#include "fuzz_host.hpp"
#include "importers/ros_msgs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t *m = data + 1;
  const std::size_t n = size - 1;
  return sc::fuzz::run_reader("cdr", [&] {
    switch (data[0] & 3) {
      case 0: (void)sc::ros::decode_imu_cdr(m, n, "msg"); break;
      case 1: (void)sc::ros::decode_temperature_cdr(m, n, "msg"); break;
      case 2: (void)sc::ros::decode_imu_ros1(m, n, "msg"); break;
      default: (void)sc::ros::decode_temperature_ros1(m, n, "msg"); break;
    }
  });
}
