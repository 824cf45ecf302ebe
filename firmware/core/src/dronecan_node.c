/* strapcal — the DroneCAN node (sc/dronecan.h): NodeStatus at 1 Hz, the services GetNodeInfo,
 * param.GetSet, param.ExecuteOpcode and RestartNode, RawIMU, and dynamic node id allocation as a
 * client (DroneCAN specification, uavcan.protocol.dynamic_node_id.Allocation): anonymous
 * requests every 600..1000 ms with the first 6 bytes of the unique id, follow-ups 0..400 ms
 * after each allocator answer that matches what was sent so far, the id taken when the allocator
 * has echoed all 16 bytes.
 */
#include "dronecan_int.h"

#define SC_DCAN_PRIO_ALLOC 30u /* allocation requests: low, as the specification advises */

static uint32_t sc_now(const sc_dcan_node_t *n) { return n->app.now_ms(n->app.ctx); }

/* xorshift32 for the allocation delays and discriminators (seeded with the unique id). */
static uint32_t sc_rand(sc_dcan_node_t *n) {
  uint32_t x = n->alloc_rand;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  n->alloc_rand = x != 0u ? x : 1u;
  return n->alloc_rand;
}

sc_status_t sc_dcan_node_init(sc_dcan_node_t *n, const sc_dcan_app_t *app,
                              const sc_dcan_node_config_t *cfg) {
  if (n == 0 || app == 0 || cfg == 0 || app->send == 0 || app->now_ms == 0 || app->status == 0 ||
      app->info == 0 || app->param_get == 0 || app->param_set == 0 || app->opcode == 0 ||
      app->restart == 0 || cfg->node_id > 127u)
    return SC_ERR_ARG;
  uint8_t *p = (uint8_t *)n;
  for (size_t i = 0; i < sizeof *n; ++i) p[i] = 0;
  n->app = *app;
  n->cfg = *cfg;
  n->node_id = cfg->node_id;
  n->boot_ms = sc_now(n);
  n->last_status_ms = n->boot_ms - 1000u; /* the first NodeStatus at the first poll */
  n->alloc_rand = ((uint32_t)sc_dcan_crc16(0xFFFFu, cfg->unique_id, 8) << 16) |
                  sc_dcan_crc16(0xFFFFu, cfg->unique_id + 8, 8);
  if (n->alloc_rand == 0u) n->alloc_rand = 1u;
  n->alloc_next_ms = n->boot_ms + 600u + sc_rand(n) % 401u;
  return SC_OK;
}

uint8_t sc_dcan_node_id(const sc_dcan_node_t *n) { return n->node_id; }
const sc_dcan_stats_t *sc_dcan_node_stats(const sc_dcan_node_t *n) { return &n->stats; }

static void sc_dcan_status_now(sc_dcan_node_t *n, sc_dcan_node_status_t *st) {
  n->app.status(n->app.ctx, st);
  st->uptime_sec = (sc_now(n) - n->boot_ms) / 1000u;
}

static uint64_t sc_dcan_served(const sc_dcan_node_t *n, uint8_t service, uint8_t request,
                               uint16_t dtid) {
  if (!service) return (n->node_id == 0u && dtid == SC_DCAN_ALLOC_ID) ? SC_DCAN_ALLOC_SIG : 0u;
  if (!request) return 0u;
  switch (dtid) {
    case SC_DCAN_GETNODEINFO_ID: return SC_DCAN_GETNODEINFO_SIG;
    case SC_DCAN_GETSET_ID: return SC_DCAN_GETSET_SIG;
    case SC_DCAN_OPCODE_ID: return SC_DCAN_OPCODE_SIG;
    case SC_DCAN_RESTARTNODE_ID: return SC_DCAN_RESTARTNODE_SIG;
    default: return 0u;
  }
}

uint64_t sc_dcan_node_wants(const sc_dcan_node_t *n, uint8_t service, uint8_t request,
                            uint16_t dtid) {
  const uint64_t sig = sc_dcan_served(n, service, request, dtid);
  if (sig != 0u || n->app.client_wants == 0) return sig;
  return n->app.client_wants(n->app.ctx, service, request, dtid);
}

/* ---- services ----------------------------------------------------------------------------------
 */

static int sc_dcan_name_eq(const sc_dcan_getset_resp_t *r, const sc_dcan_getset_req_t *q) {
  if (r->name_len != q->name_len) return 0;
  for (unsigned i = 0; i < q->name_len; ++i)
    if (r->name[i] != q->name[i]) return 0;
  return 1;
}

