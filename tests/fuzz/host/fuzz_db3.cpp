// libFuzzer harness: the rosbag2 .db3 reader (host/src/importers/ros_bag.cpp: the SQLite header's
// page count check, then SQLite reading the topics and messages tables and the CDR decoding).
// SQLite opens files only: the input is written to one temporary file, reused for every input.
#include <unistd.h>

#include <cstdio>
#include <string>

#include "fuzz_host.hpp"
#include "importers/ros_bag.hpp"

namespace {
const std::string &db_path() {
  static const std::string path = [] {
    const char *tmp = std::getenv("TMPDIR");
    std::string p = std::string(tmp && *tmp ? tmp : "/tmp") + "/sc-fuzz-db3-" +
                    std::to_string(static_cast<long>(::getpid())) + ".db3";
    return p;
  }();
  return path;
}
struct Cleanup {
  ~Cleanup() { std::remove(db_path().c_str()); }
} g_cleanup;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  std::FILE *f = std::fopen(db_path().c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  if (std::fclose(f) != 0) std::abort();
  return sc::fuzz::run_reader("db3", [&] {
    sc::ros::Bag bag;
    sc::ros::read_db3_file(db_path(), bag);
  });
}
