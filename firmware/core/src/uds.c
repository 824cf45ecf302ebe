/* strapcal — UDS server (ISO 14229-1:2013) and SecurityAccess state. See sc/uds.h for the
 * policy and docs/protocol.md for the byte-level description and golden vectors.
 */
#include "sc/uds.h"

#include "sc/hmac.h"
#include "sc/sha256.h"

#define SC_RESP_SESSION_LEN 6u /* 50 sub P2(2) P2*(2), ISO 14229-1 table 29 */

static void sc_wipe(void *p, size_t n) {
  volatile uint8_t *vp = (volatile uint8_t *)p;
  for (size_t i = 0; i < n; ++i) vp[i] = 0;
}

static void sc_put_be16(uint8_t *p, uint16_t v) {
  p[0] = (uint8_t)(v >> 8);
  p[1] = (uint8_t)(v & 0xFFu);
}
static uint16_t sc_get_be16(const uint8_t *p) { return (uint16_t)((p[0] << 8) | p[1]); }

static void sc_put_le32(uint8_t *p, uint32_t v) {
  for (unsigned i = 0; i < 4u; ++i) p[i] = (uint8_t)(v >> (8u * i));
}

/* ------------------------------------------------------------------------------------------ */
/* SecurityAccess */

static const uint8_t sc_tag_pool[7] = {'s', 'c', '-', 'p', 'o', 'o', 'l'};
static const uint8_t sc_tag_seed[7] = {'s', 'c', '-', 's', 'e', 'e', 'd'};

sc_status_t sc_sa_init(sc_sa_t *sa, const uint8_t secret[SC_UDS_SECRET_LEN],
                       sc_status_t (*entropy)(void *ctx, uint8_t *buf, uint32_t len),
                       void *entropy_ctx, uint32_t now_ms) {
  if (sa == 0 || secret == 0 || entropy == 0) return SC_ERR_ARG;
  for (unsigned i = 0; i < SC_UDS_SECRET_LEN; ++i) sa->secret[i] = secret[i];
  sa->entropy = entropy;
  sa->entropy_ctx = entropy_ctx;
  sa->seed_counter = 0;
  sa->failed = 0;
  sa->locked_out = 0;
  sa->lockout_start_ms = 0;
  sa->changed = 0;
  /* pool = SHA-256("sc-pool" || secret || now || E): with the secret mixed in, seeds stay
   * unpredictable to anyone without it even if the entropy source is weak. */
  uint8_t e[32] = {0};
  const sc_status_t st = entropy(entropy_ctx, e, sizeof e);
  uint8_t t[4];
  sc_put_le32(t, now_ms);
  sc_sha256_t h;
  sc_sha256_init(&h);
  sc_sha256_update(&h, sc_tag_pool, sizeof sc_tag_pool);
  sc_sha256_update(&h, sa->secret, SC_UDS_SECRET_LEN);
  sc_sha256_update(&h, t, sizeof t);
  if (st == SC_OK) sc_sha256_update(&h, e, sizeof e);
  sc_sha256_final(&h, sa->pool);
  sc_wipe(e, sizeof e);
  return st;
}

int sc_sa_locked_out(sc_sa_t *sa, uint32_t now_ms) {
  if (sa->locked_out && (uint32_t)(now_ms - sa->lockout_start_ms) >= SC_UDS_SA_LOCKOUT_MS) {
    sa->locked_out = 0;
    sa->failed = 0;
  }
  return sa->locked_out ? 1 : 0;
}

void sc_sa_power_up(sc_sa_t *sa, uint8_t failed, uint32_t now_ms) {
  sa->failed = failed;
  if (failed > 0u) {
    /* The same timer as the lock-out: its expiry restarts the counter in RAM, while the store
     * keeps the last value checked, so a restart inside the delay starts it again. */
    sa->locked_out = 1;
    sa->lockout_start_ms = now_ms;
  }
}

