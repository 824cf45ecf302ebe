// strapcal host — a DroneCAN (UAVCAN v0) client for `--port dronecan:IFACE[,node=N][,host=N]`.
//
// The host is itself a DroneCAN node with a fixed id (default 127, the id the DroneCAN GUI tool
// uses): it publishes NodeStatus at 1 Hz and answers GetNodeInfo ("org.strapcal.host"), as the
// specification asks of every node with an id. Frames, transfer CRCs, reassembly and every
// message's layout are the firmware's own C code (sc/dronecan.h, firmware/core/src/dronecan*.c,
// the client's directions of the same layouts): one definition of each message. The bus is a
// SocketCAN CAN_RAW socket that passes 29-bit frames only (ISO-TP and the 11-bit stream on the
// same interface are not read). docs/protocol.md, "Host DroneCAN port".
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sc/dronecan.h"
#include "transport/link.hpp"

namespace sc::transport {

// Raw 29-bit frames (identifiers without SC_CAN_ID_EXT).
class ExtFrameBus {
 public:
  virtual ~ExtFrameBus() = default;
  // false: the transmit queue is full now (the frame stays queued in the node; try later).
  virtual bool send(const CanFrame &f) = 0;
  virtual bool recv(CanFrame &f, int timeout_ms) = 0;
  virtual std::string where() const = 0;  // "can0"
};
// CAN_RAW on a SocketCAN interface, 29-bit data frames only. Throws TransportError.
std::unique_ptr<ExtFrameBus> open_dronecan_socket(const std::string &iface);

struct DcanParam {
  std::uint16_t index = 0;
  std::string name;
  sc_dcan_value_t value{}, def{}, max{}, min{};
};
// "42", "0.0001234", "true", "\"SN1\"", "(empty)".
std::string dcan_value_text(const sc_dcan_value_t &v);
double dcan_f32(std::uint32_t bits);
double dcan_f16(std::uint16_t bits);

class DronecanClient {
 public:
  static constexpr std::uint8_t kDefaultHostNode = 127;
  DronecanClient(std::unique_ptr<ExtFrameBus> bus, std::uint8_t host_node);
  DronecanClient(const DronecanClient &) = delete;
  DronecanClient &operator=(const DronecanClient &) = delete;
  ~DronecanClient();

  // Listens for NodeStatus for ms: the node ids heard, ascending (the host's own excluded).
  std::vector<std::uint8_t> listen(int ms);
  // The node to talk to: `node` when nonzero (checked with GetNodeInfo), else the only node
  // heard. Throws TransportError naming what was heard.
  std::uint8_t select_node(std::uint8_t node);
  sc_dcan_node_info_t node_info(std::uint8_t node);
  // GetSet by name (or by index when name is empty); v: set this value first (nullptr: read).
  // nullopt: the node has no such parameter.
  std::optional<DcanParam> getset(std::uint8_t node, std::uint16_t index, const std::string &name,
                                  const sc_dcan_value_t *v = nullptr);
  // GetSet by name, the parameter required (TransportError when the node has none).
  DcanParam param(std::uint8_t node, const std::string &name, const sc_dcan_value_t *v = nullptr);
  std::vector<DcanParam> params(std::uint8_t node);
  // ExecuteOpcode (0 SAVE, 1 ERASE): the node's `ok`.
  bool execute_opcode(std::uint8_t node, std::uint8_t opcode);
  // RawIMU of `node` for up to ms; fn per message with its transfer id; stops when fn returns
  // false.
  void rawimu(std::uint8_t node, int ms,
              const std::function<bool(const sc_dcan_rawimu_t &, std::uint8_t tid)> &fn);
  // The last NodeStatus heard from node (nullopt: none yet).
  std::optional<sc_dcan_node_status_t> status_of(std::uint8_t node) const;
  const sc_dcan_stats_t &stats() const { return *sc_dcan_node_stats(&node_); }
  std::string where() const { return bus_->where(); }

  struct Transfer {
    sc_dcan_rx_slot_t key{};  // src, service, request, dtid, tid (buf unused)
    std::vector<std::uint8_t> payload;
  };

 private:
  // Reads frames for up to ms (at least one poll of the host node).
  void pump(int ms);
  std::vector<std::uint8_t> call(std::uint8_t node, std::uint8_t dtid, std::uint64_t sig,
                                 const std::vector<std::uint8_t> &req, const char *what);
  static std::uint64_t wants(void *ctx, std::uint8_t service, std::uint8_t request,
                             std::uint16_t dtid);
  static void on_transfer(void *ctx, const sc_dcan_rx_slot_t *key, const std::uint8_t *payload,
                          std::size_t len);

  std::unique_ptr<ExtFrameBus> bus_;
  sc_dcan_node_t node_{};
  std::deque<Transfer> responses_;
  std::deque<Transfer> imu_;
  std::map<std::uint8_t, sc_dcan_node_status_t> heard_;
  std::map<std::uint32_t, std::uint8_t> tids_;  // (dtid << 8 | node) -> next transfer id
};

}  // namespace sc::transport
