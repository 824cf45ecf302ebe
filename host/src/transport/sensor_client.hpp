// strapcal host — the operations the CLI needs from a sensor, over either protocol: UDS on a
// CAN-like port (can:, sim:) or the I2C register map (i2c:, sim-i2c:). Both carry the same
// DIDs, routines and unlock rule (docs/protocol.md).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "transport/link.hpp"
#include "transport/uds_client.hpp"

namespace sc::transport {

// Decoded status DID FD01 (layout in docs/protocol.md).
struct DeviceStatus {
  std::uint8_t version = 0, flags = 0, active_slot = 0xFF, session = 0;
  std::uint32_t image_seq = 0, cal_id = 0, field_seq = 0, samples = 0, saturations = 0,
                temp_clamps = 0, corrupt_slots = 0, corrupt_field = 0, flash_errors = 0,
                image_writes = 0, resets = 0, max_erase = 0;
  std::uint8_t field_source = 0, routine_state = 0, routine_reason = 0, stream_mode = 0;
};
DeviceStatus parse_status(const std::vector<std::uint8_t> &b);

// Decoded routine status record (docs/protocol.md).
struct RoutineRecord {
  std::uint8_t state = 0, reason = 0, pose = 0, progress = 0, committed = 0, positions = 0;
  std::int32_t bias_q22[3] = {0, 0, 0}, sigma_q22[3] = {0, 0, 0};
};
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
