// The host's DroneCAN port (transport/dronecan_client, transport/ops_dronecan) against the
// firmware's DroneCAN node in-process (the device of device_fixture.hpp, node 10, an image
// flashed over UDS): read (GetNodeInfo + every parameter), discovery, a wrong node id, zero
// (the zero-rate trigger storing the field bias UDS reads back), record (RawIMU equal to the
// compensation of the samples fed), malformed frames dropped and counted, and the port URI.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <string>
#include <thread>

#include "device_fixture.hpp"
#include "sc/crc32c.h"
#include "transport/ops_dronecan.hpp"

using namespace sc_device_test;
using sc::transport::CanFrame;

namespace {

class ClientTest;

// The bus between the client and the in-process device: every recv runs the device for one
// millisecond of its clock (feeding a still sample every 5 ms, 200 Hz) and hands over the
// device's 29-bit frames; its 11-bit frames (UDS, the stream) are not DroneCAN's.
class FakeBus final : public sc::transport::ExtFrameBus {
 public:
  explicit FakeBus(ClientTest *t) : t_(t) {}
  bool send(const CanFrame &f) override;
  bool recv(CanFrame &f, int timeout_ms) override;
  std::string where() const override { return "fake0"; }
  std::deque<CanFrame> inject;  // delivered to the client before the device's frames

 private:
  ClientTest *t_;
};

class ClientTest : public DeviceTest {
 protected:
  void SetUp() override {
    dcan_enable_ = 1;
    dcan_node_id_ = 10;
    boot();
    unlock(SC_UDS_SESSION_PROGRAMMING);
    image_ = make_image(0x5EED);
    ASSERT_EQ(write_image(image_).at(0), 0x6E);
    ASSERT_EQ(uds({0x10, 0x01}).at(0), 0x50);
    for (int k = 0; k < 200; ++k) still_sample();  // at rest for the motion detector
    auto bus = std::make_unique<FakeBus>(this);
    bus_ = bus.get();
    client_ = std::make_unique<sc::transport::DronecanClient>(std::move(bus), 127);
  }

 public:
  void run_one_ms(std::deque<CanFrame> &out) {
    tick();
    if (now_ % 5 == 0) still_sample();
    for (const auto &f : stream_) {
      if (!(f.id & SC_CAN_ID_EXT)) continue;
      CanFrame c;
      c.id = f.id & SC_CAN_ID_EXT_MASK;
      c.dlc = f.dlc;
      std::memcpy(c.data, f.data, f.dlc);
      out.push_back(c);
    }
    stream_.clear();
  }
  void to_device(const CanFrame &f) {
    sc_device_can_rx(dev_.get(), f.id | SC_CAN_ID_EXT, f.data, f.dlc);
  }
  std::deque<CanFrame> from_device_;

 protected:
  Bytes image_;
  FakeBus *bus_ = nullptr;
  std::unique_ptr<sc::transport::DronecanClient> client_;
};

bool FakeBus::send(const CanFrame &f) {
  t_->to_device(f);
  return true;
}

bool FakeBus::recv(CanFrame &f, int timeout_ms) {
  if (!inject.empty()) {
    f = inject.front();
    inject.pop_front();
    return true;
  }
  if (t_->from_device_.empty()) {
    t_->run_one_ms(t_->from_device_);
    // About 20 device milliseconds per wall millisecond: fast, and bounded.
    if (t_->from_device_.empty() && timeout_ms > 0)
      std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
  if (t_->from_device_.empty()) return false;
  f = t_->from_device_.front();
  t_->from_device_.pop_front();
  return true;
}

}  // namespace

TEST_F(ClientTest, ReadReportsNodeInfoAndEveryParameter) {
  const std::string r = sc::transport::dronecan_read_report(*client_, client_->select_node(10));
  EXPECT_NE(r.find("name       org.strapcal.imu\n"), std::string::npos) << r;
  char crc[32];
  std::snprintf(crc, sizeof crc, "image crc 0x%08x", sc_crc32c(image_.data(), image_.size()));
  EXPECT_NE(r.find(crc), std::string::npos) << r;
  EXPECT_NE(r.find("health OK, mode OPERATIONAL"), std::string::npos) << r;
  std::size_t params = 0;
  for (std::size_t p = r.find("\nparam "); p != std::string::npos; p = r.find("\nparam ", p + 1))
    ++params;
  EXPECT_EQ(params, 13u) << r;
  EXPECT_NE(r.find("uavcan.node_id               10 (default 10, range 0..125)"), std::string::npos)
      << r;
  EXPECT_NE(r.find("image.cal_id                 24301"), std::string::npos) << r;
  EXPECT_NE(r.find("image.serial                 \"DEV-1\""), std::string::npos) << r;
}

TEST_F(ClientTest, FindsTheOnlyNodeAndNamesItWhenTheIdIsWrong) {
  EXPECT_EQ(client_->select_node(0), 10);
  try {
    client_->select_node(11);
    ADD_FAILURE() << "node 11 answered";
  } catch (const sc::transport::TransportError &e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("DroneCAN node 11 did not answer GetNodeInfo on fake0"), std::string::npos)
        << w;
    EXPECT_NE(w.find("nodes heard: 10"), std::string::npos) << w;
    EXPECT_EQ(w.find('\n'), std::string::npos);
  }
}

