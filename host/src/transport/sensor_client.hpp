// strapcal host — the operations the CLI needs from a sensor, over either protocol: UDS on a
// CAN-like port (can:, sim:) or the I2C register map (i2c:, sim-i2c:). Both carry the same
// DIDs, routines and unlock rule (docs/protocol.md).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sc/wire.h"
#include "transport/link.hpp"
#include "transport/uds_client.hpp"

namespace sc::transport {

// Decoded status DID FD01 and routine status record: the records of sc/wire.h, decoded by
// the same code the device's encoders are tested against (layouts in docs/protocol.md).
using DeviceStatus = sc_status_record_t;
DeviceStatus parse_status(const std::vector<std::uint8_t> &b);

using RoutineRecord = sc_routine_record_t;
RoutineRecord parse_routine_record(const std::vector<std::uint8_t> &b);

using Progress = std::function<void(std::size_t done, std::size_t total)>;

class SensorClient {
 public:
  virtual ~SensorClient() = default;
  virtual std::vector<std::uint8_t> read_did(std::uint16_t did) = 0;
  // Enters the session writes need (programming for the image, extended for routines) and
  // unlocks SecurityAccess with the device secret.
  virtual void unlock(const std::vector<std::uint8_t> &secret, bool programming) = 0;
  virtual void write_did(std::uint16_t did, const std::vector<std::uint8_t> &data,
                         const Progress &progress = {}) = 0;
  // RoutineControl; waits through responsePending; returns the status record.
  virtual std::vector<std::uint8_t> routine(std::uint8_t sub, std::uint16_t rid,
                                            const std::vector<std::uint8_t> &option = {}) = 0;
  virtual void reset() = 0;
  virtual void keep_alive() = 0;
  virtual std::string peer() const = 0;
  virtual FrameStats stats() const { return {}; }
};

std::unique_ptr<SensorClient> open_sensor(const PortUri &port);
// UDS over an already open link.
std::unique_ptr<SensorClient> open_sensor_over(std::unique_ptr<MessageLink> link);

// One line that says what happened and what to do, for an error of `what` (e.g. "write the
// parameter image"). NRC-specific advice for the common cases.
std::string explain(const NrcError &e, const std::string &what);

}  // namespace sc::transport
