// The device as a DroneCAN node (firmware/core/src/device_dcan.c) beside UDS: node info, every
// parameter listed, set + SAVE + RestartNode keeps the settings, read-only parameters refused,
// RawIMU equal to the compensated stream, the zero-rate trigger storing a field bias, and a UDS
// image write while DroneCAN traffic runs.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "device_fixture.hpp"
#include "sc/crc32c.h"
#include "sc/dronecan.h"

using namespace sc_device_test;

namespace {

constexpr std::uint8_t kClient = 100;

class DcanDeviceTest : public DeviceTest {
 protected:
  void SetUp() override {
    dcan_enable_ = 1;
    dcan_node_id_ = 10;
    boot();
  }

  // One request from the client, answered within max_ms: the response payload.
  Bytes request(std::uint8_t dtid, std::uint64_t sig, const Bytes &payload, int max_ms = 50) {
    sc_dcan_node_t client;
    sc_dcan_app_t app{};
    std::vector<Frame> frames;
    app.ctx = &frames;
    app.send = [](void *c, std::uint32_t id, const std::uint8_t *d, std::uint8_t n) {
      Frame f{id, n, {0}};
      std::memcpy(f.data, d, n);
      static_cast<std::vector<Frame> *>(c)->push_back(f);
      return SC_OK;
    };
    app.now_ms = [](void *) { return 0u; };
    app.status = [](void *, sc_dcan_node_status_t *) {};
    app.info = [](void *, sc_dcan_node_info_t *) {};
    app.param_get = [](void *, std::uint16_t, sc_dcan_getset_resp_t *) {};
    app.param_set = [](void *, std::uint16_t, const sc_dcan_value_t *) { return 1; };
    app.opcode = [](void *, std::uint8_t) { return 0; };
    app.restart = [](void *) {};
    sc_dcan_node_config_t nc{};
    nc.node_id = kClient;
    EXPECT_EQ(sc_dcan_node_init(&client, &app, &nc), SC_OK);
    const std::uint8_t tid = static_cast<std::uint8_t>(tid_++ & 0x1F);
    EXPECT_EQ(sc_dcan_send_transfer(&client, sc_dcan_srv_id(20, dtid, 1, node_id_, kClient), sig,
                                    tid, payload.data(), payload.size()),
              SC_OK);
    stream_.clear();
    for (const auto &f : frames) sc_device_can_rx(dev_.get(), f.id, f.data, f.dlc);
    Bytes all;
    for (int t = 0; t < max_ms; ++t) {
      tick();
      for (const auto &f : stream_) {
        const std::uint32_t id = f.id & SC_CAN_ID_EXT_MASK;
        if (!(f.id & SC_CAN_ID_EXT) || (id & 0x80) == 0 || ((id >> 8) & 0x7F) != kClient) continue;
        EXPECT_EQ(id, sc_dcan_srv_id(20, dtid, 0, kClient, node_id_));  // the request's priority
        const std::uint8_t tail = f.data[f.dlc - 1];
        EXPECT_EQ(tail & 0x1F, tid);
        all.insert(all.end(), f.data, f.data + f.dlc - 1);
        if (tail & 0x40) {
          if (all.size() > 7) all.erase(all.begin(), all.begin() + 2);  // the transfer CRC
          return all;
        }
      }
      stream_.clear();
    }
    ADD_FAILURE() << "no DroneCAN response";
    return {};
  }

  Bytes getset(std::uint16_t index, const sc_dcan_value_t *v = nullptr) {
    std::uint8_t buf[64] = {0};
    sc_dcan_bits_t b;
    sc_dcan_bits_init(&b, buf, sizeof buf);
    sc_dcan_put(&b, 13, index);
    sc_dcan_put(&b, 3, v ? v->kind : 0);
    if (v && (v->kind == SC_DCAN_VAL_INT)) sc_dcan_put(&b, 64, static_cast<std::uint64_t>(v->i));
    if (v && (v->kind == SC_DCAN_VAL_BOOL)) sc_dcan_put(&b, 8, static_cast<std::uint64_t>(v->i));
    return request(SC_DCAN_GETSET_ID, SC_DCAN_GETSET_SIG, Bytes(buf, buf + sc_dcan_bits_len(&b)));
  }

