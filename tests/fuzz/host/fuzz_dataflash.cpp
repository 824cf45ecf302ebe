// libFuzzer harness: ArduPilot DataFlash (host/src/importers/dataflash.cpp) through the import
// path; the first byte picks the options (fuzz_host.hpp, run_log), the rest is the log.
#include "fuzz_host.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  return sc::fuzz::run_log(data, size, "f.bin", "ISBD");
}