sc_nrc_t sc_sa_new_seed(sc_sa_t *sa, uint32_t now_ms, uint8_t seed[SC_UDS_SEED_LEN]) {
  if (sc_sa_locked_out(sa, now_ms)) return SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED;
  uint8_t e[32];
  if (sa->entropy(sa->entropy_ctx, e, sizeof e) != SC_OK) {
    sc_wipe(e, sizeof e);
    return SC_NRC_CONDITIONS_NOT_CORRECT;
  }
  uint8_t d[SC_SHA256_DIGEST_LEN];
  uint8_t nonzero = 0;
  while (!nonzero) {
    /* seed = SHA-256("sc-seed" || pool || counter || now || E): the counter never repeats
     * within a boot, so neither does the seed (short of a SHA-256 collision). */
    uint8_t ct[8];
    sa->seed_counter++;
    sc_put_le32(ct, sa->seed_counter);
    sc_put_le32(ct + 4, now_ms);
    sc_sha256_t h;
    sc_sha256_init(&h);
    sc_sha256_update(&h, sc_tag_seed, sizeof sc_tag_seed);
    sc_sha256_update(&h, sa->pool, sizeof sa->pool);
    sc_sha256_update(&h, ct, sizeof ct);
    sc_sha256_update(&h, e, sizeof e);
    sc_sha256_final(&h, d);
    for (unsigned i = 0; i < SC_UDS_SEED_LEN; ++i) nonzero |= d[i];
  }
  for (unsigned i = 0; i < SC_UDS_SEED_LEN; ++i) seed[i] = d[i];
  /* Ratchet the pool forward. */
  sc_sha256_t h;
  sc_sha256_init(&h);
  sc_sha256_update(&h, sc_tag_pool, sizeof sc_tag_pool);
  sc_sha256_update(&h, sa->pool, sizeof sa->pool);
  sc_sha256_update(&h, e, sizeof e);
  sc_sha256_final(&h, sa->pool);
  sc_wipe(e, sizeof e);
  sc_wipe(d, sizeof d);
  return SC_NRC_POSITIVE_RESPONSE;
}

void sc_sa_compute_key(const uint8_t secret[SC_UDS_SECRET_LEN], const uint8_t seed[SC_UDS_SEED_LEN],
                       uint8_t key[SC_UDS_KEY_LEN]) {
  uint8_t mac[SC_SHA256_DIGEST_LEN];
  sc_hmac_sha256(secret, SC_UDS_SECRET_LEN, seed, SC_UDS_SEED_LEN, mac);
  for (unsigned i = 0; i < SC_UDS_KEY_LEN; ++i) key[i] = mac[i];
  sc_wipe(mac, sizeof mac);
}

sc_nrc_t sc_sa_check_key(sc_sa_t *sa, uint32_t now_ms, const uint8_t seed[SC_UDS_SEED_LEN],
                         const uint8_t key[SC_UDS_KEY_LEN]) {
  if (sc_sa_locked_out(sa, now_ms)) return SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED;
  uint8_t expect[SC_UDS_KEY_LEN];
  sc_sa_compute_key(sa->secret, seed, expect);
  const int ok = sc_ct_equal(expect, key, SC_UDS_KEY_LEN);
  sc_wipe(expect, sizeof expect);
  sa->changed = 1;
  if (ok) {
    sa->failed = 0;
    return SC_NRC_POSITIVE_RESPONSE;
  }
  if (sa->failed < 0xFFu) sa->failed++;
  if (sa->failed >= SC_UDS_SA_MAX_ATTEMPTS) {
    sa->locked_out = 1;
    sa->lockout_start_ms = now_ms;
    return SC_NRC_EXCEEDED_ATTEMPTS;
  }
  return SC_NRC_INVALID_KEY;
}

/* ------------------------------------------------------------------------------------------ */
/* Server */

sc_status_t sc_uds_init(sc_uds_server_t *s, const sc_uds_config_t *cfg, uint32_t now_ms) {
  if (s == 0 || cfg == 0 || cfg->ops == 0 || cfg->sa == 0 || cfg->send == 0) return SC_ERR_ARG;
  const sc_uds_ops_t *o = cfg->ops;
  if (o->read_did == 0 || o->write_did == 0 || o->routine == 0 || o->poll_pending == 0 ||
      o->ecu_reset == 0)
    return SC_ERR_ARG;
  s->cfg = *cfg;
  sc_wipe(&s->stats, sizeof s->stats);
  s->session = SC_UDS_SESSION_DEFAULT;
  s->unlocked = 0;
  s->seed_valid = 0;
  sc_wipe(s->seed, sizeof s->seed);
  s->last_request_ms = now_ms;
  s->pending = 0;
  s->pending_sid = 0;
  s->pending_sub = 0;
  s->pending_id = 0;
  s->pending_78_ms = 0;
  s->out_queued = 0;
  s->out_len = 0;
  return SC_OK;
}

