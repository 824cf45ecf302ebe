/* strapcal — ISO-TP (ISO 15765-2) on classic CAN, 11-bit normal addressing.
 *
 * One sc_isotp_t is one full-duplex link between two CAN identifiers: it sends data frames
 * (SF/FF/CF) and flow-control frames on cfg.tx_id and accepts frames on cfg.rx_id. The same
 * code serves the firmware (server side) and the host tool over the simulator bus (client side):
 * a client simply swaps the identifiers.
 *
 * Frames (ISO 15765-2:2016 §9.6, classic CAN, DLC 8 when padded):
 *   SF  0x0L  d0..d6          L = 1..7 data bytes
 *   FF  0x1H LL d0..d5        12-bit length H:LL = 8..4095 (an escape FF_DL = 0 is answered
 *                             with FC OVFLW: this library carries at most 4095 bytes)
 *   CF  0x2N d0..d6           N = sequence number, 1 after the FF, then wraps 15 -> 0
 *   FC  0x3S BS STmin         S = 0 CTS, 1 WAIT, 2 OVFLW
 * Padding: with cfg.padding set every frame is 8 bytes long, unused bytes SC_ISOTP_PAD_BYTE.
 *
 * As receiver the link advertises cfg.block_size / cfg.st_min in its FC frames, answers an FF
 * longer than cfg.rx_limit with FC OVFLW, checks every CF's sequence number (a lost, duplicated
 * or out-of-order CF aborts the message: N_WRONG_SN) and aborts after cfg.n_cr_ms without the
 * next CF (N_Cr). An SF or FF arriving during a reception aborts it and starts the new message
 * (N_UNEXP_PDU, ISO 15765-2 §9.8.3).
 * As sender it honours the peer's BS and STmin (0x00..0x7F ms; 0xF1..0xF9 = 100..900 us,
 * rounded up to 1 ms on this millisecond clock; reserved values are treated as 0x7F per
 * §9.6.5.5), accepts up to cfg.wft_max FC WAIT in a row, aborts on FC OVFLW, on an invalid FS
 * and after cfg.n_bs_ms without an FC (N_Bs).
 *
 * Single-threaded and poll-driven: call sc_isotp_on_frame for every received CAN frame (any id:
 * others are ignored) and sc_isotp_poll regularly (every 1 ms or faster during a transfer), all
 * with the same monotonic millisecond clock (wraparound safe). Callbacks run from inside these
 * calls; a callback may call sc_isotp_send. No malloc; RAM: 2 x 4095-byte buffers + ~60 bytes.
 */
#ifndef SC_ISOTP_H
#define SC_ISOTP_H

#include <stddef.h>
#include <stdint.h>

#include "sc/protocol.h"
#include "sc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SC_ISOTP_DEFAULT_TIMEOUT_MS 1000u /* N_Bs and N_Cr, ISO 15765-2 table 16 */
#define SC_ISOTP_DEFAULT_WFT_MAX 8u

/* Flow status values (the low nibble of an FC frame's PCI byte). */
#define SC_ISOTP_FS_CTS 0u
#define SC_ISOTP_FS_WAIT 1u
#define SC_ISOTP_FS_OVFLW 2u

typedef struct {
  uint32_t tx_id;     /* our data frames and our FC frames */
  uint32_t rx_id;     /* the peer's data frames and FC frames */
  uint8_t block_size; /* BS advertised as receiver; 0 = the sender never waits for another FC */
  uint8_t st_min;     /* STmin advertised as receiver, raw ISO 15765-2 encoding */
  uint8_t wft_max;    /* N_WFTmax: FC WAIT frames accepted in a row as sender */
  uint8_t padding;    /* nonzero: pad every frame to 8 bytes with SC_ISOTP_PAD_BYTE */
  uint16_t rx_limit;  /* longest message accepted, 1..SC_ISOTP_MAX_MSG; 0 = SC_ISOTP_MAX_MSG */
  uint16_t n_bs_ms;   /* sender: wait for FC; 0 = SC_ISOTP_DEFAULT_TIMEOUT_MS */
  uint16_t n_cr_ms;   /* receiver: wait for the next CF; 0 = SC_ISOTP_DEFAULT_TIMEOUT_MS */
  /* Transmit one CAN frame (dlc 1..8). SC_ERR_BUSY = mailbox full: the link keeps the frame
   * and retries on the next sc_isotp_poll; any other error aborts the transfer. Required. */
  sc_status_t (*send_frame)(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc);
  /* A complete message was received; msg is valid during the call only. May be NULL. */
  void (*on_rx)(void *ctx, const uint8_t *msg, size_t len);
  /* The message given to sc_isotp_send has been sent completely (SC_OK) or was aborted
   * (SC_ERR_TIMEOUT: N_Bs; SC_ERR_BUF: peer answered OVFLW; SC_ERR_STATE: invalid FS or too
   * many WAIT; or the send_frame error). May be NULL. */
  void (*on_tx_done)(void *ctx, sc_status_t st);
  void *ctx; /* passed to the three callbacks */
} sc_isotp_config_t;

