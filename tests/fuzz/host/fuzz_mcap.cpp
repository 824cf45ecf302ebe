// libFuzzer harness: the MCAP reader (host/src/importers/ros_mcap.cpp) with its zstd and lz4
// chunks, and the CDR decoding of the Imu and Temperature messages it finds.
#include "fuzz_host.hpp"
#include "importers/ros_bag.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  return sc::fuzz::run_reader("mcap", [&] {
    sc::ros::Bag bag;
    sc::ros::read_mcap_bytes(data, size, "f.mcap", bag);
  });
}