uint8_t sc_uds_session(const sc_uds_server_t *s) { return s->session; }
int sc_uds_unlocked(const sc_uds_server_t *s) { return s->unlocked ? 1 : 0; }
int sc_uds_busy(const sc_uds_server_t *s) { return (s->out_queued || s->pending) ? 1 : 0; }

/* Emit s->out[0..len). */
static void sc_emit(sc_uds_server_t *s, size_t len) {
  s->out_len = (uint16_t)len;
  const sc_status_t st = s->cfg.send(s->cfg.send_ctx, s->out, len);
  if (st == SC_ERR_BUSY) {
    s->out_queued = 1;
  } else {
    s->out_queued = 0;
    if (st != SC_OK) s->stats.send_errors++;
  }
}

static void sc_nrc(sc_uds_server_t *s, uint8_t sid, sc_nrc_t nrc) {
  s->out[0] = SC_UDS_NEGATIVE_RESPONSE;
  s->out[1] = sid;
  s->out[2] = (uint8_t)nrc;
  s->stats.negative++;
  sc_emit(s, 3u);
}

static void sc_positive(sc_uds_server_t *s, size_t len, int suppress) {
  if (suppress) {
    s->stats.suppressed++;
    return;
  }
  s->stats.positive++;
  sc_emit(s, len);
}

static int sc_secure(const sc_uds_server_t *s) {
  return s->unlocked && s->session != SC_UDS_SESSION_DEFAULT;
}

static void sc_lock(sc_uds_server_t *s) {
  s->unlocked = 0;
  s->seed_valid = 0;
  sc_wipe(s->seed, sizeof s->seed);
}

static void sc_set_session(sc_uds_server_t *s, uint8_t session) {
  if (session == s->session) return; /* same session: security state kept */
  s->session = session;
  sc_lock(s);
  if (s->cfg.ops->session_changed) s->cfg.ops->session_changed(s->cfg.ops->ctx, session);
}

static const sc_uds_did_desc_t *sc_find_did(const sc_uds_server_t *s, uint16_t did) {
  const sc_uds_ops_t *o = s->cfg.ops;
  for (size_t i = 0; i < o->did_count; ++i)
    if (o->dids[i].did == did) return &o->dids[i];
  return 0;
}

static int sc_find_rid(const sc_uds_server_t *s, uint16_t rid) {
  const sc_uds_ops_t *o = s->cfg.ops;
  for (size_t i = 0; i < o->rid_count; ++i)
    if (o->rids[i] == rid) return 1;
  return 0;
}

/* A handler answered 0x78: remember the operation and tell the client. */
static void sc_start_pending(sc_uds_server_t *s, uint8_t sid, uint8_t sub, uint16_t id,
                             uint32_t now_ms) {
  s->pending = 1;
  s->pending_sid = sid;
  s->pending_sub = sub;
  s->pending_id = id;
  s->pending_78_ms = now_ms;
  sc_nrc(s, sid, SC_NRC_RESPONSE_PENDING);
}

