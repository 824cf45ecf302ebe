/* strapcal — HMAC-SHA256 (RFC 2104, FIPS 198-1) and a constant-time comparison.
 *
 * Checked against the RFC 4231 test cases and against OpenSSL on random keys and messages
 * (tests/unit/test_sha256.cpp).
 */
#ifndef SC_HMAC_H
#define SC_HMAC_H

#include <stddef.h>
#include <stdint.h>

#include "sc/sha256.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  sc_sha256_t inner; /* H((K0 ^ ipad) || ...) */
  sc_sha256_t outer; /* H((K0 ^ opad) || ...), finished in sc_hmac_sha256_final */
} sc_hmac_sha256_t;

/* Key of any length (a key longer than the block is hashed first, RFC 2104 §2). */
void sc_hmac_sha256_init(sc_hmac_sha256_t *h, const uint8_t *key, size_t key_len);
void sc_hmac_sha256_update(sc_hmac_sha256_t *h, const uint8_t *data, size_t len);
/* Writes the 32-byte MAC and wipes the state. */
void sc_hmac_sha256_final(sc_hmac_sha256_t *h, uint8_t mac[SC_SHA256_DIGEST_LEN]);
/* One-shot. */
void sc_hmac_sha256(const uint8_t *key, size_t key_len, const uint8_t *msg, size_t msg_len,
                    uint8_t mac[SC_SHA256_DIGEST_LEN]);

/* 1 when a[0..len) == b[0..len), else 0. The time depends on len only, never on the data
 * (no early exit), so a key check does not leak how many leading bytes matched. */
int sc_ct_equal(const uint8_t *a, const uint8_t *b, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* SC_HMAC_H */
