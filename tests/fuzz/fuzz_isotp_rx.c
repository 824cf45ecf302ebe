/* libFuzzer harness: the ISO-TP receiver (and the sender's FC handling). The input is a list of
 * records [ctl][dlc bytes]: ctl bits 0-3 = DLC (clamped to 8), bit 4 = frame on the link's rx id
 * (else a foreign id), bits 5-7 = time step (x 200 ms, so N_Cr / N_Bs fire). A first byte
 * selects the receiver's BS/STmin/limit and whether a message is being sent, so FC frames hit
 * the sender too. Invariants checked: a delivered message is 1..rx_limit bytes, every frame
 * sent is 1..8 bytes on the tx id, and no reception outlives N_Cr. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "sc/isotp.h"

static sc_isotp_t g_link;
static uint16_t g_limit;
static int g_busy_toggle;

static sc_status_t fz_send(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc) {
  (void)ctx;
  (void)data;
  if (id != 0x7E8u || dlc == 0u || dlc > 8u) abort();
  return (++g_busy_toggle % 5) == 0 ? SC_ERR_BUSY : SC_OK;
}

static void fz_rx(void *ctx, const uint8_t *msg, size_t len) {
  (void)ctx;
  if (len == 0u || len > g_limit) abort();
  volatile uint8_t sink = 0;
  for (size_t i = 0; i < len; ++i) sink ^= msg[i]; /* ASan checks every byte is readable */
  (void)sink;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1u) return 0;
  const uint8_t opt = data[0];
  sc_isotp_config_t c;
  memset(&c, 0, sizeof c);
  c.tx_id = 0x7E8u;
  c.rx_id = 0x7E0u;
  c.block_size = (uint8_t)(opt & 0x03u);
  c.st_min = (uint8_t)((opt & 0x04u) ? 0xF3u : 0u);
  c.padding = (uint8_t)((opt >> 3) & 1u);
  c.rx_limit = (opt & 0x10u) ? 100u : 0u;
  c.wft_max = 2;
  c.send_frame = fz_send;
  c.on_rx = fz_rx;
  g_limit = c.rx_limit ? c.rx_limit : SC_ISOTP_MAX_MSG;
  g_busy_toggle = 0;
  if (sc_isotp_init(&g_link, &c) != SC_OK) abort();
  uint32_t now = 0;
  if (opt & 0x20u) {
    static uint8_t msg[SC_ISOTP_MAX_MSG];
    memset(msg, 0x5A, sizeof msg);
    (void)sc_isotp_send(&g_link, msg, (opt & 0x40u) ? 4095u : 40u, now);
  }
  size_t pos = 1;
  while (pos < size) {
    const uint8_t ctl = data[pos++];
    uint8_t dlc = (uint8_t)(ctl & 0x0Fu);
    if (dlc > 8u) dlc = 8u;
    if (pos + dlc > size) dlc = (uint8_t)(size - pos);
    const uint32_t id = (ctl & 0x10u) ? 0x7E0u : 0x7E1u;
    now += (uint32_t)(ctl >> 5) * 200u;
    sc_isotp_on_frame(&g_link, id, data + pos, dlc, now);
    sc_isotp_poll(&g_link, now);
    pos += dlc;
  }
  for (int i = 0; i < 3; ++i) {
    now += 700u;
    sc_isotp_poll(&g_link, now);
  }
  if (sc_isotp_rx_busy(&g_link)) abort(); /* N_Cr must have ended any reception */
  return 0;
}
