/* CRC-32C against the standard check value and the iSCSI vectors of RFC 3720 appendix B.4.
 * Runs natively and on the emulated Cortex-M4. */
#include <stdint.h>

#include "sc/crc32c.h"
#include "sc_check.h"

int main(void);

int main(void) {
  static const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  SC_CHECK_EQ_U32(sc_crc32c(check, sizeof check), 0xE3069283u);
  SC_CHECK_EQ_U32(sc_crc32c(check, 0), 0x00000000u);

  uint8_t buf[48];
  /* B.4: 32 bytes of zeroes -> aa 36 91 8a (CRC stored little-endian). */
  for (unsigned i = 0; i < 32; ++i) buf[i] = 0x00u;
  SC_CHECK_EQ_U32(sc_crc32c(buf, 32), 0x8A9136AAu);
  /* 32 bytes of ones -> 43 ab a8 62 */
  for (unsigned i = 0; i < 32; ++i) buf[i] = 0xFFu;
  SC_CHECK_EQ_U32(sc_crc32c(buf, 32), 0x62A8AB43u);
  /* 32 incrementing bytes 00..1f -> 4e 79 dd 46 */
  for (unsigned i = 0; i < 32; ++i) buf[i] = (uint8_t)i;
  SC_CHECK_EQ_U32(sc_crc32c(buf, 32), 0x46DD794Eu);
  /* 32 decrementing bytes 1f..00 -> 5c db 3f 11 */
  for (unsigned i = 0; i < 32; ++i) buf[i] = (uint8_t)(31u - i);
  SC_CHECK_EQ_U32(sc_crc32c(buf, 32), 0x113FDB5Cu);
  /* An iSCSI SCSI Read (10) command PDU -> 56 3a 96 d9 */
  static const uint8_t pdu[48] = {0x01, 0xc0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
                                  0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x14, 0x00, 0x00, 0x00,
                                  0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x00, 0x14, 0x00, 0x00,
                                  0x00, 0x18, 0x28, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
                                  0x02, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00};
  SC_CHECK_EQ_U32(sc_crc32c(pdu, sizeof pdu), 0xD9963A56u);

  /* The incremental form equals the one-shot form for every split point. */
  for (unsigned split = 0; split <= sizeof pdu; ++split) {
    uint32_t c = sc_crc32c_update(SC_CRC32C_INIT, pdu, split);
    c = sc_crc32c_update(c, pdu + split, sizeof pdu - split) ^ SC_CRC32C_XOROUT;
    SC_CHECK_EQ_U32(c, 0xD9963A56u);
  }
  return sc_check_report("crc32c");
}