/* 0x10 DiagnosticSessionControl, ISO 14229-1 §9.2. */
static void sc_svc_session(sc_uds_server_t *s, const uint8_t *req, size_t len) {
  const uint8_t sid = SC_UDS_SID_SESSION_CONTROL;
  if (len < 2u) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  const uint8_t sub = (uint8_t)(req[1] & 0x7Fu);
  const int suppress = (req[1] & SC_UDS_SUPPRESS_POS_RSP) != 0u;
  if (sub != SC_UDS_SESSION_DEFAULT && sub != SC_UDS_SESSION_PROGRAMMING &&
      sub != SC_UDS_SESSION_EXTENDED) {
    sc_nrc(s, sid, SC_NRC_SUBFUNCTION_NOT_SUPPORTED);
    return;
  }
  if (sub == SC_UDS_SESSION_PROGRAMMING && s->session == SC_UDS_SESSION_DEFAULT) {
    sc_nrc(s, sid, SC_NRC_SUBFUNCTION_NOT_SUPPORTED_IN_SESSION);
    return;
  }
  if (len != 2u) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  sc_set_session(s, sub);
  s->out[0] = (uint8_t)(sid + SC_UDS_POSITIVE_OFFSET);
  s->out[1] = sub;
  sc_put_be16(s->out + 2, (uint16_t)SC_UDS_P2_MS);              /* P2server_max, 1 ms units */
  sc_put_be16(s->out + 4, (uint16_t)(SC_UDS_P2_STAR_MS / 10u)); /* P2*server_max, 10 ms */
  sc_positive(s, SC_RESP_SESSION_LEN, suppress);
}

/* 0x11 ECUReset, §9.3. */
static void sc_svc_reset(sc_uds_server_t *s, const uint8_t *req, size_t len) {
  const uint8_t sid = SC_UDS_SID_ECU_RESET;
  if (len < 2u) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  const uint8_t sub = (uint8_t)(req[1] & 0x7Fu);
  const int suppress = (req[1] & SC_UDS_SUPPRESS_POS_RSP) != 0u;
  if (sub != SC_UDS_RESET_HARD && sub != SC_UDS_RESET_SOFT) {
    sc_nrc(s, sid, SC_NRC_SUBFUNCTION_NOT_SUPPORTED);
    return;
  }
  if (len != 2u) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  sc_nrc_t rc = s->cfg.ops->ecu_reset(s->cfg.ops->ctx, sub);
  if (rc == SC_NRC_RESPONSE_PENDING) rc = SC_NRC_GENERAL_REJECT; /* not allowed here */
  if (rc != SC_NRC_POSITIVE_RESPONSE) {
    sc_nrc(s, sid, rc);
    return;
  }
  s->out[0] = (uint8_t)(sid + SC_UDS_POSITIVE_OFFSET);
  s->out[1] = sub;
  sc_positive(s, 2u, suppress);
}

/* 0x27 SecurityAccess, §9.4. */
static void sc_svc_security(sc_uds_server_t *s, const uint8_t *req, size_t len, uint32_t now_ms) {
  const uint8_t sid = SC_UDS_SID_SECURITY_ACCESS;
  if (s->session == SC_UDS_SESSION_DEFAULT) {
    sc_nrc(s, sid, SC_NRC_SERVICE_NOT_SUPPORTED_IN_SESSION);
    return;
  }
  if (len < 2u) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  const uint8_t sub = (uint8_t)(req[1] & 0x7Fu);
  const int suppress = (req[1] & SC_UDS_SUPPRESS_POS_RSP) != 0u;
  if (sub != SC_UDS_SA_REQUEST_SEED && sub != SC_UDS_SA_SEND_KEY) {
    sc_nrc(s, sid, SC_NRC_SUBFUNCTION_NOT_SUPPORTED);
    return;
  }
  s->out[0] = (uint8_t)(sid + SC_UDS_POSITIVE_OFFSET);
  s->out[1] = sub;
  if (sub == SC_UDS_SA_REQUEST_SEED) {
    if (len != 2u) {
      sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
      return;
    }
    if (s->unlocked) {
      /* §9.4.1: an unlocked server answers a zero seed. */
      for (unsigned i = 0; i < SC_UDS_SEED_LEN; ++i) s->out[2u + i] = 0;
      sc_positive(s, 2u + SC_UDS_SEED_LEN, suppress);
      return;
    }
    /* A seed is pending: answer the same seed again. Testers on one bus share the request and
     * response identifiers, so the server cannot tell a second tester's requestSeed from a
     * repeat; a fresh seed would void the one the first tester is answering, and both keys
     * would then fail as wrong keys. Each seed still admits one key. */
    if (s->seed_valid && !sc_sa_locked_out(s->cfg.sa, now_ms)) {
      for (unsigned i = 0; i < SC_UDS_SEED_LEN; ++i) s->out[2u + i] = s->seed[i];
      sc_positive(s, 2u + SC_UDS_SEED_LEN, suppress);
      return;
    }
    const sc_nrc_t rc = sc_sa_new_seed(s->cfg.sa, now_ms, s->seed);
    if (rc != SC_NRC_POSITIVE_RESPONSE) {
      s->seed_valid = 0;
      sc_nrc(s, sid, rc);
      return;
    }
    s->seed_valid = 1;
    for (unsigned i = 0; i < SC_UDS_SEED_LEN; ++i) s->out[2u + i] = s->seed[i];
    sc_positive(s, 2u + SC_UDS_SEED_LEN, suppress);
    return;
  }
  /* sendKey */
  if (len != 2u + SC_UDS_KEY_LEN) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  if (sc_sa_locked_out(s->cfg.sa, now_ms)) {
    sc_nrc(s, sid, SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED);
    return;
  }
  if (!s->seed_valid) {
    sc_nrc(s, sid, SC_NRC_REQUEST_SEQUENCE_ERROR);
    return;
  }
  const sc_nrc_t rc = sc_sa_check_key(s->cfg.sa, now_ms, s->seed, req + 2);
  s->seed_valid = 0; /* one key per seed */
  sc_wipe(s->seed, sizeof s->seed);
  if (rc != SC_NRC_POSITIVE_RESPONSE) {
    sc_nrc(s, sid, rc);
    return;
  }
  s->unlocked = 1;
  s->out[0] = (uint8_t)(sid + SC_UDS_POSITIVE_OFFSET);
  s->out[1] = sub;
  sc_positive(s, 2u, suppress);
}

