/* strapcal — ISO-TP (ISO 15765-2:2016), classic CAN, normal addressing. See sc/isotp.h.
 *
 * Frame handling follows ISO 15765-2:2016 §9.6 (PCI encodings) and §9.8 (reception of
 * unexpected N_PDUs); the timing parameters are those of §9.7 (N_Bs, N_Cr; N_As/N_Ar are the
 * port's transmit confirmation and are not observed here).
 */
#include "sc/isotp.h"

#define SC_PCI_SF 0x0u
#define SC_PCI_FF 0x1u
#define SC_PCI_CF 0x2u
#define SC_PCI_FC 0x3u

#define SC_SF_MAX 7u  /* SF payload, classic CAN with normal addressing */
#define SC_FF_DATA 6u /* payload bytes in an FF */
#define SC_CF_DATA 7u /* payload bytes in a CF */

/* What follows once the frame in tx_frame has been handed to send_frame. */
enum { SC_AFTER_DONE = 0, SC_AFTER_WAIT_FC = 1, SC_AFTER_NEXT_CF = 2 };

static uint16_t sc_timeout(uint16_t v) {
  return (uint16_t)(v == 0u ? SC_ISOTP_DEFAULT_TIMEOUT_MS : v);
}

/* The delay to wait between CFs for a received STmin byte (§9.6.5.4/5), in clock ticks. The
 * clock has 1 ms resolution: waiting for `ticks` ticks guarantees at least ticks - 1 ms real
 * time, so one tick is added to any nonzero STmin. */
static uint32_t sc_st_min_ticks(uint8_t raw) {
  uint32_t ms;
  if (raw <= 0x7Fu) {
    ms = raw;
  } else if (raw >= 0xF1u && raw <= 0xF9u) {
    ms = 1u; /* 100..900 us, rounded up */
  } else {
    ms = 0x7Fu; /* reserved: use the longest defined value */
  }
  return ms == 0u ? 0u : ms + 1u;
}

sc_status_t sc_isotp_init(sc_isotp_t *l, const sc_isotp_config_t *cfg) {
  if (l == 0 || cfg == 0 || cfg->send_frame == 0) return SC_ERR_ARG;
  if (cfg->tx_id > 0x7FFu || cfg->rx_id > 0x7FFu || cfg->rx_limit > SC_ISOTP_MAX_MSG)
    return SC_ERR_ARG;
  uint8_t *p = (uint8_t *)l;
  for (size_t i = 0; i < offsetof(sc_isotp_t, tx_buf); ++i) p[i] = 0; /* not the buffers */
  l->cfg = *cfg;
  if (l->cfg.rx_limit == 0u) l->cfg.rx_limit = SC_ISOTP_MAX_MSG;
  l->cfg.n_bs_ms = sc_timeout(l->cfg.n_bs_ms);
  l->cfg.n_cr_ms = sc_timeout(l->cfg.n_cr_ms);
  l->tx_state = SC_ISOTP_TX_IDLE;
  l->rx_state = SC_ISOTP_RX_IDLE;
  return SC_OK;
}

void sc_isotp_reset(sc_isotp_t *l) {
  l->tx_state = SC_ISOTP_TX_IDLE;
  l->tx_frame_pending = 0;
  l->fc_pending = 0;
  l->rx_state = SC_ISOTP_RX_IDLE;
}

int sc_isotp_tx_busy(const sc_isotp_t *l) { return l->tx_state != SC_ISOTP_TX_IDLE; }
int sc_isotp_rx_busy(const sc_isotp_t *l) { return l->rx_state != SC_ISOTP_RX_IDLE; }

/* Pad (or not) a frame of `used` bytes; returns the DLC. */
static uint8_t sc_finish_frame(const sc_isotp_t *l, uint8_t *f, uint8_t used) {
  if (!l->cfg.padding) return used;
  for (uint8_t i = used; i < 8u; ++i) f[i] = SC_ISOTP_PAD_BYTE;
  return 8u;
}

static void sc_tx_finish(sc_isotp_t *l, sc_status_t st) {
  l->tx_state = SC_ISOTP_TX_IDLE;
  l->tx_frame_pending = 0;
  if (st == SC_OK) {
    l->stats.msgs_tx++;
  } else if (st == SC_ERR_TIMEOUT) {
    l->stats.tx_timeouts++;
  } else {
    l->stats.tx_aborts++;
  }
  if (l->cfg.on_tx_done) l->cfg.on_tx_done(l->cfg.ctx, st);
}

