// strapcal host — simulator bus client and the two backends over it: sim:PATH (CAN frames with
// the firmware's own ISO-TP, sc/isotp.h, linked into the host) and sim-i2c:PATH.
#include "transport/simbus_client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "sc/isotp.h"
#include "sc/le.h"
#include "sc/simbus.h"

namespace sc::transport {

SimBusClient::SimBusClient(const std::string &path) : path_(path) {
  sockaddr_un sa{};
  sa.sun_family = AF_UNIX;
  if (path.size() >= sizeof sa.sun_path)
    throw TransportError("sim:" + path + ": socket path too long");
  std::memcpy(sa.sun_path, path.c_str(), path.size() + 1);
  fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw TransportError(std::string("cannot create a socket: ") + std::strerror(errno));
  // A large receive queue: the sample stream keeps coming while this process is descheduled.
  const int want = 4 << 20;
  if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &want, sizeof want) != 0)
    (void)::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &want, sizeof want);
  if (::connect(fd_, reinterpret_cast<sockaddr *>(&sa), sizeof sa) != 0) {
    const int e = errno;
    ::close(fd_);
    fd_ = -1;
    if (e == ENOENT || e == ECONNREFUSED)
      throw TransportError("no device simulator at sim:" + path +
                           ": is strapcal-device running with --bus sim:" + path + "?");
    throw TransportError("cannot connect to sim:" + path + ": " + std::strerror(e));
  }
}

SimBusClient::~SimBusClient() {
  if (fd_ >= 0) ::close(fd_);
}

void SimBusClient::send_can(std::uint32_t id, const std::uint8_t *data, std::uint8_t dlc) {
  std::uint8_t pkt[SC_SIMBUS_CAN_LEN] = {0};
  pkt[0] = SC_SIMBUS_CAN;
  sc_le_put32(pkt + 1, id & 0x7FFu);
  pkt[5] = dlc;
  if (dlc > 0) std::memcpy(pkt + 6, data, dlc);
  for (;;) {
    const ssize_t n = ::send(fd_, pkt, sizeof pkt, MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(sizeof pkt)) return;
    if (n < 0 && errno == EINTR) continue;
    throw TransportError("sim:" + path_ + ": the device simulator went away (" +
                         std::strerror(errno) + ")");
  }
}

void SimBusClient::listen(std::uint32_t first, std::uint32_t count) {
  std::uint8_t pkt[9] = {SC_SIMBUS_LISTEN};
  sc_le_put32(pkt + 1, first);
  sc_le_put32(pkt + 5, count);
  if (::send(fd_, pkt, sizeof pkt, MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof pkt))
    throw TransportError("sim:" + path_ + ": the device simulator went away");
}

int SimBusClient::recv_packet(std::uint8_t *buf, std::size_t len, int timeout_ms) {
  const std::int64_t deadline = now_ms() + timeout_ms;
  for (;;) {
    const std::int64_t left = deadline - now_ms();
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, left > 0 ? static_cast<int>(left) : 0);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw TransportError(std::string("poll: ") + std::strerror(errno));
    if (r == 0) return -1;
    const ssize_t n = ::recv(fd_, buf, len, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw TransportError("sim:" + path_ + ": the device simulator closed the connection");
    return static_cast<int>(n);
  }
}

bool SimBusClient::recv_can(CanFrame &f, int timeout_ms) {
  const std::int64_t deadline = now_ms() + timeout_ms;
  for (;;) {
    std::uint8_t pkt[SC_SIMBUS_MAX_PACKET];
    const std::int64_t left = deadline - now_ms();
    const int n = recv_packet(pkt, sizeof pkt, left > 0 ? static_cast<int>(left) : 0);
    if (n < 0) return false;
    if (n == static_cast<int>(SC_SIMBUS_CAN_LEN) && pkt[0] == SC_SIMBUS_CAN && pkt[5] <= 8) {
      f.id = sc_le_get32(pkt + 1);
      f.dlc = pkt[5];
      std::memcpy(f.data, pkt + 6, 8);
      return true;
    }
  }
}

