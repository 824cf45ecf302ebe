// strapcal host — transports to the sensor: ISO-TP message links for UDS, I2C block access,
// CAN sample-stream sources, and the port URIs that select them.
//
//   can:IFACE[,tx=0x7E0,rx=0x7E8]   kernel CAN_ISOTP socket (SocketCAN)        -> MessageLink
//   sim:PATH[,tx=..,rx=..]          CAN frames over the simulator bus (sc/simbus.h) with the
//                                   firmware's own ISO-TP linked into the host  -> MessageLink
//   i2c:/dev/i2c-N@0x68             i2c-dev, SMBus I2C-block transfers (<= 32 bytes) -> I2cBus
//   sim-i2c:PATH[@0x68]             I2C transactions over the simulator bus    -> I2cBus
//   dronecan:IFACE[,node=N,host=127] DroneCAN node on SocketCAN (transport/dronecan_client.hpp)
// Every failure is a TransportError with one line that says what to check.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/error.hpp"

namespace sc::transport {

class TransportError : public sc::Error {
 public:
  explicit TransportError(const std::string &what, ErrorCode code = ErrorCode::Transport)
      : sc::Error(code, what) {}
};

// Frame counters of a CAN link (for the flash benchmark): frames this node sent / received on
// the link's two identifiers.
struct FrameStats {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
};

// One ISO-TP connection (request id -> response id) carrying whole UDS messages.
class MessageLink {
 public:
  virtual ~MessageLink() = default;
  // Sends one message (1..4095 bytes); returns when it is on the bus. Throws TransportError.
  virtual void send(const std::vector<std::uint8_t> &msg) = 0;
  // Waits up to timeout_ms for one message; false on timeout. Throws TransportError.
  virtual bool recv(std::vector<std::uint8_t> &msg, int timeout_ms) = 0;
  // "0x7E8 on can0": names the peer in error messages.
  virtual std::string peer() const = 0;
  virtual FrameStats stats() const { return {}; }
};

// An I2C target behind a controller, accessed with SMBus I2C-block transfers only.
class I2cBus {
 public:
  virtual ~I2cBus() = default;
  // Register write: reg then n data bytes (n <= 32). Throws TransportError (NACK included).
  virtual void write_block(std::uint8_t reg, const std::uint8_t *data, std::size_t n) = 0;
  // Register read: write reg, repeated START, read n bytes (1 <= n <= 32).
  virtual void read_block(std::uint8_t reg, std::uint8_t *data, std::size_t n) = 0;
  virtual std::string peer() const = 0;  // "0x68 on /dev/i2c-1"
};

struct CanFrame {
  std::uint32_t id = 0;
  std::uint8_t dlc = 0;
  std::uint8_t data[8] = {0};
};

// Receives raw CAN frames with identifiers in [first_id, first_id + count) (the sample stream).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual bool recv(CanFrame &f, int timeout_ms) = 0;
  virtual std::string where() const = 0;
};

struct PortUri {
  enum class Kind { Can, Sim, I2c, SimI2c, DroneCan } kind = Kind::Sim;
  std::string path;             // interface name, socket path or i2c-dev node
  std::uint32_t tx_id = 0x7E0;  // tester -> sensor
  std::uint32_t rx_id = 0x7E8;  // sensor -> tester
  std::uint8_t i2c_addr = 0x68;
  std::uint8_t dcan_node = 0;    // dronecan: the sensor's node id (0: the only node heard)
  std::uint8_t dcan_host = 127;  // dronecan: the host's own node id
  std::string text;              // as given
  bool is_can_like() const { return kind == Kind::Can || kind == Kind::Sim; }
};

// Parses a port URI (above); throws sc::Error with the accepted forms on a bad one.
PortUri parse_port_uri(const std::string &uri);

std::unique_ptr<MessageLink> open_message_link(const PortUri &p);
std::unique_ptr<I2cBus> open_i2c_bus(const PortUri &p);
// Stream frames [first_id, first_id + count) on a CAN-like port.
std::unique_ptr<FrameSource> open_frame_source(const PortUri &p, std::uint32_t first_id,
                                               std::uint32_t count);

// Individual backends (also used directly by tests).
std::unique_ptr<MessageLink> open_kernel_isotp(const std::string &iface, std::uint32_t tx_id,
                                               std::uint32_t rx_id);
std::unique_ptr<MessageLink> open_sim_isotp(const std::string &path, std::uint32_t tx_id,
                                            std::uint32_t rx_id);
std::unique_ptr<I2cBus> open_i2c_dev(const std::string &dev, std::uint8_t addr);
std::unique_ptr<I2cBus> open_sim_i2c(const std::string &path, std::uint8_t addr);
std::unique_ptr<FrameSource> open_sim_frame_source(const std::string &path, std::uint32_t first_id,
                                                   std::uint32_t count);
std::unique_ptr<FrameSource> open_can_frame_source(const std::string &iface, std::uint32_t first_id,
                                                   std::uint32_t count);

// Monotonic milliseconds (steady_clock).
inline std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace sc::transport