  struct Param {
    std::string name;
    int kind = 0;
    std::int64_t i = 0;
    std::uint32_t f32 = 0;
    std::string str;
  };
  // The value part and the name of a GetSet response.
  static Param parse(const Bytes &p) {
    Param r;
    sc_dcan_bits_t b;
    sc_dcan_bits_init(&b, const_cast<std::uint8_t *>(p.data()), p.size());
    auto value = [&](unsigned tag_bits, bool keep) {
      const int k = static_cast<int>(sc_dcan_get(&b, tag_bits));
      std::int64_t i = 0;
      if (k == SC_DCAN_VAL_INT) i = sc_dcan_get_signed(&b, 64);
      if (k == SC_DCAN_VAL_REAL) i = static_cast<std::int64_t>(sc_dcan_get(&b, 32));
      if (k == SC_DCAN_VAL_BOOL) i = static_cast<std::int64_t>(sc_dcan_get(&b, 8));
      if (k == SC_DCAN_VAL_STRING) {
        const unsigned n = static_cast<unsigned>(sc_dcan_get(&b, 8));
        for (unsigned j = 0; j < n; ++j) {
          const char c = static_cast<char>(sc_dcan_get(&b, 8));
          if (keep) r.str += c;
        }
      }
      if (keep) {
        r.kind = k;
        r.i = i;
        r.f32 = static_cast<std::uint32_t>(i);
      }
    };
    sc_dcan_get(&b, 5);
    value(3, true);
    sc_dcan_get(&b, 5);
    value(3, false);
    sc_dcan_get(&b, 6);
    value(2, false);
    sc_dcan_get(&b, 6);
    value(2, false);
    while (b.bit + 8 <= p.size() * 8) r.name += static_cast<char>(sc_dcan_get(&b, 8));
    return r;
  }
  std::uint16_t index_of(const std::string &name) {
    for (std::uint16_t i = 0; i < 64; ++i) {
      const Param p = parse(getset(i));
      if (p.name == name) return i;
      if (p.name.empty()) break;
    }
    ADD_FAILURE() << "no parameter " << name;
    return 0;
  }
  static sc_dcan_value_t ival(std::int64_t i, int kind = SC_DCAN_VAL_INT) {
    sc_dcan_value_t v{};
    v.kind = static_cast<std::uint8_t>(kind);
    v.i = i;
    return v;
  }

  void install_image() {
    unlock(SC_UDS_SESSION_PROGRAMMING);
    image_ = make_image(0x5EED);
    ASSERT_EQ(write_image(image_).at(0), 0x6E);
    ASSERT_EQ(uds({0x10, 0x01}).at(0), 0x50);
  }

  std::uint8_t node_id_ = 10;
  unsigned tid_ = 0;
  Bytes image_;
};

}  // namespace

TEST_F(DcanDeviceTest, NodeInfoNamesTheNodeAndItsImage) {
  install_image();
  const Bytes r = request(SC_DCAN_GETNODEINFO_ID, SC_DCAN_GETNODEINFO_SIG, {});
  ASSERT_GT(r.size(), 41u);
  EXPECT_EQ(std::string(r.begin() + 41, r.end()), "org.strapcal.imu");
  EXPECT_EQ(r[4] >> 6, SC_DCAN_HEALTH_OK);  // calibrated
  EXPECT_EQ(r[7], SC_FW_VERSION_MAJOR);
  EXPECT_EQ(r[9], 2);  // image_crc valid
  const std::uint32_t crc = sc_crc32c(image_.data(), image_.size());
  EXPECT_EQ(sc_le_get32(r.data() + 14), crc);
}

TEST_F(DcanDeviceTest, UncalibratedIsReportedAsError) {
  const Bytes r = request(SC_DCAN_GETNODEINFO_ID, SC_DCAN_GETNODEINFO_SIG, {});
  ASSERT_GT(r.size(), 7u);
  EXPECT_EQ(r[4] >> 6, SC_DCAN_HEALTH_ERROR);
}

TEST_F(DcanDeviceTest, EveryParameterListedAndReadOnlyOnesRefused) {
  install_image();
  std::vector<std::string> names;
  for (std::uint16_t i = 0; i < 64; ++i) {
    const Param p = parse(getset(i));
    if (p.name.empty()) break;
    names.push_back(p.name);
  }
  ASSERT_EQ(names.size(), 13u);
  EXPECT_EQ(names[0], "uavcan.node_id");
  const std::uint16_t cal = index_of("image.cal_id");
  EXPECT_EQ(parse(getset(cal)).i, 0x5EED);
  const sc_dcan_value_t v = ival(1);
  EXPECT_EQ(parse(getset(cal, &v)).i, 0x5EED);  // refused: the answer is the unchanged value
  const std::uint16_t hold = index_of("comp.overload_hold_ms");
  const std::int64_t h0 = parse(getset(hold)).i;
  const sc_dcan_value_t h = ival(h0 + 100);
  EXPECT_EQ(parse(getset(hold, &h)).i, h0);
  EXPECT_EQ(parse(getset(index_of("image.serial"))).str, "DEV-1");
  // The image in flash is unchanged, byte for byte.
  Bytes expect = {0x62, 0xFD, 0x00};
  expect.insert(expect.end(), image_.begin(), image_.end());
  EXPECT_EQ(uds({0x22, 0xFD, 0x00}), expect);
}

