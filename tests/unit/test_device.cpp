// Device core (firmware/core/src/device.c) in-process: a fake port (millisecond clock that the
// test advances, RAM NOR flash with fault injection, captured CAN frames) and the common ISO-TP
// as the tester. Request bytes -> response bytes for every DID and routine path of the glue,
// the pending (0x78) paths, the store failure path, reset semantics, the stream layout and the
// I2C front-end on the same handlers.
#include "device_fixture.hpp"

namespace {

using namespace sc_device_test;

TEST_F(DeviceTest, IdentificationAndEmptyDevice) {
  const std::string v = sc_fw_version();
  Bytes want = {0x62, 0xF1, 0x95};
  want.insert(want.end(), v.begin(), v.end());
  EXPECT_EQ(uds({0x22, 0xF1, 0x95}), want);
  Bytes serial = {0x62, 0xF1, 0x8C};
  serial.resize(3 + 16, 0);  // no image: unknown serial, all NUL
  EXPECT_EQ(uds({0x22, 0xF1, 0x8C}), serial);
  EXPECT_EQ(uds({0x22, 0xFD, 0x00}), (Bytes{0x7F, 0x22, 0x22}));  // no image stored
  Bytes fb = {0x62, 0xFD, 0x02};
  fb.resize(3 + 12, 0);
  EXPECT_EQ(uds({0x22, 0xFD, 0x02}), fb);
  EXPECT_EQ(uds({0x22, 0xFD, 0x03}), (Bytes{0x62, 0xFD, 0x03, 0x03, 0xC8, 0x00, 0x80, 0x01}));
  EXPECT_EQ(uds({0x22, 0xFD, 0x09}), (Bytes{0x7F, 0x22, 0x31}));
  const Bytes st = status();
  EXPECT_EQ(st[0], SC_DEVICE_STATUS_VERSION);
  EXPECT_EQ(st[1], SC_DEVICE_ST_MOVING);  // no image, no samples: not known to be still
  EXPECT_EQ(st[2], 0xFFu);
  EXPECT_EQ(st[3], SC_UDS_SESSION_DEFAULT);
  // Two DIDs in one request.
  const Bytes two = uds({0x22, 0xFD, 0x02, 0xFD, 0x03});
  ASSERT_EQ(two.size(), 1u + 2 + 12 + 2 + 5);
  EXPECT_EQ(two[15], 0xFD);
  EXPECT_EQ(two[16], 0x03);
}

TEST_F(DeviceTest, ImageWriteIsPendingThenActiveAndReadsBackIdentical) {
  const Bytes img = make_image(111);
  EXPECT_EQ(write_image(img), (Bytes{0x7F, 0x2E, 0x33}));  // locked
  unlock(SC_UDS_SESSION_PROGRAMMING);
  EXPECT_EQ(write_image(img), (Bytes{0x6E, 0xFD, 0x00}));
  EXPECT_GE(pending_, 1);  // 7F 2E 78 while the store wrote the flash
  Bytes want = {0x62, 0xFD, 0x00};
  want.insert(want.end(), img.begin(), img.end());
  EXPECT_EQ(uds({0x22, 0xFD, 0x00}), want);
  const Bytes st = status();
  EXPECT_TRUE(st[1] & SC_DEVICE_ST_IMAGE_VALID);
  EXPECT_TRUE(st[1] & SC_DEVICE_ST_UNLOCKED);
  EXPECT_EQ(st[2], 0u);                       // slot A
  EXPECT_EQ(sc_le_get32(st.data() + 4), 1u);  // sequence
  EXPECT_EQ(sc_le_get32(st.data() + 8), 111u);
  EXPECT_EQ(st[3], SC_UDS_SESSION_PROGRAMMING);
  // The second image goes to the other slot.
  EXPECT_EQ(write_image(make_image(222)), (Bytes{0x6E, 0xFD, 0x00}));
  const Bytes st2 = status();
  EXPECT_EQ(st2[2], 1u);
  EXPECT_EQ(sc_le_get32(st2.data() + 4), 2u);
  EXPECT_EQ(sc_le_get32(st2.data() + 8), 222u);
  Bytes serial = {0x62, 0xF1, 0x8C, 'D', 'E', 'V', '-', '1'};
  serial.resize(3 + 16, 0);
  EXPECT_EQ(uds({0x22, 0xF1, 0x8C}), serial);
}

TEST_F(DeviceTest, InvalidImageRefusedWithoutTouchingTheFlash) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(make_image(5)), (Bytes{0x6E, 0xFD, 0x00}));
  const auto ops = flash_.ops();
  Bytes bad = make_image(6);
  bad[50] ^= 0x10;  // CRC
  EXPECT_EQ(write_image(bad), (Bytes{0x7F, 0x2E, 0x31}));
  EXPECT_EQ(pending_, 0);
  EXPECT_EQ(write_image(Bytes(bad.begin(), bad.begin() + 303)), (Bytes{0x7F, 0x2E, 0x31}));
  EXPECT_EQ(flash_.ops(), ops);
  EXPECT_EQ(sc_le_get32(status().data() + 8), 5u);
}

