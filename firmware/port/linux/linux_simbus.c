/* strapcal-device — simulator bus server: an AF_UNIX SOCK_SEQPACKET listener; every client is
 * a node on a virtual CAN bus and an I2C controller on a virtual I2C bus (sc/simbus.h). */
#include "linux_simbus.h"

#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "sc/le.h"
#include "sc/simbus.h"

int sc_simbus_open(sc_simbus_t *b, const char *path, const sc_simbus_handlers_t *h) {
  memset(b, 0, sizeof *b);
  b->listen_fd = -1;
  for (int i = 0; i < SC_SIMBUS_MAX_CLIENTS; ++i) {
    b->client_fd[i] = -1;
    b->nfilt[i] = -1;
  }
  b->h = *h;
  struct sockaddr_un sa;
  memset(&sa, 0, sizeof sa);
  sa.sun_family = AF_UNIX;
  if (strlen(path) >= sizeof sa.sun_path) {
    fprintf(stderr, "strapcal-device: bus path too long (max %zu bytes): %s\n",
            sizeof sa.sun_path - 1, path);
    return 1;
  }
  const size_t plen = strlen(path) + 1; /* fits both: checked above, sizeof b->path is 108 */
  memcpy(sa.sun_path, path, plen);
  memcpy(b->path, path, plen);
  /* Replace a stale socket left by a killed simulator, but never delete anything else. */
  struct stat st;
  if (lstat(path, &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      fprintf(stderr, "strapcal-device: %s exists and is not a socket\n", path);
      return 1;
    }
    unlink(path);
  }
  b->listen_fd = socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (b->listen_fd < 0 || bind(b->listen_fd, (struct sockaddr *)&sa, sizeof sa) != 0 ||
      listen(b->listen_fd, 8) != 0) {
    fprintf(stderr, "strapcal-device: cannot listen on sim:%s: %s\n", path, strerror(errno));
    if (b->listen_fd >= 0) close(b->listen_fd);
    b->listen_fd = -1;
    return 1;
  }
  return 0;
}

static void sc_sb_drop(sc_simbus_t *b, int i) {
  close(b->client_fd[i]);
  b->client_fd[i] = -1;
  b->nfilt[i] = -1;
}

/* One packet to client i. A CAN frame (may_drop) waits up to 50 ms for room in the client's
 * socket and is then missed, as a CAN controller with a full FIFO misses it: the wait absorbs a
 * host that is briefly descheduled (a loaded machine, a replay faster than real time) without
 * losing samples, and a client that stopped reading costs at most 50 ms per frame. An I2C reply
 * waits up to 200 ms. Only clients whose filters accept the frame get it (sc_sb_wants). */
static void sc_sb_send_to(sc_simbus_t *b, int i, const uint8_t *pkt, size_t len, int may_drop) {
  for (;;) {
    const ssize_t n = send(b->client_fd[i], pkt, len, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n == (ssize_t)len) return;
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
      struct pollfd p = {b->client_fd[i], POLLOUT, 0};
      if (poll(&p, 1, may_drop ? 50 : 200) == 1 && (p.revents & POLLOUT)) continue;
      if (may_drop) b->frames_missed++;
      return;
    }
    sc_sb_drop(b, i); /* the client went away */
    return;
  }
}

static int sc_sb_wants(const sc_simbus_t *b, int i, uint32_t id) {
  if (b->client_fd[i] < 0 || b->nfilt[i] < 0) return 0;
  if (b->nfilt[i] == 0) return 1;
  for (int k = 0; k < b->nfilt[i]; ++k)
    if (id >= b->filt_first[i][k] && id - b->filt_first[i][k] < b->filt_count[i][k]) return 1;
  return 0;
}

static void sc_sb_frame(uint8_t *pkt, uint32_t id, const uint8_t *data, uint8_t dlc) {
  memset(pkt, 0, SC_SIMBUS_CAN_LEN);
  pkt[0] = (uint8_t)SC_SIMBUS_CAN;
  sc_le_put32(pkt + 1, id & 0x7FFu);
  pkt[5] = dlc;
  if (dlc > 0) memcpy(pkt + 6, data, dlc);
}

void sc_simbus_send_can(sc_simbus_t *b, uint32_t id, const uint8_t *data, uint8_t dlc) {
  uint8_t pkt[SC_SIMBUS_CAN_LEN];
  if (dlc > 8) return;
  sc_sb_frame(pkt, id, data, dlc);
  b->frames_from_device++;
  for (int i = 0; i < SC_SIMBUS_MAX_CLIENTS; ++i)
    if (sc_sb_wants(b, i, id & 0x7FFu)) sc_sb_send_to(b, i, pkt, sizeof pkt, 1);
}

