// libFuzzer harness: the ROS 1 bag reader (host/src/importers/ros_bag1.cpp) with its bz2 and lz4
// chunks, and the ROS 1 decoding of the Imu and Temperature messages it finds.
#include "fuzz_host.hpp"
#include "importers/ros_bag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  return sc::fuzz::run_reader("ros1", [&] {
    sc::ros::Bag bag;
    sc::ros::read_ros1_bytes(data, size, "f.bag", bag);
  });
}
