/* strapcal-device — SocketCAN CAN_RAW socket (Documentation/networking/can.rst).
 *
 * The device does its own ISO-TP (firmware/core), exactly as on the MCU, so the kernel only
 * moves raw frames. A receive filter keeps only the request identifier. Local loopback stays
 * on (the default), so a tester or candump on the same machine sees our frames, and
 * CAN_RAW_RECV_OWN_MSGS stays off, so we never receive our own.
 */
#include "linux_can.h"

#include "sc/port.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

int sc_linux_can_open(sc_linux_can_t *c, const char *iface, uint32_t rx_id, int ext) {
  memset(c, 0, sizeof *c);
  c->fd = -1;
  if (strlen(iface) >= sizeof c->iface || strlen(iface) >= IFNAMSIZ) {
    fprintf(stderr, "strapcal-device: interface name too long: %s\n", iface);
    return 1;
  }
  memcpy(c->iface, iface, strlen(iface) + 1); /* length checked above */
  c->fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW);
  if (c->fd < 0) {
    if (errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT)
      fprintf(stderr,
              "strapcal-device: this kernel has no SocketCAN (modprobe can-raw; or use "
              "--bus sim:PATH)\n");
    else
      fprintf(stderr, "strapcal-device: cannot open a CAN socket: %s\n", strerror(errno));
    return 1;
  }
  const unsigned idx = if_nametoindex(iface);
  if (idx == 0) {
    fprintf(stderr,
            "strapcal-device: no CAN interface %s (ip link add dev %s type vcan; ip link set %s "
            "up)\n",
            iface, iface, iface);
    sc_linux_can_close(c);
    return 1;
  }
  struct can_filter flt[2];
  flt[0].can_id = rx_id & CAN_SFF_MASK;
  flt[0].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  flt[1].can_id = CAN_EFF_FLAG; /* every 29-bit data frame */
  flt[1].can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG;
  if (setsockopt(c->fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, (ext ? 2u : 1u) * sizeof flt[0]) != 0) {
    fprintf(stderr, "strapcal-device: CAN filter: %s\n", strerror(errno));
    sc_linux_can_close(c);
    return 1;
  }
  struct sockaddr_can addr;
  memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = (int)idx;
  if (bind(c->fd, (struct sockaddr *)&addr, sizeof addr) != 0) {
    fprintf(stderr, "strapcal-device: cannot bind to %s: %s (is it up?)\n", iface, strerror(errno));
    sc_linux_can_close(c);
    return 1;
  }
  return 0;
}

int sc_linux_can_recv(sc_linux_can_t *c, uint32_t *id, uint8_t *data, uint8_t *dlc) {
  struct can_frame fr;
  for (;;) {
    const ssize_t n = read(c->fd, &fr, sizeof fr);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return 0;
    if (n < 0) {
      if (errno == ENETDOWN) {
        fprintf(stderr, "strapcal-device: %s is down\n", c->iface);
        return -1;
      }
      fprintf(stderr, "strapcal-device: CAN read on %s: %s\n", c->iface, strerror(errno));
      return -1;
    }
    if ((size_t)n != sizeof fr || (fr.can_id & (CAN_RTR_FLAG | CAN_ERR_FLAG)) || fr.can_dlc > 8)
      continue; /* not a classic data frame */
    *id = (fr.can_id & CAN_EFF_FLAG) ? ((fr.can_id & CAN_EFF_MASK) | SC_CAN_ID_EXT)
                                     : (fr.can_id & CAN_SFF_MASK);
    *dlc = fr.can_dlc;
    memcpy(data, fr.data, fr.can_dlc);
    return 1;
  }
}

int sc_linux_can_send(sc_linux_can_t *c, uint32_t id, const uint8_t *data, uint8_t dlc) {
  struct can_frame fr;
  memset(&fr, 0, sizeof fr);
  if (dlc > 8) return -1;
  fr.can_id = (id & SC_CAN_ID_EXT) ? ((id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (id & CAN_SFF_MASK);
  fr.can_dlc = dlc;
  memcpy(fr.data, data, dlc);
  for (;;) {
    const ssize_t n = write(c->fd, &fr, sizeof fr);
    if (n == (ssize_t)sizeof fr) return 0;
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) return 1;
    c->tx_errors++;
    return -1;
  }
}

void sc_linux_can_close(sc_linux_can_t *c) {
  if (c->fd >= 0) close(c->fd);
  c->fd = -1;
}
