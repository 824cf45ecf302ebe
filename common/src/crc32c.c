/* strapcal — CRC-32C (Castagnoli), reflected, nibble-table driven. See sc/crc32c.h.
 *
 * Two lookups in a 16-entry table per byte: 64 bytes of flash instead of the 1 KiB of a
 * byte table, ~2x slower, which is irrelevant at the few hundred bytes per record we check.
 * Entry n is n shifted through the reflected polynomial 0x82F63B78 four times; the unit test
 * (tests/unit/test_crc32c_table.cpp) regenerates the table bit by bit. */
#include "sc/crc32c.h"

static const uint32_t sc_crc32c_nibble[16] = {0x00000000u, 0x105EC76Fu, 0x20BD8EDEu, 0x30E349B1u,
                                              0x417B1DBCu, 0x5125DAD3u, 0x61C69362u, 0x7198540Du,
                                              0x82F63B78u, 0x92A8FC17u, 0xA24BB5A6u, 0xB21572C9u,
                                              0xC38D26C4u, 0xD3D3E1ABu, 0xE330A81Au, 0xF36E6F75u};

uint32_t sc_crc32c_update(uint32_t crc, const uint8_t *buf, size_t len) {
  for (size_t i = 0; i < len; ++i) {
    crc ^= buf[i];
    crc = (crc >> 4) ^ sc_crc32c_nibble[crc & 0x0Fu];
    crc = (crc >> 4) ^ sc_crc32c_nibble[crc & 0x0Fu];
  }
  return crc;
}

uint32_t sc_crc32c(const uint8_t *buf, size_t len) {
  return sc_crc32c_update(SC_CRC32C_INIT, buf, len) ^ SC_CRC32C_XOROUT;
}
