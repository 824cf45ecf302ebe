/* strapcal — UDS server (ISO 14229-1) and the SecurityAccess state it shares with the I2C target.
 *
 * The server holds the protocol logic; the device glue (firmware/core/src/device.c) supplies a
 * handler table (sc_uds_ops_t) for the data, the routines and the reset. The server is
 * transport-agnostic: feed it complete requests (e.g. from sc_isotp's on_rx) with
 * sc_uds_request, call sc_uds_poll regularly, and it emits responses through cfg.send (e.g.
 * sc_isotp_send). Single-threaded, poll-driven, no malloc; one 4095-byte response buffer.
 *
 * Policy (docs/protocol.md has the golden byte vectors):
 * - Sessions: default 0x01, programming 0x02, extended 0x03. Programming is entered from the
 *   extended or programming session only (from default: NRC 0x7E). Every session change locks
 *   SecurityAccess and calls ops.session_changed. Without a request for SC_UDS_S3_MS the server
 *   falls back to default (S3server; the timer is stopped while a request is pending).
 * - SecurityAccess 0x27 (level 1: 0x01 requestSeed / 0x02 sendKey) is not available in the
 *   default session (0x7F). Writes (0x2E) and routines (0x31) need an unlocked non-default
 *   session, else 0x33 (in the default session SecurityAccess is always locked).
 * - NRC checks follow ISO 14229-1 §7.5 figures 5-6: SID (0x11), SID in session (0x7F), minimum
 *   length (0x13), sub-function (0x12), sub-function in session (0x7E), then the service's own
 *   order (documented per service in docs/protocol.md).
 * - suppressPosRspMsgIndicationBit (0x80 of the sub-function) suppresses positive responses of
 *   0x10, 0x11, 0x27, 0x31 and 0x3E; negative responses are always sent; after an NRC 0x78 the
 *   final response is always sent (ISO 14229-1 §8.7.1).
 * - A handler may answer pending (SC_NRC_RESPONSE_PENDING): the server sends 7F SID 78 at once,
 *   repeats it every SC_UDS_PENDING_REPEAT_MS (< P2*server), and calls ops.poll_pending from
 *   sc_uds_poll until it gives the final answer. A request arriving meanwhile gets NRC 0x21.
 */
#ifndef SC_UDS_H
#define SC_UDS_H

#include <stddef.h>
#include <stdint.h>

#include "sc/protocol.h"
#include "sc/status.h"
#include "sc/wire.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SC_UDS_MAX_MSG SC_ISOTP_MAX_MSG
#define SC_UDS_MAX_READ_DIDS 16u       /* DIDs per ReadDataByIdentifier request */
#define SC_UDS_PENDING_REPEAT_MS 2000u /* resend 0x78 well inside P2*server (5000 ms) */

/* ------------------------------------------------------------------------------------------ */
/* SecurityAccess state, shared by every front-end (UDS server, I2C target) of one device, so
 * the failed-attempt counter, the lock-out and the seed counter are per device, not per bus.
 *
 * Seeds: seed = first 16 bytes of SHA-256("sc-seed" || pool || counter || now_ms || E), with
 * E = 32 fresh bytes from the entropy callback; pool is then replaced by
 * SHA-256("sc-pool" || pool || E). The counter makes two seeds of one boot differ even if the
 * entropy source repeated itself; the pool carries all entropy seen since init. A seed of all
 * zeros (reserved for "already unlocked") is never issued.
 * Key = first SC_UDS_KEY_LEN bytes of HMAC-SHA256(secret, seed), compared in constant time.
 * SC_UDS_SA_MAX_ATTEMPTS failed keys in a row -> 0x36 and a lock-out of SC_UDS_SA_LOCKOUT_MS
 * during which requestSeed and sendKey get 0x37; after it the counter restarts at 0. A valid
 * key resets the counter.
 *
 * Power-up delay (ISO 14229-1 §9.4, delay timer on power-up): the device
 * keeps the failed-attempt counter in its parameter store (sc/store.h) and hands it back with
 * sc_sa_power_up after every power-on. A device that left its last session with failed keys
 * (counter > 0) starts with the delay running: no seed (0x37) for SC_UDS_SA_POWERUP_DELAY_MS.
 * A power cycle is thus no way around the lock-out: at most SC_UDS_SA_MAX_ATTEMPTS keys per
 * delay, however often the unit is restarted. A device whose last key was valid (counter 0)
 * answers at once. `changed` tells the device glue that the counter moved (a key was checked)
 * and must be stored again. */
