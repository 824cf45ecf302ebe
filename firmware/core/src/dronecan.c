/* strapcal — DroneCAN transport (sc/dronecan.h): identifiers, tail bytes, the transfer CRC,
 * reassembly of received transfers and the transmit queue.
 *
 * Tail byte (last byte of every frame): bit 7 start of transfer, bit 6 end of transfer, bit 5
 * toggle (0 in the first frame, then alternating), bits 4..0 transfer id. A transfer of more
 * than 7 bytes is split into frames of 7 data bytes, the first two bytes of the first frame
 * being the transfer CRC (little-endian) over the payload, seeded with the CRC of the data type
 * signature. A received transfer is identified by source node, data type, service kind and
 * transfer id; a frame that does not continue one exactly (toggle, start, length) is dropped
 * and counted, and so is a transfer whose CRC does not match.
 */
#include "dronecan_int.h"

uint32_t sc_dcan_msg_id(uint8_t prio, uint16_t dtid, uint8_t src) {
  return ((uint32_t)(prio & 0x1Fu) << 24) | ((uint32_t)dtid << 8) | (src & 0x7Fu);
}

uint32_t sc_dcan_srv_id(uint8_t prio, uint8_t dtid, uint8_t request, uint8_t dst, uint8_t src) {
  return ((uint32_t)(prio & 0x1Fu) << 24) | ((uint32_t)dtid << 16) |
         ((uint32_t)(request != 0u) << 15) | ((uint32_t)(dst & 0x7Fu) << 8) | 0x80u | (src & 0x7Fu);
}

uint16_t sc_dcan_crc16(uint16_t crc, const uint8_t *data, size_t len) {
  for (size_t i = 0; i < len; ++i) {
    crc ^= (uint16_t)((uint16_t)data[i] << 8);
    for (unsigned k = 0; k < 8u; ++k)
      crc = (crc & 0x8000u) != 0u ? (uint16_t)(((unsigned)crc << 1u) ^ 0x1021u)
                                  : (uint16_t)((unsigned)crc << 1u);
  }
  return crc;
}

uint16_t sc_dcan_crc_seed(uint64_t signature) {
  uint8_t b[8];
  for (unsigned i = 0; i < 8u; ++i) b[i] = (uint8_t)(signature >> (8u * i));
  return sc_dcan_crc16(0xFFFFu, b, sizeof b);
}

/* ---- transmit queue -------------------------------------------------------------------------- */

static void sc_dcan_flush(sc_dcan_node_t *n) {
  while (n->txq_count > 0u) {
    const sc_dcan_frame_t *f = &n->txq[n->txq_head];
    const sc_status_t st = n->app.send(n->app.ctx, f->id | SC_CAN_ID_EXT, f->data, f->dlc);
    if (st == SC_ERR_BUSY) return;
    if (st == SC_OK)
      n->stats.frames_tx++;
    else
      n->stats.tx_errors++;
    n->txq_head = (uint8_t)((n->txq_head + 1u) % SC_DCAN_TXQ_FRAMES);
    n->txq_count--;
  }
}

static void sc_dcan_push(sc_dcan_node_t *n, uint32_t id, const uint8_t *data, size_t len,
                         uint8_t tail) {
  sc_dcan_frame_t *f = &n->txq[(n->txq_head + n->txq_count) % SC_DCAN_TXQ_FRAMES];
  f->id = id;
  for (size_t i = 0; i < len; ++i) f->data[i] = data[i];
  f->data[len] = tail;
  f->dlc = (uint8_t)(len + 1u);
  n->txq_count++;
}

sc_status_t sc_dcan_send_transfer(sc_dcan_node_t *n, uint32_t id, uint64_t signature, uint8_t tid,
                                  const uint8_t *payload, size_t len) {
  if (len > SC_DCAN_MAX_TRANSFER) return SC_ERR_ARG;
  const size_t frames = len <= 7u ? 1u : (len + 2u + 6u) / 7u;
  if (n->txq_count + frames > SC_DCAN_TXQ_FRAMES) {
    n->stats.tx_queue_full++;
    sc_dcan_flush(n);
    return SC_ERR_BUSY;
  }
  tid &= 0x1Fu;
  if (frames == 1u) {
    sc_dcan_push(n, id, payload, len, (uint8_t)(0xC0u | tid));
  } else {
    const uint16_t crc = sc_dcan_crc16(sc_dcan_crc_seed(signature), payload, len);
    uint8_t chunk[7];
    size_t pos = 0; /* position in the CRC-prefixed stream */
    uint8_t toggle = 0;
    for (size_t k = 0; k < frames; ++k) {
      size_t m = 0;
      while (m < 7u && pos < len + 2u) {
        chunk[m++] = pos == 0u   ? (uint8_t)(crc & 0xFFu)
                     : pos == 1u ? (uint8_t)(crc >> 8)
                                 : payload[pos - 2u];
        ++pos;
      }
      const uint8_t tail = (uint8_t)((k == 0u ? 0x80u : 0u) | (k + 1u == frames ? 0x40u : 0u) |
                                     (toggle ? 0x20u : 0u) | tid);
      sc_dcan_push(n, id, chunk, m, tail);
      toggle ^= 1u;
    }
  }
  n->stats.transfers_tx++;
  sc_dcan_flush(n);
  return SC_OK;
}

/* ---- reception --------------------------------------------------------------------------------
 */

static int sc_dcan_same(const sc_dcan_rx_slot_t *s, const sc_dcan_rx_slot_t *k) {
  return s->used && s->src == k->src && s->service == k->service && s->request == k->request &&
         s->dtid == k->dtid && s->tid == k->tid;
}