/* GetSet: by name when one is given, else by index; a set value goes to the application first,
 * and the answer is the value after it (unchanged when refused: GetSet has no error field). */
static void sc_dcan_getset(sc_dcan_node_t *n, const sc_dcan_getset_req_t *q,
                           sc_dcan_getset_resp_t *r) {
  uint16_t index = q->index;
  if (q->name_len > 0u) {
    for (index = 0; index < 8191u; ++index) {
      n->app.param_get(n->app.ctx, index, r);
      if (r->name_len == 0u || sc_dcan_name_eq(r, q)) break;
    }
  }
  n->app.param_get(n->app.ctx, index, r);
  if (r->name_len == 0u) return;
  if (q->value.kind != SC_DCAN_VAL_EMPTY) {
    (void)n->app.param_set(n->app.ctx, index, &q->value);
    n->app.param_get(n->app.ctx, index, r);
  }
}

static void sc_dcan_respond(sc_dcan_node_t *n, const sc_dcan_rx_slot_t *k, uint8_t prio,
                            uint64_t sig, const uint8_t *payload, size_t len) {
  const uint32_t id = sc_dcan_srv_id(prio, (uint8_t)k->dtid, 0, k->src, n->node_id);
  (void)sc_dcan_send_transfer(n, id, sig, k->tid, payload, len);
}

static void sc_dcan_service(sc_dcan_node_t *n, const sc_dcan_rx_slot_t *k, uint8_t prio,
                            const uint8_t *in, size_t len) {
  uint8_t *out = n->scratch;
  size_t out_len = 0;
  switch (k->dtid) {
    case SC_DCAN_GETNODEINFO_ID: {
      sc_dcan_node_info_t info;
      n->app.info(n->app.ctx, &info);
      sc_dcan_status_now(n, &info.status);
      if (sc_dcan_enc_node_info(&info, out, sizeof n->scratch, &out_len) == SC_OK)
        sc_dcan_respond(n, k, prio, SC_DCAN_GETNODEINFO_SIG, out, out_len);
      return;
    }
    case SC_DCAN_GETSET_ID: {
      sc_dcan_getset_req_t q;
      sc_dcan_getset_resp_t r;
      if (sc_dcan_dec_getset_req(in, len, &q) != SC_OK) return;
      r.name_len = 0;
      r.value.kind = r.def.kind = r.max.kind = r.min.kind = SC_DCAN_VAL_EMPTY;
      sc_dcan_getset(n, &q, &r);
      if (r.name_len == 0u) r.value.kind = r.def.kind = r.max.kind = r.min.kind = SC_DCAN_VAL_EMPTY;
      if (sc_dcan_enc_getset_resp(&r, out, sizeof n->scratch, &out_len) == SC_OK)
        sc_dcan_respond(n, k, prio, SC_DCAN_GETSET_SIG, out, out_len);
      return;
    }
    case SC_DCAN_OPCODE_ID: {
      uint8_t op = 0;
      int64_t arg = 0;
      if (sc_dcan_dec_opcode_req(in, len, &op, &arg) != SC_OK) return;
      const uint8_t ok = (uint8_t)(n->app.opcode(n->app.ctx, op) != 0);
      if (sc_dcan_enc_opcode_resp(0, ok, out, sizeof n->scratch, &out_len) == SC_OK)
        sc_dcan_respond(n, k, prio, SC_DCAN_OPCODE_SIG, out, out_len);
      return;
    }
    case SC_DCAN_RESTARTNODE_ID: {
      if (len != 5u) return;
      uint64_t magic = 0;
      for (unsigned i = 0; i < 5u; ++i) magic |= (uint64_t)in[i] << (8u * i);
      const uint8_t ok = (uint8_t)(magic == SC_DCAN_RESTART_MAGIC);
      out[0] = (uint8_t)(ok ? 0x80u : 0u); /* bool ok: the first bit */
      sc_dcan_respond(n, k, prio, SC_DCAN_RESTARTNODE_SIG, out, 1);
      if (ok) n->app.restart(n->app.ctx);
      return;
    }
    default: return;
  }
}

/* ---- dynamic node id allocation ---------------------------------------------------------------
 */