TEST_F(DeviceTest, FlashFailureGives0x72AndKeepsTheOldParameters) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  const Bytes old_img = make_image(7);
  ASSERT_EQ(write_image(old_img), (Bytes{0x6E, 0xFD, 0x00}));
  flash_.cut_after(5);  // the flash dies in the middle of the next write
  EXPECT_EQ(write_image(make_image(8)), (Bytes{0x7F, 0x2E, 0x72}));
  EXPECT_GE(pending_, 1);
  EXPECT_EQ(sc_le_get32(status().data() + 8), 7u);  // compensation still the old set
  flash_.reboot();
  // After a reset (mount again) the old image is the active one.
  EXPECT_EQ(uds({0x11, 0x01}), (Bytes{0x51, 0x01}));
  for (int i = 0; i < 5; ++i) tick();
  Bytes want = {0x62, 0xFD, 0x00};
  want.insert(want.end(), old_img.begin(), old_img.end());
  EXPECT_EQ(uds({0x22, 0xFD, 0x00}), want);
  EXPECT_EQ(sc_le_get32(status().data() + 8), 7u);
}

TEST_F(DeviceTest, ResetRemountsRestartsSessionsAndKeepsTheLockOut) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(make_image(9)), (Bytes{0x6E, 0xFD, 0x00}));
  EXPECT_EQ(uds({0x11, 0x01}), (Bytes{0x51, 0x01}));
  for (int i = 0; i < 5; ++i) tick();
  const Bytes st = status();
  EXPECT_EQ(st[3], SC_UDS_SESSION_DEFAULT);
  EXPECT_FALSE(st[1] & SC_DEVICE_ST_UNLOCKED);
  EXPECT_EQ(sc_le_get32(st.data() + 44), 1u);  // resets
  EXPECT_EQ(sc_le_get32(st.data() + 8), 9u);   // image installed again
  // Three wrong keys, then a reset: still locked out.
  ASSERT_EQ(uds({0x10, 0x03}).at(0), 0x50);
  for (int i = 0; i < 3; ++i) {
    const Bytes seed = uds({0x27, 0x01});
    ASSERT_EQ(seed.size(), 18u);
    Bytes req = {0x27, 0x02};
    req.resize(2 + SC_UDS_KEY_LEN, 0xAB);
    EXPECT_EQ(uds(req), (Bytes{0x7F, 0x27, static_cast<std::uint8_t>(i < 2 ? 0x35 : 0x36)}));
  }
  EXPECT_EQ(uds({0x11, 0x01}), (Bytes{0x51, 0x01}));
  for (int i = 0; i < 5; ++i) tick();
  ASSERT_EQ(uds({0x10, 0x03}).at(0), 0x50);
  EXPECT_EQ(uds({0x27, 0x01}), (Bytes{0x7F, 0x27, 0x37}));
  EXPECT_TRUE(status()[1] & SC_DEVICE_ST_LOCKOUT);
}

