/* strapcal-device — SocketCAN (CAN_RAW) access for the firmware's own ISO-TP. */
#ifndef SC_LINUX_CAN_H
#define SC_LINUX_CAN_H

#include <stdint.h>

typedef struct {
  int fd;
  char iface[32];
  uint32_t tx_errors;
} sc_linux_can_t;

/* Open a CAN_RAW socket on iface, receiving only the frames with identifier rx_id (the
 * tester's requests) and, with ext set, every 29-bit frame (the DroneCAN node). Prints one line
 * with what to do and returns non-zero on error. */
int sc_linux_can_open(sc_linux_can_t *c, const char *iface, uint32_t rx_id, int ext);
/* Receive one frame if one is queued: 1 = got one, 0 = none, -1 = error (printed). A 29-bit
 * frame's id carries SC_CAN_ID_EXT (sc/port.h). */
int sc_linux_can_recv(sc_linux_can_t *c, uint32_t *id, uint8_t *data, uint8_t *dlc);
/* Send one classic frame (29-bit with SC_CAN_ID_EXT in id); 0 = sent, 1 = queue full (try later),
 * -1 = error. */
int sc_linux_can_send(sc_linux_can_t *c, uint32_t id, const uint8_t *data, uint8_t dlc);
void sc_linux_can_close(sc_linux_can_t *c);

#endif