TEST_F(ClientTest, ZeroStoresTheFieldBiasUdsReadsBack) {
  EXPECT_THROW(sc::transport::dronecan_zero(*client_, 10, 91.0, 1, {}), sc::Error);
  EXPECT_THROW(sc::transport::dronecan_zero(*client_, 10, 45.0, 0.2, {}), sc::Error);
  const auto r = sc::transport::dronecan_zero(*client_, 10, 45.0, 1, {});
  EXPECT_NE(r.bias_rad_s[0], 0.0);
  const Bytes fb = uds({0x22, 0xFD, 0x02});
  ASSERT_EQ(fb.size(), 15u);
  for (int i = 0; i < 3; ++i) {
    const auto q22 = static_cast<std::int32_t>(sc_le_get32(fb.data() + 3 + 4 * i));
    EXPECT_FLOAT_EQ(static_cast<float>(r.bias_rad_s[i]), static_cast<float>(std::ldexp(q22, -22)));
  }
}

TEST_F(ClientTest, RecordIsTheCompensatedSamples) {
  sc::transport::RecordOptions ro;
  ro.duration_s = 0.5;
  const auto rec = sc::transport::dronecan_record(*client_, 10, ro, "dronecan:fake0,node=10");
  ASSERT_GE(rec.main.samples.size(), 20u);
  EXPECT_EQ(rec.missed, 0u);
  EXPECT_FALSE(rec.main.has_temp);
  EXPECT_EQ(rec.rate_hz, 50);
  // Every sample fed is the same still sample: every RawIMU mean is its compensation.
  sc_raw_sample_t s{};
  s.acc_lsb[2] = 2048;
  s.gyr_lsb[0] = 2;
  s.temp_degc = 25 << 16;
  sc_comp_sample_t c;
  sc_comp_apply(&dev_->comp, &s, &c);
  const double dt = 1.0 / rec.rate_hz;
  for (std::size_t k = 0; k < rec.main.samples.size(); ++k) {
    const auto &x = rec.main.samples[k];
    EXPECT_NEAR(x.t_s, static_cast<double>(k) * dt, 1e-6);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(x.acc[i], std::ldexp(c.acc_mps2[i], -20), 1e-6 * 9.81 + 1e-9) << k;
      EXPECT_NEAR(x.gyr[i], std::ldexp(c.gyr_rad_s[i], -22), 1e-6 * 1e-3 + 1e-10) << k;
    }
  }
  ro.compensated = false;
  EXPECT_THROW(sc::transport::dronecan_record(*client_, 10, ro, "x"), sc::Error);
}

TEST_F(ClientTest, MalformedFramesAreDroppedAndCounted) {
  // A RawIMU-like transfer from node 10 with a wrong transfer CRC, and a stray end frame.
  CanFrame a, b, stray;
  a.id = b.id = stray.id = sc_dcan_msg_id(8, SC_DCAN_RAWIMU_ID, 10);
  a.dlc = b.dlc = stray.dlc = 8;
  for (int i = 0; i < 7; ++i) a.data[i] = b.data[i] = stray.data[i] = 0x55;
  a.data[7] = 0x80 | 3;         // start, toggle 0, tid 3
  b.data[7] = 0x40 | 0x20 | 3;  // end, toggle 1
  stray.data[7] = 0x40 | 7;     // an end with no start
  bus_->inject = {a, b, stray};
  sc::transport::RecordOptions ro;
  ro.duration_s = 0.2;
  const auto rec = sc::transport::dronecan_record(*client_, 10, ro, "x");
  EXPECT_GT(rec.main.samples.size(), 0u);
  EXPECT_EQ(client_->stats().rx_crc_errors, 1u);
  EXPECT_GE(client_->stats().rx_bad_frames, 1u);
}

TEST(DronecanPortUri, NodeAndHostIds) {
  const auto p = sc::transport::parse_port_uri("dronecan:can0,node=42");
  EXPECT_EQ(p.kind, sc::transport::PortUri::Kind::DroneCan);
  EXPECT_EQ(p.path, "can0");
  EXPECT_EQ(p.dcan_node, 42);
  EXPECT_EQ(p.dcan_host, 127);
  EXPECT_EQ(sc::transport::parse_port_uri("dronecan:vcan0").dcan_node, 0);
  EXPECT_EQ(sc::transport::parse_port_uri("dronecan:vcan0,host=100").dcan_host, 100);
  for (const char *bad : {"dronecan:can0,node=0", "dronecan:can0,node=128",
                          "dronecan:", "dronecan:can0,node=5,host=5", "dronecan:can0,tx=1"})
    EXPECT_THROW(sc::transport::parse_port_uri(bad), sc::Error) << bad;
}
