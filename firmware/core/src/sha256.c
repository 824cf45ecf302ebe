/* strapcal — SHA-256, FIPS 180-4 §6.2. Written from the standard; see sc/sha256.h. */
#include "sc/sha256.h"

/* §4.2.2: the first 32 bits of the fractional parts of the cube roots of the first 64 primes. */
static const uint32_t sc_sha256_k[64] = {
    0x428a2f98u, 0x71374491u, 0xb5c0fbcfu, 0xe9b5dba5u, 0x3956c25bu, 0x59f111f1u, 0x923f82a4u,
    0xab1c5ed5u, 0xd807aa98u, 0x12835b01u, 0x243185beu, 0x550c7dc3u, 0x72be5d74u, 0x80deb1feu,
    0x9bdc06a7u, 0xc19bf174u, 0xe49b69c1u, 0xefbe4786u, 0x0fc19dc6u, 0x240ca1ccu, 0x2de92c6fu,
    0x4a7484aau, 0x5cb0a9dcu, 0x76f988dau, 0x983e5152u, 0xa831c66du, 0xb00327c8u, 0xbf597fc7u,
    0xc6e00bf3u, 0xd5a79147u, 0x06ca6351u, 0x14292967u, 0x27b70a85u, 0x2e1b2138u, 0x4d2c6dfcu,
    0x53380d13u, 0x650a7354u, 0x766a0abbu, 0x81c2c92eu, 0x92722c85u, 0xa2bfe8a1u, 0xa81a664bu,
    0xc24b8b70u, 0xc76c51a3u, 0xd192e819u, 0xd6990624u, 0xf40e3585u, 0x106aa070u, 0x19a4c116u,
    0x1e376c08u, 0x2748774cu, 0x34b0bcb5u, 0x391c0cb3u, 0x4ed8aa4au, 0x5b9cca4fu, 0x682e6ff3u,
    0x748f82eeu, 0x78a5636fu, 0x84c87814u, 0x8cc70208u, 0x90befffau, 0xa4506cebu, 0xbef9a3f7u,
    0xc67178f2u};

static uint32_t sc_rotr(uint32_t x, unsigned n) { return (x >> n) | (x << (32u - n)); }

/* §6.2.2: one 512-bit block. */
static void sc_sha256_block(uint32_t h[8], const uint8_t *p) {
  uint32_t w[64];
  for (size_t t = 0; t < 16u; ++t) {
    w[t] = ((uint32_t)p[4u * t] << 24) | ((uint32_t)p[4u * t + 1u] << 16) |
           ((uint32_t)p[4u * t + 2u] << 8) | (uint32_t)p[4u * t + 3u];
  }
  for (unsigned t = 16; t < 64u; ++t) {
    const uint32_t s0 = sc_rotr(w[t - 15u], 7) ^ sc_rotr(w[t - 15u], 18) ^ (w[t - 15u] >> 3);
    const uint32_t s1 = sc_rotr(w[t - 2u], 17) ^ sc_rotr(w[t - 2u], 19) ^ (w[t - 2u] >> 10);
    w[t] = w[t - 16u] + s0 + w[t - 7u] + s1;
  }
  uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], hh = h[7];
  for (unsigned t = 0; t < 64u; ++t) {
    const uint32_t big_s1 = sc_rotr(e, 6) ^ sc_rotr(e, 11) ^ sc_rotr(e, 25);
    const uint32_t ch = (e & f) ^ (~e & g);
    const uint32_t t1 = hh + big_s1 + ch + sc_sha256_k[t] + w[t];
    const uint32_t big_s0 = sc_rotr(a, 2) ^ sc_rotr(a, 13) ^ sc_rotr(a, 22);
    const uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
    const uint32_t t2 = big_s0 + maj;
    hh = g;
    g = f;
    f = e;
    e = d + t1;
    d = c;
    c = b;
    b = a;
    a = t1 + t2;
  }
  h[0] += a;
  h[1] += b;
  h[2] += c;
  h[3] += d;
  h[4] += e;
  h[5] += f;
  h[6] += g;
  h[7] += hh;
}

void sc_sha256_init(sc_sha256_t *s) {
  /* §5.3.3 */
  s->h[0] = 0x6a09e667u;
  s->h[1] = 0xbb67ae85u;
  s->h[2] = 0x3c6ef372u;
  s->h[3] = 0xa54ff53au;
  s->h[4] = 0x510e527fu;
  s->h[5] = 0x9b05688cu;
  s->h[6] = 0x1f83d9abu;
  s->h[7] = 0x5be0cd19u;
  s->total_len = 0;
  s->block_len = 0;
}

void sc_sha256_update(sc_sha256_t *s, const uint8_t *data, size_t len) {
  s->total_len += (uint64_t)len;
  while (len > 0u) {
    if (s->block_len == 0u && len >= SC_SHA256_BLOCK_LEN) {
      sc_sha256_block(s->h, data);
      data += SC_SHA256_BLOCK_LEN;
      len -= SC_SHA256_BLOCK_LEN;
      continue;
    }
    size_t n = SC_SHA256_BLOCK_LEN - s->block_len;
    if (n > len) n = len;
    for (size_t i = 0; i < n; ++i) s->block[s->block_len + i] = data[i];
    s->block_len += (uint32_t)n;
    data += n;
    len -= n;
    if (s->block_len == SC_SHA256_BLOCK_LEN) {
      sc_sha256_block(s->h, s->block);
      s->block_len = 0;
    }
  }
}

void sc_sha256_final(sc_sha256_t *s, uint8_t digest[SC_SHA256_DIGEST_LEN]) {
  /* §5.1.1: append 0x80, zeros to 56 mod 64, then the length in bits, big-endian 64-bit. */
  const uint64_t bits = s->total_len << 3;
  s->block[s->block_len++] = 0x80u;
  if (s->block_len > 56u) {
    while (s->block_len < SC_SHA256_BLOCK_LEN) s->block[s->block_len++] = 0;
    sc_sha256_block(s->h, s->block);
    s->block_len = 0;
  }
  while (s->block_len < 56u) s->block[s->block_len++] = 0;
  for (unsigned i = 0; i < 8u; ++i) s->block[56u + i] = (uint8_t)(bits >> (56u - 8u * i));
  sc_sha256_block(s->h, s->block);
  for (size_t i = 0; i < 8u; ++i) {
    digest[4u * i] = (uint8_t)(s->h[i] >> 24);
    digest[4u * i + 1u] = (uint8_t)(s->h[i] >> 16);
    digest[4u * i + 2u] = (uint8_t)(s->h[i] >> 8);
    digest[4u * i + 3u] = (uint8_t)s->h[i];
  }
  /* Wipe: the state of a keyed hash (HMAC) reveals the key's derived pads. */
  volatile uint8_t *vp = (volatile uint8_t *)s;
  for (size_t i = 0; i < sizeof(*s); ++i) vp[i] = 0;
}

void sc_sha256(const uint8_t *data, size_t len, uint8_t digest[SC_SHA256_DIGEST_LEN]) {
  sc_sha256_t s;
  sc_sha256_init(&s);
  sc_sha256_update(&s, data, len);
  sc_sha256_final(&s, digest);
}
