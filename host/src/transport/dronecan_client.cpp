// strapcal host — DroneCAN client (transport/dronecan_client.hpp): the host node on the
// firmware's node code, its service calls and the SocketCAN bus of 29-bit frames.
#include "transport/dronecan_client.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace sc::transport {

namespace {

constexpr int kCallTimeoutMs = 500;  // per attempt; a node answers within a few ms
constexpr int kCallAttempts = 3;
constexpr std::uint8_t kRequestPriority = 16;

class DronecanSocket final : public ExtFrameBus {
 public:
  explicit DronecanSocket(const std::string &iface) : iface_(iface) {
    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW);
    if (fd_ < 0) {
      const int e = errno;
      if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT)
        throw TransportError("this kernel has no SocketCAN CAN_RAW: cannot open dronecan:" + iface +
                             " (modprobe can-raw, or use a machine with CAN)");
      throw TransportError("cannot open a CAN socket: " + std::string(std::strerror(e)));
    }
    const unsigned idx = iface.size() < IFNAMSIZ ? ::if_nametoindex(iface.c_str()) : 0;
    if (idx == 0) fail("no CAN interface " + iface + ": is the adapter plugged in ('ip link')?");
    can_filter flt{};
    flt.can_id = CAN_EFF_FLAG;  // every 29-bit data frame, nothing else
    flt.can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &flt, sizeof flt) != 0)
      fail("CAN filter on " + iface + ": " + std::strerror(errno));
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(idx);
    if (::bind(fd_, reinterpret_cast<sockaddr *>(&addr), sizeof addr) != 0)
      fail("cannot bind to " + iface + ": " + std::strerror(errno) + " (is it up?)");
  }
  DronecanSocket(const DronecanSocket &) = delete;
  DronecanSocket &operator=(const DronecanSocket &) = delete;
  ~DronecanSocket() override { ::close(fd_); }

  bool send(const CanFrame &f) override {
    can_frame fr{};
    fr.can_id = (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
    fr.can_dlc = f.dlc;
    std::memcpy(fr.data, f.data, f.dlc);
    for (;;) {
      const ssize_t n = ::write(fd_, &fr, sizeof fr);
      if (n == static_cast<ssize_t>(sizeof fr)) return true;
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == ENOBUFS)) return false;
      if (n < 0 && errno == ENETDOWN) throw TransportError(iface_ + " is down");
      throw TransportError("CAN write on " + iface_ + ": " + std::strerror(errno));
    }
  }

  bool recv(CanFrame &f, int timeout_ms) override {
    for (;;) {
      can_frame fr{};
      const ssize_t n = ::read(fd_, &fr, sizeof fr);
      if (n == static_cast<ssize_t>(sizeof fr)) {
        if ((fr.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) || !(fr.can_id & CAN_EFF_FLAG) ||
            fr.can_dlc > 8)
          continue;
        f.id = fr.can_id & CAN_EFF_MASK;
        f.dlc = fr.can_dlc;
        std::memcpy(f.data, fr.data, fr.can_dlc);
        return true;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno != EAGAIN) {
        if (errno == ENETDOWN) throw TransportError(iface_ + " is down");
        throw TransportError("CAN read on " + iface_ + ": " + std::strerror(errno));
      }
      if (timeout_ms <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, timeout_ms) <= 0) return false;
      timeout_ms = 0;
    }
  }

  std::string where() const override { return iface_; }

 private:
  [[noreturn]] void fail(const std::string &msg) {
    ::close(fd_);
    throw TransportError(msg);
  }
  std::string iface_;
  int fd_ = -1;
};

}  // namespace

std::unique_ptr<ExtFrameBus> open_dronecan_socket(const std::string &iface) {
  return std::make_unique<DronecanSocket>(iface);
}

