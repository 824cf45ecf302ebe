// SHA-256 and HMAC-SHA256 of firmware/core: FIPS 180-4 example vectors, RFC 4231 test cases,
// and agreement with OpenSSL on seeded random inputs split into random update() chunks.
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

extern "C" {
#include "sc/hmac.h"
#include "sc/sha256.h"
#include "sc/uds.h"
}

namespace {

std::string hex(const uint8_t *p, size_t n) {
  static const char *d = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}

std::vector<uint8_t> bytes(const std::string &s) {
  return std::vector<uint8_t>(s.begin(), s.end());
}

std::string sha_hex(const std::vector<uint8_t> &m) {
  uint8_t d[32];
  sc_sha256(m.data(), m.size(), d);
  return hex(d, 32);
}

std::string hmac_hex(const std::vector<uint8_t> &k, const std::vector<uint8_t> &m) {
  uint8_t d[32];
  sc_hmac_sha256(k.data(), k.size(), m.data(), m.size(), d);
  return hex(d, 32);
}

// FIPS 180-4 / NIST CSRC "SHA256.pdf" example values.
TEST(Sha256, Fips180Examples) {
  EXPECT_EQ(sha_hex(bytes("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha_hex(bytes("")), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha_hex(bytes("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha_hex(bytes("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmno"
                          "ijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu")),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST(Sha256, MillionA) {
  // One million 'a', fed in uneven pieces so partial blocks are exercised.
  sc_sha256_t s;
  sc_sha256_init(&s);
  std::vector<uint8_t> chunk(997, 'a');
  size_t left = 1000000;
  while (left > 0) {
    const size_t n = left < chunk.size() ? left : chunk.size();
    sc_sha256_update(&s, chunk.data(), n);
    left -= n;
  }
  uint8_t d[32];
  sc_sha256_final(&s, d);
  EXPECT_EQ(hex(d, 32), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// RFC 4231 §4.2-4.8.
TEST(HmacSha256, Rfc4231) {
  EXPECT_EQ(hmac_hex(std::vector<uint8_t>(20, 0x0b), bytes("Hi There")),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  EXPECT_EQ(hmac_hex(bytes("Jefe"), bytes("what do ya want for nothing?")),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  EXPECT_EQ(hmac_hex(std::vector<uint8_t>(20, 0xaa), std::vector<uint8_t>(50, 0xdd)),
            "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe");
  std::vector<uint8_t> k4;
  for (int i = 1; i <= 25; ++i) k4.push_back(static_cast<uint8_t>(i));
  EXPECT_EQ(hmac_hex(k4, std::vector<uint8_t>(50, 0xcd)),
            "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b");
  EXPECT_EQ(hmac_hex(std::vector<uint8_t>(20, 0x0c), bytes("Test With Truncation")).substr(0, 32),
            "a3b6167473100ee06e0c796c2955552b");
  EXPECT_EQ(hmac_hex(std::vector<uint8_t>(131, 0xaa),
                     bytes("Test Using Larger Than Block-Size Key - Hash Key First")),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
  EXPECT_EQ(hmac_hex(std::vector<uint8_t>(131, 0xaa),
                     bytes("This is a test using a larger than block-size key and a larger than "
                           "block-size data. The key needs to be hashed before being used by the "
                           "HMAC algorithm.")),
            "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
}

std::vector<uint8_t> random_bytes(std::mt19937 &rng, size_t n) {
  std::vector<uint8_t> v(n);
  for (auto &b : v) b = static_cast<uint8_t>(rng());
  return v;
}

TEST(Sha256, MatchesOpenSslOnRandomInputs) {
  std::mt19937 rng(20261213);
  for (int iter = 0; iter < 600; ++iter) {
    const size_t len = iter < 300 ? static_cast<size_t>(iter) : rng() % 5000;
    const auto m = random_bytes(rng, len);
    uint8_t ref[32];
    unsigned ref_len = 0;
    ASSERT_EQ(EVP_Digest(m.data(), m.size(), ref, &ref_len, EVP_sha256(), nullptr), 1);
    // Streaming with random chunk sizes must equal the one-shot digest.
    sc_sha256_t s;
    sc_sha256_init(&s);
    size_t pos = 0;
    while (pos < len) {
      const size_t n = std::min<size_t>(len - pos, rng() % 130);
      sc_sha256_update(&s, m.data() + pos, n);
      pos += n;
    }
    uint8_t d[32];
    sc_sha256_final(&s, d);
    ASSERT_EQ(hex(d, 32), hex(ref, 32)) << "length " << len;
  }
}

TEST(HmacSha256, MatchesOpenSslOnRandomInputs) {
  std::mt19937 rng(4231);
  for (int iter = 0; iter < 400; ++iter) {
    const auto key = random_bytes(rng, rng() % 200);  // below, at and above the block size
    const auto msg = random_bytes(rng, rng() % 1000);
    uint8_t ref[32];
    unsigned ref_len = 0;
    ASSERT_NE(HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), msg.data(), msg.size(),
                   ref, &ref_len),
              nullptr);
    sc_hmac_sha256_t h;
    sc_hmac_sha256_init(&h, key.data(), key.size());
    const size_t split = msg.empty() ? 0 : rng() % msg.size();
    sc_hmac_sha256_update(&h, msg.data(), split);
    sc_hmac_sha256_update(&h, msg.data() + split, msg.size() - split);
    uint8_t d[32];
    sc_hmac_sha256_final(&h, d);
    ASSERT_EQ(hex(d, 32), hex(ref, 32)) << "key " << key.size() << " msg " << msg.size();
  }
}

// The SecurityAccess key rule: first 16 bytes of HMAC-SHA256(secret, seed), as OpenSSL has it.
TEST(SecurityKey, IsTruncatedHmacOfSeed) {
  std::mt19937 rng(27);
  for (int iter = 0; iter < 50; ++iter) {
    const auto secret = random_bytes(rng, SC_UDS_SECRET_LEN);
    const auto seed = random_bytes(rng, SC_UDS_SEED_LEN);
    uint8_t ref[32];
    unsigned ref_len = 0;
    HMAC(EVP_sha256(), secret.data(), static_cast<int>(secret.size()), seed.data(), seed.size(),
         ref, &ref_len);
    uint8_t key[SC_UDS_KEY_LEN];
    sc_sa_compute_key(secret.data(), seed.data(), key);
    ASSERT_EQ(hex(key, SC_UDS_KEY_LEN), hex(ref, SC_UDS_KEY_LEN));
  }
}

TEST(ConstantTimeEqual, DetectsEveryDifference) {
  std::vector<uint8_t> a(16, 0x5a), b(16, 0x5a);
  EXPECT_EQ(sc_ct_equal(a.data(), b.data(), 16), 1);
  EXPECT_EQ(sc_ct_equal(a.data(), b.data(), 0), 1);
  for (size_t i = 0; i < 16; ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      b = a;
      b[i] = static_cast<uint8_t>(b[i] ^ (1u << bit));
      ASSERT_EQ(sc_ct_equal(a.data(), b.data(), 16), 0) << i << ":" << bit;
    }
  }
}

}  // namespace
