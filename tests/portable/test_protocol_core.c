/* The protocol libraries on the target itself: SHA-256 (FIPS 180-4 examples), HMAC-SHA256
 * (RFC 4231 cases 2 and 6), an ISO-TP loopback between two links, and a UDS unlock sequence.
 * Runs natively and on the emulated Cortex-M4; the exhaustive tests (every ISO-TP length, every
 * NRC path, OpenSSL comparisons) are the GoogleTest ones in tests/unit. */
#include <stddef.h>
#include <stdint.h>

#include "sc/hmac.h"
#include "sc/isotp.h"
#include "sc/sha256.h"
#include "sc/uds.h"
#include "sc_check.h"

int main(void);

static int sc_eq(const uint8_t *a, const uint8_t *b, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (a[i] != b[i]) return 0;
  return 1;
}

static void test_sha(void) {
  static const uint8_t abc_digest[32] = {0xba, 0x78, 0x16, 0xbf, 0x8f, 0x01, 0xcf, 0xea,
                                         0x41, 0x41, 0x40, 0xde, 0x5d, 0xae, 0x22, 0x23,
                                         0xb0, 0x03, 0x61, 0xa3, 0x96, 0x17, 0x7a, 0x9c,
                                         0xb4, 0x10, 0xff, 0x61, 0xf2, 0x00, 0x15, 0xad};
  static const uint8_t two_block_digest[32] = {0x24, 0x8d, 0x6a, 0x61, 0xd2, 0x06, 0x38, 0xb8,
                                               0xe5, 0xc0, 0x26, 0x93, 0x0c, 0x3e, 0x60, 0x39,
                                               0xa3, 0x3c, 0xe4, 0x59, 0x64, 0xff, 0x21, 0x67,
                                               0xf6, 0xec, 0xed, 0xd4, 0x19, 0xdb, 0x06, 0xc1};
  static const char two_block[] = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  uint8_t d[32];
  sc_sha256((const uint8_t *)"abc", 3, d);
  SC_CHECK(sc_eq(d, abc_digest, 32));
  sc_sha256((const uint8_t *)two_block, sizeof two_block - 1u, d);
  SC_CHECK(sc_eq(d, two_block_digest, 32));

  static const uint8_t case2[32] = {0x5b, 0xdc, 0xc1, 0x46, 0xbf, 0x60, 0x75, 0x4e,
                                    0x6a, 0x04, 0x24, 0x26, 0x08, 0x95, 0x75, 0xc7,
                                    0x5a, 0x00, 0x3f, 0x08, 0x9d, 0x27, 0x39, 0x83,
                                    0x9d, 0xec, 0x58, 0xb9, 0x64, 0xec, 0x38, 0x43};
  static const char msg2[] = "what do ya want for nothing?";
  sc_hmac_sha256((const uint8_t *)"Jefe", 4, (const uint8_t *)msg2, sizeof msg2 - 1u, d);
  SC_CHECK(sc_eq(d, case2, 32));
  static const uint8_t case6[32] = {0x60, 0xe4, 0x31, 0x59, 0x1e, 0xe0, 0xb6, 0x7f,
                                    0x0d, 0x8a, 0x26, 0xaa, 0xcb, 0xf5, 0xb7, 0x7f,
                                    0x8e, 0x0b, 0xc6, 0x21, 0x37, 0x28, 0xc5, 0x14,
                                    0x05, 0x46, 0x04, 0x0f, 0x0e, 0xe3, 0x7f, 0x54};
  static const char msg6[] = "Test Using Larger Than Block-Size Key - Hash Key First";
  uint8_t key6[131];
  for (unsigned i = 0; i < sizeof key6; ++i) key6[i] = 0xaa;
  sc_hmac_sha256(key6, sizeof key6, (const uint8_t *)msg6, sizeof msg6 - 1u, d);
  SC_CHECK(sc_eq(d, case6, 32));
}

