/* strapcal — a DroneCAN (UAVCAN v0) node on classic CAN, beside UDS on the same bus.
 *
 * Three layers, all C99, no malloc, no OS, caller-allocated state:
 *   - DSDL serialisation (dronecan_dsdl.c): the bit stream of the DroneCAN specification (bits
 *     MSB first, multi-byte scalars little-endian, the last partial byte holding the top bits),
 *     float16/float32 from fixed point by integer arithmetic (the rounding of libuavcan's
 *     float16 conversion, which the Python stack uses too), and the messages this node speaks.
 *   - Transport (dronecan.c): 29-bit identifiers, tail byte (start, end, toggle, transfer id),
 *     the transfer CRC (CRC-16-CCITT-FALSE seeded with the data type signature) of multi-frame
 *     transfers, reassembly per source node, data type and transfer id, a transmit queue.
 *   - Node (dronecan_node.c): NodeStatus at 1 Hz, GetNodeInfo, param.GetSet,
 *     param.ExecuteOpcode, RestartNode, RawIMU, dynamic node id allocation as a client. The
 *     parameters themselves belong to the application (sc_dcan_app_t): the device glue
 *     (device_dcan.c) documents its set in docs/protocol.md ("DroneCAN node").
 *
 * Frames reach the node and leave it with the identifier flag SC_CAN_ID_EXT (sc/port.h) set:
 * a 29-bit frame. 11-bit frames (ISO-TP, the stream) are never the node's.
 * Data type ids and signatures: the DroneCAN DSDL (uavcan.* namespace), checked against the
 * Python stack's definitions by tests/unit/test_dronecan.cpp and its golden vectors.
 */
#ifndef SC_DRONECAN_H
#define SC_DRONECAN_H

#include <stddef.h>
#include <stdint.h>

#include "sc/port.h"
#include "sc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- data types (id, signature) ------------------------------------------------------------ */
#define SC_DCAN_NODESTATUS_ID 341u
#define SC_DCAN_NODESTATUS_SIG 0x0F0868D0C1A7C6F1ull
#define SC_DCAN_GETNODEINFO_ID 1u
#define SC_DCAN_GETNODEINFO_SIG 0xEE468A8121C46A9Eull
#define SC_DCAN_RESTARTNODE_ID 5u
#define SC_DCAN_RESTARTNODE_SIG 0x569E05394A3017F0ull
#define SC_DCAN_RESTART_MAGIC 0xACCE551B1Eull
#define SC_DCAN_GETSET_ID 11u
#define SC_DCAN_GETSET_SIG 0xA7B622F939D1A4D5ull
#define SC_DCAN_OPCODE_ID 10u
#define SC_DCAN_OPCODE_SIG 0x3B131AC5EB69D2CDull
#define SC_DCAN_ALLOC_ID 1u
#define SC_DCAN_ALLOC_SIG 0x0B2A812620A11D40ull
#define SC_DCAN_RAWIMU_ID 1003u
#define SC_DCAN_RAWIMU_SIG 0x8280632C40E574B5ull

#define SC_DCAN_MAX_TRANSFER 256u /* longest payload received or sent (GetSet: <= 238) */
#define SC_DCAN_RX_SLOTS 3u       /* transfers reassembled at once */
#define SC_DCAN_TXQ_FRAMES 48u    /* frames queued while the mailbox is full */
#define SC_DCAN_NAME_MAX 80u
#define SC_DCAN_PARAM_NAME_MAX 92u
#define SC_DCAN_PARAM_STR_MAX 128u
#define SC_DCAN_RX_TIMEOUT_MS 2000u /* transfer-id timeout of the specification */

/* NodeStatus health and mode (uavcan.protocol.NodeStatus). */
#define SC_DCAN_HEALTH_OK 0u
#define SC_DCAN_HEALTH_WARNING 1u
#define SC_DCAN_HEALTH_ERROR 2u
#define SC_DCAN_HEALTH_CRITICAL 3u
#define SC_DCAN_MODE_OPERATIONAL 0u
#define SC_DCAN_MODE_INITIALIZATION 1u
#define SC_DCAN_MODE_MAINTENANCE 2u

/* ---- DSDL bit stream ------------------------------------------------------------------------ */
typedef struct {
  uint8_t *buf;        /* the bytes written (NULL for a reader) */
  const uint8_t *rbuf; /* the bytes read */
  size_t cap_bits;
  size_t bit;     /* next bit to write / read */
  uint8_t failed; /* a write beyond cap or a read beyond the end */
} sc_dcan_bits_t;