typedef struct {
  uint8_t secret[SC_UDS_SECRET_LEN];
  sc_status_t (*entropy)(void *ctx, uint8_t *buf, uint32_t len);
  void *entropy_ctx;
  uint8_t pool[32];
  uint32_t seed_counter; /* seeds issued since init */
  uint8_t failed;        /* failed keys in a row */
  uint8_t locked_out;    /* lock-out running */
  uint32_t lockout_start_ms;
  uint8_t changed; /* failed changed by a key check since the glue last stored it */
} sc_sa_t;

#define SC_UDS_SA_POWERUP_DELAY_MS SC_UDS_SA_LOCKOUT_MS

/* Copy the secret and mix the first entropy into the pool. entropy is required (SC_ERR_ARG);
 * an entropy error is returned (the state is still usable: seeds then fail with 0x22 until the
 * source works). */
sc_status_t sc_sa_init(sc_sa_t *sa, const uint8_t secret[SC_UDS_SECRET_LEN],
                       sc_status_t (*entropy)(void *ctx, uint8_t *buf, uint32_t len),
                       void *entropy_ctx, uint32_t now_ms);

/* A fresh seed. SC_NRC_POSITIVE_RESPONSE, SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED during the
 * lock-out, SC_NRC_CONDITIONS_NOT_CORRECT when the entropy source fails. */
sc_nrc_t sc_sa_new_seed(sc_sa_t *sa, uint32_t now_ms, uint8_t seed[SC_UDS_SEED_LEN]);

/* Check a key against the seed that was issued: SC_NRC_POSITIVE_RESPONSE (counter reset),
 * SC_NRC_INVALID_KEY, SC_NRC_EXCEEDED_ATTEMPTS (this failure started the lock-out) or
 * SC_NRC_REQUIRED_TIME_DELAY_NOT_EXPIRED (lock-out running; the key is not even checked). */
sc_nrc_t sc_sa_check_key(sc_sa_t *sa, uint32_t now_ms, const uint8_t seed[SC_UDS_SEED_LEN],
                         const uint8_t key[SC_UDS_KEY_LEN]);

/* 1 while the lock-out delay runs (ends it when expired). */
int sc_sa_locked_out(sc_sa_t *sa, uint32_t now_ms);

/* After power-on: the failed-attempt counter kept in the store. failed > 0 starts the
 * power-up delay (SC_UDS_SA_POWERUP_DELAY_MS from now_ms). */
void sc_sa_power_up(sc_sa_t *sa, uint8_t failed, uint32_t now_ms);

/* The key for a seed: first SC_UDS_KEY_LEN bytes of HMAC-SHA256(secret, seed). Used by the
 * server and by the host client. */
void sc_sa_compute_key(const uint8_t secret[SC_UDS_SECRET_LEN], const uint8_t seed[SC_UDS_SEED_LEN],
                       uint8_t key[SC_UDS_KEY_LEN]);

/* ------------------------------------------------------------------------------------------ */
/* Handler table supplied by the device glue. Every handler returns an NRC wire value:
 * SC_NRC_POSITIVE_RESPONSE (0) = done, SC_NRC_RESPONSE_PENDING (0x78) = started, answer comes
 * from poll_pending, anything else = that NRC is sent. */

#define SC_UDS_DID_READ 0x01u        /* readable with 0x22 */
#define SC_UDS_DID_WRITE 0x02u       /* writable with 0x2E (always needs an unlocked session) */
#define SC_UDS_DID_READ_SECURE 0x04u /* reading also needs an unlocked non-default session */

typedef struct {
  uint16_t did;
  uint8_t access;     /* SC_UDS_DID_* */
  uint16_t write_len; /* exact length of a write's data record; 0 = any 1..4092 bytes */
} sc_uds_did_desc_t;

