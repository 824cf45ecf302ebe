// libFuzzer harness: the session CSV reader (host/src/io/session_csv.cpp).
#include "fuzz_host.hpp"
#include "io/session_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  return sc::fuzz::run_reader("session csv", [&] {
    (void)sc::parse_session_csv(reinterpret_cast<const char *>(data), size, "f.csv");
  });
}