void sc_dcan_bits_init(sc_dcan_bits_t *b, uint8_t *buf, size_t cap_bytes);
/* A reader over bytes it never writes (sc_dcan_put on it fails). */
void sc_dcan_bits_init_read(sc_dcan_bits_t *b, const uint8_t *in, size_t len_bytes);
/* The bytes used so far (rounded up). */
size_t sc_dcan_bits_len(const sc_dcan_bits_t *b);
void sc_dcan_put(sc_dcan_bits_t *b, unsigned len, uint64_t v); /* len 1..64 */
uint64_t sc_dcan_get(sc_dcan_bits_t *b, unsigned len);         /* unsigned */
int64_t sc_dcan_get_signed(sc_dcan_bits_t *b, unsigned len);

/* IEEE binary32 bits of num / (den * 2^frac), rounded to nearest even (den >= 1). */
uint32_t sc_dcan_f32_bits(int64_t num, uint32_t den, unsigned frac);
/* binary16 bits of a binary32 value as the Python stack converts it (libuavcan's algorithm:
 * round on the 13th bit; in the float16 subnormal range its integer arithmetic adds 0x1001). */
uint16_t sc_dcan_f16_from_f32(uint32_t f32);

/* ---- messages ------------------------------------------------------------------------------- */
typedef struct {
  uint32_t uptime_sec;
  uint8_t health, mode, sub_mode;
  uint16_t vendor_status;
} sc_dcan_node_status_t;

typedef struct {
  sc_dcan_node_status_t status;
  uint8_t sw_major, sw_minor;
  uint8_t sw_flags;    /* optional_field_flags: 1 vcs_commit valid, 2 image_crc valid */
  uint32_t vcs_commit; /* optional field 1 */
  uint64_t image_crc;  /* optional field 2 */
  uint8_t hw_major, hw_minor;
  uint8_t unique_id[16];
  char name[SC_DCAN_NAME_MAX + 1]; /* NUL-terminated */
} sc_dcan_node_info_t;

/* uavcan.protocol.param.Value (and NumericValue: tags 0..2 only). */
typedef enum {
  SC_DCAN_VAL_EMPTY = 0,
  SC_DCAN_VAL_INT = 1,
  SC_DCAN_VAL_REAL = 2, /* binary32 bits in f32 */
  SC_DCAN_VAL_BOOL = 3,
  SC_DCAN_VAL_STRING = 4
} sc_dcan_val_kind_t;

typedef struct {
  uint8_t kind; /* sc_dcan_val_kind_t */
  uint8_t str_len;
  int64_t i; /* INT, BOOL (0/1) */
  uint32_t f32;
  uint8_t str[SC_DCAN_PARAM_STR_MAX];
} sc_dcan_value_t;

typedef struct {
  uint16_t index;
  sc_dcan_value_t value;
  uint8_t name_len;
  uint8_t name[SC_DCAN_PARAM_NAME_MAX];
} sc_dcan_getset_req_t;

typedef struct {
  sc_dcan_value_t value, def, max, min; /* max/min: EMPTY, INT or REAL */
  uint8_t name_len;                     /* 0: no such parameter */
  uint8_t name[SC_DCAN_PARAM_NAME_MAX];
} sc_dcan_getset_resp_t;

typedef struct {
  uint64_t timestamp_us;         /* uint56 */
  uint32_t interval_f32;         /* seconds */
  uint16_t rate_latest_f16[3];   /* rad/s */
  uint32_t rate_integral_f32[3]; /* rad */
  uint16_t acc_latest_f16[3];    /* m/s^2 */
  uint32_t acc_integral_f32[3];  /* m/s */
} sc_dcan_rawimu_t;

/* Encoders: the payload into out[0..cap), its length in *len; SC_ERR_BUF when it does not fit.
 * Decoders: SC_ERR_LENGTH for a payload too short or too long. */
sc_status_t sc_dcan_enc_node_status(const sc_dcan_node_status_t *m, uint8_t *out, size_t cap,
                                    size_t *len);
sc_status_t sc_dcan_enc_node_info(const sc_dcan_node_info_t *m, uint8_t *out, size_t cap,
                                  size_t *len);
sc_status_t sc_dcan_dec_getset_req(const uint8_t *in, size_t len, sc_dcan_getset_req_t *m);
sc_status_t sc_dcan_enc_getset_resp(const sc_dcan_getset_resp_t *m, uint8_t *out, size_t cap,
                                    size_t *len);
