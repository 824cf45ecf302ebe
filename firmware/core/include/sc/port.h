/* strapcal — the port table: everything the firmware core needs from hardware or an OS, as one
 * small table of function pointers (time, flash, entropy, CAN transmit). The core never includes
 * an OS header; firmware/port/linux and firmware/port/cortex-m4 fill this in, tests fill it with
 * emulations. All functions are called from the core's single thread of execution.
 */
#ifndef SC_PORT_H
#define SC_PORT_H

#include <stdint.h>

#include "sc/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* NOR flash as on STM32F4/L4: erase sets a whole sector to 0xFF; program only clears bits
 * (1 -> 0) in units of `prog_unit` bytes at `prog_unit`-aligned addresses; programming a unit
 * that would need a 0 -> 1 transition is an error (SC_ERR_FLASH) and changes nothing. */
typedef struct {
  uint32_t sector_size;  /* bytes per erase sector */
  uint32_t sector_count; /* sectors available to the parameter store */
  uint32_t prog_unit;    /* 4 (word) or 8 (double word) */
  sc_status_t (*read)(void *ctx, uint32_t addr, uint8_t *buf, uint32_t len);
  sc_status_t (*erase)(void *ctx, uint32_t sector);
  sc_status_t (*program)(void *ctx, uint32_t addr, const uint8_t *buf, uint32_t len);
  void *ctx;
} sc_flash_t;

/* Flag of a 29-bit (extended) identifier, in can_send's id and sc_device_can_rx's id. */
#define SC_CAN_ID_EXT 0x80000000u
#define SC_CAN_ID_EXT_MASK 0x1FFFFFFFu

typedef struct {
  sc_flash_t flash;
  uint32_t (*now_ms)(void *ctx); /* monotonic milliseconds (wraps after 49 days) */
  /* Fill buf with len bytes from a hardware/OS entropy source; SC_OK or an error. */
  sc_status_t (*entropy)(void *ctx, uint8_t *buf, uint32_t len);
  /* Queue one classic CAN frame (dlc 0..8): an 11-bit id, or a 29-bit id with SC_CAN_ID_EXT
   * set (the DroneCAN node, sc/dronecan.h); SC_ERR_BUSY when the mailbox is full. */
  sc_status_t (*can_send)(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc);
  void *ctx; /* passed to now_ms, entropy and can_send */
} sc_port_t;

#ifdef __cplusplus
}
#endif

#endif /* SC_PORT_H */
