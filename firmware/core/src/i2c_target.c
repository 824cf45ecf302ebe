/* strapcal — I2C target register machine. See sc/i2c_target.h, the register and command ids in
 * sc/protocol.h, and docs/protocol.md ("I2C register map") for the byte layouts.
 */
#include "sc/i2c_target.h"

#include "sc/image.h"

static void sc_fill(uint8_t *p, size_t n, uint8_t v) {
  for (size_t i = 0; i < n; ++i) p[i] = v;
}

static uint16_t sc_get_le16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static void sc_put_le16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)(v & 0xFFu);
  p[1] = (uint8_t)(v >> 8);
}

static void sc_i2c_clear(sc_i2c_target_t *t) {
  sc_fill(t->buf, sizeof t->buf, 0xFFu);
  t->buf_len = 0;
  t->win_offset = 0;
  t->buf_secure = 0;
}

/* Locking also drops a secure DID from the buffer: the window is readable without unlock. */
static void sc_i2c_lock(sc_i2c_target_t *t) {
  t->unlocked = 0;
  t->seed_valid = 0;
  sc_fill(t->seed, sizeof t->seed, 0);
  if (t->buf_secure) sc_i2c_clear(t);
}

sc_status_t sc_i2c_init(sc_i2c_target_t *t, const sc_i2c_config_t *cfg, uint32_t now_ms) {
  if (t == 0 || cfg == 0 || cfg->ops == 0 || cfg->sa == 0) return SC_ERR_ARG;
  const sc_uds_ops_t *o = cfg->ops;
  if (o->read_did == 0 || o->write_did == 0 || o->routine == 0 || o->poll_pending == 0 ||
      o->ecu_reset == 0)
    return SC_ERR_ARG;
  t->cfg = *cfg;
  sc_fill((uint8_t *)&t->stats, sizeof t->stats, 0);
  t->reg = SC_I2C_REG_ID;
  t->buf_secure = 0;
  sc_i2c_lock(t);
  t->result = SC_NRC_POSITIVE_RESPONSE;
  t->last_cmd = 0;
  t->pending = 0;
  t->pending_cmd = 0;
  t->last_activity_ms = now_ms;
  t->result_len = 0;
  sc_fill(t->result_data, sizeof t->result_data, 0);
  sc_i2c_clear(t);
  return SC_OK;
}

static const sc_uds_did_desc_t *sc_i2c_find_did(const sc_i2c_target_t *t, uint16_t did) {
  const sc_uds_ops_t *o = t->cfg.ops;
  for (size_t i = 0; i < o->did_count; ++i)
    if (o->dids[i].did == did) return &o->dids[i];
  return 0;
}

static int sc_i2c_find_rid(const sc_i2c_target_t *t, uint16_t rid) {
  const sc_uds_ops_t *o = t->cfg.ops;
  for (size_t i = 0; i < o->rid_count; ++i)
    if (o->rids[i] == rid) return 1;
  return 0;
}

/* The unlock lapses like a UDS session after S3 without traffic (never while busy). */
static void sc_i2c_touch(sc_i2c_target_t *t, uint32_t now_ms) {
  if (t->unlocked && !t->pending && (uint32_t)(now_ms - t->last_activity_ms) >= SC_UDS_S3_MS)
    sc_i2c_lock(t);
  t->last_activity_ms = now_ms;
}