/* 0x22 ReadDataByIdentifier, §10.2: unknown DIDs in a list are skipped; none known -> 0x31. */
static void sc_svc_read(sc_uds_server_t *s, const uint8_t *req, size_t len) {
  const uint8_t sid = SC_UDS_SID_READ_DID;
  if (len < 3u || ((len - 1u) & 1u) != 0u || (len - 1u) / 2u > SC_UDS_MAX_READ_DIDS) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  const size_t n = (len - 1u) / 2u;
  size_t known = 0;
  for (size_t i = 0; i < n; ++i) {
    const sc_uds_did_desc_t *d = sc_find_did(s, sc_get_be16(req + 1u + 2u * i));
    if (d == 0 || (d->access & SC_UDS_DID_READ) == 0u) continue;
    known++;
    if ((d->access & SC_UDS_DID_READ_SECURE) != 0u && !sc_secure(s)) {
      sc_nrc(s, sid, SC_NRC_SECURITY_ACCESS_DENIED);
      return;
    }
  }
  if (known == 0u) {
    sc_nrc(s, sid, SC_NRC_REQUEST_OUT_OF_RANGE);
    return;
  }
  s->out[0] = (uint8_t)(sid + SC_UDS_POSITIVE_OFFSET);
  size_t pos = 1;
  for (size_t i = 0; i < n; ++i) {
    const uint16_t did = sc_get_be16(req + 1u + 2u * i);
    const sc_uds_did_desc_t *d = sc_find_did(s, did);
    if (d == 0 || (d->access & SC_UDS_DID_READ) == 0u) continue;
    if (pos + 2u > SC_UDS_MAX_MSG) {
      sc_nrc(s, sid, SC_NRC_RESPONSE_TOO_LONG);
      return;
    }
    sc_put_be16(s->out + pos, did);
    const size_t cap = SC_UDS_MAX_MSG - pos - 2u;
    size_t dlen = 0;
    sc_nrc_t rc = s->cfg.ops->read_did(s->cfg.ops->ctx, did, s->out + pos + 2u, cap, &dlen);
    if (rc == SC_NRC_RESPONSE_PENDING) rc = SC_NRC_GENERAL_REJECT; /* not allowed here */
    if (rc == SC_NRC_POSITIVE_RESPONSE && dlen > cap) rc = SC_NRC_RESPONSE_TOO_LONG;
    if (rc != SC_NRC_POSITIVE_RESPONSE) {
      sc_nrc(s, sid, rc);
      return;
    }
    pos += 2u + dlen;
  }
  sc_positive(s, pos, 0);
}