/* Counters only grow (since sc_isotp_init). frames_tx counts every frame handed to send_frame
 * successfully, FC included: the bench's frame count. */
typedef struct {
  uint32_t frames_tx;
  uint32_t frames_rx; /* frames on rx_id */
  uint32_t msgs_tx;   /* messages sent completely */
  uint32_t msgs_rx;   /* messages delivered to on_rx */
  uint32_t rx_wrong_sn;
  uint32_t rx_timeouts;   /* N_Cr */
  uint32_t rx_overflows;  /* FF refused with OVFLW */
  uint32_t rx_unexpected; /* reception aborted by a new SF/FF, or ignored malformed frames */
  uint32_t tx_timeouts;   /* N_Bs */
  uint32_t tx_aborts;     /* OVFLW, invalid FS, too many WAIT, send_frame error */
  uint32_t fc_wait_rx;    /* FC WAIT frames received */
} sc_isotp_stats_t;

typedef enum { SC_ISOTP_TX_IDLE = 0, SC_ISOTP_TX_WAIT_FC, SC_ISOTP_TX_SENDING } sc_isotp_tx_state_t;
typedef enum { SC_ISOTP_RX_IDLE = 0, SC_ISOTP_RX_RECEIVING } sc_isotp_rx_state_t;

/* All fields private; sized for 4095-byte messages both ways. */
typedef struct {
  sc_isotp_config_t cfg;
  sc_isotp_stats_t stats;
  /* sender */
  sc_isotp_tx_state_t tx_state;
  uint16_t tx_len, tx_pos;
  uint8_t tx_sn;
  uint8_t tx_bs;        /* peer's BS */
  uint8_t tx_block_cnt; /* CFs sent in the current block */
  uint8_t tx_wait_cnt;  /* FC WAIT in a row */
  uint32_t tx_st_min_ms;
  uint32_t tx_timer_ms;     /* start of the N_Bs wait, or time of the last CF */
  uint8_t tx_frame_pending; /* a frame refused with SC_ERR_BUSY waits in tx_frame */
  uint8_t tx_frame_dlc;
  uint8_t tx_frame_after; /* what follows once tx_frame has left */
  uint8_t tx_frame[8];
  uint8_t fc_pending; /* an FC refused with SC_ERR_BUSY waits in fc_frame */
  uint8_t fc_frame_dlc;
  uint8_t fc_frame[8];
  /* receiver */
  sc_isotp_rx_state_t rx_state;
  uint16_t rx_len, rx_pos;
  uint8_t rx_sn;
  uint8_t rx_block_cnt;
  uint32_t rx_timer_ms; /* time of the FF or the last CF */
  uint8_t tx_buf[SC_ISOTP_MAX_MSG];
  uint8_t rx_buf[SC_ISOTP_MAX_MSG];
} sc_isotp_t;

/* Initialise a link (idle, counters zero). SC_ERR_ARG when send_frame is NULL, an id is not
 * 11-bit, or rx_limit > SC_ISOTP_MAX_MSG. */
sc_status_t sc_isotp_init(sc_isotp_t *l, const sc_isotp_config_t *cfg);

/* Start sending msg[0..len), len 1..4095 (copied). An SF or the FF is handed to send_frame
 * at once. SC_ERR_BUSY while a previous message is still being sent; SC_ERR_ARG for a bad
 * length. Completion is reported through on_tx_done. */
sc_status_t sc_isotp_send(sc_isotp_t *l, const uint8_t *msg, size_t len, uint32_t now_ms);

/* Feed one received CAN frame. Frames whose id is not cfg.rx_id are ignored. */
void sc_isotp_on_frame(sc_isotp_t *l, uint32_t id, const uint8_t *data, uint8_t dlc,
                       uint32_t now_ms);

/* Advance timers: send due CFs (honouring STmin/BS), retry a frame refused with SC_ERR_BUSY,
 * and fire N_Bs / N_Cr timeouts. */
void sc_isotp_poll(sc_isotp_t *l, uint32_t now_ms);

/* 1 while a message is being sent (sc_isotp_send would answer SC_ERR_BUSY). */
int sc_isotp_tx_busy(const sc_isotp_t *l);
/* 1 while a multi-frame message is being received. */
int sc_isotp_rx_busy(const sc_isotp_t *l);

/* Abort any transfer in progress (no callback), keep config and counters. */
void sc_isotp_reset(sc_isotp_t *l);

/* The fewest CAN frames ISO-TP needs to carry one message of len bytes in one direction
 * (1 SF, or FF + CFs) plus the FC frames the receiver must send with block size bs
 * (0 = one FC). For the bench's minimum frame count. */
uint32_t sc_isotp_min_frames(size_t len, uint8_t bs);

#ifdef __cplusplus
}
#endif

#endif /* SC_ISOTP_H */
