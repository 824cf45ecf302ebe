// Regression tests of device defects found by attacking it, on the device core in-process (the
// fixture of test_device.cpp): an image the core refuses is refused before it is stored, the
// SecurityAccess counter and its delay survive a power cycle, the stream marks its restarts. Each
// failed before its fix (checked by running it against the previous commit).
#include "device_fixture.hpp"
#include "sc/crc32c.h"
#include "sc/wire.h"

namespace {

using namespace sc_device_test;

// An image the core refuses: matrix rows 1.5 / 1.3 / 1.3 pass every per-field range check (diagonal
// >= 0.25, each entry within Q3.29) but break the accumulator limit sum_j |M_ij| < 4 of
// sc_comp_init. Before the fix the write got a positive response, the flash held the image and the
// device ran uncalibrated after a reset.
Bytes inadmissible_image(std::uint32_t cal_id) {
  Bytes img = make_image(cal_id);
  const std::size_t m0 = 40 + 4 + 12 * 4;  // docs/image.md: acc triad, weight, 12 bias words
  const std::int32_t row[3] = {static_cast<std::int32_t>(1.5 * (1 << 29)),
                               static_cast<std::int32_t>(std::lround(1.3 * (1 << 29))),
                               static_cast<std::int32_t>(std::lround(1.3 * (1 << 29)))};
  for (int j = 0; j < 3; ++j) sc_le_put32(img.data() + m0 + 4 * j, sc_i32_to_u32(row[j]));
  const std::size_t off_crc = img.size() - 4;  // the CRC is the last word (either version)
  sc_le_put32(img.data() + off_crc, sc_crc32c(img.data(), off_crc));
  return img;
}

TEST_F(DeviceTest, ImageTheCompensationRefusesIsNotStoredNorAcknowledged) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(make_image(21)), (Bytes{0x6E, 0xFD, 0x00}));
  const Bytes bad = inadmissible_image(22);
  sc_cal_t cal;
  EXPECT_EQ(sc_image_decode(bad.data(), bad.size(), &cal), SC_ERR_FIELD);
  EXPECT_EQ(write_image(bad), (Bytes{0x7F, 0x2E, 0x31}));
  sc_status_record_t st;
  const Bytes b = status();
  ASSERT_EQ(sc_status_record_decode(b.data(), b.size(), &st), SC_OK);
  EXPECT_EQ(st.cal_id, 21u);
  EXPECT_EQ(st.image_writes, 1u);  // the refused image never reached the flash
  EXPECT_TRUE(st.flags2 & SC_DEVICE_ST2_STORED_IN_USE);
  EXPECT_EQ(st.install_refused, 0u);
  // After a power cycle the stored image is the one in use.
  boot();
  const Bytes b2 = status();
  ASSERT_EQ(sc_status_record_decode(b2.data(), b2.size(), &st), SC_OK);
  EXPECT_TRUE(st.flags & SC_DEVICE_ST_IMAGE_VALID);
  EXPECT_TRUE(st.flags2 & SC_DEVICE_ST2_STORED_IN_USE);
  EXPECT_EQ(st.cal_id, 21u);
}

// The same set is refused by every reader and writer: quantise, encode, comp_init.
TEST(Admissibility, OneRuleForImageAndCompensation) {
  sc_params_t p;
  sc_params_identity(&p, kAccLsb, kGyrLsb);
  p.acc.m[0][0] = 1.5;
  p.acc.m[0][1] = 1.3;
  p.acc.m[0][2] = 1.3;
  sc_cal_t cal;
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_FIELD);
  p.acc.m[0][1] = 1.2;  // row sum 4.0 - 0.1: admissible
  p.acc.m[0][2] = 1.2;
  ASSERT_EQ(sc_cal_from_params(&p, &cal), SC_OK);
  sc_comp_t c;
  EXPECT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  cal.acc.m[0][2] = static_cast<std::int32_t>(std::lround(1.3 * (1 << 29)));
  cal.acc.m[0][1] = static_cast<std::int32_t>(std::lround(1.3 * (1 << 29)));
  EXPECT_EQ(sc_cal_validate(&cal), SC_ERR_FIELD);
  EXPECT_EQ(sc_comp_init(&c, &cal, nullptr), SC_ERR_FIELD);
  std::uint8_t img[SC_IMAGE_SIZE];
  std::size_t len = 0;
  EXPECT_EQ(sc_image_encode(&cal, img, sizeof img, &len), SC_ERR_FIELD);
}

Bytes wrong_key(DeviceTest &) {
  Bytes req = {0x27, 0x02};
  req.resize(2 + SC_UDS_KEY_LEN, 0xAB);
  return req;
}

