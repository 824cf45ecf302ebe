// libFuzzer harness: the imu_tk two-file reader (host/src/io/session_csv.cpp, parse_imutk):
// the input is split at its first NUL byte into the accelerometer and the gyro file.
#include <cstring>

#include "fuzz_host.hpp"
#include "io/session_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  const auto *text = reinterpret_cast<const char *>(data);
  const void *z = std::memchr(text, '\0', size);
  const std::size_t a = z ? static_cast<std::size_t>(static_cast<const char *>(z) - text) : size;
  const std::size_t g0 = a < size ? a + 1 : size;
  return sc::fuzz::run_reader(
      "imutk", [&] { (void)sc::parse_imutk(text, a, "acc.txt", text + g0, size - g0, "gyr.txt"); });
}