/* Hand tx_frame to the port. Returns 1 when it left (or the transfer ended), 0 when the port
 * was busy and the frame stays pending. */
static int sc_tx_emit(sc_isotp_t *l, uint32_t now_ms) {
  const sc_status_t st = l->cfg.send_frame(l->cfg.ctx, l->cfg.tx_id, l->tx_frame, l->tx_frame_dlc);
  if (st == SC_ERR_BUSY) {
    l->tx_frame_pending = 1;
    return 0;
  }
  l->tx_frame_pending = 0;
  if (st != SC_OK) {
    sc_tx_finish(l, st);
    return 1;
  }
  l->stats.frames_tx++;
  l->tx_timer_ms = now_ms;
  switch (l->tx_frame_after) {
    case SC_AFTER_DONE: sc_tx_finish(l, SC_OK); break;
    case SC_AFTER_WAIT_FC:
      l->tx_state = SC_ISOTP_TX_WAIT_FC;
      l->tx_wait_cnt = 0;
      break;
    default: l->tx_state = SC_ISOTP_TX_SENDING; break;
  }
  return 1;
}

/* Send the CFs that are due now. */
static void sc_tx_pump(sc_isotp_t *l, uint32_t now_ms) {
  while (l->tx_state == SC_ISOTP_TX_SENDING && !l->tx_frame_pending) {
    if (l->tx_st_min_ms != 0u && (uint32_t)(now_ms - l->tx_timer_ms) < l->tx_st_min_ms) return;
    uint16_t n = (uint16_t)(l->tx_len - l->tx_pos);
    if (n > SC_CF_DATA) n = SC_CF_DATA;
    l->tx_frame[0] = (uint8_t)((SC_PCI_CF << 4) | l->tx_sn);
    for (uint16_t i = 0; i < n; ++i) l->tx_frame[1u + i] = l->tx_buf[l->tx_pos + i];
    l->tx_frame_dlc = sc_finish_frame(l, l->tx_frame, (uint8_t)(1u + n));
    l->tx_pos = (uint16_t)(l->tx_pos + n);
    l->tx_sn = (uint8_t)((l->tx_sn + 1u) & 0x0Fu);
    if (l->tx_pos >= l->tx_len) {
      l->tx_frame_after = SC_AFTER_DONE;
    } else if (l->tx_bs != 0u && (uint8_t)(l->tx_block_cnt + 1u) >= l->tx_bs) {
      l->tx_frame_after = SC_AFTER_WAIT_FC;
      l->tx_block_cnt = 0;
    } else {
      l->tx_frame_after = SC_AFTER_NEXT_CF;
      l->tx_block_cnt++;
    }
    if (!sc_tx_emit(l, now_ms)) return;
    if (l->tx_st_min_ms != 0u) return; /* the next CF needs a later tick */
  }
}

sc_status_t sc_isotp_send(sc_isotp_t *l, const uint8_t *msg, size_t len, uint32_t now_ms) {
  if (msg == 0 || len == 0u || len > SC_ISOTP_MAX_MSG) return SC_ERR_ARG;
  if (l->tx_state != SC_ISOTP_TX_IDLE) return SC_ERR_BUSY;
  for (size_t i = 0; i < len; ++i) l->tx_buf[i] = msg[i];
  l->tx_len = (uint16_t)len;
  if (len <= SC_SF_MAX) {
    l->tx_frame[0] = (uint8_t)len; /* PCI type SF (0) in the high nibble */
    for (size_t i = 0; i < len; ++i) l->tx_frame[1u + i] = msg[i];
    l->tx_frame_dlc = sc_finish_frame(l, l->tx_frame, (uint8_t)(1u + len));
    l->tx_pos = (uint16_t)len;
    l->tx_frame_after = SC_AFTER_DONE;
  } else {
    l->tx_frame[0] = (uint8_t)((SC_PCI_FF << 4) | (len >> 8));
    l->tx_frame[1] = (uint8_t)(len & 0xFFu);
    for (unsigned i = 0; i < SC_FF_DATA; ++i) l->tx_frame[2u + i] = msg[i];
    l->tx_frame_dlc = 8u;
    l->tx_pos = SC_FF_DATA;
    l->tx_sn = 1u;
    l->tx_block_cnt = 0;
    l->tx_frame_after = SC_AFTER_WAIT_FC;
  }
  /* Busy until the frame has left: a refused frame is retried from sc_isotp_poll. */
  l->tx_state = SC_ISOTP_TX_SENDING;
  (void)sc_tx_emit(l, now_ms);
  return SC_OK;
}