TEST_F(DeviceTest, RoutineRefusedWithoutImageOrWhileMoving) {
  unlock(SC_UDS_SESSION_EXTENDED);
  const Bytes start = {0x31, 0x01, 0x02, 0x01, 0, 0, 0, 0, 10, 0};  // lat 0, 10 s
  EXPECT_EQ(uds(start), (Bytes{0x7F, 0x31, 0x22}));                 // no calibration
  ASSERT_EQ(uds({0x10, 0x02}).at(0), 0x50);
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(make_image(10)), (Bytes{0x6E, 0xFD, 0x00}));
  unlock(SC_UDS_SESSION_EXTENDED);
  for (int i = 0; i < 100; ++i) sample(0, 0, 2048, 0, 0, 300);  // turning at 18 deg/s
  EXPECT_EQ(uds(start), (Bytes{0x7F, 0x31, 0x22}));
  EXPECT_TRUE(status()[1] & SC_DEVICE_ST_MOVING);
  // Bad option records.
  for (int i = 0; i < 60; ++i) still_sample();
  EXPECT_EQ(uds({0x31, 0x01, 0x02, 0x01, 0, 0}), (Bytes{0x7F, 0x31, 0x13}));
  EXPECT_EQ(uds({0x31, 0x01, 0x02, 0x01, 0, 0, 0, 0, 0, 0}), (Bytes{0x7F, 0x31, 0x31}));  // 0 s
  EXPECT_EQ(uds({0x31, 0x01, 0x02, 0x02, 0, 0, 0, 0, 10, 0, 3}),
            (Bytes{0x7F, 0x31, 0x31}));                                 // 3 positions
  EXPECT_EQ(uds({0x31, 0x03, 0x02, 0x01}), (Bytes{0x7F, 0x31, 0x24}));  // results first
  EXPECT_EQ(uds({0x31, 0x02, 0x02, 0x01}), (Bytes{0x7F, 0x31, 0x24}));  // stop first
  // Still for 0.3 s: accepted; moving during the window aborts it with a reason.
  const Bytes ok = uds(start);
  ASSERT_EQ(ok.size(), 4u + SC_ROUTINE_RECORD_LEN);
  EXPECT_EQ(ok[4], SC_FIELD_MEASURE);
  for (int i = 0; i < 400; ++i) still_sample();
  for (int i = 0; i < 50; ++i) sample(0, 0, 2048, 400, 0, 0);
  const Bytes res = uds({0x31, 0x03, 0x02, 0x01});
  ASSERT_EQ(res.size(), 4u + SC_ROUTINE_RECORD_LEN);
  EXPECT_EQ(res[4], SC_FIELD_ABORTED);
  EXPECT_NE(res[5], SC_FIELD_OK);
  EXPECT_EQ(res[8], 0u);  // not committed
  EXPECT_FALSE(status()[1] & SC_DEVICE_ST_FIELD_STORED);
}

TEST_F(DeviceTest, ZeroRateMeasuresCommitsAndApplies) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(make_image(11)), (Bytes{0x6E, 0xFD, 0x00}));
  unlock(SC_UDS_SESSION_EXTENDED);
  for (int i = 0; i < 60; ++i) still_sample();
  const Bytes start = {0x31, 0x01, 0x02, 0x01, 0, 0, 0, 0, 5, 0};  // equator, 5 s
  ASSERT_EQ(uds(start).at(0), 0x71);
  // Results wait (0x78) until the window ends, then the result is stored and applied.
  const Bytes res = uds({0x31, 0x03, 0x02, 0x01}, /*feed_still=*/true);
  ASSERT_EQ(res.size(), 4u + SC_ROUTINE_RECORD_LEN) << int(res.at(0));
  EXPECT_GE(pending_, 1);
  EXPECT_EQ(res[4], SC_FIELD_DONE);
  EXPECT_EQ(res[8], 1u);  // committed
  // The residual rate: raw 2 counts on x after the image's own 1e-3 rad/s bias.
  sc_cal_t cal;
  const Bytes img = make_image(11);
  ASSERT_EQ(sc_image_decode(img.data(), img.size(), &cal), SC_OK);
  sc_comp_t emu;
  ASSERT_EQ(sc_comp_init(&emu, &cal, nullptr), SC_OK);
  sc_raw_sample_t in{};
  in.acc_lsb[2] = 2048;
  in.gyr_lsb[0] = 2;
  in.temp_degc = 25 << 16;
  sc_comp_sample_t o;
  sc_comp_apply(&emu, &in, &o);
  const std::int32_t bias_x = sc_u32_to_i32(sc_le_get32(res.data() + 10));
  EXPECT_NEAR(bias_x, o.gyr_rad_s[0], 2);
  const Bytes fb = uds({0x22, 0xFD, 0x02});
  ASSERT_EQ(fb.size(), 15u);
  EXPECT_EQ(sc_u32_to_i32(sc_le_get32(fb.data() + 3)), bias_x);
  const Bytes st = status();
  EXPECT_TRUE(st[1] & SC_DEVICE_ST_FIELD_STORED);
  EXPECT_EQ(st[52], SC_FIELD_SRC_ZERO_RATE);
  // The compensated stream now has the bias removed.
  stream_.clear();
  still_sample();
  ASSERT_EQ(stream_.size(), 8u);  // raw then compensated
  const Frame &f = stream_[5];    // compensated base+1: acc z, gyro x
  ASSERT_EQ(f.id, SC_CAN_ID_STREAM_BASE + 1);
  EXPECT_EQ(sc_u32_to_i32(sc_le_get32(f.data + 4)), o.gyr_rad_s[0] - bias_x);
}

