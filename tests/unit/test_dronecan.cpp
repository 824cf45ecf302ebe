// The firmware's DroneCAN node (firmware/core/src/dronecan*.c): serialisation byte for byte
// against golden vectors made by the Python DroneCAN stack (tests/data/dronecan_golden.txt,
// tests/tools/dronecan_golden.py), the frames of single- and multi-frame transfers (tail byte,
// toggle, transfer CRC), reassembly and its refusals, the services through a fake application,
// and dynamic node id allocation against a scripted allocator.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "sc/dronecan.h"
}

namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes unhex(const std::string &h) {
  Bytes b;
  for (std::size_t i = 0; i + 1 < h.size(); i += 2)
    b.push_back(static_cast<std::uint8_t>(std::stoul(h.substr(i, 2), nullptr, 16)));
  return b;
}

struct Golden {
  std::map<std::string, std::string> v;
  std::vector<std::pair<long long, unsigned>> f16;
  struct F32 {
    long long num;
    unsigned den, frac, bits;
  };
  std::vector<F32> f32;
  Golden() {
    std::ifstream in(std::string(SC_TEST_DATA_DIR) + "/dronecan_golden.txt");
    EXPECT_TRUE(in.good()) << "tests/data/dronecan_golden.txt missing";
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      std::string name;
      ls >> name;
      if (name == "f16") {
        long long q;
        std::string h;
        ls >> q >> h;
        f16.emplace_back(q, static_cast<unsigned>(std::stoul(h, nullptr, 16)));
      } else if (name == "f32") {
        F32 f{};
        std::string h;
        ls >> f.num >> f.den >> f.frac >> h;
        f.bits = static_cast<unsigned>(std::stoul(h, nullptr, 16));
        f32.push_back(f);
      } else {
        std::string rest;
        std::getline(ls, rest);
        v[name] = rest.substr(rest.find_first_not_of(' '));
      }
    }
  }
  Bytes bytes(const std::string &name) const {
    auto it = v.find(name);
    EXPECT_NE(it, v.end()) << name;
    return it == v.end() ? Bytes{} : unhex(it->second);
  }
};

const Golden &golden() {
  static const Golden g;
  return g;
}

struct Frame {
  std::uint32_t id;
  Bytes d;
};

std::string frames_str(const std::vector<Frame> &fs) {
  std::string s;
  char buf[16];
  for (const auto &f : fs) {
    if (!s.empty()) s += ' ';
    std::snprintf(buf, sizeof buf, "%08X:", static_cast<unsigned>(f.id & SC_CAN_ID_EXT_MASK));
    s += buf;
    for (auto b : f.d) {
      std::snprintf(buf, sizeof buf, "%02x", b);
      s += buf;
    }
  }
  return s;
}

// A node with a fake application: parameters in a small table, frames captured.
struct Harness {
  std::unique_ptr<sc_dcan_node_t> node{new sc_dcan_node_t};
  std::vector<Frame> out;
  std::uint32_t now = 5000;
  int busy = 0;  // answer SC_ERR_BUSY this many times
  std::int64_t params[2] = {7, 0};
  int restarts = 0, saves = 0;

