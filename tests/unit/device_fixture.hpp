// The device-core test fixture (shared by test_device.cpp and test_device_issue13.cpp): a fake
// port (millisecond clock that the test advances, RAM NOR flash with fault injection, captured
// CAN frames) and the common ISO-TP as the tester.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <deque>
#include <memory>
#include <random>
#include <vector>

#include "flash_emul.hpp"
#include "sc/comp.h"
#include "sc/device.h"
#include "sc/image.h"
#include "sc/isotp.h"
#include "sc/le.h"
#include "sc/version.h"
#include "transport/stream.hpp"

namespace sc_device_test {

using Bytes = std::vector<std::uint8_t>;

const std::uint8_t kSecret[SC_UDS_SECRET_LEN] = {1, 2,  3,  4,  5,  6,  7,  8,
                                                 9, 10, 11, 12, 13, 14, 15, 16};
constexpr double kAccLsb = 16 * 9.80665 / 32768.0;           // m/s^2 per count
constexpr double kGyrLsb = 2000.0 * M_PI / 180.0 / 32768.0;  // rad/s per count

inline Bytes make_image(std::uint32_t cal_id, const char *serial = "DEV-1") {
  sc_params_t p;
  sc_params_identity(&p, kAccLsb, kGyrLsb);
  bool ended = false;  // NUL-padded, like strncpy
  for (std::size_t i = 0; i < SC_SERIAL_LEN; ++i) {
    if (!ended && serial[i] == '\0') ended = true;
    p.serial[i] = ended ? '\0' : serial[i];
  }
  p.cal_id = cal_id;
  p.gyr.bias[0][0] = 1e-3;
  sc_cal_t cal;
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_OK);
  Bytes img(SC_IMAGE_SIZE);
  std::size_t len = 0;
  EXPECT_EQ(sc_image_encode(&cal, img.data(), img.size(), &len), SC_OK);
  return img;
}

struct Frame {
  std::uint32_t id;
  std::uint8_t dlc;
  std::uint8_t data[8];
};

class DeviceTest : public ::testing::Test {
 protected:
  void SetUp() override { boot(); }

  void boot(std::uint8_t stream_mode = SC_STREAM_BOTH) {
    port_ = sc_port_t{};
    port_.flash = flash_.flash();
    port_.now_ms = [](void *ctx) { return static_cast<DeviceTest *>(ctx)->now_; };
    port_.entropy = [](void *ctx, std::uint8_t *buf, std::uint32_t len) {
      auto *self = static_cast<DeviceTest *>(ctx);
      for (std::uint32_t i = 0; i < len; ++i) buf[i] = static_cast<std::uint8_t>(self->rng_());
      return SC_OK;
    };
    port_.can_send = [](void *ctx, std::uint32_t id, const std::uint8_t *d, std::uint8_t dlc) {
      auto *self = static_cast<DeviceTest *>(ctx);
      Frame f{id, dlc, {0}};
      std::memcpy(f.data, d, dlc);
      if (id == SC_CAN_ID_RESPONSE)
        self->to_tester_.push_back(f);
      else
        self->stream_.push_back(f);
      return SC_OK;
    };
    port_.ctx = this;
    sc_device_config_t cfg;
    sc_device_config_default(&cfg);
    std::memcpy(cfg.secret, kSecret, sizeof kSecret);
    cfg.stream_mode = stream_mode;
    cfg.dcan_enable = dcan_enable_;
    cfg.dcan_node_id = dcan_node_id_;
    dev_ = std::make_unique<sc_device_t>();
    ASSERT_EQ(sc_device_init(dev_.get(), &port_, &cfg), SC_OK);
    tester_ = std::make_unique<sc_isotp_t>();
    sc_isotp_config_t tc{};
    tc.tx_id = SC_CAN_ID_REQUEST;
    tc.rx_id = SC_CAN_ID_RESPONSE;
    tc.padding = 1;
    tc.wft_max = SC_ISOTP_DEFAULT_WFT_MAX;
    tc.send_frame = [](void *ctx, std::uint32_t id, const std::uint8_t *d, std::uint8_t dlc) {
      auto *self = static_cast<DeviceTest *>(ctx);
      Frame f{id, dlc, {0}};
      std::memcpy(f.data, d, dlc);
      self->to_device_.push_back(f);
      return SC_OK;
    };
    tc.on_rx = [](void *ctx, const std::uint8_t *m, std::size_t n) {
      static_cast<DeviceTest *>(ctx)->responses_.emplace_back(m, m + n);
    };
    tc.ctx = this;
    ASSERT_EQ(sc_isotp_init(tester_.get(), &tc), SC_OK);
  }

