/* strapcal — SHA-256 (FIPS 180-4) for the MCU: no malloc, no OS, streaming.
 *
 * Cost: one 64-byte block compression per 64 input bytes (64 rounds); state 108 bytes.
 * Checked against the FIPS 180-4 example vectors and against OpenSSL on random inputs
 * (tests/unit/test_sha256.cpp).
 */
#ifndef SC_SHA256_H
#define SC_SHA256_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SC_SHA256_DIGEST_LEN 32u
#define SC_SHA256_BLOCK_LEN 64u

typedef struct {
  uint32_t h[8];                      /* chaining value H(i) */
  uint64_t total_len;                 /* bytes hashed so far (message length mod 2^64) */
  uint8_t block[SC_SHA256_BLOCK_LEN]; /* partial block */
  uint32_t block_len;                 /* bytes in block, 0..63 */
} sc_sha256_t;

/* Start a new hash (H(0) of FIPS 180-4 §5.3.3). */
void sc_sha256_init(sc_sha256_t *s);
/* Hash len bytes (data may be NULL when len == 0). */
void sc_sha256_update(sc_sha256_t *s, const uint8_t *data, size_t len);
/* Pad (§5.1.1), write the 32-byte digest and wipe the state. */
void sc_sha256_final(sc_sha256_t *s, uint8_t digest[SC_SHA256_DIGEST_LEN]);
/* One-shot. */
void sc_sha256(const uint8_t *data, size_t len, uint8_t digest[SC_SHA256_DIGEST_LEN]);

#ifdef __cplusplus
}
#endif

#endif /* SC_SHA256_H */