/* Queue (or send) a flow-control frame from the receiver side. */
static void sc_send_fc(sc_isotp_t *l, uint8_t fs, uint8_t bs, uint8_t st_min) {
  l->fc_frame[0] = (uint8_t)((SC_PCI_FC << 4) | fs);
  l->fc_frame[1] = bs;
  l->fc_frame[2] = st_min;
  l->fc_frame_dlc = sc_finish_frame(l, l->fc_frame, 3u);
  const sc_status_t st = l->cfg.send_frame(l->cfg.ctx, l->cfg.tx_id, l->fc_frame, l->fc_frame_dlc);
  if (st == SC_OK) {
    l->fc_pending = 0;
    l->stats.frames_tx++;
  } else if (st == SC_ERR_BUSY) {
    l->fc_pending = 1;
  } else {
    l->fc_pending = 0; /* the peer's N_Bs will fire */
  }
}

static void sc_rx_deliver(sc_isotp_t *l, const uint8_t *msg, size_t len) {
  l->stats.msgs_rx++;
  if (l->cfg.on_rx) l->cfg.on_rx(l->cfg.ctx, msg, len);
}

static void sc_on_fc(sc_isotp_t *l, const uint8_t *data, uint8_t dlc, uint32_t now_ms) {
  if (l->tx_state != SC_ISOTP_TX_WAIT_FC || l->tx_frame_pending) return; /* §9.8.3: ignore */
  if (dlc < 3u) return;
  switch (data[0] & 0x0Fu) {
    case SC_ISOTP_FS_CTS:
      l->tx_bs = data[1];
      l->tx_st_min_ms = sc_st_min_ticks(data[2]);
      l->tx_block_cnt = 0;
      l->tx_wait_cnt = 0;
      l->tx_state = SC_ISOTP_TX_SENDING;
      /* The first CF after an FC may follow at once (STmin separates CFs). */
      l->tx_timer_ms = now_ms - l->tx_st_min_ms;
      sc_tx_pump(l, now_ms);
      break;
    case SC_ISOTP_FS_WAIT:
      l->stats.fc_wait_rx++;
      if (++l->tx_wait_cnt > l->cfg.wft_max) {
        sc_tx_finish(l, SC_ERR_STATE);
      } else {
        l->tx_timer_ms = now_ms; /* N_Bs restarts */
      }
      break;
    case SC_ISOTP_FS_OVFLW: sc_tx_finish(l, SC_ERR_BUF); break;
    default: sc_tx_finish(l, SC_ERR_STATE); break; /* invalid FS, §9.6.5.2 */
  }
}