  // One millisecond of bus traffic and polling.
  void tick() {
    while (!to_device_.empty()) {
      const Frame f = to_device_.front();
      to_device_.pop_front();
      sc_device_can_rx(dev_.get(), f.id, f.data, f.dlc);
    }
    while (!to_tester_.empty()) {
      const Frame f = to_tester_.front();
      to_tester_.pop_front();
      sc_isotp_on_frame(tester_.get(), f.id, f.data, f.dlc, now_);
    }
    sc_isotp_poll(tester_.get(), now_);
    sc_device_poll(dev_.get());
    ++now_;
  }

  // Request -> final response; pending_ counts the 0x78 seen. samples: feed still samples
  // while waiting (a routine needs them).
  Bytes uds(const Bytes &req, bool feed_still = false, int max_ms = 600000) {
    responses_.clear();
    pending_ = 0;
    EXPECT_EQ(sc_isotp_send(tester_.get(), req.data(), req.size(), now_), SC_OK);
    for (int t = 0; t < max_ms; ++t) {
      tick();
      if (feed_still && now_ % 5 == 0) still_sample();
      while (!responses_.empty()) {
        Bytes r = responses_.front();
        responses_.pop_front();
        if (r.size() == 3 && r[0] == 0x7F && r[2] == 0x78) {
          ++pending_;
          continue;
        }
        return r;
      }
    }
    ADD_FAILURE() << "no response";
    return {};
  }

  void unlock(std::uint8_t session) {
    ASSERT_EQ(uds({0x10, 0x03}).at(0), 0x50);
    if (session == SC_UDS_SESSION_PROGRAMMING) {
      ASSERT_EQ(uds({0x10, 0x02}).at(0), 0x50);
    }
    const Bytes seed = uds({0x27, 0x01});
    ASSERT_EQ(seed.size(), 18u);
    std::uint8_t key[SC_UDS_KEY_LEN];
    sc_sa_compute_key(kSecret, seed.data() + 2, key);
    Bytes req = {0x27, 0x02};
    req.insert(req.end(), key, key + sizeof key);
    ASSERT_EQ(uds(req), (Bytes{0x67, 0x02}));
  }

  Bytes write_image(const Bytes &img) {
    Bytes req = {0x2E, 0xFD, 0x00};
    req.insert(req.end(), img.begin(), img.end());
    return uds(req);
  }

  // A still sensor: 1 g on z, a small constant rate on x (the residual bias to find).
  void still_sample() { sample(0, 0, 2048, 2, 0, 0); }
  void sample(int ax, int ay, int az, int gx, int gy, int gz) {
    sc_raw_sample_t s{};
    s.acc_lsb[0] = ax;
    s.acc_lsb[1] = ay;
    s.acc_lsb[2] = az;
    s.gyr_lsb[0] = gx;
    s.gyr_lsb[1] = gy;
    s.gyr_lsb[2] = gz;
    s.temp_degc = 25 << 16;
    sc_device_sample(dev_.get(), &s);
  }

  Bytes status() {
    const Bytes r = uds({0x22, 0xFD, 0x01});
    EXPECT_EQ(r.size(), 3u + SC_DEVICE_STATUS_LEN);
    return Bytes(r.begin() + 3, r.end());
  }

  sc_test::FlashEmul flash_{4096, 4, 8};
  sc_port_t port_{};
  std::unique_ptr<sc_device_t> dev_;
  std::unique_ptr<sc_isotp_t> tester_;
  std::deque<Frame> to_device_, to_tester_;
  std::vector<Frame> stream_;
  std::deque<Bytes> responses_;
  std::uint32_t now_ = 1000;
  int pending_ = 0;
  std::minstd_rand rng_{42};
  std::uint8_t dcan_enable_ = 0, dcan_node_id_ = 0;  // the DroneCAN node (test_device_dcan.cpp)
};

}  // namespace sc_device_test