sc_status_t sc_dcan_enc_rawimu(const sc_dcan_rawimu_t *m, uint8_t *out, size_t cap, size_t *len);
/* ExecuteOpcode request {uint8 opcode, int48 argument}; response {int48 argument, bool ok}. */
sc_status_t sc_dcan_dec_opcode_req(const uint8_t *in, size_t len, uint8_t *opcode, int64_t *arg);
sc_status_t sc_dcan_enc_opcode_resp(int64_t arg, uint8_t ok, uint8_t *out, size_t cap, size_t *len);
/* The client's directions (the host's DroneCAN port), on the same layouts as the node's. */
sc_status_t sc_dcan_dec_node_status(const uint8_t *in, size_t len, sc_dcan_node_status_t *m);
sc_status_t sc_dcan_dec_node_info(const uint8_t *in, size_t len, sc_dcan_node_info_t *m);
sc_status_t sc_dcan_enc_getset_req(const sc_dcan_getset_req_t *m, uint8_t *out, size_t cap,
                                   size_t *len);
sc_status_t sc_dcan_dec_getset_resp(const uint8_t *in, size_t len, sc_dcan_getset_resp_t *m);
sc_status_t sc_dcan_dec_rawimu(const uint8_t *in, size_t len, sc_dcan_rawimu_t *m);
sc_status_t sc_dcan_enc_opcode_req(uint8_t opcode, int64_t arg, uint8_t *out, size_t cap,
                                   size_t *len);
sc_status_t sc_dcan_dec_opcode_resp(const uint8_t *in, size_t len, int64_t *arg, uint8_t *ok);
/* dynamic_node_id.Allocation {uint7 node_id, bool first_part, uint8[<=16] unique_id (tail)}. */
sc_status_t sc_dcan_enc_alloc(uint8_t node_id, uint8_t first, const uint8_t *uid, size_t uid_len,
                              uint8_t *out, size_t cap, size_t *len);
sc_status_t sc_dcan_dec_alloc(const uint8_t *in, size_t len, uint8_t *node_id, uint8_t *first,
                              uint8_t uid[16], size_t *uid_len);

/* ---- transport ------------------------------------------------------------------------------ */
/* 29-bit identifiers (priority 0..31). */
uint32_t sc_dcan_msg_id(uint8_t prio, uint16_t dtid, uint8_t src);
uint32_t sc_dcan_srv_id(uint8_t prio, uint8_t dtid, uint8_t request, uint8_t dst, uint8_t src);
/* CRC-16-CCITT-FALSE continued over data (crc = 0xFFFF to start). */
uint16_t sc_dcan_crc16(uint16_t crc, const uint8_t *data, size_t len);
/* The transfer CRC's seed for a data type: the CRC of its signature's 8 bytes, little-endian. */
uint16_t sc_dcan_crc_seed(uint64_t signature);

typedef struct {
  uint8_t used;
  uint8_t prio;    /* priority of the frames (a response is sent with the request's) */
  uint8_t src;     /* source node */
  uint8_t service; /* 1: service frame */
  uint8_t request; /* service: 1 request, 0 response */
  uint16_t dtid;
  uint8_t tid;    /* transfer id */
  uint8_t toggle; /* expected toggle bit of the next frame */
  uint16_t len;   /* bytes so far, transfer CRC included */
  uint32_t start_ms;
  uint8_t buf[SC_DCAN_MAX_TRANSFER + 2];
} sc_dcan_rx_slot_t;

typedef struct {
  uint32_t id;
  uint8_t dlc;
  uint8_t data[8];
} sc_dcan_frame_t;

/* Counters only grow. */
typedef struct {
  uint32_t frames_rx, frames_tx;
  uint32_t transfers_rx, transfers_tx;
  uint32_t rx_crc_errors;    /* multi-frame transfers whose CRC did not match */
  uint32_t rx_bad_frames;    /* toggle, start or length wrong, unknown transfer */
  uint32_t rx_no_slot;       /* transfers dropped: every slot busy */
  uint32_t rx_timeouts;      /* transfers abandoned after SC_DCAN_RX_TIMEOUT_MS */
  uint32_t tx_queue_full;    /* transfers refused: the queue could not take them */
  uint32_t tx_errors;        /* frames the port refused with other than SC_ERR_BUSY */
  uint32_t rawimu_published; /* RawIMU transfers queued */
} sc_dcan_stats_t;

