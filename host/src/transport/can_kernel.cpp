// strapcal host — SocketCAN backends: can:IFACE through the kernel's CAN_ISOTP socket
// (Documentation/networking/iso15765-2.rst) and the sample stream through CAN_RAW.
//
// Pitfalls (../shared/ENVIRONMENT.md): without CAN_ISOTP_WAIT_TX_DONE a write() reports success
// even when the peer never sent its flow control, and the error only surfaces on the next
// call; so the flag is always set and a write() error is reported against this request. TX
// padding with 0xCC gives the 8-byte frames testers expect. The kernel's N_Bs is fixed at 1 s.
#include <linux/can.h>
#include <linux/can/isotp.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "sc/protocol.h"
#include "transport/link.hpp"

namespace sc::transport {

namespace {

std::string hex_id(std::uint32_t id) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%03X", id);
  return b;
}

int open_can_socket(int type, int proto, const std::string &iface) {
  const int fd = ::socket(PF_CAN, type | SOCK_CLOEXEC, proto);
  if (fd < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT)
      throw TransportError("this kernel has no SocketCAN: cannot open can:" + iface +
                           " (use a machine with CAN, or sim:PATH)");
    if (e == EPROTONOSUPPORT)
      throw TransportError(proto == CAN_ISOTP
                               ? "the kernel has no CAN ISO-TP: run 'modprobe can-isotp'"
                               : "the kernel has no CAN_RAW: run 'modprobe can-raw'");
    throw TransportError("cannot open a CAN socket: " + std::string(std::strerror(e)));
  }
  return fd;
}

unsigned iface_index(int fd, const std::string &iface) {
  if (iface.size() >= IFNAMSIZ) {
    ::close(fd);
    throw TransportError("CAN interface name too long: " + iface);
  }
  const unsigned idx = ::if_nametoindex(iface.c_str());
  if (idx == 0) {
    ::close(fd);
    throw TransportError("no CAN interface " + iface + ": is the adapter plugged in ('ip link')?");
  }
  return idx;
}

class KernelIsoTpLink final : public MessageLink {
 public:
  KernelIsoTpLink(const std::string &iface, std::uint32_t tx_id, std::uint32_t rx_id)
      : iface_(iface), rx_id_(rx_id) {
    fd_ = open_can_socket(SOCK_DGRAM, CAN_ISOTP, iface);
    const unsigned idx = iface_index(fd_, iface);
    can_isotp_options opt{};
    opt.flags = CAN_ISOTP_TX_PADDING | CAN_ISOTP_WAIT_TX_DONE;
    opt.txpad_content = SC_ISOTP_PAD_BYTE;
    opt.rxpad_content = SC_ISOTP_PAD_BYTE;
    opt.frame_txtime = CAN_ISOTP_FRAME_TXTIME_ZERO;  // no extra gap between our CFs
    can_isotp_fc_options fc{};
    fc.bs = 0;  // one FC per message: the fewest frames (the device's RAM takes 4095 bytes)
    fc.stmin = 0;
    fc.wftmax = 0;
    if (::setsockopt(fd_, SOL_CAN_ISOTP, CAN_ISOTP_OPTS, &opt, sizeof opt) != 0 ||
        ::setsockopt(fd_, SOL_CAN_ISOTP, CAN_ISOTP_RECV_FC, &fc, sizeof fc) != 0) {
      const int e = errno;
      ::close(fd_);
      throw TransportError("CAN_ISOTP options on " + iface + ": " + std::strerror(e));
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(idx);
    addr.can_addr.tp.tx_id = tx_id;
    addr.can_addr.tp.rx_id = rx_id;
    if (::bind(fd_, reinterpret_cast<sockaddr *>(&addr), sizeof addr) != 0) {
      const int e = errno;
      ::close(fd_);
      throw TransportError("cannot bind ISO-TP " + hex_id(tx_id) + "/" + hex_id(rx_id) + " on " +
                           iface + ": " + std::strerror(e) + " (is the interface up?)");
    }
  }
  ~KernelIsoTpLink() override { ::close(fd_); }

  void send(const std::vector<std::uint8_t> &msg) override {
    for (;;) {
      const ssize_t n = ::write(fd_, msg.data(), msg.size());
      if (n == static_cast<ssize_t>(msg.size())) {
        // Frames this message took: SF, or FF + CFs (the FC is the peer's).
        tx_frames_ += msg.size() <= 7 ? 1 : 1 + (msg.size() - 6 + 6) / 7;
        rx_frames_ += msg.size() <= 7 ? 0 : 1;
        return;
      }
      if (n < 0 && errno == EINTR) continue;
      const int e = errno;
      if (e == ECOMM || e == ETIMEDOUT)
        throw TransportError("no response from " + peer() +
                             ": is the sensor powered and the bitrate right?");
      if (e == ENETDOWN) throw TransportError(iface_ + " is down: 'ip link set " + iface_ + " up'");
      if (e == EMSGSIZE) throw TransportError("message too long for ISO-TP (4095 bytes)");
      if (e == ENOBUFS)
        throw TransportError(iface_ +
                             ": transmit queue full: is the bus terminated and the "
                             "bitrate right?");
      throw TransportError("ISO-TP send on " + iface_ + ": " + std::strerror(e));
    }
  }

  bool recv(std::vector<std::uint8_t> &msg, int timeout_ms) override {
    const std::int64_t deadline = now_ms() + timeout_ms;
    for (;;) {
      const std::int64_t left = deadline - now_ms();
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, left > 0 ? static_cast<int>(left) : 0);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) throw TransportError(std::string("poll: ") + std::strerror(errno));
      if (r == 0) return false;
      std::uint8_t buf[SC_ISOTP_MAX_MSG + 1];
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        const int e = errno;
        // The kernel reports a reception aborted by the peer (lost CF, N_Cr): the response is
        // lost; report it as such rather than waiting for the full timeout.
        if (e == EILSEQ || e == ETIMEDOUT || e == ECOMM || e == EBADMSG)
          throw TransportError("incomplete response from " + peer() + " (" + std::strerror(e) +
                               "): check the bus wiring and termination");
        throw TransportError("ISO-TP receive on " + iface_ + ": " + std::strerror(e));
      }
      msg.assign(buf, buf + n);
      rx_frames_ += n <= 7 ? 1 : 1 + (static_cast<std::size_t>(n) - 6 + 6) / 7;
      tx_frames_ += n <= 7 ? 0 : 1;
      return true;
    }
  }

  std::string peer() const override { return hex_id(rx_id_) + " on " + iface_; }
  FrameStats stats() const override { return {tx_frames_, rx_frames_}; }

 private:
  int fd_ = -1;
  std::string iface_;
  std::uint32_t rx_id_;  // the peer (the sensor) sends on it
  std::uint64_t tx_frames_ = 0, rx_frames_ = 0;
};

