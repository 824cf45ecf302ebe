/* libFuzzer harness: the DroneCAN receiver (sc/dronecan.h: reassembly, transfer CRC, the
 * services' decoders, allocation answers). The first byte selects the node id (0: allocating)
 * and how often the mailbox is full; then records [ctl][sel][dlc bytes]: ctl bits 0-3 = DLC
 * (clamped 1..8), bits 4-5 = identifier kind (0 a request to the node from source sel & 0x7F with
 * data type GetSet, 1 the same with data type sel (any service), 2 an allocation message from
 * node sel, 3 a 29-bit identifier of 4 more bytes), bits 6-7 = time step (x 700 ms, so the
 * reassembly timeout fires). A payload-sized record is also fed straight to the decoders.
 * Invariants: every frame sent is extended, 1..8 bytes, carries a tail byte whose transfer id is
 * in range; the application sees only parameter indices the node asked for; a node id stays
 * 0..125. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "sc/dronecan.h"

static sc_dcan_node_t g_node;
static uint32_t g_now;
static uint32_t g_busy_every, g_calls;

static sc_status_t fz_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc) {
  (void)ctx;
  if ((id & SC_CAN_ID_EXT) == 0u || dlc == 0u || dlc > 8u) abort();
  volatile uint8_t sink = data[dlc - 1u]; /* the tail byte is readable */
  (void)sink;
  if (g_busy_every != 0u && (++g_calls % g_busy_every) == 0u) return SC_ERR_BUSY;
  return SC_OK;
}
static uint32_t fz_now(void *ctx) {
  (void)ctx;
  return g_now;
}
static void fz_status(void *ctx, sc_dcan_node_status_t *st) {
  (void)ctx;
  memset(st, 0, sizeof *st);
}
static void fz_info(void *ctx, sc_dcan_node_info_t *info) {
  (void)ctx;
  memset(info, 0, sizeof *info);
  memcpy(info->name, "fuzz", 5);
}
static void fz_get(void *ctx, uint16_t index, sc_dcan_getset_resp_t *r) {
  (void)ctx;
  memset(r, 0, sizeof *r);
  if (index > 8191u) abort();
  if (index >= 3u) return;
  r->name_len = 3;
  memcpy(r->name, index == 0u ? "p.a" : index == 1u ? "p.b" : "p.c", 3);
  r->value.kind = (uint8_t)(index + 1u); /* INT, REAL, BOOL */
  r->value.i = 1;
}
static int fz_set(void *ctx, uint16_t index, const sc_dcan_value_t *v) {
  (void)ctx;
  if (index >= 3u || v->kind > SC_DCAN_VAL_STRING || v->str_len > SC_DCAN_PARAM_STR_MAX) abort();
  return 0;
}
static int fz_opcode(void *ctx, uint8_t op) {
  (void)ctx;
  return op == 0u;
}
static void fz_restart(void *ctx) { (void)ctx; }

static void fz_decoders(const uint8_t *p, size_t n) {
  sc_dcan_getset_req_t q;
  if (sc_dcan_dec_getset_req(p, n, &q) == SC_OK &&
      (q.name_len > SC_DCAN_PARAM_NAME_MAX || q.value.str_len > SC_DCAN_PARAM_STR_MAX))
    abort();
  uint8_t op, id, first, uid[16];
  int64_t arg;
  size_t uid_len = 0;
  (void)sc_dcan_dec_opcode_req(p, n, &op, &arg);
  if (sc_dcan_dec_alloc(p, n, &id, &first, uid, &uid_len) == SC_OK && (uid_len > 16u || id > 127u))
    abort();
  /* The client's directions (the host's dronecan: port receives these from the bus). */
  static sc_dcan_node_info_t info;
  if (sc_dcan_dec_node_info(p, n, &info) == SC_OK && info.name[SC_DCAN_NAME_MAX] != '\0') abort();
  static sc_dcan_getset_resp_t r;
  if (sc_dcan_dec_getset_resp(p, n, &r) == SC_OK &&
      (r.name_len > SC_DCAN_PARAM_NAME_MAX || r.value.str_len > SC_DCAN_PARAM_STR_MAX ||
       r.max.kind > SC_DCAN_VAL_REAL || r.min.kind > SC_DCAN_VAL_REAL))
    abort();
  sc_dcan_rawimu_t m;
  sc_dcan_node_status_t st;
  uint8_t ok = 0;
  (void)sc_dcan_dec_rawimu(p, n, &m);
  (void)sc_dcan_dec_node_status(p, n, &st);
  (void)sc_dcan_dec_opcode_resp(p, n, &arg, &ok);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1u) return 0;
  const sc_dcan_app_t app = {0,      fz_send,   fz_now,     fz_status, fz_info, fz_get,
                             fz_set, fz_opcode, fz_restart, 0,         0};
  sc_dcan_node_config_t cfg;
  memset(&cfg, 0, sizeof cfg);
  cfg.node_id = (data[0] & 1u) ? 0u : 42u;
  for (unsigned i = 0; i < 16u; ++i) cfg.unique_id[i] = (uint8_t)i;
  cfg.priority_status = 16;
  cfg.priority_rawimu = 8;
  g_now = 0;
  g_calls = 0;
  g_busy_every = (data[0] >> 1) & 7u;
  if (sc_dcan_node_init(&g_node, &app, &cfg) != SC_OK) abort();
  fz_decoders(data + 1, size - 1u);
  size_t pos = 1;
  while (pos + 2u <= size) {
    const uint8_t ctl = data[pos], sel = data[pos + 1u];
    pos += 2u;
    uint8_t dlc = (uint8_t)(ctl & 0x0Fu);
    if (dlc > 8u) dlc = 8u;
    if (dlc == 0u) dlc = 1u;
    uint32_t id;
    switch ((ctl >> 4) & 3u) {
      case 0: id = sc_dcan_srv_id(20, SC_DCAN_GETSET_ID, 1, 42, sel & 0x7Fu); break;
      case 1: id = sc_dcan_srv_id(20, sel, 1, 42, 100); break;
      case 2: id = sc_dcan_msg_id(20, SC_DCAN_ALLOC_ID, sel & 0x7Fu); break;
      default:
        if (pos + 4u > size) return 0;
        id = (uint32_t)data[pos] | ((uint32_t)data[pos + 1u] << 8) |
             ((uint32_t)data[pos + 2u] << 16) | ((uint32_t)(data[pos + 3u] & 0x1Fu) << 24);
        pos += 4u;
    }
    if (pos + dlc > size) return 0;
    sc_dcan_node_on_frame(&g_node, id | SC_CAN_ID_EXT, data + pos, dlc);
    pos += dlc;
    g_now += ((ctl >> 6) & 3u) * 700u;
    sc_dcan_node_poll(&g_node);
    if (sc_dcan_node_id(&g_node) > 125u) abort();
  }
  return 0;
}