static void sc_sb_handle(sc_simbus_t *b, int from, const uint8_t *pkt, size_t len) {
  if (len == SC_SIMBUS_CAN_LEN && pkt[0] == SC_SIMBUS_CAN && pkt[5] <= 8) {
    const uint32_t id = sc_le_get32(pkt + 1);
    if (id > 0x7FFu) return; /* not a classic 11-bit frame: a real controller drops it too */
    b->frames_from_clients++;
    for (int i = 0; i < SC_SIMBUS_MAX_CLIENTS; ++i)
      if (i != from && sc_sb_wants(b, i, id)) sc_sb_send_to(b, i, pkt, len, 1);
    if (b->h.on_can != NULL) b->h.on_can(b->h.ctx, id, pkt + 6, pkt[5]);
    return;
  }
  if (len >= 4 && pkt[0] == SC_SIMBUS_I2C_XFER && pkt[2] <= SC_SIMBUS_I2C_MAX_WRITE &&
      pkt[3] <= SC_SIMBUS_I2C_MAX_READ && len == 4u + pkt[2]) {
    uint8_t reply[2 + SC_SIMBUS_I2C_MAX_READ];
    memset(reply, 0, sizeof reply);
    reply[0] = (uint8_t)SC_SIMBUS_I2C_REPLY;
    reply[1] = (uint8_t)SC_SIMBUS_I2C_NACK_ADDR;
    if (b->h.on_i2c != NULL)
      reply[1] = b->h.on_i2c(b->h.ctx, pkt[1], pkt + 4, pkt[2], reply + 2, pkt[3]);
    const size_t rlen = reply[1] == SC_SIMBUS_I2C_ACK ? 2u + pkt[3] : 2u;
    sc_sb_send_to(b, from, reply, rlen, 0);
    return;
  }
  if (len >= 1 && pkt[0] == SC_SIMBUS_LISTEN && (len - 1) % 8u == 0 &&
      (len - 1) / 8u <= SC_SIMBUS_MAX_FILTERS) {
    const int k = (int)((len - 1) / 8u);
    for (int f = 0; f < k; ++f) {
      b->filt_first[from][f] = sc_le_get32(pkt + 1 + 8 * f);
      b->filt_count[from][f] = sc_le_get32(pkt + 5 + 8 * f);
    }
    b->nfilt[from] = k;
    return;
  }
  /* Malformed packet: ignored, as a bus ignores a corrupted frame. */
}

int sc_simbus_poll(sc_simbus_t *b, int timeout_ms) {
  struct pollfd p[1 + SC_SIMBUS_MAX_CLIENTS];
  int map[1 + SC_SIMBUS_MAX_CLIENTS];
  nfds_t n = 0;
  p[n].fd = b->listen_fd;
  p[n].events = POLLIN;
  p[n].revents = 0;
  map[n++] = -1;
  for (int i = 0; i < SC_SIMBUS_MAX_CLIENTS; ++i)
    if (b->client_fd[i] >= 0) {
      p[n].fd = b->client_fd[i];
      p[n].events = POLLIN;
      p[n].revents = 0;
      map[n++] = i;
    }
  const int r = poll(p, n, timeout_ms);
  if (r < 0) return errno == EINTR ? -1 : 0;
  if (p[0].revents & POLLIN) {
    const int fd = accept4(b->listen_fd, NULL, NULL, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd >= 0) {
      /* Room for a burst of the sample stream (1600 frames/s and more with --speed) while a
       * client is descheduled: AF_UNIX charges queued packets to the sender's buffer. */
      const int want = 4 << 20;
      if (setsockopt(fd, SOL_SOCKET, SO_SNDBUFFORCE, &want, sizeof want) != 0)
        (void)setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &want, sizeof want);
      int placed = 0;
      for (int i = 0; i < SC_SIMBUS_MAX_CLIENTS && !placed; ++i)
        if (b->client_fd[i] < 0) {
          b->client_fd[i] = fd;
          placed = 1;
        }
      if (!placed) close(fd); /* bus full */
    }
  }
  for (nfds_t k = 1; k < n; ++k) {
    const int i = map[k];
    if (b->client_fd[i] < 0 || p[k].revents == 0) continue;
    /* Drain what is queued, a bounded number of packets per poll so that the sample clock
     * keeps running under a flood. */
    for (int m = 0; m < 64 && b->client_fd[i] >= 0; ++m) {
      uint8_t pkt[SC_SIMBUS_MAX_PACKET];
      const ssize_t len = recv(b->client_fd[i], pkt, sizeof pkt, MSG_DONTWAIT);
      if (len < 0 && errno == EINTR) continue;
      if (len < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
      if (len <= 0) {
        sc_sb_drop(b, i);
        break;
      }
      sc_sb_handle(b, i, pkt, (size_t)len);
    }
  }
  return 0;
}

void sc_simbus_close(sc_simbus_t *b) {
  for (int i = 0; i < SC_SIMBUS_MAX_CLIENTS; ++i)
    if (b->client_fd[i] >= 0) sc_sb_drop(b, i);
  if (b->listen_fd >= 0) {
    close(b->listen_fd);
    unlink(b->path);
  }
  b->listen_fd = -1;
}