double dcan_f32(std::uint32_t bits) {
  float f = 0;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

double dcan_f16(std::uint16_t h) {
  const int e = (h >> 10) & 0x1F;
  const int m = h & 0x3FF;
  double v = e == 0    ? std::ldexp(m, -24)
             : e == 31 ? (m ? std::nan("") : HUGE_VAL)
                       : std::ldexp(m + 1024, e - 25);
  return (h & 0x8000) ? -v : v;
}

std::string dcan_value_text(const sc_dcan_value_t &v) {
  char b[48];
  switch (v.kind) {
    case SC_DCAN_VAL_INT: return std::to_string(v.i);
    case SC_DCAN_VAL_REAL: std::snprintf(b, sizeof b, "%.9g", dcan_f32(v.f32)); return b;
    case SC_DCAN_VAL_BOOL: return v.i ? "true" : "false";
    case SC_DCAN_VAL_STRING:
      return "\"" + std::string(reinterpret_cast<const char *>(v.str), v.str_len) + "\"";
    default: return "(empty)";
  }
}

DronecanClient::DronecanClient(std::unique_ptr<ExtFrameBus> bus, std::uint8_t host_node)
    : bus_(std::move(bus)) {
  if (host_node < 1 || host_node > 127)
    throw TransportError("DroneCAN host node id " + std::to_string(host_node) + ": use 1..127");
  sc_dcan_app_t app{};
  app.ctx = this;
  app.send = [](void *c, std::uint32_t id, const std::uint8_t *d, std::uint8_t n) {
    CanFrame f;
    f.id = id & SC_CAN_ID_EXT_MASK;
    f.dlc = n;
    std::memcpy(f.data, d, n);
    return static_cast<DronecanClient *>(c)->bus_->send(f) ? SC_OK : SC_ERR_BUSY;
  };
  app.now_ms = [](void *) { return static_cast<std::uint32_t>(now_ms()); };
  app.status = [](void *, sc_dcan_node_status_t *st) {
    st->health = SC_DCAN_HEALTH_OK;
    st->mode = SC_DCAN_MODE_OPERATIONAL;
    st->sub_mode = 0;
    st->vendor_status = 0;
  };
  app.info = [](void *, sc_dcan_node_info_t *info) {
    *info = sc_dcan_node_info_t{};
    info->sw_major = 1;
    std::snprintf(info->name, sizeof info->name, "org.strapcal.host");
  };
  app.param_get = [](void *, std::uint16_t, sc_dcan_getset_resp_t *r) { r->name_len = 0; };
  app.param_set = [](void *, std::uint16_t, const sc_dcan_value_t *) { return 1; };
  app.opcode = [](void *, std::uint8_t) { return 0; };
  app.restart = [](void *) {};  // a tool does not restart on request
  app.client_wants = &DronecanClient::wants;
  app.client_transfer = &DronecanClient::on_transfer;
  sc_dcan_node_config_t nc{};
  nc.node_id = host_node;
  nc.priority_status = 16;
  nc.priority_rawimu = 8;
  if (sc_dcan_node_init(&node_, &app, &nc) != SC_OK)
    throw TransportError("DroneCAN host node: bad configuration");
}

DronecanClient::~DronecanClient() = default;

std::uint64_t DronecanClient::wants(void *, std::uint8_t service, std::uint8_t request,
                                    std::uint16_t dtid) {
  if (service && !request) {
    switch (dtid) {
      case SC_DCAN_GETNODEINFO_ID: return SC_DCAN_GETNODEINFO_SIG;
      case SC_DCAN_GETSET_ID: return SC_DCAN_GETSET_SIG;
      case SC_DCAN_OPCODE_ID: return SC_DCAN_OPCODE_SIG;
      default: return 0;
    }
  }
  if (!service && dtid == SC_DCAN_NODESTATUS_ID) return SC_DCAN_NODESTATUS_SIG;
  if (!service && dtid == SC_DCAN_RAWIMU_ID) return SC_DCAN_RAWIMU_SIG;
  return 0;
}

void DronecanClient::on_transfer(void *ctx, const sc_dcan_rx_slot_t *key,
                                 const std::uint8_t *payload, std::size_t len) {
  auto *self = static_cast<DronecanClient *>(ctx);
  if (!key->service && key->dtid == SC_DCAN_NODESTATUS_ID) {
    sc_dcan_node_status_t st{};
    if (key->src != 0 && sc_dcan_dec_node_status(payload, len, &st) == SC_OK)
      self->heard_[key->src] = st;
    return;
  }
  Transfer t;
  t.key.src = key->src;
  t.key.service = key->service;
  t.key.request = key->request;
  t.key.dtid = key->dtid;
  t.key.tid = key->tid;
  t.payload.assign(payload, payload + len);
  auto &q = key->service ? self->responses_ : self->imu_;
  q.push_back(std::move(t));
  if (q.size() > 4096) q.pop_front();  // nobody reading: keep the newest
}

void DronecanClient::pump(int ms) {
  const std::int64_t end = now_ms() + ms;
  CanFrame f;
  do {
    const int left = static_cast<int>(std::max<std::int64_t>(0, end - now_ms()));
    if (bus_->recv(f, std::min(left, 10)))
      sc_dcan_node_on_frame(&node_, f.id | SC_CAN_ID_EXT, f.data, f.dlc);
    sc_dcan_node_poll(&node_);
  } while (now_ms() < end);
}

std::vector<std::uint8_t> DronecanClient::listen(int ms) {
  pump(ms);
  std::vector<std::uint8_t> ids;
  for (const auto &h : heard_)
    if (h.first != sc_dcan_node_id(&node_)) ids.push_back(h.first);
  return ids;
}

std::optional<sc_dcan_node_status_t> DronecanClient::status_of(std::uint8_t node) const {
  const auto it = heard_.find(node);
  if (it == heard_.end()) return std::nullopt;
  return it->second;
}

namespace {
std::string id_list(const std::vector<std::uint8_t> &ids) {
  std::string s;
  for (const auto id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s.empty() ? "none" : s;
}
}  // namespace

std::uint8_t DronecanClient::select_node(std::uint8_t node) {
  if (node != 0) {
    (void)node_info(node);  // throws, naming the nodes heard, when it does not answer
    return node;
  }
  const auto ids = listen(1500);  // NodeStatus comes at 1 Hz at least
  if (ids.empty())
    throw TransportError("no DroneCAN node heard on " + where() +
                         " (no NodeStatus in 1.5 s): is the node powered, the bus up and its "
                         "bit rate right?");
  if (ids.size() > 1)
    throw TransportError("several DroneCAN nodes on " + where() + " (node ids " + id_list(ids) +
                         "): choose one with dronecan:" + where() + ",node=N");
  return ids.front();
}

std::vector<std::uint8_t> DronecanClient::call(std::uint8_t node, std::uint8_t dtid,
                                               std::uint64_t sig,
                                               const std::vector<std::uint8_t> &req,
                                               const char *what) {
  if (node < 1 || node > 127 || node == sc_dcan_node_id(&node_))
    throw TransportError("DroneCAN node id " + std::to_string(node) +
                         ": use 1..127, not the host's own (host=N)");
  for (int attempt = 0; attempt < kCallAttempts; ++attempt) {
    std::uint8_t &next = tids_[static_cast<std::uint32_t>(dtid) << 8 | node];
    const std::uint8_t tid = next;
    next = static_cast<std::uint8_t>((next + 1) & 0x1F);
    const std::uint32_t id =
        sc_dcan_srv_id(kRequestPriority, dtid, 1, node, sc_dcan_node_id(&node_));
    if (sc_dcan_send_transfer(&node_, id, sig, tid, req.data(), req.size()) != SC_OK)
      throw TransportError(std::string("cannot queue the ") + what + " request on " + where() +
                           ": the bus does not take frames");
    const std::int64_t end = now_ms() + kCallTimeoutMs;
    while (now_ms() < end) {
      pump(5);
      for (auto it = responses_.begin(); it != responses_.end(); ++it) {
        if (it->key.src != node || it->key.dtid != dtid || it->key.tid != tid) continue;
        std::vector<std::uint8_t> p = std::move(it->payload);
        responses_.erase(it);
        return p;
      }
    }
  }
  const auto ids = listen(0);
  throw TransportError("DroneCAN node " + std::to_string(node) + " did not answer " + what +
                       " on " + where() + " (" + std::to_string(kCallAttempts) +
                       " tries; nodes heard: " + id_list(ids) + "): check node=N");
}

sc_dcan_node_info_t DronecanClient::node_info(std::uint8_t node) {
  const auto p = call(node, SC_DCAN_GETNODEINFO_ID, SC_DCAN_GETNODEINFO_SIG, {}, "GetNodeInfo");
  sc_dcan_node_info_t info{};
  if (sc_dcan_dec_node_info(p.data(), p.size(), &info) != SC_OK)
    throw TransportError("malformed GetNodeInfo response from DroneCAN node " +
                         std::to_string(node) + " (" + std::to_string(p.size()) + " bytes)");
  return info;
}

std::optional<DcanParam> DronecanClient::getset(std::uint8_t node, std::uint16_t index,
                                                const std::string &name, const sc_dcan_value_t *v) {
  sc_dcan_getset_req_t q{};
  q.index = index;
  if (name.size() > SC_DCAN_PARAM_NAME_MAX)
    throw TransportError("DroneCAN parameter name too long: " + name);
  q.name_len = static_cast<std::uint8_t>(name.size());
  std::memcpy(q.name, name.data(), name.size());
  if (v) q.value = *v;
  std::uint8_t buf[SC_DCAN_MAX_TRANSFER];
  std::size_t len = 0;
  if (sc_dcan_enc_getset_req(&q, buf, sizeof buf, &len) != SC_OK)
    throw TransportError("DroneCAN GetSet request for " + name + " does not fit a transfer");
  const auto p = call(node, SC_DCAN_GETSET_ID, SC_DCAN_GETSET_SIG,
                      std::vector<std::uint8_t>(buf, buf + len), "param.GetSet");
  DcanParam r;
  sc_dcan_getset_resp_t resp{};
  if (sc_dcan_dec_getset_resp(p.data(), p.size(), &resp) != SC_OK)
    throw TransportError("malformed param.GetSet response from DroneCAN node " +
                         std::to_string(node) + " (" + std::to_string(p.size()) + " bytes)");
  if (resp.name_len == 0) return std::nullopt;
  r.index = index;
  r.name.assign(reinterpret_cast<const char *>(resp.name), resp.name_len);
  r.value = resp.value;
  r.def = resp.def;
  r.max = resp.max;
  r.min = resp.min;
  return r;
}

DcanParam DronecanClient::param(std::uint8_t node, const std::string &name,
                                const sc_dcan_value_t *v) {
  auto r = getset(node, 0, name, v);
  if (!r || r->name != name)
    throw TransportError("DroneCAN node " + std::to_string(node) + " has no parameter " + name +
                         ": is it a strapcal sensor (strapcal read --port dronecan:...)?");
  return *r;
}

std::vector<DcanParam> DronecanClient::params(std::uint8_t node) {
  std::vector<DcanParam> all;
  for (std::uint16_t i = 0; i < 512; ++i) {
    auto r = getset(node, i, "");
    if (!r) break;
    all.push_back(*r);
  }
  return all;
}

bool DronecanClient::execute_opcode(std::uint8_t node, std::uint8_t opcode) {
  std::uint8_t buf[8];
  std::size_t len = 0;
  (void)sc_dcan_enc_opcode_req(opcode, 0, buf, sizeof buf, &len);
  const auto p = call(node, SC_DCAN_OPCODE_ID, SC_DCAN_OPCODE_SIG,
                      std::vector<std::uint8_t>(buf, buf + len), "param.ExecuteOpcode");
  std::int64_t arg = 0;
  std::uint8_t ok = 0;
  if (sc_dcan_dec_opcode_resp(p.data(), p.size(), &arg, &ok) != SC_OK)
    throw TransportError("malformed param.ExecuteOpcode response from DroneCAN node " +
                         std::to_string(node));
  return ok != 0;
}

void DronecanClient::rawimu(
    std::uint8_t node, int ms,
    const std::function<bool(const sc_dcan_rawimu_t &, std::uint8_t tid)> &fn) {
  imu_.clear();
  const std::int64_t end = now_ms() + ms;
  while (now_ms() < end) {
    pump(std::min<int>(20, static_cast<int>(std::max<std::int64_t>(1, end - now_ms()))));
    while (!imu_.empty()) {
      const Transfer t = std::move(imu_.front());
      imu_.pop_front();
      sc_dcan_rawimu_t m{};
      if (t.key.src != node) continue;
      if (sc_dcan_dec_rawimu(t.payload.data(), t.payload.size(), &m) != SC_OK)
        throw TransportError("malformed RawIMU from DroneCAN node " + std::to_string(node) + " (" +
                             std::to_string(t.payload.size()) + " bytes)");
      if (!fn(m, t.key.tid)) return;
    }
  }
}

}  // namespace sc::transport
