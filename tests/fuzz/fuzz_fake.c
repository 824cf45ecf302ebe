#include "fuzz_fake.h"

#include <string.h>

static const sc_uds_did_desc_t sc_fuzz_dids[] = {
    {SC_DID_SERIAL_NUMBER, SC_UDS_DID_READ, 0},
    {SC_DID_FW_VERSION, SC_UDS_DID_READ, 0},
    {SC_DID_PARAM_IMAGE, SC_UDS_DID_READ | SC_UDS_DID_WRITE, 0},
    {SC_DID_STATUS, SC_UDS_DID_READ, 0},
    {SC_DID_FIELD_BIAS, SC_UDS_DID_READ | SC_UDS_DID_WRITE, 12},
    {0xFD03, SC_UDS_DID_READ | SC_UDS_DID_READ_SECURE, 0},
    {0xFD10, SC_UDS_DID_READ, 0},
};
static const uint16_t sc_fuzz_rids[] = {SC_RID_ZERO_RATE, SC_RID_REVERSAL};

static sc_status_t fz_entropy(void *ctx, uint8_t *buf, uint32_t len) {
  sc_fuzz_dev_t *d = (sc_fuzz_dev_t *)ctx;
  if (d->mode == 0xEE) return SC_ERR_STATE;
  d->entropy_calls++;
  for (uint32_t i = 0; i < len; ++i) buf[i] = (uint8_t)(d->entropy_calls + i);
  return SC_OK;
}

static sc_nrc_t fz_read(void *ctx, uint16_t did, uint8_t *buf, size_t cap, size_t *len) {
  sc_fuzz_dev_t *d = (sc_fuzz_dev_t *)ctx;
  size_t n = did == 0xFD10 ? 3000u : did == SC_DID_PARAM_IMAGE ? d->store_len : 16u;
  if ((d->mode & 7u) == 5u) return SC_NRC_CONDITIONS_NOT_CORRECT;
  if ((d->mode & 7u) == 6u) return SC_NRC_RESPONSE_PENDING; /* not allowed: must be handled */
  if ((d->mode & 7u) == 7u) n = cap + 1u;                   /* a buggy handler's length */
  if (n > cap) {
    *len = n;
    return SC_NRC_POSITIVE_RESPONSE;
  }
  if (did == SC_DID_PARAM_IMAGE) {
    memcpy(buf, d->store, n);
  } else {
    memset(buf, (int)(did & 0xFFu), n);
  }
  *len = n;
  return SC_NRC_POSITIVE_RESPONSE;
}

static sc_nrc_t fz_write(void *ctx, uint16_t did, const uint8_t *data, size_t len) {
  sc_fuzz_dev_t *d = (sc_fuzz_dev_t *)ctx;
  (void)did;
  switch (d->mode & 3u) {
    case 1: return SC_NRC_REQUEST_OUT_OF_RANGE;
    case 2: return SC_NRC_GENERAL_PROGRAMMING_FAILURE;
    case 3: d->pending_left = (uint32_t)(d->mode >> 4); return SC_NRC_RESPONSE_PENDING;
    default: break;
  }
  d->store_len = len < sizeof d->store ? len : sizeof d->store;
  memcpy(d->store, data, d->store_len);
  return SC_NRC_POSITIVE_RESPONSE;
}

static sc_nrc_t fz_routine(void *ctx, uint8_t sub, uint16_t rid, const uint8_t *opt, size_t opt_len,
                           uint8_t *out, size_t cap, size_t *out_len) {
  sc_fuzz_dev_t *d = (sc_fuzz_dev_t *)ctx;
  (void)sub;
  (void)rid;
  *out_len = 0;
  switch (d->mode & 3u) {
    case 1: return SC_NRC_CONDITIONS_NOT_CORRECT;
    case 2: return SC_NRC_REQUEST_SEQUENCE_ERROR;
    case 3: d->pending_left = (uint32_t)(d->mode >> 4); return SC_NRC_RESPONSE_PENDING;
    default: break;
  }
  size_t n = opt_len < cap ? opt_len : cap;
  if (n) memcpy(out, opt, n);
  *out_len = n;
  return SC_NRC_POSITIVE_RESPONSE;
}

static sc_nrc_t fz_poll(void *ctx, uint8_t *out, size_t cap, size_t *out_len) {
  sc_fuzz_dev_t *d = (sc_fuzz_dev_t *)ctx;
  *out_len = 0;
  if (d->pending_left > 0u) {
    d->pending_left--;
    return SC_NRC_RESPONSE_PENDING;
  }
  if ((d->mode & 0x08u) != 0u) return SC_NRC_GENERAL_PROGRAMMING_FAILURE;
  if (cap >= 4u) {
    memset(out, 0xA5, 4);
    *out_len = 4;
  }
  return SC_NRC_POSITIVE_RESPONSE;
}

static sc_nrc_t fz_reset(void *ctx, uint8_t type) {
  sc_fuzz_dev_t *d = (sc_fuzz_dev_t *)ctx;
  (void)type;
  if ((d->mode & 3u) == 1u) return SC_NRC_CONDITIONS_NOT_CORRECT;
  if ((d->mode & 3u) == 3u) return SC_NRC_RESPONSE_PENDING; /* not allowed: must be handled */
  return SC_NRC_POSITIVE_RESPONSE;
}

void sc_fuzz_dev_init(sc_fuzz_dev_t *d) {
  memset(d, 0, sizeof *d);
  for (unsigned i = 0; i < SC_UDS_SECRET_LEN; ++i) d->secret[i] = (uint8_t)i;
  d->ops.ctx = d;
  d->ops.dids = sc_fuzz_dids;
  d->ops.did_count = sizeof sc_fuzz_dids / sizeof sc_fuzz_dids[0];
  d->ops.rids = sc_fuzz_rids;
  d->ops.rid_count = 2;
  d->ops.read_did = fz_read;
  d->ops.write_did = fz_write;
  d->ops.routine = fz_routine;
  d->ops.poll_pending = fz_poll;
  d->ops.ecu_reset = fz_reset;
  d->ops.session_changed = 0;
  (void)sc_sa_init(&d->sa, d->secret, fz_entropy, d, 0);
}