std::uint8_t SimBusClient::i2c_xfer(std::uint8_t addr, const std::uint8_t *wdata, std::size_t wlen,
                                    std::uint8_t *rdata, std::size_t rlen, int timeout_ms) {
  if (wlen > SC_SIMBUS_I2C_MAX_WRITE || rlen > SC_SIMBUS_I2C_MAX_READ)
    throw TransportError("I2C transfer longer than 32 bytes");
  std::uint8_t pkt[4 + SC_SIMBUS_I2C_MAX_WRITE];
  pkt[0] = SC_SIMBUS_I2C_XFER;
  pkt[1] = addr;
  pkt[2] = static_cast<std::uint8_t>(wlen);
  pkt[3] = static_cast<std::uint8_t>(rlen);
  if (wlen > 0) std::memcpy(pkt + 4, wdata, wlen);
  if (::send(fd_, pkt, 4 + wlen, MSG_NOSIGNAL) != static_cast<ssize_t>(4 + wlen))
    throw TransportError("sim-i2c:" + path_ + ": the device simulator went away");
  const std::int64_t deadline = now_ms() + timeout_ms;
  for (;;) {
    std::uint8_t rep[SC_SIMBUS_MAX_PACKET];
    const std::int64_t left = deadline - now_ms();
    const int n = recv_packet(rep, sizeof rep, left > 0 ? static_cast<int>(left) : 0);
    if (n < 0)
      throw TransportError("no I2C answer from sim-i2c:" + path_ + ": is the simulator stuck?");
    if (n >= 2 && rep[0] == SC_SIMBUS_I2C_REPLY) {
      if (rep[1] == SC_SIMBUS_I2C_ACK) {
        if (static_cast<std::size_t>(n) != 2 + rlen)
          throw TransportError("sim-i2c:" + path_ + ": malformed I2C reply");
        if (rlen > 0) std::memcpy(rdata, rep + 2, rlen);
      }
      return rep[1];
    }
    // A CAN frame (we are not listening, but be tolerant): skip.
  }
}

namespace {

// sim:PATH — the common ISO-TP (sc/isotp.h) over simulator-bus CAN frames.
class SimIsoTpLink final : public MessageLink {
 public:
  SimIsoTpLink(const std::string &path, std::uint32_t tx_id, std::uint32_t rx_id)
      : bus_(path), rx_id_(rx_id), tp_(std::make_unique<sc_isotp_t>()) {
    sc_isotp_config_t cfg{};
    cfg.tx_id = tx_id;
    cfg.rx_id = rx_id;
    cfg.block_size = 0;  // as the kernel's CAN_ISOTP default: one FC per message
    cfg.st_min = 0;
    cfg.wft_max = SC_ISOTP_DEFAULT_WFT_MAX;
    cfg.padding = 1;
    cfg.send_frame = &SimIsoTpLink::send_frame;
    cfg.on_rx = &SimIsoTpLink::on_rx;
    cfg.on_tx_done = &SimIsoTpLink::on_tx_done;
    cfg.ctx = this;
    if (sc_isotp_init(tp_.get(), &cfg) != SC_OK)
      throw TransportError("sim:" + path + ": invalid CAN identifiers");
    bus_.listen(rx_id, 1);
  }

  void send(const std::vector<std::uint8_t> &msg) override {
    tx_done_ = false;
    const sc_status_t st = sc_isotp_send(tp_.get(), msg.data(), msg.size(), clock());
    if (st != SC_OK) throw TransportError("ISO-TP send: " + std::string(sc_status_str(st)));
    // The kernel's CAN_ISOTP with WAIT_TX_DONE returns when the last frame is out; do the same.
    while (!tx_done_) pump(5);
    if (tx_status_ != SC_OK)
      throw TransportError(
          tx_status_ == SC_ERR_TIMEOUT
              ? "no flow control from " + peer() + ": is the sensor powered and the bitrate right?"
              : "ISO-TP send to " + peer() + " aborted: " + sc_status_str(tx_status_));
  }

  bool recv(std::vector<std::uint8_t> &msg, int timeout_ms) override {
    const std::int64_t deadline = now_ms() + timeout_ms;
    while (rx_.empty()) {
      const std::int64_t left = deadline - now_ms();
      // A reception in progress may finish after the deadline only within N_Cr; give up then.
      if (left <= 0 && !sc_isotp_rx_busy(tp_.get())) return false;
      pump(left > 0 ? static_cast<int>(std::min<std::int64_t>(left, 5)) : 5);
    }
    msg = std::move(rx_.front());
    rx_.erase(rx_.begin());
    return true;
  }

  std::string peer() const override {
    char b[64];
    std::snprintf(b, sizeof b, "0x%03X on sim:", rx_id_);
    return b + bus_.path();
  }

  FrameStats stats() const override { return {tp_->stats.frames_tx, tp_->stats.frames_rx}; }