// The failed-attempt counter: before the fix a power cycle cleared the failed-attempt counter and
// the lock-out (about 40 attempts per second by restarting the unit).
TEST_F(DeviceTest, FailedAttemptsAndTheirDelaySurviveAPowerCycle) {
  ASSERT_EQ(uds({0x10, 0x03}).at(0), 0x50);
  ASSERT_EQ(uds({0x27, 0x01}).size(), 18u);
  EXPECT_EQ(uds(wrong_key(*this)), (Bytes{0x7F, 0x27, 0x35}));
  for (int i = 0; i < 5; ++i) tick();  // the counter reaches the store
  boot();                              // power cycle: a new core on the same flash
  sc_status_record_t st;
  Bytes b = status();
  ASSERT_EQ(sc_status_record_decode(b.data(), b.size(), &st), SC_OK);
  EXPECT_EQ(st.sa_failed, 1u);
  EXPECT_TRUE(st.flags2 & SC_DEVICE_ST2_SA_DELAY);
  ASSERT_EQ(uds({0x10, 0x03}).at(0), 0x50);
  EXPECT_EQ(uds({0x27, 0x01}), (Bytes{0x7F, 0x27, 0x37}));  // power-up delay: no seed
  now_ += SC_UDS_SA_POWERUP_DELAY_MS - 100;
  ASSERT_EQ(uds({0x10, 0x03}).at(0), 0x50);
  EXPECT_EQ(uds({0x27, 0x01}), (Bytes{0x7F, 0x27, 0x37}));  // still running
  now_ += 200;
  unlock(SC_UDS_SESSION_EXTENDED);  // after the delay, the right key works
  for (int i = 0; i < 5; ++i) tick();
  boot();  // a valid key cleared the stored counter: no delay at the next power-on
  b = status();
  ASSERT_EQ(sc_status_record_decode(b.data(), b.size(), &st), SC_OK);
  EXPECT_EQ(st.sa_failed, 0u);
  EXPECT_FALSE(st.flags2 & SC_DEVICE_ST2_SA_DELAY);
  unlock(SC_UDS_SESSION_EXTENDED);
}

TEST_F(DeviceTest, LockOutSurvivesPowerCyclesWithinTheDelay) {
  ASSERT_EQ(uds({0x10, 0x03}).at(0), 0x50);
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(uds({0x27, 0x01}).size(), 18u);
    EXPECT_EQ(uds(wrong_key(*this)),
              (Bytes{0x7F, 0x27, static_cast<std::uint8_t>(i < 2 ? 0x35 : 0x36)}));
  }
  for (int i = 0; i < 5; ++i) tick();
  // Restart the unit again and again: every power-on starts the delay again.
  for (int k = 0; k < 5; ++k) {
    boot();
    ASSERT_EQ(uds({0x10, 0x03}).at(0), 0x50);
    EXPECT_EQ(uds({0x27, 0x01}), (Bytes{0x7F, 0x27, 0x37})) << "power cycle " << k;
    now_ += 1000;
  }
  // The RAM counter of a device that sat out its delay restarts; the attempts are again
  // limited to SC_UDS_SA_MAX_ATTEMPTS.
  now_ += SC_UDS_SA_POWERUP_DELAY_MS;
  ASSERT_EQ(uds({0x10, 0x03}).at(0), 0x50);
  ASSERT_EQ(uds({0x27, 0x01}).size(), 18u);
  EXPECT_EQ(uds(wrong_key(*this)), (Bytes{0x7F, 0x27, 0x35}));
}

// Stream restarts: the stream marks a restart (epoch bits and the restart flag of the first sets),
// so that a receiver does not take the new sequence for a wrap.
TEST_F(DeviceTest, StreamMarksItsRestart) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(make_image(31)), (Bytes{0x6E, 0xFD, 0x00}));
  auto sets = [&](int n) {
    stream_.clear();
    for (int i = 0; i < n; ++i) still_sample();
    sc::transport::StreamDecoder dec(SC_CAN_ID_STREAM_BASE);
    std::vector<sc::transport::StreamSet> out;
    for (const auto &f : stream_) {
      sc::transport::CanFrame cf;
      cf.id = f.id;
      cf.dlc = f.dlc;
      std::memcpy(cf.data, f.data, 8);
      if (auto s = dec.feed(cf)) out.push_back(*s);
    }
    return out;
  };
  // Long after boot: no restart flag.
  for (int i = 0; i < 20; ++i) still_sample();
  const auto before = sets(4);
  ASSERT_FALSE(before.empty());
  sc::transport::StreamRestartDetector det;
  for (const auto &s : before) {
    EXPECT_FALSE(s.flags & SC_STREAM_FLAG_RESTART);
    EXPECT_FALSE(det.restarted(s));
  }
  EXPECT_EQ(uds({0x11, 0x01}), (Bytes{0x51, 0x01}));
  for (int i = 0; i < 5; ++i) tick();
  const auto after = sets(SC_STREAM_RESTART_SETS + 2);
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(after.front().seq, 0u);
  EXPECT_TRUE(after.front().flags & SC_STREAM_FLAG_RESTART);
  EXPECT_NE(after.front().flags & SC_STREAM_EPOCH_MASK, before.back().flags & SC_STREAM_EPOCH_MASK);
  EXPECT_TRUE(det.restarted(after.front()));
  EXPECT_FALSE(det.restarted(after[1]));  // the same new stream
  EXPECT_FALSE(after.back().flags & SC_STREAM_FLAG_RESTART);
}

}  // namespace
