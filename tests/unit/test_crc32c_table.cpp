// CRC-32C: the implementation equals a bit-serial computation straight from the polynomial for
// every single byte value and for random buffers (the RFC 3720 vectors are in
// tests/portable/test_crc32c.c, which also runs on the Cortex-M4).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "sc/crc32c.h"

namespace {

std::uint32_t bitwise(const std::uint8_t *p, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ ((crc & 1u) ? 0x82F63B78u : 0u);
  }
  return crc ^ 0xFFFFFFFFu;
}

TEST(Crc32c, MatchesBitSerialDefinition) {
  for (int v = 0; v < 256; ++v) {
    const std::uint8_t b = static_cast<std::uint8_t>(v);
    EXPECT_EQ(sc_crc32c(&b, 1), bitwise(&b, 1)) << v;
  }
  std::mt19937 rng(1);
  for (std::size_t n = 1; n < 700; n += 13) {
    std::vector<std::uint8_t> buf(n);
    for (auto &x : buf) x = static_cast<std::uint8_t>(rng());
    EXPECT_EQ(sc_crc32c(buf.data(), n), bitwise(buf.data(), n)) << n;
  }
}

}  // namespace