static sc_nrc_t sc_i2c_command(sc_i2c_target_t *t, const uint8_t *p, size_t n, uint32_t now_ms) {
  const uint8_t cmd = p[0];
  const uint8_t *a = p + 1;
  const size_t alen = n - 1u;
  const sc_uds_ops_t *o = t->cfg.ops;
  switch (cmd) {
    case SC_I2C_CMD_REQUEST_SEED: {
      if (alen != 0u) return SC_NRC_INCORRECT_LENGTH;
      if (t->unlocked) { /* as UDS: an unlocked target shows a zero seed */
        sc_fill(t->seed, sizeof t->seed, 0);
        t->seed_valid = 0;
        return SC_NRC_POSITIVE_RESPONSE;
      }
      /* as UDS: a pending seed is shown again, not replaced (see uds.c) */
      if (t->seed_valid && !sc_sa_locked_out(t->cfg.sa, now_ms)) return SC_NRC_POSITIVE_RESPONSE;
      const sc_nrc_t rc = sc_sa_new_seed(t->cfg.sa, now_ms, t->seed);
      t->seed_valid = rc == SC_NRC_POSITIVE_RESPONSE;
      if (!t->seed_valid) sc_fill(t->seed, sizeof t->seed, 0);
      return rc;
    }
    case SC_I2C_CMD_LOCK:
      if (alen != 0u) return SC_NRC_INCORRECT_LENGTH;
      sc_i2c_lock(t);
      return SC_NRC_POSITIVE_RESPONSE;
    case SC_I2C_CMD_CLEAR:
      if (alen != 0u) return SC_NRC_INCORRECT_LENGTH;
      sc_i2c_clear(t);
      return SC_NRC_POSITIVE_RESPONSE;
    case SC_I2C_CMD_LOAD_DID: {
      if (alen != 2u) return SC_NRC_INCORRECT_LENGTH;
      const sc_uds_did_desc_t *d = sc_i2c_find_did(t, sc_get_le16(a));
      if (d == 0 || (d->access & SC_UDS_DID_READ) == 0u) return SC_NRC_REQUEST_OUT_OF_RANGE;
      if ((d->access & SC_UDS_DID_READ_SECURE) != 0u && !t->unlocked)
        return SC_NRC_SECURITY_ACCESS_DENIED;
      size_t len = 0;
      sc_i2c_clear(t); /* nothing of an earlier load survives past the new data */
      sc_nrc_t rc = o->read_did(o->ctx, d->did, t->buf, sizeof t->buf, &len);
      if (rc == SC_NRC_RESPONSE_PENDING) rc = SC_NRC_GENERAL_REJECT;
      if (rc == SC_NRC_POSITIVE_RESPONSE && len > sizeof t->buf) rc = SC_NRC_RESPONSE_TOO_LONG;
      if (rc != SC_NRC_POSITIVE_RESPONSE) {
        sc_i2c_clear(t); /* the handler may have written part of the buffer */
        return rc;
      }
      t->buf_len = (uint16_t)len;
      t->win_offset = 0;
      t->buf_secure = (d->access & SC_UDS_DID_READ_SECURE) != 0u;
      return SC_NRC_POSITIVE_RESPONSE;
    }
    case SC_I2C_CMD_COMMIT_DID: {
      if (alen != 4u) return SC_NRC_INCORRECT_LENGTH;
      const sc_uds_did_desc_t *d = sc_i2c_find_did(t, sc_get_le16(a));
      if (d == 0 || (d->access & SC_UDS_DID_WRITE) == 0u) return SC_NRC_REQUEST_OUT_OF_RANGE;
      if (!t->unlocked) return SC_NRC_SECURITY_ACCESS_DENIED;
      const uint16_t len = sc_get_le16(a + 2);
      if (len == 0u || len > sizeof t->buf || (d->write_len != 0u && len != d->write_len))
        return SC_NRC_INCORRECT_LENGTH;
      const sc_nrc_t rc = o->write_did(o->ctx, d->did, t->buf, len);
      if (rc == SC_NRC_RESPONSE_PENDING) {
        t->pending = 1;
        t->pending_cmd = cmd;
      }
      return rc;
    }
    case SC_I2C_CMD_ROUTINE: {
      if (alen < 3u) return SC_NRC_INCORRECT_LENGTH;
      const uint8_t sub = a[0];
      if (sub != SC_UDS_ROUTINE_START && sub != SC_UDS_ROUTINE_STOP &&
          sub != SC_UDS_ROUTINE_RESULTS)
        return SC_NRC_SUBFUNCTION_NOT_SUPPORTED;
      const uint16_t rid = sc_get_le16(a + 1);
      if (!sc_i2c_find_rid(t, rid)) return SC_NRC_REQUEST_OUT_OF_RANGE;
      if (!t->unlocked) return SC_NRC_SECURITY_ACCESS_DENIED;
      size_t olen = 0;
      t->result_len = 0;
      sc_nrc_t rc = o->routine(o->ctx, sub, rid, a + 3, alen - 3u, t->result_data,
                               sizeof t->result_data, &olen);
      if (rc == SC_NRC_RESPONSE_PENDING) {
        t->pending = 1;
        t->pending_cmd = cmd;
        return rc;
      }
      if (rc == SC_NRC_POSITIVE_RESPONSE && olen > sizeof t->result_data)
        rc = SC_NRC_RESPONSE_TOO_LONG;
      if (rc == SC_NRC_POSITIVE_RESPONSE) t->result_len = (uint8_t)olen;
      return rc;
    }
    case SC_I2C_CMD_RESET: {
      if (alen != 1u) return SC_NRC_INCORRECT_LENGTH;
      if (a[0] != SC_UDS_RESET_HARD && a[0] != SC_UDS_RESET_SOFT)
        return SC_NRC_SUBFUNCTION_NOT_SUPPORTED;
      sc_nrc_t rc = o->ecu_reset(o->ctx, a[0]);
      if (rc == SC_NRC_RESPONSE_PENDING) rc = SC_NRC_GENERAL_REJECT;
      return rc;
    }
    default: return SC_NRC_SERVICE_NOT_SUPPORTED;
  }
}

