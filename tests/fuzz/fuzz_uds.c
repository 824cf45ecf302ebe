/* libFuzzer harness: the UDS server with a fake handler table (fuzz_fake.c). The input is a list
 * of records [ctl][len][len bytes]: ctl bits 0-2 = time step (x 1500 ms: S3, lock-out and
 * 0x78 repeats are reached), bit 3 = the transport is busy for this response, bits 4-7 = the
 * fake's answer mode. A record of length 0xFF sends "27 02 <correct key>" for the last seed the
 * server issued, so the unlocked paths are reached. Invariants: every response is 1..4095 bytes,
 * a negative response is exactly 3 bytes, a positive one starts with SID + 0x40. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_fake.h"
#include "sc/uds.h"

static sc_fuzz_dev_t g_dev;
static sc_uds_server_t g_srv;
static uint8_t g_seed[SC_UDS_SEED_LEN];
static int g_busy;

static sc_status_t fz_send(void *ctx, const uint8_t *msg, size_t len) {
  (void)ctx;
  if (len == 0u || len > SC_UDS_MAX_MSG) abort();
  if (msg[0] == SC_UDS_NEGATIVE_RESPONSE) {
    if (len != 3u || msg[2] == 0u) abort();
  } else if ((msg[0] & SC_UDS_POSITIVE_OFFSET) == 0u) {
    abort();
  }
  if (msg[0] == 0x67u && len == 2u + SC_UDS_SEED_LEN && msg[1] == 0x01u)
    memcpy(g_seed, msg + 2, SC_UDS_SEED_LEN);
  if (g_busy) {
    g_busy = 0;
    return SC_ERR_BUSY;
  }
  return SC_OK;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  sc_fuzz_dev_init(&g_dev);
  sc_uds_config_t c = {&g_dev.ops, &g_dev.sa, fz_send, 0};
  if (sc_uds_init(&g_srv, &c, 0) != SC_OK) abort();
  memset(g_seed, 0, sizeof g_seed);
  uint32_t now = 0;
  size_t pos = 0;
  static uint8_t req[SC_UDS_MAX_MSG];
  while (pos + 2u <= size) {
    const uint8_t ctl = data[pos];
    size_t len = data[pos + 1u];
    pos += 2u;
    for (uint32_t i = 0; i < (ctl & 7u); ++i) {
      now += 1500u;
      sc_uds_poll(&g_srv, now);
    }
    g_busy = (ctl & 8u) != 0u;
    g_dev.mode = (uint8_t)(ctl >> 4);
    if (len == 0xFFu) {
      req[0] = SC_UDS_SID_SECURITY_ACCESS;
      req[1] = SC_UDS_SA_SEND_KEY;
      sc_sa_compute_key(g_dev.secret, g_seed, req + 2);
      len = 2u + SC_UDS_KEY_LEN;
    } else {
      if (pos + len > size) len = size - pos;
      memcpy(req, data + pos, len);
      pos += len;
    }
    sc_uds_request(&g_srv, req, len, now);
    sc_uds_poll(&g_srv, now);
  }
  for (int i = 0; i < 4; ++i) {
    now += 2000u;
    sc_uds_poll(&g_srv, now);
  }
  return 0;
}