static void sc_dcan_alloc_send(sc_dcan_node_t *n) {
  const uint8_t got = n->alloc_got;
  size_t m = 16u - got;
  if (m > 6u) m = 6u;
  uint8_t p[7];
  size_t len = 0;
  if (sc_dcan_enc_alloc(0, got == 0u, n->cfg.unique_id + got, m, p, sizeof p, &len) != SC_OK)
    return;
  /* Anonymous: source 0, a random discriminator in bits 23..10, data type id's low 2 bits. */
  const uint32_t disc = (sc_dcan_crc16(0xFFFFu, p, len) ^ sc_rand(n)) & 0x3FFFu;
  const uint32_t id = ((uint32_t)SC_DCAN_PRIO_ALLOC << 24) | (disc << 10) |
                      ((uint32_t)(SC_DCAN_ALLOC_ID & 3u) << 8);
  if (sc_dcan_send_transfer(n, id, SC_DCAN_ALLOC_SIG, n->tid_alloc, p, len) == SC_OK)
    n->tid_alloc = (uint8_t)((n->tid_alloc + 1u) & 0x1Fu);
}

static void sc_dcan_alloc_answer(sc_dcan_node_t *n, const uint8_t *in, size_t len) {
  uint8_t id = 0, first = 0, uid[16];
  size_t uid_len = 0;
  const uint32_t now = sc_now(n);
  if (sc_dcan_dec_alloc(in, len, &id, &first, uid, &uid_len) != SC_OK) return;
  int match = uid_len > 0u;
  for (size_t i = 0; i < uid_len && match; ++i) match = uid[i] == n->cfg.unique_id[i];
  if (!match) {
    /* Another node's allocation: start again, after a fresh request period. */
    n->alloc_got = 0;
    n->alloc_next_ms = now + 600u + sc_rand(n) % 401u;
    return;
  }
  if (uid_len == 16u) {
    if (id >= 1u && id <= 125u) n->node_id = id;
    return;
  }
  n->alloc_got = (uint8_t)uid_len;
  n->alloc_next_ms = now + sc_rand(n) % 401u;
}

void sc_dcan_node_on_transfer(sc_dcan_node_t *n, const sc_dcan_rx_slot_t *key,
                              const uint8_t *payload, size_t len) {
  if (sc_dcan_served(n, key->service, key->request, key->dtid) == 0u) {
    if (n->app.client_transfer != 0) n->app.client_transfer(n->app.ctx, key, payload, len);
    return;
  }
  if (!key->service) {
    if (key->src != 0u) sc_dcan_alloc_answer(n, payload, len);
    return;
  }
  /* The response goes out with the request's priority, to its source, with its transfer id. */
  sc_dcan_service(n, key, key->prio, payload, len);
}

void sc_dcan_node_poll(sc_dcan_node_t *n) {
  const uint32_t now = sc_now(n);
  sc_dcan_transport_poll(n, now);
  if (n->node_id == 0u) {
    if ((int32_t)(now - n->alloc_next_ms) >= 0) {
      sc_dcan_alloc_send(n);
      /* Without an answer the whole exchange restarts after the request period. */
      n->alloc_next_ms = now + 600u + sc_rand(n) % 401u;
      if (n->alloc_got != 0u) n->alloc_got = 0;
    }
    return;
  }
  if (now - n->last_status_ms < 1000u) return;
  n->last_status_ms = now;
  sc_dcan_node_status_t st;
  sc_dcan_status_now(n, &st);
  uint8_t p[7];
  size_t len = 0;
  if (sc_dcan_enc_node_status(&st, p, sizeof p, &len) != SC_OK) return;
  const uint32_t id = sc_dcan_msg_id(n->cfg.priority_status, SC_DCAN_NODESTATUS_ID, n->node_id);
  if (sc_dcan_send_transfer(n, id, SC_DCAN_NODESTATUS_SIG, n->tid_status, p, len) == SC_OK)
    n->tid_status = (uint8_t)((n->tid_status + 1u) & 0x1Fu);
}

sc_status_t sc_dcan_node_publish_rawimu(sc_dcan_node_t *n, const sc_dcan_rawimu_t *m) {
  if (n->node_id == 0u) return SC_ERR_STATE;
  uint8_t p[64];
  size_t len = 0;
  const sc_status_t st = sc_dcan_enc_rawimu(m, p, sizeof p, &len);
  if (st != SC_OK) return st;
  const uint32_t id = sc_dcan_msg_id(n->cfg.priority_rawimu, SC_DCAN_RAWIMU_ID, n->node_id);
  const sc_status_t s2 = sc_dcan_send_transfer(n, id, SC_DCAN_RAWIMU_SIG, n->tid_rawimu, p, len);
  if (s2 != SC_OK) return s2;
  n->tid_rawimu = (uint8_t)((n->tid_rawimu + 1u) & 0x1Fu);
  n->stats.rawimu_published++;
  return SC_OK;
}