static sc_nrc_t sc_i2c_key(sc_i2c_target_t *t, const uint8_t *p, size_t n, uint32_t now_ms) {
  if (n != SC_UDS_KEY_LEN) return SC_NRC_INCORRECT_LENGTH;
  if (sc_sa_locked_out(t->cfg.sa, now_ms)) return SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED;
  if (!t->seed_valid) return SC_NRC_REQUEST_SEQUENCE_ERROR;
  const sc_nrc_t rc = sc_sa_check_key(t->cfg.sa, now_ms, t->seed, p);
  t->seed_valid = 0; /* one key per seed */
  sc_fill(t->seed, sizeof t->seed, 0);
  if (rc == SC_NRC_POSITIVE_RESPONSE) t->unlocked = 1;
  return rc;
}

sc_status_t sc_i2c_write(sc_i2c_target_t *t, const uint8_t *data, size_t len, uint32_t now_ms) {
  if (data == 0 || len == 0u || len > 1u + SC_I2C_BLOCK_MAX) {
    t->stats.nacks++;
    return SC_ERR_ARG;
  }
  const uint8_t *p = data + 1;
  const size_t n = len - 1u;
  if (n != 0u && t->pending) { /* busy: NACK data writes (like an EEPROM's write cycle) */
    t->stats.nacks++;
    return SC_ERR_BUSY;
  }
  t->stats.writes++;
  sc_i2c_touch(t, now_ms);
  t->reg = data[0];
  if (n == 0u) return SC_OK; /* register pointer for the next read */
  sc_nrc_t rc;
  switch (t->reg) {
    case SC_I2C_REG_COMMAND:
      t->last_cmd = p[0];
      rc = sc_i2c_command(t, p, n, now_ms);
      break;
    case SC_I2C_REG_KEY: rc = sc_i2c_key(t, p, n, now_ms); break;
    case SC_I2C_REG_WIN_OFFSET:
      if (n != 2u) {
        rc = SC_NRC_INCORRECT_LENGTH;
      } else if (sc_get_le16(p) > SC_I2C_BUF_SIZE) {
        rc = SC_NRC_REQUEST_OUT_OF_RANGE;
      } else {
        t->win_offset = sc_get_le16(p);
        rc = SC_NRC_POSITIVE_RESPONSE;
      }
      break;
    case SC_I2C_REG_WIN_DATA:
      if (!t->unlocked) {
        rc = SC_NRC_SECURITY_ACCESS_DENIED;
      } else if ((size_t)t->win_offset + n > SC_I2C_BUF_SIZE) {
        rc = SC_NRC_REQUEST_OUT_OF_RANGE;
      } else {
        for (size_t i = 0; i < n; ++i) t->buf[t->win_offset + i] = p[i];
        t->win_offset = (uint16_t)(t->win_offset + n);
        if (t->win_offset > t->buf_len) t->buf_len = t->win_offset;
        rc = SC_NRC_POSITIVE_RESPONSE;
      }
      break;
    default: rc = SC_NRC_REQUEST_OUT_OF_RANGE; break; /* read-only or unmapped */
  }
  t->result = (uint8_t)rc;
  if (rc != SC_NRC_POSITIVE_RESPONSE && rc != SC_NRC_RESPONSE_PENDING) t->stats.refused++;
  return SC_OK;
}

/* A string DID (serial, version) into out[0..cap), NUL-padded; zeros when unavailable. */
static void sc_i2c_string_did(sc_i2c_target_t *t, uint16_t did, uint8_t *out, size_t cap) {
  uint8_t tmp[SC_I2C_BLOCK_MAX];
  size_t len = 0;
  const sc_uds_ops_t *o = t->cfg.ops;
  sc_fill(out, cap, 0);
  if (o->read_did(o->ctx, did, tmp, sizeof tmp, &len) != SC_NRC_POSITIVE_RESPONSE) return;
  for (size_t i = 0; i < len && i < cap && i < sizeof tmp; ++i) out[i] = tmp[i];
}

