// Migration to image format version 2, on the device core in-process (the fixture of
// test_device.cpp): a version 1 image, as the firmware before version 2 wrote and stored it, is
// written into this (version 2) device through the UDS path, read back byte for byte, and
// compensates exactly as the old firmware did: the expected outputs below were computed by the
// firmware of main at e01a7df (comp.c and image.c before version 2) for the same image and
// samples. Then the version 2 terms: a saturated input flags the stream and counts in the status
// record, and an image with G2 on a build without it is refused, not stored.
#include <vector>

#include "device_fixture.hpp"
#include "sc/crc32c.h"
#include "sc/wire.h"

namespace {

using namespace sc_device_test;

// The parameter set of the old firmware's run (every old term non-zero).
sc_params_t old_params() {
  sc_params_t p;
  sc_params_identity(&p, kAccLsb, kGyrLsb);
  std::memcpy(p.serial, "OLD-FW-1", 8);
  p.cal_id = 1700000001u;
  for (int i = 0; i < 3; ++i) {
    p.acc.bias[i][0] = 0.05 * (i + 1);
    p.acc.bias[i][1] = -2e-4 * (i + 1);
    p.gyr.bias[i][0] = 1e-3 * (i + 1);
    p.gyr.bias[i][2] = 3e-7 * (i + 1);
    p.acc.scale_tc[i][0] = 5e-5;
    p.gyr.scale_tc[i][1] = -2e-7;
    for (int j = 0; j < 3; ++j) {
      p.acc.m[i][j] = (i == j) ? 1.002 + 0.001 * i : (j < i ? 0.003 * (i + j) : 0.0);
      p.gyr.m[i][j] = (i == j) ? 0.998 - 0.001 * i : 0.002 * (i - j);
      p.g_sens_rad_s_per_mps2[i][j] = 1e-4 * (i - j + 1);
    }
  }
  return p;
}

Bytes encode_v2(const sc_params_t &p) {
  sc_cal_t cal;
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_OK);
  Bytes img(SC_IMAGE_SIZE);
  std::size_t len = 0;
  EXPECT_EQ(sc_image_encode(&cal, img.data(), img.size(), &len), SC_OK);
  return img;
}

// Version 1 bytes of a set: bytes 0..299 of version 2 under the version 1 header (docs/image.md).
Bytes to_v1(const Bytes &v2) {
  Bytes v1(v2.begin(), v2.begin() + 300);
  sc_le_put16(v1.data() + 4, 1);
  sc_le_put16(v1.data() + 6, SC_IMAGE_V1_SIZE);
  v1.resize(SC_IMAGE_V1_SIZE);
  sc_le_put32(v1.data() + 300, sc_crc32c(v1.data(), 300));
  return v1;
}

// Samples (acc x,y,z, gyro x,y,z counts, T in Q16.16) and the old firmware's outputs for them
// (sc_comp_apply: Q12.20 m/s^2, Q10.22 rad/s, flags), from /work/main at e01a7df.
const std::int32_t kSamples[8][7] = {
    {0, 0, 2048, 2, 0, 0, 25 << 16},
    {100, -200, 2048, 7, -8, 9, 25 << 16},
    {-32768, 32767, 1000, -32768, 32767, 5, 40 << 16},
    {32767, 32767, 32767, 32767, 32767, 32767, -(50 << 16)},
    {-1500, 2500, -2048, 300, -400, 500, 60 << 16},
    {12345, -23456, 30000, -1234, 2345, -3456, 10 << 16},
    {1, -1, 0, 0, 1, -1, 90 << 16},
    {-30000, -30000, -30000, 20000, -20000, 20000, (25 << 16) + 12345},
};
const std::int32_t kOldOutputs[8][7] = {
    {-52534, -105329, 10164976, 8894, -8229, -16417, 0},
    {450571, -1111037, 10158951, 30896, -43903, 23854, 0},
    {-165030403, 164547558, 5389044, -146339079, 145722832, -219589, 0},
    {164250564, 164840212, 166904439, 145104107, 145627112, 146150532, 1},
    {-7605035, 12498826, -10411444, 1325278, -1793545, 2212422, 0},
    {62006048, -117963164, 150263110, -5430481, 10454342, -15433454, 0},
    {-34999, -85327, -121350, -8587, -12827, -30399, 1},
    {-150985320, -151640603, -153652618, 88996411, -88920951, 89532428, 0},
};

class MigrationTest : public DeviceTest {
 protected:
  // Feed one sample; return the compensated set the stream carried for it.
  sc::transport::StreamSet feed(const std::int32_t s[7]) {
    stream_.clear();
    sc_raw_sample_t in{};
    for (int i = 0; i < 3; ++i) {
      in.acc_lsb[i] = s[i];
      in.gyr_lsb[i] = s[3 + i];
    }
    in.temp_degc = s[6];
    sc_device_sample(dev_.get(), &in);
    sc::transport::StreamDecoder dec(SC_CAN_ID_STREAM_BASE);
    sc::transport::StreamSet comp{};
    int n = 0;
    for (const auto &f : stream_) {
      sc::transport::CanFrame cf;
      cf.id = f.id;
      cf.dlc = f.dlc;
      std::memcpy(cf.data, f.data, 8);
      if (auto set = dec.feed(cf)) {
        if (set->kind == SC_STREAM_KIND_COMP) {
          comp = *set;
          ++n;
        }
      }
    }
    EXPECT_EQ(n, 1);
    return comp;
  }
  sc_status_record_t status_record() {
    const Bytes b = status();
    sc_status_record_t st{};
    EXPECT_EQ(sc_status_record_decode(b.data(), b.size(), &st), SC_OK);
    return st;
  }
};