/* 0x2E WriteDataByIdentifier, §11.3 (figure 21 order: length, DID, security, length). */
static void sc_svc_write(sc_uds_server_t *s, const uint8_t *req, size_t len, uint32_t now_ms) {
  const uint8_t sid = SC_UDS_SID_WRITE_DID;
  if (len < 4u) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  const uint16_t did = sc_get_be16(req + 1);
  const sc_uds_did_desc_t *d = sc_find_did(s, did);
  if (d == 0 || (d->access & SC_UDS_DID_WRITE) == 0u) {
    sc_nrc(s, sid, SC_NRC_REQUEST_OUT_OF_RANGE);
    return;
  }
  if (!sc_secure(s)) {
    sc_nrc(s, sid, SC_NRC_SECURITY_ACCESS_DENIED);
    return;
  }
  if (d->write_len != 0u && len - 3u != d->write_len) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  const sc_nrc_t rc = s->cfg.ops->write_did(s->cfg.ops->ctx, did, req + 3, len - 3u);
  if (rc == SC_NRC_RESPONSE_PENDING) {
    sc_start_pending(s, sid, 0, did, now_ms);
    return;
  }
  if (rc != SC_NRC_POSITIVE_RESPONSE) {
    sc_nrc(s, sid, rc);
    return;
  }
  s->out[0] = (uint8_t)(sid + SC_UDS_POSITIVE_OFFSET);
  sc_put_be16(s->out + 1, did);
  sc_positive(s, 3u, 0);
}

/* 0x31 RoutineControl, §13.2. */
static void sc_svc_routine(sc_uds_server_t *s, const uint8_t *req, size_t len, uint32_t now_ms) {
  const uint8_t sid = SC_UDS_SID_ROUTINE_CONTROL;
  if (len < 4u) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  const uint8_t sub = (uint8_t)(req[1] & 0x7Fu);
  const int suppress = (req[1] & SC_UDS_SUPPRESS_POS_RSP) != 0u;
  if (sub != SC_UDS_ROUTINE_START && sub != SC_UDS_ROUTINE_STOP && sub != SC_UDS_ROUTINE_RESULTS) {
    sc_nrc(s, sid, SC_NRC_SUBFUNCTION_NOT_SUPPORTED);
    return;
  }
  const uint16_t rid = sc_get_be16(req + 2);
  if (!sc_find_rid(s, rid)) {
    sc_nrc(s, sid, SC_NRC_REQUEST_OUT_OF_RANGE);
    return;
  }
  if (!sc_secure(s)) {
    sc_nrc(s, sid, SC_NRC_SECURITY_ACCESS_DENIED);
    return;
  }
  size_t olen = 0;
  const size_t cap = SC_UDS_MAX_MSG - 4u;
  sc_nrc_t rc =
      s->cfg.ops->routine(s->cfg.ops->ctx, sub, rid, req + 4, len - 4u, s->out + 4, cap, &olen);
  if (rc == SC_NRC_RESPONSE_PENDING) {
    sc_start_pending(s, sid, sub, rid, now_ms);
    return;
  }
  if (rc == SC_NRC_POSITIVE_RESPONSE && olen > cap) rc = SC_NRC_RESPONSE_TOO_LONG;
  if (rc != SC_NRC_POSITIVE_RESPONSE) {
    sc_nrc(s, sid, rc);
    return;
  }
  s->out[0] = (uint8_t)(sid + SC_UDS_POSITIVE_OFFSET);
  s->out[1] = sub;
  sc_put_be16(s->out + 2, rid);
  sc_positive(s, 4u + olen, suppress);
}

/* 0x3E TesterPresent, §9.6: only zeroSubFunction. */
static void sc_svc_tester_present(sc_uds_server_t *s, const uint8_t *req, size_t len) {
  const uint8_t sid = SC_UDS_SID_TESTER_PRESENT;
  if (len < 2u) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  const uint8_t sub = (uint8_t)(req[1] & 0x7Fu);
  if (sub != 0u) {
    sc_nrc(s, sid, SC_NRC_SUBFUNCTION_NOT_SUPPORTED);
    return;
  }
  if (len != 2u) {
    sc_nrc(s, sid, SC_NRC_INCORRECT_LENGTH);
    return;
  }
  s->out[0] = (uint8_t)(sid + SC_UDS_POSITIVE_OFFSET);
  s->out[1] = 0;
  sc_positive(s, 2u, (req[1] & SC_UDS_SUPPRESS_POS_RSP) != 0u);
}

