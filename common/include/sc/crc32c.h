/* strapcal — CRC-32C (Castagnoli), as used by iSCSI (RFC 3720 B.4).
 *
 * Reflected polynomial 0x82F63B78 (normal form 0x1EDC6F41), initial value 0xFFFFFFFF, final
 * XOR 0xFFFFFFFF. Check value: "123456789" -> 0xE3069283. Chosen over CRC-32/ISO-HDLC for its
 * larger Hamming distance at the lengths of our records (Koopman, "32-bit CRCs", 2002).
 * Nibble-table driven (64-byte const table): no state, reentrant.
 */
#ifndef SC_CRC32C_H
#define SC_CRC32C_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* CRC of buf[0..len). */
uint32_t sc_crc32c(const uint8_t *buf, size_t len);

/* Incremental form: crc = sc_crc32c_update(SC_CRC32C_INIT, a, n); ...; result = crc ^
 * SC_CRC32C_XOROUT. sc_crc32c(buf, len) == sc_crc32c_update(SC_CRC32C_INIT, buf, len) ^
 * SC_CRC32C_XOROUT. */
#define SC_CRC32C_INIT 0xFFFFFFFFu
#define SC_CRC32C_XOROUT 0xFFFFFFFFu
uint32_t sc_crc32c_update(uint32_t crc, const uint8_t *buf, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* SC_CRC32C_H */