/* ISO-TP: two links, frames passed through a small queue. */
typedef struct {
  uint32_t id;
  uint8_t dlc;
  uint8_t d[8];
} sc_frame_t;

static sc_frame_t g_q[64];
static unsigned g_qh, g_qt;
static sc_isotp_t g_a, g_b;
static uint8_t g_msg[SC_ISOTP_MAX_MSG];
static size_t g_rx_len;
static int g_rx_ok, g_tx_done;

static sc_status_t q_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc) {
  (void)ctx;
  if ((uint8_t)(g_qt - g_qh) >= 64u) return SC_ERR_BUSY;
  sc_frame_t *f = &g_q[g_qt++ % 64u];
  f->id = id;
  f->dlc = dlc;
  for (unsigned i = 0; i < dlc; ++i) f->d[i] = data[i];
  return SC_OK;
}
static void b_rx(void *ctx, const uint8_t *m, size_t len) {
  (void)ctx;
  g_rx_len = len;
  g_rx_ok = sc_eq(m, g_msg, len);
}
static void a_done(void *ctx, sc_status_t st) {
  (void)ctx;
  g_tx_done = st == SC_OK ? 1 : -1;
}

static void test_isotp(void) {
  sc_isotp_config_t c = {0};
  c.tx_id = 0x7E0u;
  c.rx_id = 0x7E8u;
  c.padding = 1;
  c.send_frame = q_send;
  c.on_tx_done = a_done;
  SC_CHECK(sc_isotp_init(&g_a, &c) == SC_OK);
  c.tx_id = 0x7E8u;
  c.rx_id = 0x7E0u;
  c.block_size = 8;
  c.on_tx_done = 0;
  c.on_rx = b_rx;
  SC_CHECK(sc_isotp_init(&g_b, &c) == SC_OK);
  static const size_t lens[] = {1, 7, 8, 13, 14, 100, 304, 4095};
  uint32_t now = 0;
  for (unsigned k = 0; k < sizeof lens / sizeof lens[0]; ++k) {
    for (size_t i = 0; i < lens[k]; ++i) g_msg[i] = (uint8_t)(i * 7u + k);
    g_rx_len = 0;
    g_rx_ok = 0;
    g_tx_done = 0;
    SC_CHECK(sc_isotp_send(&g_a, g_msg, lens[k], now) == SC_OK);
    for (int step = 0; step < 2000 && g_tx_done == 0; ++step) {
      while (g_qh != g_qt) {
        const sc_frame_t f = g_q[g_qh++ % 64u];
        sc_isotp_on_frame(&g_a, f.id, f.d, f.dlc, now);
        sc_isotp_on_frame(&g_b, f.id, f.d, f.dlc, now);
      }
      sc_isotp_poll(&g_a, now);
      sc_isotp_poll(&g_b, now);
      ++now;
    }
    while (g_qh != g_qt) { /* the last CF may still be queued */
      const sc_frame_t f = g_q[g_qh++ % 64u];
      sc_isotp_on_frame(&g_b, f.id, f.d, f.dlc, now);
    }
    SC_CHECK(g_tx_done == 1);
    SC_CHECK_EQ_U32(g_rx_len, lens[k]);
    SC_CHECK(g_rx_ok);
  }
  SC_CHECK_EQ_U32(g_b.stats.rx_wrong_sn, 0);
}

/* UDS: extended session, seed, key, tester present, with a minimal handler table. */
static uint8_t g_resp[64];
static size_t g_resp_len;