TEST_F(DcanDeviceTest, SettingsSavedSurviveRestartNode) {
  const std::uint16_t rate = index_of("imu.rawimu_rate_hz");
  const sc_dcan_value_t r100 = ival(100), id42 = ival(42);
  EXPECT_EQ(parse(getset(rate, &r100)).i, 100);
  EXPECT_EQ(parse(getset(0, &id42)).i, 42);
  const Bytes ok = request(SC_DCAN_OPCODE_ID, SC_DCAN_OPCODE_SIG, Bytes(7, 0));
  ASSERT_EQ(ok.size(), 7u);
  EXPECT_EQ(ok[6] & 0x80, 0x80);
  // RestartNode: answered, then the device restarts and comes back as node 42.
  const std::uint32_t resets = sc_device_stats(dev_.get())->resets;
  const Bytes rr =
      request(SC_DCAN_RESTARTNODE_ID, SC_DCAN_RESTARTNODE_SIG, {0x1E, 0x1B, 0x55, 0xCE, 0xAC});
  ASSERT_EQ(rr.size(), 1u);
  EXPECT_EQ(rr[0], 0x80);
  for (int t = 0; t < 10; ++t) tick();
  EXPECT_EQ(sc_device_stats(dev_.get())->resets, resets + 1);
  node_id_ = 42;
  EXPECT_EQ(parse(getset(rate)).i, 100);
  EXPECT_EQ(parse(getset(0)).i, 42);
  // A power cycle too (a new device on the same flash).
  boot();
  EXPECT_EQ(parse(getset(rate)).i, 100);
  // ERASE: the build's defaults from the next restart on.
  EXPECT_EQ(request(SC_DCAN_OPCODE_ID, SC_DCAN_OPCODE_SIG, {1, 0, 0, 0, 0, 0, 0}).at(6) & 0x80,
            0x80);
  boot();
  node_id_ = 10;
  EXPECT_EQ(parse(getset(0)).i, 10);
}

TEST_F(DcanDeviceTest, RawImuCarriesTheCompensatedStream) {
  install_image();
  const sc_dcan_value_t full = ival(200);  // the sample rate
  ASSERT_EQ(parse(getset(index_of("imu.rawimu_rate_hz"), &full)).i, 200);
  stream_.clear();
  for (int k = 0; k < 20; ++k) sample(10 * k, -3 * k, 2048, 2 + k, -k, 7);
  std::vector<Frame> comp_frames_;
  std::vector<Bytes> imus;
  Bytes cur;
  for (const auto &f : stream_) {
    if (f.id & SC_CAN_ID_EXT) {
      if (((f.id >> 8) & 0xFFFF) != SC_DCAN_RAWIMU_ID) continue;
      cur.insert(cur.end(), f.data, f.data + f.dlc - 1);
      if (f.data[f.dlc - 1] & 0x40) {
        imus.emplace_back(cur.begin() + 2, cur.end());
        cur.clear();
      }
      continue;
    }
    comp_frames_.push_back(f);
  }
  // The stream's sets, 4 frames each (sc/wire.h); the compensated ones are compared.
  std::vector<sc_stream_set_t> comp;
  for (std::size_t k = 0; k + SC_STREAM_FRAMES <= comp_frames_.size(); k += SC_STREAM_FRAMES) {
    std::uint8_t fr[SC_STREAM_FRAMES][8];
    for (unsigned j = 0; j < SC_STREAM_FRAMES; ++j) std::memcpy(fr[j], comp_frames_[k + j].data, 8);
    sc_stream_set_t set;
    ASSERT_EQ(sc_stream_set_decode(fr, &set), SC_OK);
    if (set.kind == SC_STREAM_KIND_COMP) comp.push_back(set);
  }
  ASSERT_EQ(imus.size(), 20u);
  ASSERT_EQ(comp.size(), 20u);
  for (std::size_t k = 0; k < imus.size(); ++k) {
    const sc_stream_set_t &set = comp[k];
    sc_dcan_bits_t b;
    sc_dcan_bits_init(&b, imus[k].data(), imus[k].size());
    sc_dcan_get(&b, 56);
    EXPECT_EQ(sc_dcan_get(&b, 32), sc_dcan_f32_bits(1, 200, 0));
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(sc_dcan_get(&b, 16), sc_dcan_f16_from_f32(sc_dcan_f32_bits(set.v[3 + i], 1, 22)));
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(sc_dcan_get(&b, 32), sc_dcan_f32_bits(set.v[3 + i], 200, 22));
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(sc_dcan_get(&b, 16), sc_dcan_f16_from_f32(sc_dcan_f32_bits(set.v[i], 1, 20)));
    for (int i = 0; i < 3; ++i) EXPECT_EQ(sc_dcan_get(&b, 32), sc_dcan_f32_bits(set.v[i], 200, 20));
  }
}