// A second zero-rate on a device that already has a field bias measures the same bias again:
// the routine sees the output before the field correction, so a re-zero keeps the correction
// (it stored the residual, about 0, and dropped the first run's bias until 2026-12-24).
TEST_F(DeviceTest, ZeroRateAgainKeepsTheCorrection) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(make_image(11)), (Bytes{0x6E, 0xFD, 0x00}));
  unlock(SC_UDS_SESSION_EXTENDED);
  for (int i = 0; i < 60; ++i) still_sample();
  const Bytes start = {0x31, 0x01, 0x02, 0x01, 0, 0, 0, 0, 5, 0};  // equator, 5 s
  std::int32_t bias[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    ASSERT_EQ(uds(start).at(0), 0x71) << "run " << run;
    const Bytes res = uds({0x31, 0x03, 0x02, 0x01}, /*feed_still=*/true);
    ASSERT_EQ(res.size(), 4u + SC_ROUTINE_RECORD_LEN) << "run " << run;
    ASSERT_EQ(res[4], SC_FIELD_DONE) << "run " << run;
    ASSERT_EQ(res[8], 1u) << "run " << run;  // committed
    const Bytes fb = uds({0x22, 0xFD, 0x02});
    ASSERT_EQ(fb.size(), 15u);
    bias[run] = sc_u32_to_i32(sc_le_get32(fb.data() + 3));
    EXPECT_EQ(sc_u32_to_i32(sc_le_get32(res.data() + 10)), bias[run]) << "run " << run;
  }
  EXPECT_NE(bias[0], 0);
  EXPECT_NEAR(bias[1], bias[0], 2);
}

// Reversal, 2 poses: the first window ends in ROTATE (answered at once, so the tester can
// prompt), the device follows the 180 deg turn about the vertical, measures the second pose,
// then stores the result.
TEST_F(DeviceTest, ReversalAnswersBetweenPosesAndCommits) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(make_image(14)), (Bytes{0x6E, 0xFD, 0x00}));
  unlock(SC_UDS_SESSION_EXTENDED);
  for (int i = 0; i < 60; ++i) still_sample();
  const Bytes start = {0x31, 0x01, 0x02, 0x02, 0, 0, 0, 0, 4, 0, 2};  // equator, 4 s, 2 poses
  ASSERT_EQ(uds(start).at(0), 0x71);
  Bytes res = uds({0x31, 0x03, 0x02, 0x02}, /*feed_still=*/true);
  ASSERT_EQ(res.size(), 4u + SC_ROUTINE_RECORD_LEN);
  EXPECT_GE(pending_, 1);
  ASSERT_EQ(res[4], SC_FIELD_ROTATE) << "reason " << int(res[5]);
  EXPECT_EQ(res[6], 1u);  // the next pose
  // While rotating, results answer at once.
  res = uds({0x31, 0x03, 0x02, 0x02});
  EXPECT_EQ(res[4], SC_FIELD_ROTATE);
  EXPECT_EQ(pending_, 0);
  // 180 deg about z at ~90 deg/s (1475 counts), then still again.
  for (int i = 0; i < 400; ++i) {
    sample(0, 0, 2048, 2, 0, 1475);
    if (i % 5 == 0) tick();
  }
  res = uds({0x31, 0x03, 0x02, 0x02}, /*feed_still=*/true);
  for (int k = 0; k < 100 && res.size() == 4u + SC_ROUTINE_RECORD_LEN && res[4] == SC_FIELD_ROTATE;
       ++k) {
    for (int i = 0; i < 20; ++i) still_sample();
    res = uds({0x31, 0x03, 0x02, 0x02}, /*feed_still=*/true);
  }
  ASSERT_EQ(res.size(), 4u + SC_ROUTINE_RECORD_LEN);
  EXPECT_EQ(res[4], SC_FIELD_DONE) << "reason " << int(res[5]);
  EXPECT_EQ(res[8], 1u);  // committed
  EXPECT_EQ(res[9], 2u);  // positions
  const Bytes st = status();
  EXPECT_EQ(st[52], SC_FIELD_SRC_REVERSAL2);
}