  explicit Harness(std::uint8_t node_id) {
    sc_dcan_app_t app{};
    app.ctx = this;
    app.send = [](void *c, std::uint32_t id, const std::uint8_t *d, std::uint8_t n) {
      auto *h = static_cast<Harness *>(c);
      if (h->busy > 0) {
        --h->busy;
        return SC_ERR_BUSY;
      }
      EXPECT_NE(id & SC_CAN_ID_EXT, 0u);
      h->out.push_back({id, Bytes(d, d + n)});
      return SC_OK;
    };
    app.now_ms = [](void *c) { return static_cast<Harness *>(c)->now; };
    app.status = [](void *, sc_dcan_node_status_t *st) {
      st->health = SC_DCAN_HEALTH_WARNING;
      st->mode = SC_DCAN_MODE_OPERATIONAL;
      st->sub_mode = 0;
      st->vendor_status = 0x55;
    };
    app.info = [](void *, sc_dcan_node_info_t *i) {
      std::memset(i, 0, sizeof *i);
      i->sw_major = 3;
      std::strcpy(i->name, "test.node");
    };
    app.param_get = [](void *c, std::uint16_t index, sc_dcan_getset_resp_t *r) {
      auto *h = static_cast<Harness *>(c);
      std::memset(r, 0, sizeof *r);
      if (index > 1) return;
      const char *nm = index == 0 ? "a.rw" : "b.ro";
      r->name_len = static_cast<std::uint8_t>(std::strlen(nm));
      std::memcpy(r->name, nm, r->name_len);
      r->value.kind = SC_DCAN_VAL_INT;
      r->value.i = h->params[index];
    };
    app.param_set = [](void *c, std::uint16_t index, const sc_dcan_value_t *v) {
      auto *h = static_cast<Harness *>(c);
      if (index != 0 || v->kind != SC_DCAN_VAL_INT) return 1;
      h->params[0] = v->i;
      return 0;
    };
    app.opcode = [](void *c, std::uint8_t op) {
      ++static_cast<Harness *>(c)->saves;
      return op == 0 ? 1 : 0;
    };
    app.restart = [](void *c) { ++static_cast<Harness *>(c)->restarts; };
    sc_dcan_node_config_t cfg{};
    cfg.node_id = node_id;
    for (int i = 0; i < 16; ++i) cfg.unique_id[i] = static_cast<std::uint8_t>(0xA0 + i);
    cfg.priority_status = 16;
    cfg.priority_rawimu = 8;
    EXPECT_EQ(sc_dcan_node_init(node.get(), &app, &cfg), SC_OK);
  }

  void feed(const std::vector<Frame> &fs) {
    for (const auto &f : fs)
      sc_dcan_node_on_frame(node.get(), f.id | SC_CAN_ID_EXT, f.d.data(),
                            static_cast<std::uint8_t>(f.d.size()));
  }
};

// Frames of one transfer as a client would send them (the firmware's own transport, which the
// golden frames check separately).
std::vector<Frame> client_frames(std::uint32_t id, std::uint64_t sig, std::uint8_t tid,
                                 const Bytes &payload) {
  Harness h(99);
  h.out.clear();
  EXPECT_EQ(sc_dcan_send_transfer(h.node.get(), id, sig, tid, payload.data(), payload.size()),
            SC_OK);
  return h.out;
}

// Reassemble one transfer from frames (checks tail bytes and the CRC independently).
Bytes reassemble(const std::vector<Frame> &fs, std::uint64_t sig) {
  Bytes all;
  for (std::size_t k = 0; k < fs.size(); ++k) {
    const std::uint8_t tail = fs[k].d.back();
    EXPECT_EQ((tail & 0x80) != 0, k == 0);
    EXPECT_EQ((tail & 0x40) != 0, k + 1 == fs.size());
    EXPECT_EQ((tail >> 5) & 1, k % 2);
    all.insert(all.end(), fs[k].d.begin(), fs[k].d.end() - 1);
  }
  if (fs.size() == 1) return all;
  const Bytes p(all.begin() + 2, all.end());
  EXPECT_EQ(sc_dcan_crc16(sc_dcan_crc_seed(sig), p.data(), p.size()), all[0] | (all[1] << 8));
  return p;
}

}  // namespace

TEST(DronecanDsdl, Float16OfFixedPointMatchesThePythonStack) {
  ASSERT_GT(golden().f16.size(), 300u);
  for (const auto &c : golden().f16)
    EXPECT_EQ(sc_dcan_f16_from_f32(sc_dcan_f32_bits(c.first, 1, 22)), c.second) << c.first;
}

TEST(DronecanDsdl, Float32OfRatiosMatchesThePythonStack) {
  ASSERT_GT(golden().f32.size(), 250u);
  for (const auto &c : golden().f32)
    EXPECT_EQ(sc_dcan_f32_bits(c.num, c.den, c.frac), c.bits)
        << c.num << "/" << c.den << "/2^" << c.frac;
}