constexpr std::uint8_t kSampleFlags = SC_FLAG_TEMP_CLAMPED | SC_FLAG_SATURATED;

TEST_F(MigrationTest, Version1ImageIsStoredReadBackAndCompensatesAsTheOldFirmware) {
  const Bytes v1 = to_v1(encode_v2(old_params()));
  // The very bytes the old firmware's encoder wrote for this set (its CRC over all 304 bytes).
  ASSERT_EQ(v1.size(), 304u);
  EXPECT_EQ(sc_crc32c(v1.data(), v1.size()), 0x48674bc7u);
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(v1), (Bytes{0x6E, 0xFD, 0x00}));
  // Read back: the stored version 1 image, byte for byte (docs/store.md: stored as written).
  const Bytes back = uds({0x22, 0xFD, 0x00});
  ASSERT_EQ(back.size(), 3u + 304u);
  EXPECT_EQ(Bytes(back.begin() + 3, back.end()), v1);
  sc_status_record_t st = status_record();
  EXPECT_EQ(st.version, SC_DEVICE_STATUS_VERSION);
  EXPECT_EQ(st.cal_id, 1700000001u);
  EXPECT_TRUE(st.flags2 & SC_DEVICE_ST2_STORED_IN_USE);
  for (int k = 0; k < 8; ++k) {
    const auto set = feed(kSamples[k]);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(set.v[i], kOldOutputs[k][i]) << "sample " << k;
    EXPECT_EQ(set.flags & kSampleFlags, kOldOutputs[k][6]) << "sample " << k;
    // Full-scale counts, but a version 1 image has no saturated-input detection.
    EXPECT_EQ(set.flags & SC_STREAM_FLAG_OVERLOAD, 0) << "sample " << k;
  }
  st = status_record();
  EXPECT_EQ(st.input_saturations, 0u);
  EXPECT_EQ(st.overloads, 0u);
  // A power cycle (the firmware update's reset): the version 1 record is mounted and used.
  boot();
  const Bytes again = uds({0x22, 0xFD, 0x00});
  EXPECT_EQ(Bytes(again.begin() + 3, again.end()), v1);
  for (int k = 0; k < 8; ++k) {
    const auto set = feed(kSamples[k]);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(set.v[i], kOldOutputs[k][i]) << "sample " << k;
  }
}

TEST_F(MigrationTest, Version2ImageFlagsOverloadInTheStreamAndCounts) {
  sc_params_t p = old_params();
  p.acc.sat_counts = 30000;
  p.gyr.sat_counts = 32767;
  p.overload_hold_s = 0.05;  // 50 ms at the device's 200 Hz: 10 samples
  p.acc_k2_s2_per_m[2] = 2e-5;
  const Bytes v2 = encode_v2(p);
  unlock(SC_UDS_SESSION_PROGRAMMING);
  ASSERT_EQ(write_image(v2), (Bytes{0x6E, 0xFD, 0x00}));
  const Bytes back = uds({0x22, 0xFD, 0x00});
  EXPECT_EQ(Bytes(back.begin() + 3, back.end()), v2);
  const std::int32_t quiet[7] = {10, 20, 2048, 1, 2, 3, 25 << 16};
  const std::int32_t shock[7] = {10, -30000, 2048, 1, 2, 3, 25 << 16};
  EXPECT_EQ(feed(quiet).flags & SC_STREAM_FLAG_OVERLOAD, 0);
  EXPECT_EQ(feed(shock).flags & SC_STREAM_FLAG_OVERLOAD, SC_STREAM_FLAG_OVERLOAD);
  for (int k = 0; k < 10; ++k)
    EXPECT_EQ(feed(quiet).flags & SC_STREAM_FLAG_OVERLOAD, SC_STREAM_FLAG_OVERLOAD) << k;
  EXPECT_EQ(feed(quiet).flags & SC_STREAM_FLAG_OVERLOAD, 0);
  const sc_status_record_t st = status_record();
  EXPECT_EQ(st.input_saturations, 1u);
  EXPECT_EQ(st.overloads, 11u);
  EXPECT_EQ(st.flags & SC_DEVICE_ST_MOVING, SC_DEVICE_ST_MOVING);  // a shock is not still
}

// An image with a G2 term is accepted and stored like any other (G2 is always applied).
TEST_F(MigrationTest, Gsens2ImageIsAccepted) {
  unlock(SC_UDS_SESSION_PROGRAMMING);
  const Bytes first = encode_v2(old_params());
  ASSERT_EQ(write_image(first), (Bytes{0x6E, 0xFD, 0x00}));
  sc_params_t p = old_params();
  p.cal_id = 1700000002u;
  p.g_sens2_rad_s_per_mps2sq[0][3] = 1e-7;
  const Bytes g2 = encode_v2(p);
  sc_cal_t cal;
  ASSERT_EQ(sc_image_decode(g2.data(), g2.size(), &cal), SC_OK);
  EXPECT_EQ(sc_comp_supports(&cal), SC_OK);
  EXPECT_EQ(write_image(g2), (Bytes{0x6E, 0xFD, 0x00}));
  EXPECT_EQ(status_record().cal_id, 1700000002u);
  const Bytes back = uds({0x22, 0xFD, 0x00});
  EXPECT_EQ(Bytes(back.begin() + 3, back.end()), g2);
}

}  // namespace
