/* strapcal — HMAC-SHA256, RFC 2104 / FIPS 198-1 §4. See sc/hmac.h. */
#include "sc/hmac.h"

static void sc_wipe(void *p, size_t n) {
  volatile uint8_t *vp = (volatile uint8_t *)p;
  for (size_t i = 0; i < n; ++i) vp[i] = 0;
}

void sc_hmac_sha256_init(sc_hmac_sha256_t *h, const uint8_t *key, size_t key_len) {
  /* K0: the key, hashed when longer than the block (FIPS 198-1 step 2), zero-padded. */
  uint8_t k0[SC_SHA256_BLOCK_LEN];
  uint8_t pad[SC_SHA256_BLOCK_LEN];
  for (unsigned i = 0; i < SC_SHA256_BLOCK_LEN; ++i) k0[i] = 0;
  if (key_len > SC_SHA256_BLOCK_LEN) {
    sc_sha256(key, key_len, k0);
  } else {
    for (size_t i = 0; i < key_len; ++i) k0[i] = key[i];
  }
  for (unsigned i = 0; i < SC_SHA256_BLOCK_LEN; ++i) pad[i] = (uint8_t)(k0[i] ^ 0x36u);
  sc_sha256_init(&h->inner);
  sc_sha256_update(&h->inner, pad, SC_SHA256_BLOCK_LEN);
  for (unsigned i = 0; i < SC_SHA256_BLOCK_LEN; ++i) pad[i] = (uint8_t)(k0[i] ^ 0x5Cu);
  sc_sha256_init(&h->outer);
  sc_sha256_update(&h->outer, pad, SC_SHA256_BLOCK_LEN);
  sc_wipe(k0, sizeof k0);
  sc_wipe(pad, sizeof pad);
}

void sc_hmac_sha256_update(sc_hmac_sha256_t *h, const uint8_t *data, size_t len) {
  sc_sha256_update(&h->inner, data, len);
}

void sc_hmac_sha256_final(sc_hmac_sha256_t *h, uint8_t mac[SC_SHA256_DIGEST_LEN]) {
  uint8_t inner[SC_SHA256_DIGEST_LEN];
  sc_sha256_final(&h->inner, inner);
  sc_sha256_update(&h->outer, inner, sizeof inner);
  sc_sha256_final(&h->outer, mac);
  sc_wipe(inner, sizeof inner);
}

void sc_hmac_sha256(const uint8_t *key, size_t key_len, const uint8_t *msg, size_t msg_len,
                    uint8_t mac[SC_SHA256_DIGEST_LEN]) {
  sc_hmac_sha256_t h;
  sc_hmac_sha256_init(&h, key, key_len);
  sc_hmac_sha256_update(&h, msg, msg_len);
  sc_hmac_sha256_final(&h, mac);
}

int sc_ct_equal(const uint8_t *a, const uint8_t *b, size_t len) {
  /* Accumulate every difference; one data-independent branch at the end. volatile keeps the
   * compiler from turning the loop into an early-exit memcmp. */
  volatile uint8_t diff = 0;
  for (size_t i = 0; i < len; ++i) diff = (uint8_t)(diff | (a[i] ^ b[i]));
  return (int)(1u & ((((unsigned)diff) - 1u) >> 8));
}
