// strapcal host — port URI parsing (transport/link.hpp).
#include <cstdlib>

#include "transport/i2c_trace.hpp"
#include "transport/link.hpp"

namespace sc::transport {

namespace {

const char *kForms =
    "expected can:IFACE[,tx=0x7E0,rx=0x7E8], sim:PATH[,tx=..,rx=..], i2c:/dev/i2c-N@0x68 or "
    "sim-i2c:PATH[@0x68] or dronecan:IFACE[,node=N,host=127]";

std::uint32_t parse_num(const std::string &uri, const std::string &s, std::uint32_t max) {
  if (s.empty()) throw sc::Error("port " + uri + ": empty number; " + kForms);
  char *end = nullptr;
  const unsigned long v = std::strtoul(s.c_str(), &end, 0);
  if (*end != '\0' || v > max)
    throw sc::Error("port " + uri + ": bad number '" + s + "' (at most " + std::to_string(max) +
                    ")");
  return static_cast<std::uint32_t>(v);
}

// Splits "NAME,k=v,k=v": NAME into p.path, then each option to opt(key, value).
template <class F>
void split_opts(const std::string &rest, PortUri &p, F opt) {
  const auto comma = rest.find(',');
  p.path = rest.substr(0, comma);
  std::string opts = comma == std::string::npos ? "" : rest.substr(comma + 1);
  while (!opts.empty()) {
    const auto c = opts.find(',');
    const std::string kv = opts.substr(0, c);
    opts = c == std::string::npos ? "" : opts.substr(c + 1);
    const auto eq = kv.find('=');
    opt(kv.substr(0, eq), eq == std::string::npos ? std::string() : kv.substr(eq + 1));
  }
}

// "IFACE[,tx=N][,rx=N]": the CAN options.
void parse_can_opts(const std::string &uri, const std::string &rest, PortUri &p) {
  split_opts(rest, p, [&](const std::string &k, const std::string &v) {
    if (k == "tx")
      p.tx_id = parse_num(uri, v, 0x7FF);
    else if (k == "rx")
      p.rx_id = parse_num(uri, v, 0x7FF);
    else
      throw sc::Error("port " + uri + ": unknown option '" + k + "' (tx=, rx=)");
  });
  if (p.tx_id == p.rx_id) throw sc::Error("port " + uri + ": tx and rx identifiers are equal");
}

// "IFACE[,node=N][,host=N]": the DroneCAN options.
void parse_dronecan_opts(const std::string &uri, const std::string &rest, PortUri &p) {
  split_opts(rest, p, [&](const std::string &k, const std::string &v) {
    if (k != "node" && k != "host")
      throw sc::Error("port " + uri + ": unknown option '" + k + "' (node=, host=)");
    const std::uint32_t id = parse_num(uri, v, 127);
    if (id == 0) throw sc::Error("port " + uri + ": " + k + "=0: a node id is 1..127");
    (k == "node" ? p.dcan_node : p.dcan_host) = static_cast<std::uint8_t>(id);
  });
  if (p.dcan_node == p.dcan_host)
    throw sc::Error("port " + uri + ": node and host ids are equal (the host's default is 127)");
}

void parse_i2c_addr(const std::string &uri, const std::string &rest, PortUri &p,
                    bool addr_required) {
  const auto at = rest.rfind('@');
  if (at == std::string::npos) {
    if (addr_required) throw sc::Error("port " + uri + ": no target address; " + kForms);
    p.path = rest;
    return;
  }
  p.path = rest.substr(0, at);
  const std::uint32_t a = parse_num(uri, rest.substr(at + 1), 0x7F);
  if (a < 0x08 || a > 0x77)
    throw sc::Error("port " + uri + ": 0x" + rest.substr(at + 1) +
                    " is a reserved I2C address (use 0x08..0x77)");
  p.i2c_addr = static_cast<std::uint8_t>(a);
}

}  // namespace

PortUri parse_port_uri(const std::string &uri) {
  PortUri p;
  p.text = uri;
  const auto colon = uri.find(':');
  if (colon == std::string::npos) throw sc::Error("port " + uri + ": no scheme; " + kForms);
  const std::string scheme = uri.substr(0, colon);
  const std::string rest = uri.substr(colon + 1);
  if (scheme == "can") {
    p.kind = PortUri::Kind::Can;
    parse_can_opts(uri, rest, p);
  } else if (scheme == "sim") {
    p.kind = PortUri::Kind::Sim;
    parse_can_opts(uri, rest, p);
  } else if (scheme == "i2c") {
    p.kind = PortUri::Kind::I2c;
    parse_i2c_addr(uri, rest, p, true);
  } else if (scheme == "dronecan") {
    p.kind = PortUri::Kind::DroneCan;
    parse_dronecan_opts(uri, rest, p);
  } else if (scheme == "sim-i2c") {
    p.kind = PortUri::Kind::SimI2c;
    parse_i2c_addr(uri, rest, p, false);
  } else {
    throw sc::Error("port " + uri + ": unknown scheme '" + scheme + "'; " + kForms);
  }
  if (p.path.empty()) throw sc::Error("port " + uri + ": empty path; " + kForms);
  return p;
}

std::unique_ptr<MessageLink> open_message_link(const PortUri &p) {
  switch (p.kind) {
    case PortUri::Kind::Can: return open_kernel_isotp(p.path, p.tx_id, p.rx_id);
    case PortUri::Kind::Sim: return open_sim_isotp(p.path, p.tx_id, p.rx_id);
    case PortUri::Kind::DroneCan:
      throw sc::Error("port " + p.text +
                      " is a DroneCAN port: this command needs UDS (can:IFACE); DroneCAN serves "
                      "read, zero and record");
    default: throw sc::Error("port " + p.text + " is an I2C port, not a CAN port");
  }
}

std::unique_ptr<I2cBus> open_i2c_bus(const PortUri &p) {
  switch (p.kind) {
    case PortUri::Kind::I2c: return maybe_trace_i2c(open_i2c_dev(p.path, p.i2c_addr));
    case PortUri::Kind::SimI2c: return maybe_trace_i2c(open_sim_i2c(p.path, p.i2c_addr));
    default: throw sc::Error("port " + p.text + " is a CAN port, not an I2C port");
  }
}

}  // namespace sc::transport