static sc_status_t u_send(void *ctx, const uint8_t *m, size_t len) {
  (void)ctx;
  g_resp_len = len < sizeof g_resp ? len : sizeof g_resp;
  for (size_t i = 0; i < g_resp_len; ++i) g_resp[i] = m[i];
  return SC_OK;
}
static sc_status_t u_entropy(void *ctx, uint8_t *b, uint32_t n) {
  static uint8_t k;
  (void)ctx;
  for (uint32_t i = 0; i < n; ++i) b[i] = (uint8_t)(k++ ^ 0x5Au);
  return SC_OK;
}
static sc_nrc_t u_read(void *c, uint16_t did, uint8_t *b, size_t cap, size_t *len) {
  (void)c;
  (void)did;
  (void)b;
  (void)cap;
  *len = 0;
  return SC_NRC_REQUEST_OUT_OF_RANGE;
}
static sc_nrc_t u_write(void *c, uint16_t did, const uint8_t *d, size_t len) {
  (void)c;
  (void)did;
  (void)d;
  (void)len;
  return SC_NRC_POSITIVE_RESPONSE;
}
static sc_nrc_t u_routine(void *c, uint8_t sub, uint16_t rid, const uint8_t *o, size_t ol,
                          uint8_t *out, size_t cap, size_t *olen) {
  (void)c;
  (void)sub;
  (void)rid;
  (void)o;
  (void)ol;
  (void)out;
  (void)cap;
  *olen = 0;
  return SC_NRC_POSITIVE_RESPONSE;
}
static sc_nrc_t u_poll(void *c, uint8_t *out, size_t cap, size_t *olen) {
  (void)c;
  (void)out;
  (void)cap;
  *olen = 0;
  return SC_NRC_POSITIVE_RESPONSE;
}
static sc_nrc_t u_reset(void *c, uint8_t t) {
  (void)c;
  (void)t;
  return SC_NRC_POSITIVE_RESPONSE;
}

static sc_uds_server_t g_srv;
static sc_sa_t g_sa;

static void req(const uint8_t *r, size_t n) {
  g_resp_len = 0;
  sc_uds_request(&g_srv, r, n, 0);
}

static void test_uds(void) {
  static const uint8_t secret[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
  static sc_uds_ops_t ops;
  ops.read_did = u_read;
  ops.write_did = u_write;
  ops.routine = u_routine;
  ops.poll_pending = u_poll;
  ops.ecu_reset = u_reset;
  SC_CHECK(sc_sa_init(&g_sa, secret, u_entropy, 0, 0) == SC_OK);
  const sc_uds_config_t cfg = {&ops, &g_sa, u_send, 0};
  SC_CHECK(sc_uds_init(&g_srv, &cfg, 0) == SC_OK);
  static const uint8_t ext[] = {0x10, 0x03}, ext_rsp[] = {0x50, 0x03, 0x00, 0x32, 0x01, 0xF4};
  req(ext, sizeof ext);
  SC_CHECK(g_resp_len == sizeof ext_rsp && sc_eq(g_resp, ext_rsp, sizeof ext_rsp));
  static const uint8_t seed_req[] = {0x27, 0x01};
  req(seed_req, sizeof seed_req);
  SC_CHECK_EQ_U32(g_resp_len, 18);
  SC_CHECK(g_resp[0] == 0x67 && g_resp[1] == 0x01);
  uint8_t key_req[18] = {0x27, 0x02};
  sc_sa_compute_key(secret, g_resp + 2, key_req + 2);
  req(key_req, sizeof key_req);
  SC_CHECK(g_resp_len == 2 && g_resp[0] == 0x67 && g_resp[1] == 0x02);
  SC_CHECK(sc_uds_unlocked(&g_srv));
  static const uint8_t tp[] = {0x3E, 0x00};
  req(tp, sizeof tp);
  SC_CHECK(g_resp_len == 2 && g_resp[0] == 0x7E && g_resp[1] == 0x00);
  static const uint8_t bad[] = {0x22, 0x12, 0x34};
  req(bad, sizeof bad);
  SC_CHECK(g_resp_len == 3 && g_resp[0] == 0x7F && g_resp[1] == 0x22 && g_resp[2] == 0x31);
}

int main(void) {
  test_sha();
  test_isotp();
  test_uds();
  return sc_check_report("protocol_core");
}