typedef struct {
  void *ctx; /* passed to every handler */

  const sc_uds_did_desc_t *dids; /* the DIDs the device knows (others: 0x31) */
  size_t did_count;
  const uint16_t *rids; /* the routine ids the device knows (others: 0x31) */
  size_t rid_count;

  /* Read a DID's data record into buf[0..cap), set *len. Synchronous: 0, or an NRC such as
   * 0x22 (conditions) or 0x31; pending is not allowed here (it is answered 0x10). */
  sc_nrc_t (*read_did)(void *ctx, uint16_t did, uint8_t *buf, size_t cap, size_t *len);
  /* Write a DID (length already checked against write_len, session and security checked).
   * E.g. 0x31 when the image does not decode/validate, 0x72 when the store failed, 0x22 when
   * busy, 0x78 when the flash write runs in the background. */
  sc_nrc_t (*write_did)(void *ctx, uint16_t did, const uint8_t *data, size_t len);
  /* RoutineControl: sub = SC_UDS_ROUTINE_START/STOP/RESULTS, rid from rids, the option record
   * opt[0..opt_len). Write the status record (may be empty) to out[0..cap), set *out_len.
   * E.g. 0x22 (sensor moving), 0x24 (results before start / stop when not running), 0x13
   * (bad option length), 0x31 (option out of range), 0x78 (running, answer later). */
  sc_nrc_t (*routine)(void *ctx, uint8_t sub, uint16_t rid, const uint8_t *opt, size_t opt_len,
                      uint8_t *out, size_t cap, size_t *out_len);
  /* Called from sc_uds_poll / sc_i2c_poll after a handler answered 0x78: 0x78 while still
   * busy, else the final answer; for a routine the status record goes to out as above (for a
   * write out is unused). At most one operation is pending per device. */
  sc_nrc_t (*poll_pending)(void *ctx, uint8_t *out, size_t cap, size_t *out_len);
  /* ECUReset accepted (type SC_UDS_RESET_HARD or _SOFT): 0 or 0x22. Called before the
   * positive response is queued: the glue performs the reset only after the response has left
   * (e.g. when sc_isotp_tx_busy() is 0) and then re-initialises the server. */
  sc_nrc_t (*ecu_reset)(void *ctx, uint8_t type);
  /* Optional (may be NULL): the active session changed (request or S3 timeout). */
  void (*session_changed)(void *ctx, uint8_t session);
} sc_uds_ops_t;

typedef struct {
  const sc_uds_ops_t *ops;
  sc_sa_t *sa;
  /* Emit one response message (1..4095 bytes, copied by the callee). SC_ERR_BUSY: the server
   * keeps it and retries from sc_uds_poll. Required. */
  sc_status_t (*send)(void *ctx, const uint8_t *msg, size_t len);
  void *send_ctx;
} sc_uds_config_t;

typedef struct {
  uint32_t requests;
  uint32_t positive;
  uint32_t negative; /* NRC responses sent, 0x78 included */
  uint32_t suppressed;
  uint32_t s3_timeouts;
  uint32_t send_errors; /* responses dropped because send failed with other than BUSY */
} sc_uds_stats_t;

/* All fields private. */
typedef struct {
  sc_uds_config_t cfg;
  sc_uds_stats_t stats;
  uint8_t session;  /* SC_UDS_SESSION_* */
  uint8_t unlocked; /* SecurityAccess level 1 unlocked in this session */
  uint8_t seed_valid;
  uint8_t seed[SC_UDS_SEED_LEN];
  uint32_t last_request_ms; /* S3 reference */
  /* pending operation (after a handler answered 0x78) */
  uint8_t pending;
  uint8_t pending_sid;
  uint8_t pending_sub; /* routine sub-function */
  uint16_t pending_id; /* DID or RID */
  uint32_t pending_78_ms;
  /* output slot: a response refused with SC_ERR_BUSY */
  uint8_t out_queued;
  uint16_t out_len;
  uint8_t out[SC_UDS_MAX_MSG];
} sc_uds_server_t;

/* Initialise: default session, locked, nothing pending. SC_ERR_ARG for a missing ops, sa,
 * send, read_did, write_did, routine, poll_pending or ecu_reset. */
sc_status_t sc_uds_init(sc_uds_server_t *s, const sc_uds_config_t *cfg, uint32_t now_ms);

/* Handle one complete request (physical addressing). The response, if any, is emitted through
 * cfg.send before this returns (or queued when send is busy). */
void sc_uds_request(sc_uds_server_t *s, const uint8_t *req, size_t len, uint32_t now_ms);

/* S3 timeout, pending operations and their 0x78 repeats, queued output. */
void sc_uds_poll(sc_uds_server_t *s, uint32_t now_ms);

/* The active session (SC_UDS_SESSION_*) and whether SecurityAccess is unlocked. */
uint8_t sc_uds_session(const sc_uds_server_t *s);
int sc_uds_unlocked(const sc_uds_server_t *s);
/* 1 while a response waits for the transport (send answered SC_ERR_BUSY) or an operation is
 * pending: an ECU reset must wait until this is 0 and the transport is idle. */
int sc_uds_busy(const sc_uds_server_t *s);

/* sc_nrc_name (the ISO 14229-1 annex A names) is in sc/wire.h, shared with the host. */

#ifdef __cplusplus
}
#endif

#endif /* SC_UDS_H */