static sc_dcan_rx_slot_t *sc_dcan_slot_for_start(sc_dcan_node_t *n, const sc_dcan_rx_slot_t *k) {
  sc_dcan_rx_slot_t *free_slot = 0;
  for (unsigned i = 0; i < SC_DCAN_RX_SLOTS; ++i) {
    sc_dcan_rx_slot_t *s = &n->rx[i];
    /* A new transfer from the same source and data type replaces its unfinished predecessor. */
    if (s->used && s->src == k->src && s->service == k->service && s->request == k->request &&
        s->dtid == k->dtid)
      return s;
    if (!s->used && free_slot == 0) free_slot = s;
  }
  return free_slot;
}

static void sc_dcan_parse_id(uint32_t id, sc_dcan_rx_slot_t *k, uint8_t *dst) {
  k->prio = (uint8_t)((id >> 24) & 0x1Fu);
  k->src = (uint8_t)(id & 0x7Fu);
  k->service = (uint8_t)((id >> 7) & 1u);
  if (k->service) {
    k->dtid = (uint16_t)((id >> 16) & 0xFFu);
    k->request = (uint8_t)((id >> 15) & 1u);
    *dst = (uint8_t)((id >> 8) & 0x7Fu);
  } else {
    k->dtid = k->src == 0u ? (uint16_t)((id >> 8) & 3u) : (uint16_t)((id >> 8) & 0xFFFFu);
    k->request = 0;
    *dst = 0;
  }
}

static void sc_dcan_continue(sc_dcan_node_t *n, const sc_dcan_rx_slot_t *k, const uint8_t *data,
                             uint8_t dlc, uint64_t sig) {
  const uint8_t tail = data[dlc - 1u];
  const uint8_t toggle = (uint8_t)((tail >> 5) & 1u);
  const uint8_t m = (uint8_t)(dlc - 1u);
  sc_dcan_rx_slot_t *s = 0;
  for (unsigned i = 0; i < SC_DCAN_RX_SLOTS && s == 0; ++i)
    if (sc_dcan_same(&n->rx[i], k)) s = &n->rx[i];
  if (s == 0 || toggle != s->toggle || m == 0u || s->len + m > sizeof s->buf) {
    n->stats.rx_bad_frames++;
    if (s != 0) s->used = 0;
    return;
  }
  for (unsigned i = 0; i < m; ++i) s->buf[s->len + i] = data[i];
  s->len = (uint16_t)(s->len + m);
  s->toggle ^= 1u;
  if ((tail & 0x40u) == 0u) return;
  s->used = 0;
  const uint16_t want = (uint16_t)(s->buf[0] | (s->buf[1] << 8));
  if (sc_dcan_crc16(sc_dcan_crc_seed(sig), s->buf + 2, s->len - 2u) != want) {
    n->stats.rx_crc_errors++;
    return;
  }
  n->stats.transfers_rx++;
  sc_dcan_node_on_transfer(n, s, s->buf + 2, s->len - 2u);
}

void sc_dcan_node_on_frame(sc_dcan_node_t *n, uint32_t id, const uint8_t *data, uint8_t dlc) {
  if (dlc < 1u || dlc > 8u) return;
  n->stats.frames_rx++;
  sc_dcan_rx_slot_t k;
  uint8_t dst = 0;
  sc_dcan_parse_id(id & SC_CAN_ID_EXT_MASK, &k, &dst);
  if (k.service && (n->node_id == 0u || dst != n->node_id)) return; /* not addressed to us */
  const uint64_t sig = sc_dcan_node_wants(n, k.service, k.request, k.dtid);
  if (sig == 0u) return;
  const uint8_t tail = data[dlc - 1u];
  k.tid = (uint8_t)(tail & 0x1Fu);
  const int start = (tail & 0x80u) != 0u, end = (tail & 0x40u) != 0u;
  if (start && end) {
    if ((tail & 0x20u) != 0u) {
      n->stats.rx_bad_frames++;
      return;
    }
    n->stats.transfers_rx++;
    sc_dcan_node_on_transfer(n, &k, data, dlc - 1u);
    return;
  }
  if (!start) {
    sc_dcan_continue(n, &k, data, dlc, sig);
    return;
  }
  /* The first frame of a multi-frame transfer: 8 bytes, toggle 0, CRC in front. */
  sc_dcan_rx_slot_t *s = sc_dcan_slot_for_start(n, &k);
  if (s == 0) {
    n->stats.rx_no_slot++;
    return;
  }
  if (dlc != 8u || (tail & 0x20u) != 0u) {
    n->stats.rx_bad_frames++;
    s->used = 0;
    return;
  }
  *s = k;
  s->used = 1;
  s->toggle = 1;
  s->start_ms = n->app.now_ms(n->app.ctx);
  for (unsigned i = 0; i < 7u; ++i) s->buf[i] = data[i];
  s->len = 7;
}

void sc_dcan_transport_poll(sc_dcan_node_t *n, uint32_t now_ms) {
  sc_dcan_flush(n);
  for (unsigned i = 0; i < SC_DCAN_RX_SLOTS; ++i) {
    sc_dcan_rx_slot_t *s = &n->rx[i];
    if (s->used && now_ms - s->start_ms > SC_DCAN_RX_TIMEOUT_MS) {
      s->used = 0;
      n->stats.rx_timeouts++;
    }
  }
}

int sc_dcan_node_idle(const sc_dcan_node_t *n) { return n->txq_count == 0u; }