size_t sc_i2c_read(sc_i2c_target_t *t, uint8_t *out, size_t len, uint32_t now_ms) {
  if (out == 0 || len == 0u || len > SC_I2C_BLOCK_MAX) {
    t->stats.nacks++;
    return 0;
  }
  t->stats.reads++;
  sc_i2c_touch(t, now_ms);
  uint8_t r[SC_I2C_BLOCK_MAX];
  size_t rlen = 0;
  sc_fill(r, sizeof r, 0xFFu);
  switch (t->reg) {
    case SC_I2C_REG_ID:
      r[0] = SC_I2C_ID_MAGIC0;
      r[1] = SC_I2C_ID_MAGIC1;
      r[2] = SC_I2C_MAP_VERSION;
      r[3] = SC_IMAGE_VERSION;
      sc_put_le16(r + 4, (uint16_t)SC_IMAGE_SIZE);
      r[6] = SC_I2C_BLOCK_MAX;
      r[7] = 0;
      sc_i2c_string_did(t, SC_DID_SERIAL_NUMBER, r + 8, 16u);
      rlen = SC_I2C_ID_LEN;
      break;
    case SC_I2C_REG_FW_VERSION:
      sc_i2c_string_did(t, SC_DID_FW_VERSION, r, sizeof r);
      rlen = sizeof r;
      break;
    case SC_I2C_REG_STATUS:
      r[0] = (uint8_t)((t->unlocked ? SC_I2C_STATUS_UNLOCKED : 0u) |
                       (t->pending ? SC_I2C_STATUS_BUSY : 0u) |
                       (sc_sa_locked_out(t->cfg.sa, now_ms) ? SC_I2C_STATUS_LOCKOUT : 0u) |
                       (t->seed_valid ? SC_I2C_STATUS_SEED_VALID : 0u));
      r[1] = t->result;
      r[2] = t->last_cmd;
      r[3] = t->cfg.sa->failed;
      sc_put_le16(r + 4, t->win_offset);
      sc_put_le16(r + 6, t->buf_len);
      rlen = SC_I2C_STATUS_LEN;
      break;
    case SC_I2C_REG_SEED:
      for (unsigned i = 0; i < SC_UDS_SEED_LEN; ++i) r[i] = t->seed[i];
      rlen = SC_UDS_SEED_LEN;
      break;
    case SC_I2C_REG_WIN_OFFSET:
      sc_put_le16(r, t->win_offset);
      rlen = 2u;
      break;
    case SC_I2C_REG_WIN_DATA: {
      size_t n = len;
      if ((size_t)t->win_offset + n > SC_I2C_BUF_SIZE) n = SC_I2C_BUF_SIZE - t->win_offset;
      for (size_t i = 0; i < n; ++i) r[i] = t->buf[t->win_offset + i];
      t->win_offset = (uint16_t)(t->win_offset + n);
      rlen = n;
      break;
    }
    case SC_I2C_REG_RESULT:
      r[0] = t->result_len;
      for (unsigned i = 0; i < t->result_len; ++i) r[1u + i] = t->result_data[i];
      rlen = 1u + t->result_len;
      break;
    default: break; /* write-only or unmapped: 0xFF */
  }
  (void)rlen; /* bytes past a register's end stay 0xFF */
  for (size_t i = 0; i < len; ++i) out[i] = r[i];
  return len;
}

void sc_i2c_poll(sc_i2c_target_t *t, uint32_t now_ms) {
  if (t->pending) {
    const sc_uds_ops_t *o = t->cfg.ops;
    uint8_t scratch[SC_I2C_BLOCK_MAX - 1u];
    const int routine = t->pending_cmd == SC_I2C_CMD_ROUTINE;
    uint8_t *out = routine ? t->result_data : scratch;
    size_t olen = 0;
    sc_nrc_t rc = o->poll_pending(o->ctx, out, sizeof t->result_data, &olen);
    if (rc == SC_NRC_RESPONSE_PENDING) return;
    t->pending = 0;
    t->last_activity_ms = now_ms;
    if (rc == SC_NRC_POSITIVE_RESPONSE && olen > sizeof t->result_data)
      rc = SC_NRC_RESPONSE_TOO_LONG;
    if (routine) t->result_len = rc == SC_NRC_POSITIVE_RESPONSE ? (uint8_t)olen : 0u;
    t->result = (uint8_t)rc;
    if (rc != SC_NRC_POSITIVE_RESPONSE) t->stats.refused++;
    return;
  }
  if (t->unlocked && (uint32_t)(now_ms - t->last_activity_ms) >= SC_UDS_S3_MS) sc_i2c_lock(t);
}