class CanRawFrameSource final : public FrameSource {
 public:
  CanRawFrameSource(const std::string &iface, std::uint32_t first, std::uint32_t count)
      : iface_(iface) {
    fd_ = open_can_socket(SOCK_RAW, CAN_RAW, iface);
    const unsigned idx = iface_index(fd_, iface);
    std::vector<can_filter> flt;
    for (std::uint32_t i = 0; i < count; ++i)
      flt.push_back({(first + i) & CAN_SFF_MASK, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, flt.data(),
                     static_cast<socklen_t>(flt.size() * sizeof(can_filter))) != 0) {
      const int e = errno;
      ::close(fd_);
      throw TransportError("CAN_RAW filter on " + iface + ": " + std::strerror(e));
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(idx);
    if (::bind(fd_, reinterpret_cast<sockaddr *>(&addr), sizeof addr) != 0) {
      const int e = errno;
      ::close(fd_);
      throw TransportError("cannot bind CAN_RAW on " + iface + ": " + std::strerror(e));
    }
  }
  ~CanRawFrameSource() override { ::close(fd_); }
  bool recv(CanFrame &f, int timeout_ms) override {
    const std::int64_t deadline = now_ms() + timeout_ms;
    for (;;) {
      const std::int64_t left = deadline - now_ms();
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, left > 0 ? static_cast<int>(left) : 0);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) throw TransportError(std::string("poll: ") + std::strerror(errno));
      if (r == 0) return false;
      can_frame fr{};
      const ssize_t n = ::read(fd_, &fr, sizeof fr);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw TransportError("CAN receive on " + iface_ + ": " + std::strerror(errno));
      if (n != static_cast<ssize_t>(sizeof fr) || fr.can_dlc > 8) continue;
      f.id = fr.can_id & CAN_SFF_MASK;
      f.dlc = fr.can_dlc;
      std::memcpy(f.data, fr.data, 8);
      return true;
    }
  }
  std::string where() const override { return iface_; }

 private:
  int fd_ = -1;
  std::string iface_;
};

}  // namespace

std::unique_ptr<MessageLink> open_kernel_isotp(const std::string &iface, std::uint32_t tx_id,
                                               std::uint32_t rx_id) {
  return std::make_unique<KernelIsoTpLink>(iface, tx_id, rx_id);
}

std::unique_ptr<FrameSource> open_can_frame_source(const std::string &iface, std::uint32_t first,
                                                   std::uint32_t count) {
  return std::make_unique<CanRawFrameSource>(iface, first, count);
}

std::unique_ptr<FrameSource> open_frame_source(const PortUri &p, std::uint32_t first,
                                               std::uint32_t count) {
  switch (p.kind) {
    case PortUri::Kind::Can: return open_can_frame_source(p.path, first, count);
    case PortUri::Kind::Sim: return open_sim_frame_source(p.path, first, count);
    default:
      throw sc::Error("the sample stream is sent on CAN only: use a can: or sim: port, not " +
                      p.text);
  }
}

}  // namespace sc::transport
