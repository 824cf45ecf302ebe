// strapcal host — read, zero and record over a DroneCAN port (dronecan:IFACE[,node=N,host=N]),
// the sensor's DroneCAN node (docs/protocol.md, "DroneCAN node" and "Host DroneCAN port").
// Every failure is an sc::Error with one line; nothing is changed on the node by read/record.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "transport/dronecan_client.hpp"
#include "transport/ops.hpp"

namespace sc::transport {

// The client on the port's interface (a SocketCAN socket).
std::unique_ptr<DronecanClient> open_dronecan(const PortUri &port);

// `strapcal read`: GetNodeInfo, the last NodeStatus and every parameter (param.GetSet by
// index), as the text the command prints.
std::string dronecan_read_report(DronecanClient &c, std::uint8_t node);

struct DcanZeroResult {
  double bias_rad_s[3] = {0, 0, 0};
  double seconds = 0;
};
// `strapcal zero`: field.zero_rate_lat_udeg, field.zero_rate_duration_s, then the trigger
// field.zero_rate; waits until it clears and reads the stored field bias (field.source 1).
// Throws when the node refuses the trigger or stores nothing (the gates rejected the window).
DcanZeroResult dronecan_zero(DronecanClient &c, std::uint8_t node, double lat_deg,
                             double duration_s,
                             const std::function<void(const std::string &)> &info);

// `strapcal record`: RawIMU into a compensated session (m/s^2, rad/s, no temperature column):
// one sample per RawIMU, the interval's mean (integral / integration_interval) at its
// timestamp (the latest sample's). missed: RawIMU not received (timestamp gaps).
Recording dronecan_record(DronecanClient &c, std::uint8_t node, const RecordOptions &opt,
                          const std::string &source);

}  // namespace sc::transport
