/* strapcal — CRC-32C (Castagnoli), reflected, table-driven. See sc/crc32c.h. */
#include "sc/crc32c.h"

/* The 256-entry table for the reflected polynomial 0x82F63B78, generated at compile time would
 * need C11; it is computed once here by a constant expression macro instead of a literal dump
 * so that it can be audited against the polynomial. */
#define SC_CRC_P 0x82F63B78u
#define SC_CRC_S1(c) (((c)&1u) ? (((c) >> 1) ^ SC_CRC_P) : ((c) >> 1))
#define SC_CRC_S2(c) SC_CRC_S1(SC_CRC_S1(c))
#define SC_CRC_S4(c) SC_CRC_S2(SC_CRC_S2(c))
#define SC_CRC_S8(c) SC_CRC_S4(SC_CRC_S4(c))
#define SC_CRC_E(n) SC_CRC_S8((uint32_t)(n))
#define SC_CRC_R4(n) SC_CRC_E(n), SC_CRC_E((n) + 1u), SC_CRC_E((n) + 2u), SC_CRC_E((n) + 3u)
#define SC_CRC_R16(n) SC_CRC_R4(n), SC_CRC_R4((n) + 4u), SC_CRC_R4((n) + 8u), SC_CRC_R4((n) + 12u)
#define SC_CRC_R64(n) \
  SC_CRC_R16(n), SC_CRC_R16((n) + 16u), SC_CRC_R16((n) + 32u), SC_CRC_R16((n) + 48u)

static const uint32_t sc_crc32c_table[256] = {SC_CRC_R64(0u), SC_CRC_R64(64u), SC_CRC_R64(128u),
                                              SC_CRC_R64(192u)};

uint32_t sc_crc32c_update(uint32_t crc, const uint8_t *buf, size_t len) {
  for (size_t i = 0; i < len; ++i) {
    crc = sc_crc32c_table[(crc ^ buf[i]) & 0xFFu] ^ (crc >> 8);
  }
  return crc;
}

uint32_t sc_crc32c(const uint8_t *buf, size_t len) {
  return sc_crc32c_update(SC_CRC32C_INIT, buf, len) ^ SC_CRC32C_XOROUT;
}