TEST_F(DcanDeviceTest, ZeroRateTriggerStoresAFieldBias) {
  install_image();
  for (int k = 0; k < 200; ++k) still_sample();  // at rest for the motion detector
  const sc_dcan_value_t dur = ival(1), on = ival(1, SC_DCAN_VAL_BOOL);
  ASSERT_EQ(parse(getset(index_of("field.zero_rate_duration_s"), &dur)).i, 1);
  const std::uint16_t trig = index_of("field.zero_rate");
  EXPECT_EQ(parse(getset(trig, &on)).i, 1);
  for (int t = 0; t < 20000 && parse(getset(trig)).i != 0; t += 50)
    for (int k = 0; k < 10; ++k) still_sample();
  EXPECT_EQ(parse(getset(trig)).i, 0);
  EXPECT_EQ(parse(getset(index_of("field.source"))).i, SC_FIELD_SRC_ZERO_RATE);
  // The bias found is the residual rate on x (2 counts), read over UDS as well.
  const Param bx = parse(getset(index_of("field.bias_x_rad_s")));
  EXPECT_EQ(bx.kind, SC_DCAN_VAL_REAL);
  EXPECT_NE(bx.f32, 0u);
  const Bytes fb = uds({0x22, 0xFD, 0x02});
  ASSERT_EQ(fb.size(), 15u);
  EXPECT_EQ(sc_dcan_f32_bits(static_cast<std::int32_t>(sc_le_get32(fb.data() + 3)), 1, 22), bx.f32);
}

// An ECUReset (the end of every UDS flash) or RestartNode restarts the node: its transfer ids
// begin again at 0, as the DroneCAN specification allows a restarted node. But no compensated
// sample may go unpublished: the samples since the last RawIMU leave in one shorter RawIMU before
// the reset, so that the integration intervals cover every sample and each timestamp advances by
// its own interval (tests/vm/dronecan_interop.py checks the same on vcan, `consecutive`).
TEST_F(DcanDeviceTest, ResetCostsNoRawImuSample) {
  install_image();  // RawIMU at the default 50 Hz: every 4 samples
  stream_.clear();
  int fed = 0;
  auto feed = [&](int n) {
    for (int k = 0; k < n; ++k, ++fed) {
      sample(3 * k, 0, 2048, 2, 0, 0);
      tick();
    }
  };
  feed(14);  // three RawIMU and 2 samples of the next
  ASSERT_EQ(uds({0x11, 0x01}), (Bytes{0x51, 0x01}));
  for (int t = 0; t < 5; ++t) tick();
  EXPECT_EQ(sc_device_stats(dev_.get())->resets, 1u);
  feed(16);
  std::vector<sc_dcan_rawimu_t> imus;
  std::vector<int> tids;
  Bytes cur;
  for (const auto &f : stream_) {
    if (!(f.id & SC_CAN_ID_EXT) || ((f.id >> 8) & 0xFFFF) != SC_DCAN_RAWIMU_ID) continue;
    cur.insert(cur.end(), f.data, f.data + f.dlc - 1);
    if (!(f.data[f.dlc - 1] & 0x40)) continue;
    sc_dcan_rawimu_t m{};
    ASSERT_EQ(sc_dcan_dec_rawimu(cur.data() + 2, cur.size() - 2, &m), SC_OK);
    imus.push_back(m);
    tids.push_back(f.data[f.dlc - 1] & 0x1F);
    cur.clear();
  }
  std::string seen;  // tid:timestamp/interval of each, for a failure message
  for (std::size_t k = 0; k < imus.size(); ++k) {
    float dt = 0;
    std::memcpy(&dt, &imus[k].interval_f32, sizeof dt);
    seen += std::to_string(tids[k]) + ":" + std::to_string(imus[k].timestamp_us) + "/" +
            std::to_string(std::lround(dt * 200.0f)) + " ";
  }
  ASSERT_EQ(imus.size(), 8u) << seen;  // 3 x 4, the 2 before the reset, 4 x 4
  EXPECT_EQ(tids, (std::vector<int>{0, 1, 2, 3, 0, 1, 2, 3})) << seen;  // from 0 after a restart
  int covered = 0;
  for (std::size_t k = 0; k < imus.size(); ++k) {
    float dt = 0;
    std::memcpy(&dt, &imus[k].interval_f32, sizeof dt);
    const int n = static_cast<int>(std::lround(dt * 200.0f));
    covered += n;
    if (k > 0) {
      EXPECT_EQ(imus[k].timestamp_us - imus[k - 1].timestamp_us,
                static_cast<std::uint64_t>(n) * 5000u)
          << k;
    }
  }
  EXPECT_EQ(covered, fed);  // every sample fed, in exactly one RawIMU
}