void sc_uds_request(sc_uds_server_t *s, const uint8_t *req, size_t len, uint32_t now_ms) {
  if (req == 0 || len == 0u) return; /* nothing to answer */
  s->stats.requests++;
  s->last_request_ms = now_ms; /* S3 restarts with every request (ISO 14229-2 §7.2) */
  const uint8_t sid = req[0];
  if (s->pending) {
    sc_nrc(s, sid, SC_NRC_BUSY_REPEAT_REQUEST);
    return;
  }
  switch (sid) {
    case SC_UDS_SID_SESSION_CONTROL: sc_svc_session(s, req, len); break;
    case SC_UDS_SID_ECU_RESET: sc_svc_reset(s, req, len); break;
    case SC_UDS_SID_SECURITY_ACCESS: sc_svc_security(s, req, len, now_ms); break;
    case SC_UDS_SID_READ_DID: sc_svc_read(s, req, len); break;
    case SC_UDS_SID_WRITE_DID: sc_svc_write(s, req, len, now_ms); break;
    case SC_UDS_SID_ROUTINE_CONTROL: sc_svc_routine(s, req, len, now_ms); break;
    case SC_UDS_SID_TESTER_PRESENT: sc_svc_tester_present(s, req, len); break;
    default: sc_nrc(s, sid, SC_NRC_SERVICE_NOT_SUPPORTED); break;
  }
}

void sc_uds_poll(sc_uds_server_t *s, uint32_t now_ms) {
  if (s->out_queued) {
    const sc_status_t st = s->cfg.send(s->cfg.send_ctx, s->out, s->out_len);
    if (st != SC_ERR_BUSY) {
      s->out_queued = 0;
      if (st != SC_OK) s->stats.send_errors++;
    }
  }
  if (s->pending) {
    /* The final response is built in s->out: wait until a queued response has left. */
    if (s->out_queued) return;
    const size_t off = s->pending_sid == SC_UDS_SID_ROUTINE_CONTROL ? 4u : 3u;
    const size_t cap = SC_UDS_MAX_MSG - off;
    size_t olen = 0;
    sc_nrc_t rc = s->cfg.ops->poll_pending(s->cfg.ops->ctx, s->out + off, cap, &olen);
    if (rc == SC_NRC_RESPONSE_PENDING) {
      if ((uint32_t)(now_ms - s->pending_78_ms) >= SC_UDS_PENDING_REPEAT_MS) {
        s->pending_78_ms = now_ms;
        sc_nrc(s, s->pending_sid, SC_NRC_RESPONSE_PENDING);
      }
      return;
    }
    s->pending = 0;
    s->last_request_ms = now_ms;
    if (rc == SC_NRC_POSITIVE_RESPONSE && olen > cap) rc = SC_NRC_RESPONSE_TOO_LONG;
    if (rc != SC_NRC_POSITIVE_RESPONSE) {
      sc_nrc(s, s->pending_sid, rc);
      return;
    }
    /* After a 0x78 the final positive response is sent even when suppression was asked
     * (ISO 14229-1 §8.7.1 / table 4). */
    s->out[0] = (uint8_t)(s->pending_sid + SC_UDS_POSITIVE_OFFSET);
    if (s->pending_sid == SC_UDS_SID_ROUTINE_CONTROL) {
      s->out[1] = s->pending_sub;
      sc_put_be16(s->out + 2, s->pending_id);
      sc_positive(s, 4u + olen, 0);
    } else {
      sc_put_be16(s->out + 1, s->pending_id);
      sc_positive(s, 3u, 0);
    }
    return;
  }
  if (s->session != SC_UDS_SESSION_DEFAULT &&
      (uint32_t)(now_ms - s->last_request_ms) >= SC_UDS_S3_MS) {
    s->stats.s3_timeouts++;
    sc_set_session(s, SC_UDS_SESSION_DEFAULT);
  }
}
