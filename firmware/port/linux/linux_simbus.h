/* strapcal-device — the simulator bus server (framing in sc/simbus.h). */
#ifndef SC_LINUX_SIMBUS_H
#define SC_LINUX_SIMBUS_H

#include <stdint.h>

#include "sc/simbus.h"

#define SC_SIMBUS_MAX_CLIENTS 8

typedef struct {
  /* Called for each CAN frame a client sent (after it was relayed to the other clients). */
  void (*on_can)(void *ctx, uint32_t id, const uint8_t *data, uint8_t dlc);
  /* One I2C transaction: returns an SC_SIMBUS_I2C_* status and fills rdata[0..rlen). */
  uint8_t (*on_i2c)(void *ctx, uint8_t addr, const uint8_t *wdata, uint8_t wlen, uint8_t *rdata,
                    uint8_t rlen);
  void *ctx;
} sc_simbus_handlers_t;

typedef struct {
  int listen_fd;
  int client_fd[SC_SIMBUS_MAX_CLIENTS];
  /* CAN filters per client (sc/simbus.h LISTEN): nfilt < 0 = not listening, 0 = all ids. */
  int nfilt[SC_SIMBUS_MAX_CLIENTS];
  uint32_t filt_first[SC_SIMBUS_MAX_CLIENTS][SC_SIMBUS_MAX_FILTERS];
  uint32_t filt_count[SC_SIMBUS_MAX_CLIENTS][SC_SIMBUS_MAX_FILTERS];
  char path[108];
  sc_simbus_handlers_t h;
  uint32_t frames_from_device;
  uint32_t frames_from_clients;
  uint32_t frames_missed; /* frames a full client socket could not take */
} sc_simbus_t;

/* Listen at path (a stale socket file there is replaced). Prints one line and returns non-zero
 * on error. */
int sc_simbus_open(sc_simbus_t *b, const char *path, const sc_simbus_handlers_t *h);
/* Wait up to timeout_ms for traffic and handle all of it. Returns 0, or -1 when interrupted by
 * a signal. */
int sc_simbus_poll(sc_simbus_t *b, int timeout_ms);
/* Send one frame of the device to every client listening for its id (a full client misses it). */
void sc_simbus_send_can(sc_simbus_t *b, uint32_t id, const uint8_t *data, uint8_t dlc);
void sc_simbus_close(sc_simbus_t *b);

#endif