 private:
  static std::uint32_t clock() { return static_cast<std::uint32_t>(now_ms()); }
  void pump(int timeout_ms) {
    CanFrame f;
    if (bus_.recv_can(f, timeout_ms)) {
      sc_isotp_on_frame(tp_.get(), f.id, f.data, f.dlc, clock());
      // Drain whatever else is queued without waiting.
      while (bus_.recv_can(f, 0)) sc_isotp_on_frame(tp_.get(), f.id, f.data, f.dlc, clock());
    }
    sc_isotp_poll(tp_.get(), clock());
  }
  static sc_status_t send_frame(void *ctx, std::uint32_t id, const std::uint8_t *data,
                                std::uint8_t dlc) {
    auto *self = static_cast<SimIsoTpLink *>(ctx);
    try {
      self->bus_.send_can(id, data, dlc);
    } catch (const TransportError &) {
      return SC_ERR_STATE;
    }
    return SC_OK;
  }
  static void on_rx(void *ctx, const std::uint8_t *msg, std::size_t len) {
    static_cast<SimIsoTpLink *>(ctx)->rx_.emplace_back(msg, msg + len);
  }
  static void on_tx_done(void *ctx, sc_status_t st) {
    auto *self = static_cast<SimIsoTpLink *>(ctx);
    self->tx_done_ = true;
    self->tx_status_ = st;
  }

  SimBusClient bus_;
  std::uint32_t rx_id_;  // the peer (the sensor) sends on it
  std::unique_ptr<sc_isotp_t> tp_;
  std::vector<std::vector<std::uint8_t>> rx_;
  bool tx_done_ = false;
  sc_status_t tx_status_ = SC_OK;
};

class SimI2c final : public I2cBus {
 public:
  SimI2c(const std::string &path, std::uint8_t addr) : bus_(path), addr_(addr) {}
  void write_block(std::uint8_t reg, const std::uint8_t *data, std::size_t n) override {
    if (n > SC_SIMBUS_I2C_MAX_READ) throw TransportError("I2C block write longer than 32 bytes");
    std::uint8_t w[1 + SC_SIMBUS_I2C_MAX_READ];
    w[0] = reg;
    if (n > 0) std::memcpy(w + 1, data, n);
    check(bus_.i2c_xfer(addr_, w, 1 + n, nullptr, 0, kTimeoutMs), "write", reg);
  }
  void read_block(std::uint8_t reg, std::uint8_t *data, std::size_t n) override {
    if (n == 0 || n > SC_SIMBUS_I2C_MAX_READ)
      throw TransportError("I2C block read of 0 or more than 32 bytes");
    check(bus_.i2c_xfer(addr_, &reg, 1, data, n, kTimeoutMs), "read", reg);
  }
  std::string peer() const override {
    char b[16];
    std::snprintf(b, sizeof b, "0x%02X", addr_);
    return std::string(b) + " on sim-i2c:" + bus_.path();
  }

 private:
  static constexpr int kTimeoutMs = 1000;
  void check(std::uint8_t st, const char *what, std::uint8_t reg) {
    if (st == SC_SIMBUS_I2C_ACK) return;
    char b[64];
    std::snprintf(b, sizeof b, "register 0x%02X: ", reg);
    if (st == SC_SIMBUS_I2C_NACK_ADDR)
      throw TransportError("no I2C target at " + peer() +
                           ": is the address right (strapcal-device --i2c-addr)?");
    throw TransportError(std::string("I2C ") + what + " of " + b + "NACK from " + peer());
  }
  SimBusClient bus_;
  std::uint8_t addr_;
};

class SimFrameSource final : public FrameSource {
 public:
  SimFrameSource(const std::string &path, std::uint32_t first, std::uint32_t count)
      : bus_(path), first_(first), count_(count) {
    bus_.listen(first, count);
  }
  bool recv(CanFrame &f, int timeout_ms) override {
    const std::int64_t deadline = now_ms() + timeout_ms;
    for (;;) {
      const std::int64_t left = deadline - now_ms();
      if (!bus_.recv_can(f, left > 0 ? static_cast<int>(left) : 0)) return false;
      if (f.id >= first_ && f.id < first_ + count_) return true;
    }
  }
  std::string where() const override { return "sim:" + bus_.path(); }

 private:
  SimBusClient bus_;
  std::uint32_t first_, count_;
};

}  // namespace

std::unique_ptr<MessageLink> open_sim_isotp(const std::string &path, std::uint32_t tx_id,
                                            std::uint32_t rx_id) {
  return std::make_unique<SimIsoTpLink>(path, tx_id, rx_id);
}

std::unique_ptr<I2cBus> open_sim_i2c(const std::string &path, std::uint8_t addr) {
  return std::make_unique<SimI2c>(path, addr);
}

std::unique_ptr<FrameSource> open_sim_frame_source(const std::string &path, std::uint32_t first,
                                                   std::uint32_t count) {
  return std::make_unique<SimFrameSource>(path, first, count);
}

}  // namespace sc::transport