void sc_isotp_on_frame(sc_isotp_t *l, uint32_t id, const uint8_t *data, uint8_t dlc,
                       uint32_t now_ms) {
  if (id != l->cfg.rx_id || data == 0 || dlc == 0u || dlc > 8u) return;
  l->stats.frames_rx++;
  const uint8_t type = (uint8_t)(data[0] >> 4);
  if (type == SC_PCI_FC) {
    sc_on_fc(l, data, dlc, now_ms);
    return;
  }
  if (type == SC_PCI_SF) {
    const uint8_t sf_dl = (uint8_t)(data[0] & 0x0Fu);
    if (sf_dl == 0u || sf_dl > SC_SF_MAX || sf_dl > dlc - 1u || sf_dl > l->cfg.rx_limit) {
      l->stats.rx_unexpected++;
      return;
    }
    if (l->rx_state == SC_ISOTP_RX_RECEIVING) {
      l->stats.rx_unexpected++; /* the SF replaces the message in progress */
      l->rx_state = SC_ISOTP_RX_IDLE;
    }
    sc_rx_deliver(l, data + 1, sf_dl);
    return;
  }
  if (type == SC_PCI_FF) {
    if (dlc != 8u) { /* an FF always fills the frame */
      l->stats.rx_unexpected++;
      return;
    }
    const uint16_t ff_dl = (uint16_t)(((data[0] & 0x0Fu) << 8) | data[1]);
    if (ff_dl != 0u && ff_dl <= SC_SF_MAX) { /* would have fitted an SF: invalid */
      l->stats.rx_unexpected++;
      return;
    }
    if (l->rx_state == SC_ISOTP_RX_RECEIVING) {
      l->stats.rx_unexpected++;
      l->rx_state = SC_ISOTP_RX_IDLE;
    }
    if (ff_dl == 0u || ff_dl > l->cfg.rx_limit) { /* 0: escape, > 4095 bytes */
      l->stats.rx_overflows++;
      sc_send_fc(l, SC_ISOTP_FS_OVFLW, 0, 0);
      return;
    }
    for (unsigned i = 0; i < SC_FF_DATA; ++i) l->rx_buf[i] = data[2u + i];
    l->rx_len = ff_dl;
    l->rx_pos = SC_FF_DATA;
    l->rx_sn = 1u;
    l->rx_block_cnt = 0;
    l->rx_state = SC_ISOTP_RX_RECEIVING;
    l->rx_timer_ms = now_ms;
    sc_send_fc(l, SC_ISOTP_FS_CTS, l->cfg.block_size, l->cfg.st_min);
    return;
  }
  if (type == SC_PCI_CF) {
    if (l->rx_state != SC_ISOTP_RX_RECEIVING) return; /* §9.8.3: ignore */
    if ((data[0] & 0x0Fu) != l->rx_sn) {
      l->stats.rx_wrong_sn++; /* lost, repeated or reordered CF: N_WRONG_SN */
      l->rx_state = SC_ISOTP_RX_IDLE;
      return;
    }
    uint16_t n = (uint16_t)(l->rx_len - l->rx_pos);
    if (n > SC_CF_DATA) n = SC_CF_DATA;
    if (dlc < 1u + n) { /* a short CF cannot carry the data it must */
      l->stats.rx_unexpected++;
      l->rx_state = SC_ISOTP_RX_IDLE;
      return;
    }
    for (uint16_t i = 0; i < n; ++i) l->rx_buf[l->rx_pos + i] = data[1u + i];
    l->rx_pos = (uint16_t)(l->rx_pos + n);
    l->rx_sn = (uint8_t)((l->rx_sn + 1u) & 0x0Fu);
    l->rx_timer_ms = now_ms;
    if (l->rx_pos >= l->rx_len) {
      l->rx_state = SC_ISOTP_RX_IDLE;
      sc_rx_deliver(l, l->rx_buf, l->rx_len);
    } else if (l->cfg.block_size != 0u && ++l->rx_block_cnt >= l->cfg.block_size) {
      l->rx_block_cnt = 0;
      sc_send_fc(l, SC_ISOTP_FS_CTS, l->cfg.block_size, l->cfg.st_min);
    }
    return;
  }
  l->stats.rx_unexpected++; /* PCI types 4..15: not classic-CAN ISO-TP */
}

void sc_isotp_poll(sc_isotp_t *l, uint32_t now_ms) {
  if (l->fc_pending) {
    const sc_status_t st =
        l->cfg.send_frame(l->cfg.ctx, l->cfg.tx_id, l->fc_frame, l->fc_frame_dlc);
    if (st != SC_ERR_BUSY) l->fc_pending = 0;
    if (st == SC_OK) l->stats.frames_tx++;
  }
  if (l->rx_state == SC_ISOTP_RX_RECEIVING &&
      (uint32_t)(now_ms - l->rx_timer_ms) >= l->cfg.n_cr_ms) {
    l->stats.rx_timeouts++; /* N_Cr */
    l->rx_state = SC_ISOTP_RX_IDLE;
  }
  if (l->tx_frame_pending) {
    if (!sc_tx_emit(l, now_ms)) return;
  }
  if (l->tx_state == SC_ISOTP_TX_WAIT_FC && (uint32_t)(now_ms - l->tx_timer_ms) >= l->cfg.n_bs_ms) {
    sc_tx_finish(l, SC_ERR_TIMEOUT); /* N_Bs */
    return;
  }
  sc_tx_pump(l, now_ms);
}

uint32_t sc_isotp_min_frames(size_t len, uint8_t bs) {
  if (len == 0u) return 0;
  if (len <= SC_SF_MAX) return 1;
  const uint32_t cfs = (uint32_t)((len - SC_FF_DATA + SC_CF_DATA - 1u) / SC_CF_DATA);
  const uint32_t fcs = bs == 0u ? 1u : (cfs + bs - 1u) / bs;
  return 1u + cfs + fcs;
}