/* ---- node ------------------------------------------------------------------------------------ */
/* What the node asks of its application. Every function is required unless marked optional. */
typedef struct {
  void *ctx;
  sc_status_t (*send)(void *ctx, uint32_t id, const uint8_t *data,
                      uint8_t dlc); /* SC_CAN_ID_EXT set */
  uint32_t (*now_ms)(void *ctx);
  /* health, mode, vendor status (uptime is the node's own). */
  void (*status)(void *ctx, sc_dcan_node_status_t *st);
  /* GetNodeInfo's fields except status. */
  void (*info)(void *ctx, sc_dcan_node_info_t *info);
  /* Parameter by index (0..): fill resp (name_len 0 = past the end). */
  void (*param_get)(void *ctx, uint16_t index, sc_dcan_getset_resp_t *resp);
  /* Set by index: 0 stored in RAM, nonzero refused (read-only, bad kind, out of range). */
  int (*param_set)(void *ctx, uint16_t index, const sc_dcan_value_t *v);
  /* ExecuteOpcode: 0 SAVE, 1 ERASE (factory defaults); 1 = done (ok), 0 = refused. */
  int (*opcode)(void *ctx, uint8_t opcode);
  /* RestartNode accepted: restart after the response has left (sc_dcan_node_idle). */
  void (*restart)(void *ctx);
  /* Optional, for a client (the host): the signature of a further data type to receive (a
   * response addressed to this node: service 1, request 0; or a message: service 0), 0 for
   * none; and each such transfer once complete (key: src, prio, service, request, dtid, tid). */
  uint64_t (*client_wants)(void *ctx, uint8_t service, uint8_t request, uint16_t dtid);
  void (*client_transfer)(void *ctx, const sc_dcan_rx_slot_t *key, const uint8_t *payload,
                          size_t len);
} sc_dcan_app_t;

typedef struct {
  uint8_t node_id;         /* 1..127 (126, 127: tools); 0: allocate dynamically */
  uint8_t unique_id[16];   /* the hardware unique id (allocation and GetNodeInfo) */
  uint8_t priority_status; /* priority of NodeStatus (default 16) */
  uint8_t priority_rawimu; /* priority of RawIMU (default 8) */
} sc_dcan_node_config_t;

/* All fields private. */
typedef struct {
  sc_dcan_app_t app;
  sc_dcan_node_config_t cfg;
  sc_dcan_stats_t stats;
  uint8_t node_id; /* 0 until allocated */
  uint32_t boot_ms;
  uint32_t last_status_ms;
  uint8_t tid_status, tid_rawimu, tid_alloc;
  /* dynamic allocation (client) */
  uint32_t alloc_next_ms;
  uint8_t alloc_got; /* unique-id bytes the allocator has confirmed */
  uint32_t alloc_rand;
  sc_dcan_rx_slot_t rx[SC_DCAN_RX_SLOTS];
  sc_dcan_frame_t txq[SC_DCAN_TXQ_FRAMES];
  uint8_t txq_head, txq_count;
  uint8_t scratch[SC_DCAN_MAX_TRANSFER + 2];
} sc_dcan_node_t;

sc_status_t sc_dcan_node_init(sc_dcan_node_t *n, const sc_dcan_app_t *app,
                              const sc_dcan_node_config_t *cfg);
/* One received 29-bit frame (id without SC_CAN_ID_EXT). */
void sc_dcan_node_on_frame(sc_dcan_node_t *n, uint32_t id, const uint8_t *data, uint8_t dlc);
/* NodeStatus timer, allocation requests, queued frames, reassembly timeouts. */
void sc_dcan_node_poll(sc_dcan_node_t *n);
/* Publish one RawIMU (nothing before a node id is known). SC_ERR_BUSY: the queue is full. */
sc_status_t sc_dcan_node_publish_rawimu(sc_dcan_node_t *n, const sc_dcan_rawimu_t *m);
/* The node id in use (0: not yet allocated). */
uint8_t sc_dcan_node_id(const sc_dcan_node_t *n);
/* 1 when nothing waits in the transmit queue. */
int sc_dcan_node_idle(const sc_dcan_node_t *n);
const sc_dcan_stats_t *sc_dcan_node_stats(const sc_dcan_node_t *n);

/* Transport, for the node and for a host client: queue one transfer's frames (single frame
 * without CRC when payload <= 7 bytes). SC_ERR_BUSY when the queue has no room for all. */
sc_status_t sc_dcan_send_transfer(sc_dcan_node_t *n, uint32_t id, uint64_t signature, uint8_t tid,
                                  const uint8_t *payload, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* SC_DRONECAN_H */