TEST_F(DeviceTest, StreamCarriesRawAndCompensatedSetsOfOneSample) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  const Bytes img = make_image(12);
  ASSERT_EQ(write_image(img), (Bytes{0x6E, 0xFD, 0x00}));
  stream_.clear();
  sample(100, -200, 2048, 7, -8, 9);
  ASSERT_EQ(stream_.size(), 8u);
  sc::transport::StreamDecoder dec(SC_CAN_ID_STREAM_BASE);
  std::vector<sc::transport::StreamSet> sets;
  for (const auto &f : stream_) {
    EXPECT_EQ(f.dlc, 8u);
    sc::transport::CanFrame cf;
    cf.id = f.id;
    cf.dlc = f.dlc;
    std::memcpy(cf.data, f.data, 8);
    if (auto s = dec.feed(cf)) sets.push_back(*s);
  }
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].kind, SC_STREAM_KIND_RAW);
  EXPECT_EQ(sets[1].kind, SC_STREAM_KIND_COMP);
  EXPECT_EQ(sets[0].seq, sets[1].seq);
  EXPECT_EQ(sets[0].v[0], 100);
  EXPECT_EQ(sets[0].v[1], -200);
  EXPECT_EQ(sets[0].v[5], 9);
  EXPECT_EQ(sets[0].temp_q16, 25 << 16);
  sc_cal_t cal;
  ASSERT_EQ(sc_image_decode(img.data(), img.size(), &cal), SC_OK);
  sc_comp_t emu;
  ASSERT_EQ(sc_comp_init(&emu, &cal, nullptr), SC_OK);
  sc_raw_sample_t in{{100, -200, 2048}, {7, -8, 9}, 25 << 16};
  sc_comp_sample_t o;
  sc_comp_apply(&emu, &in, &o);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(sets[1].v[i], o.acc_mps2[i]);
    EXPECT_EQ(sets[1].v[3 + i], o.gyr_rad_s[i]);
  }
  // Mode off through the DID (unlocked session): no frames.
  unlock(SC_UDS_SESSION_EXTENDED);
  EXPECT_EQ(uds({0x2E, 0xFD, 0x03, 0x00}), (Bytes{0x6E, 0xFD, 0x03}));
  EXPECT_EQ(uds({0x2E, 0xFD, 0x03, 0x04}), (Bytes{0x7F, 0x2E, 0x31}));
  stream_.clear();
  still_sample();
  EXPECT_TRUE(stream_.empty());
}

TEST_F(DeviceTest, I2cFrontEndWritesTheSameImage) {
  const Bytes img = make_image(13);
  auto i2c_w = [&](const Bytes &b) { return sc_device_i2c_write(dev_.get(), b.data(), b.size()); };
  auto i2c_r = [&](std::uint8_t reg, std::size_t n) {
    Bytes out(n);
    EXPECT_EQ(i2c_w({reg}), SC_OK);
    EXPECT_EQ(sc_device_i2c_read(dev_.get(), out.data(), n), n);
    return out;
  };
  ASSERT_EQ(i2c_w({SC_I2C_REG_COMMAND, SC_I2C_CMD_REQUEST_SEED}), SC_OK);
  const Bytes seed = i2c_r(SC_I2C_REG_SEED, 16);
  std::uint8_t key[16];
  sc_sa_compute_key(kSecret, seed.data(), key);
  Bytes kw = {SC_I2C_REG_KEY};
  kw.insert(kw.end(), key, key + 16);
  ASSERT_EQ(i2c_w(kw), SC_OK);
  EXPECT_EQ(i2c_r(SC_I2C_REG_STATUS, 8)[1], 0u);
  ASSERT_EQ(i2c_w({SC_I2C_REG_WIN_OFFSET, 0, 0}), SC_OK);
  for (std::size_t off = 0; off < img.size(); off += 32) {
    Bytes w = {SC_I2C_REG_WIN_DATA};
    w.insert(w.end(), img.begin() + off, img.begin() + std::min(img.size(), off + 32));
    ASSERT_EQ(i2c_w(w), SC_OK);
  }
  ASSERT_EQ(i2c_w({SC_I2C_REG_COMMAND, SC_I2C_CMD_COMMIT_DID, 0x00, 0xFD,
                   static_cast<std::uint8_t>(img.size() & 0xFF),
                   static_cast<std::uint8_t>(img.size() >> 8)}),
            SC_OK);
  EXPECT_EQ(i2c_r(SC_I2C_REG_STATUS, 8)[1], SC_NRC_RESPONSE_PENDING);
  int polls = 0;
  while (i2c_r(SC_I2C_REG_STATUS, 8)[1] == SC_NRC_RESPONSE_PENDING && polls < 1000) {
    tick();
    ++polls;
  }
  EXPECT_EQ(i2c_r(SC_I2C_REG_STATUS, 8)[1], 0u);
  // While the I2C write was pending, a UDS write would have been refused; now UDS reads it.
  Bytes want = {0x62, 0xFD, 0x00};
  want.insert(want.end(), img.begin(), img.end());
  EXPECT_EQ(uds({0x22, 0xFD, 0x00}), want);
}

}  // namespace