TEST(DronecanDsdl, NodeStatusAndNodeInfo) {
  std::uint8_t buf[300];
  std::size_t len = 0;
  const sc_dcan_node_status_t st{123456, 1, 2, 0, 0xBEEF};
  ASSERT_EQ(sc_dcan_enc_node_status(&st, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("node_status"));
  sc_dcan_node_info_t info{};
  info.status = {77, 0, 0, 0, 0x0103};
  info.sw_major = 0;
  info.sw_minor = 1;
  info.sw_flags = 2;
  info.image_crc = 0x89ABCDEF;
  info.hw_major = 1;
  for (int i = 0; i < 16; ++i) info.unique_id[i] = static_cast<std::uint8_t>(i);
  std::strcpy(info.name, "org.strapcal.imu");
  ASSERT_EQ(sc_dcan_enc_node_info(&info, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("node_info"));
  EXPECT_EQ(sc_dcan_enc_node_info(&info, buf, 20, &len), SC_ERR_BUF);
}

namespace {
sc_dcan_value_t ival(std::int64_t i) {
  sc_dcan_value_t v{};
  v.kind = SC_DCAN_VAL_INT;
  v.i = i;
  return v;
}
void set_name(sc_dcan_getset_resp_t &r, const char *n) {
  r.name_len = static_cast<std::uint8_t>(std::strlen(n));
  std::memcpy(r.name, n, r.name_len);
}
}  // namespace

TEST(DronecanDsdl, GetSetResponses) {
  std::uint8_t buf[300];
  std::size_t len = 0;
  sc_dcan_getset_resp_t r{};
  r.value = ival(42);
  r.def = ival(0);
  r.min = ival(0);
  r.max = ival(125);
  set_name(r, "uavcan.node_id");
  ASSERT_EQ(sc_dcan_enc_getset_resp(&r, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("getset_resp_int"));
  r = sc_dcan_getset_resp_t{};
  r.value.kind = SC_DCAN_VAL_REAL;
  r.value.f32 = sc_dcan_f32_bits(-1234567, 1, 22);
  set_name(r, "field.bias_x_rad_s");
  ASSERT_EQ(sc_dcan_enc_getset_resp(&r, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("getset_resp_real"));
  r = sc_dcan_getset_resp_t{};
  r.value.kind = SC_DCAN_VAL_STRING;
  r.value.str_len = 7;
  std::memcpy(r.value.str, "SN-0001", 7);
  set_name(r, "image.serial");
  ASSERT_EQ(sc_dcan_enc_getset_resp(&r, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("getset_resp_string"));
  r = sc_dcan_getset_resp_t{};
  r.value.kind = r.def.kind = SC_DCAN_VAL_BOOL;
  r.value.i = 1;
  set_name(r, "field.zero_rate");
  ASSERT_EQ(sc_dcan_enc_getset_resp(&r, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("getset_resp_bool"));
  r = sc_dcan_getset_resp_t{};
  ASSERT_EQ(sc_dcan_enc_getset_resp(&r, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("getset_resp_empty"));
}

TEST(DronecanDsdl, GetSetRequestsDecoded) {
  sc_dcan_getset_req_t q{};
  Bytes b = golden().bytes("getset_req_int");
  ASSERT_EQ(sc_dcan_dec_getset_req(b.data(), b.size(), &q), SC_OK);
  EXPECT_EQ(q.index, 3);
  EXPECT_EQ(q.value.kind, SC_DCAN_VAL_INT);
  EXPECT_EQ(q.value.i, -5);
  ASSERT_EQ(q.name_len, 1);
  EXPECT_EQ(q.name[0], 'x');
  b = golden().bytes("getset_req_string");
  ASSERT_EQ(sc_dcan_dec_getset_req(b.data(), b.size(), &q), SC_OK);
  EXPECT_EQ(q.index, 8191);
  EXPECT_EQ(q.value.kind, SC_DCAN_VAL_STRING);
  EXPECT_EQ(std::string(q.value.str, q.value.str + q.value.str_len), "abc");
  EXPECT_EQ(q.name_len, 0);
  b = golden().bytes("getset_req_empty");
  ASSERT_EQ(sc_dcan_dec_getset_req(b.data(), b.size(), &q), SC_OK);
  EXPECT_EQ(q.index, 12);
  EXPECT_EQ(q.value.kind, SC_DCAN_VAL_EMPTY);
  b = golden().bytes("getset_req_real");
  ASSERT_EQ(sc_dcan_dec_getset_req(b.data(), b.size(), &q), SC_OK);
  EXPECT_EQ(q.value.kind, SC_DCAN_VAL_REAL);
  EXPECT_EQ(q.value.f32, 0x3F000000u);
  EXPECT_EQ(std::string(q.name, q.name + q.name_len), "imu.rawimu_rate_hz");
  // A string longer than its length prefix allows, and a payload cut short, are refused.
  Bytes bad = {0x00, 0x04, 200};
  EXPECT_EQ(sc_dcan_dec_getset_req(bad.data(), bad.size(), &q), SC_ERR_LENGTH);
  bad = {0x03, 0x01, 0xFB};
  EXPECT_EQ(sc_dcan_dec_getset_req(bad.data(), bad.size(), &q), SC_ERR_LENGTH);
}

namespace {
sc_dcan_rawimu_t golden_rawimu() {
  const std::int32_t rate[3] = {12345, -98765, 100}, acc[3] = {10283010, -5, 3 * 1048576};
  const std::int64_t rsum[3] = {123456789, -1, 255}, asum[3] = {2056602000, -7000000, 0};
  sc_dcan_rawimu_t m{};
  m.timestamp_us = 1234567890;
  m.interval_f32 = sc_dcan_f32_bits(1, 200, 0);
  for (int i = 0; i < 3; ++i) {
    m.rate_latest_f16[i] = sc_dcan_f16_from_f32(sc_dcan_f32_bits(rate[i], 1, 22));
    m.acc_latest_f16[i] = sc_dcan_f16_from_f32(sc_dcan_f32_bits(acc[i], 1, 20));
    m.rate_integral_f32[i] = sc_dcan_f32_bits(rsum[i], 200, 22);
    m.acc_integral_f32[i] = sc_dcan_f32_bits(asum[i], 200, 20);
  }
  return m;
}
}  // namespace

TEST(DronecanDsdl, RawImuAndSmallServices) {
  std::uint8_t buf[64];
  std::size_t len = 0;
  const sc_dcan_rawimu_t m = golden_rawimu();
  ASSERT_EQ(sc_dcan_enc_rawimu(&m, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("rawimu"));
  ASSERT_EQ(sc_dcan_enc_opcode_resp(0, 1, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("opcode_resp"));
  Bytes b = golden().bytes("opcode_req");
  std::uint8_t op = 0;
  std::int64_t arg = 0;
  ASSERT_EQ(sc_dcan_dec_opcode_req(b.data(), b.size(), &op, &arg), SC_OK);
  EXPECT_EQ(op, 1);
  EXPECT_EQ(arg, -3);
  const std::uint8_t uid[6] = {0, 1, 2, 3, 4, 5};
  ASSERT_EQ(sc_dcan_enc_alloc(0, 1, uid, 6, buf, sizeof buf, &len), SC_OK);
  EXPECT_EQ(Bytes(buf, buf + len), golden().bytes("alloc_first"));
  b = golden().bytes("alloc_answer");
  std::uint8_t id = 0, first = 1, got[16];
  std::size_t n = 0;
  ASSERT_EQ(sc_dcan_dec_alloc(b.data(), b.size(), &id, &first, got, &n), SC_OK);
  EXPECT_EQ(id, 125);
  EXPECT_EQ(first, 0);
  ASSERT_EQ(n, 16u);
  EXPECT_EQ(got[15], 15);
}

TEST(DronecanTransport, FramesMatchThePythonStack) {
  Harness h(42);
  std::uint8_t buf[300];
  std::size_t len = 0;
  const sc_dcan_node_status_t st{123456, 1, 2, 0, 0xBEEF};
  ASSERT_EQ(sc_dcan_enc_node_status(&st, buf, sizeof buf, &len), SC_OK);
  ASSERT_EQ(sc_dcan_send_transfer(h.node.get(), sc_dcan_msg_id(16, SC_DCAN_NODESTATUS_ID, 42),
                                  SC_DCAN_NODESTATUS_SIG, 5, buf, len),
            SC_OK);
  EXPECT_EQ(frames_str(h.out), golden().v.at("node_status_frames"));
  h.out.clear();
  const Bytes info = golden().bytes("node_info");
  ASSERT_EQ(
      sc_dcan_send_transfer(h.node.get(), sc_dcan_srv_id(24, SC_DCAN_GETNODEINFO_ID, 0, 100, 42),
                            SC_DCAN_GETNODEINFO_SIG, 7, info.data(), info.size()),
      SC_OK);
  EXPECT_EQ(frames_str(h.out), golden().v.at("node_info_frames"));
  h.out.clear();
  const sc_dcan_rawimu_t m = golden_rawimu();
  ASSERT_EQ(sc_dcan_enc_rawimu(&m, buf, sizeof buf, &len), SC_OK);
  ASSERT_EQ(sc_dcan_send_transfer(h.node.get(), sc_dcan_msg_id(8, SC_DCAN_RAWIMU_ID, 42),
                                  SC_DCAN_RAWIMU_SIG, 31, buf, len),
            SC_OK);
  EXPECT_EQ(frames_str(h.out), golden().v.at("rawimu_frames"));
}

TEST(DronecanTransport, BusyMailboxKeepsFramesInOrder) {
  Harness h(42);
  h.busy = 3;
  const Bytes info = golden().bytes("node_info");
  ASSERT_EQ(sc_dcan_send_transfer(h.node.get(), sc_dcan_srv_id(24, 1, 0, 100, 42),
                                  SC_DCAN_GETNODEINFO_SIG, 7, info.data(), info.size()),
            SC_OK);
  EXPECT_TRUE(h.out.empty());
  EXPECT_FALSE(sc_dcan_node_idle(h.node.get()));
  for (int i = 0; i < 4; ++i) sc_dcan_node_poll(h.node.get());
  // The response first, complete and in order; the NodeStatus of the first poll behind it.
  ASSERT_EQ(h.out.size(), 10u);
  EXPECT_EQ(h.out.back().id & SC_CAN_ID_EXT_MASK, sc_dcan_msg_id(16, SC_DCAN_NODESTATUS_ID, 42));
  h.out.pop_back();
  EXPECT_EQ(frames_str(h.out), golden().v.at("node_info_frames"));
  EXPECT_EQ(reassemble(h.out, SC_DCAN_GETNODEINFO_SIG), info);
}

namespace {
// Requests to node 42 from client 100.
std::vector<Frame> getset_req(std::uint16_t index, const sc_dcan_value_t *v, std::uint8_t tid,
                              const char *name = "") {
  std::uint8_t buf[300];
  sc_dcan_bits_t b;
  std::memset(buf, 0, sizeof buf);
  sc_dcan_bits_init(&b, buf, sizeof buf);
  sc_dcan_put(&b, 13, index);
  sc_dcan_put(&b, 3, v ? v->kind : 0);
  if (v && v->kind == SC_DCAN_VAL_INT) sc_dcan_put(&b, 64, static_cast<std::uint64_t>(v->i));
  for (const char *p = name; *p; ++p) sc_dcan_put(&b, 8, static_cast<std::uint8_t>(*p));
  return client_frames(sc_dcan_srv_id(20, SC_DCAN_GETSET_ID, 1, 42, 100), SC_DCAN_GETSET_SIG, tid,
                       Bytes(buf, buf + sc_dcan_bits_len(&b)));
}
std::int64_t resp_int(const Bytes &p) {
  sc_dcan_bits_t b;
  sc_dcan_bits_init(&b, const_cast<std::uint8_t *>(p.data()), p.size());
  sc_dcan_get(&b, 5);
  EXPECT_EQ(sc_dcan_get(&b, 3), SC_DCAN_VAL_INT);
  return sc_dcan_get_signed(&b, 64);
}
}  // namespace

TEST(DronecanNode, ServicesAnswerTheirRequester) {
  Harness h(42);
  // GetNodeInfo, an empty request: a multi-frame response to node 100 with the request's tid.
  h.feed(client_frames(sc_dcan_srv_id(20, SC_DCAN_GETNODEINFO_ID, 1, 42, 100),
                       SC_DCAN_GETNODEINFO_SIG, 9, {}));
  ASSERT_GT(h.out.size(), 1u);
  EXPECT_EQ(h.out[0].id & SC_CAN_ID_EXT_MASK,
            sc_dcan_srv_id(20, SC_DCAN_GETNODEINFO_ID, 0, 100, 42));
  EXPECT_EQ(h.out[0].d.back() & 0x1F, 9);
  const Bytes info = reassemble(h.out, SC_DCAN_GETNODEINFO_SIG);
  EXPECT_EQ(std::string(info.end() - 9, info.end()), "test.node");
  EXPECT_EQ(info[4], (1 << 6) | 0);  // health WARNING, mode OPERATIONAL
  // GetSet: set by index, read back; a refused set (read-only) answers the unchanged value.
  h.out.clear();
  const sc_dcan_value_t v = ival(-77);
  h.feed(getset_req(0, &v, 1));
  EXPECT_EQ(h.params[0], -77);
  EXPECT_EQ(resp_int(reassemble(h.out, SC_DCAN_GETSET_SIG)), -77);
  h.out.clear();
  h.feed(getset_req(0, &v, 2, "b.ro"));  // by name: index 1, refused
  EXPECT_EQ(h.params[1], 0);
  EXPECT_EQ(resp_int(reassemble(h.out, SC_DCAN_GETSET_SIG)), 0);
  // Past the end: an empty response (the client's end of the list).
  h.out.clear();
  h.feed(getset_req(2, nullptr, 3));
  EXPECT_EQ(reassemble(h.out, SC_DCAN_GETSET_SIG), golden().bytes("getset_resp_empty"));
  // Requests to another node are not ours.
  h.out.clear();
  h.feed(client_frames(sc_dcan_srv_id(20, SC_DCAN_GETNODEINFO_ID, 1, 43, 100),
                       SC_DCAN_GETNODEINFO_SIG, 9, {}));
  EXPECT_TRUE(h.out.empty());
  // RestartNode: the wrong magic is refused, the right one accepted.
  h.feed(client_frames(sc_dcan_srv_id(20, SC_DCAN_RESTARTNODE_ID, 1, 42, 100),
                       SC_DCAN_RESTARTNODE_SIG, 4, {1, 2, 3, 4, 5}));
  EXPECT_EQ(h.restarts, 0);
  ASSERT_EQ(h.out.size(), 1u);
  EXPECT_EQ(h.out[0].d[0], 0x00);
  h.out.clear();
  h.feed(client_frames(sc_dcan_srv_id(20, SC_DCAN_RESTARTNODE_ID, 1, 42, 100),
                       SC_DCAN_RESTARTNODE_SIG, 5, golden().bytes("restart_req")));
  EXPECT_EQ(h.restarts, 1);
  ASSERT_EQ(h.out.size(), 1u);
  EXPECT_EQ(Bytes(h.out[0].d.begin(), h.out[0].d.end() - 1), golden().bytes("restart_resp"));
  // ExecuteOpcode SAVE.
  h.out.clear();
  h.feed(client_frames(sc_dcan_srv_id(20, SC_DCAN_OPCODE_ID, 1, 42, 100), SC_DCAN_OPCODE_SIG, 6,
                       Bytes(7, 0)));
  EXPECT_EQ(h.saves, 1);
  EXPECT_EQ(reassemble(h.out, SC_DCAN_OPCODE_SIG), golden().bytes("opcode_resp"));
}

TEST(DronecanNode, ReassemblyRefusesBrokenTransfers) {
  Harness h(42);
  const sc_dcan_value_t v = ival(1234);
  auto fs = getset_req(0, &v, 1, "a.rw");
  ASSERT_GT(fs.size(), 2u);
  // A flipped payload bit: CRC error, nothing set.
  auto bad = fs;
  bad[1].d[0] ^= 0x01;
  h.feed(bad);
  EXPECT_EQ(h.params[0], 7);
  EXPECT_EQ(sc_dcan_node_stats(h.node.get())->rx_crc_errors, 1u);
  // A lost middle frame: the toggle breaks the transfer.
  bad = fs;
  bad.erase(bad.begin() + 1);
  h.feed(bad);
  EXPECT_EQ(h.params[0], 7);
  EXPECT_GE(sc_dcan_node_stats(h.node.get())->rx_bad_frames, 1u);
  // Two clients interleaved frame by frame: both transfers complete.
  auto other = fs;
  for (auto &f : other) f.id = (f.id & ~0x7Fu) | 101u;
  std::vector<Frame> mixed;
  for (std::size_t i = 0; i < fs.size(); ++i) {
    mixed.push_back(fs[i]);
    mixed.push_back(other[i]);
  }
  h.out.clear();
  h.feed(mixed);
  EXPECT_EQ(h.params[0], 1234);
  EXPECT_EQ(sc_dcan_node_stats(h.node.get())->transfers_rx, 2u);
  // A transfer that stops arriving is forgotten after the timeout.
  h.feed({fs[0]});
  h.now += SC_DCAN_RX_TIMEOUT_MS + 1;
  sc_dcan_node_poll(h.node.get());
  EXPECT_EQ(sc_dcan_node_stats(h.node.get())->rx_timeouts, 1u);
}

TEST(DronecanNode, NodeStatusOncePerSecond) {
  Harness h(42);
  for (int t = 0; t < 3000; ++t, ++h.now) sc_dcan_node_poll(h.node.get());
  ASSERT_EQ(h.out.size(), 3u);
  for (std::size_t k = 0; k < h.out.size(); ++k) {
    EXPECT_EQ(h.out[k].id & SC_CAN_ID_EXT_MASK, sc_dcan_msg_id(16, SC_DCAN_NODESTATUS_ID, 42));
    EXPECT_EQ(h.out[k].d.size(), 8u);
    EXPECT_EQ(h.out[k].d[7], 0xC0 | k);  // single frame, transfer id counting
  }
  EXPECT_EQ(h.out[2].d[0], 2);  // uptime 2 s
}

TEST(DronecanNode, DynamicAllocationAsClient) {
  Harness h(0);
  // Silent until the first request period (600..1000 ms) has passed.
  for (int t = 0; t < 599; ++t, ++h.now) sc_dcan_node_poll(h.node.get());
  EXPECT_TRUE(h.out.empty());
  std::uint8_t uid[16];
  for (int i = 0; i < 16; ++i) uid[i] = static_cast<std::uint8_t>(0xA0 + i);
  std::size_t confirmed = 0;
  for (int t = 0; t < 10000 && sc_dcan_node_id(h.node.get()) == 0; ++t, ++h.now) {
    sc_dcan_node_poll(h.node.get());
    for (const auto &f : h.out) {
      const std::uint32_t id = f.id & SC_CAN_ID_EXT_MASK;
      ASSERT_EQ(id & 0x7F, 0u) << "anonymous";
      ASSERT_EQ((id >> 8) & 3, SC_DCAN_ALLOC_ID);
      ASSERT_EQ(f.d.back() & 0xC0, 0xC0) << "single frame";
      const std::uint8_t first = f.d[0] & 1;
      const std::size_t n = f.d.size() - 2;
      EXPECT_EQ(first, confirmed == 0);
      ASSERT_EQ(std::memcmp(f.d.data() + 1, uid + confirmed, n), 0);
      confirmed += n;
      // The allocator's answer: everything received so far, node id 77 once complete.
      std::uint8_t p[17];
      std::size_t len = 0;
      ASSERT_EQ(sc_dcan_enc_alloc(confirmed == 16 ? 77 : 0, 0, uid, confirmed, p, sizeof p, &len),
                SC_OK);
      h.feed(client_frames(sc_dcan_msg_id(30, SC_DCAN_ALLOC_ID, 1), SC_DCAN_ALLOC_SIG, 0,
                           Bytes(p, p + len)));
    }
    h.out.clear();
  }
  EXPECT_EQ(confirmed, 16u);
  EXPECT_EQ(sc_dcan_node_id(h.node.get()), 77);
  // Another node's answer restarts nothing once allocated; NodeStatus now comes from 77.
  for (int t = 0; t < 1100; ++t, ++h.now) sc_dcan_node_poll(h.node.get());
  ASSERT_FALSE(h.out.empty());
  EXPECT_EQ(h.out.back().id & 0x7F, 77u);
}

TEST(DronecanNode, RawImuOnlyWithANodeId) {
  Harness h(0);
  const sc_dcan_rawimu_t m = golden_rawimu();
  EXPECT_EQ(sc_dcan_node_publish_rawimu(h.node.get(), &m), SC_ERR_STATE);
  Harness g(42);
  EXPECT_EQ(sc_dcan_node_publish_rawimu(g.node.get(), &m), SC_OK);
  EXPECT_EQ(reassemble(g.out, SC_DCAN_RAWIMU_SIG), golden().bytes("rawimu"));
}
