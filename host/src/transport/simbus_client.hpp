// strapcal host — a client node on the simulator bus (framing: common/include/sc/simbus.h).
#pragma once

#include <cstdint>
#include <string>

#include "transport/link.hpp"

namespace sc::transport {

class SimBusClient {
 public:
  // Connects to the simulator listening at path. Throws TransportError ("no simulator at ...").
  explicit SimBusClient(const std::string &path);
  ~SimBusClient();
  SimBusClient(const SimBusClient &) = delete;
  SimBusClient &operator=(const SimBusClient &) = delete;

  void send_can(std::uint32_t id, const std::uint8_t *data, std::uint8_t dlc);
  // Asks the device to forward the CAN frames with ids [first, first + count) to this client.
  void listen(std::uint32_t first, std::uint32_t count);
  // Waits up to timeout_ms for the next CAN frame; false on timeout.
  bool recv_can(CanFrame &f, int timeout_ms);
  // One I2C transaction (write wdata, then read rlen bytes). Returns the SC_SIMBUS_I2C_* status.
  std::uint8_t i2c_xfer(std::uint8_t addr, const std::uint8_t *wdata, std::size_t wlen,
                        std::uint8_t *rdata, std::size_t rlen, int timeout_ms);
  const std::string &path() const { return path_; }

 private:
  // Receives one packet into buf (max len); -1 on timeout. Throws when the simulator went away.
  int recv_packet(std::uint8_t *buf, std::size_t len, int timeout_ms);
  int fd_ = -1;
  std::string path_;
};

}  // namespace sc::transport
