// Fixed-point compensation (comp.c), image version 2 terms: K2 by hand on the identity set, the
// saturated-input test at its exact thresholds on both input paths, the overload hold (flags,
// restart, counters, the sample rate), and a version 1 image meaning exactly the old chain.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "sc/comp.h"
#include "sc/crc32c.h"
#include "sc/image.h"
#include "sc/le.h"

namespace {

// Identity set: w = 1 internal LSB per count (Q17.15 raw 2^15), unit matrices, no terms.
sc_cal_t identity_cal() {
  sc_cal_t c;
  std::memset(&c, 0, sizeof c);
  std::memcpy(c.serial, "OVL", 3);
  c.t_ref_degc = 25 * 65536;
  c.t_min_degc = -40 * 65536;
  c.t_max_degc = 85 * 65536;
  c.acc.lsb_weight = 1 << 15;
  c.gyr.lsb_weight = 1 << 15;
  for (int i = 0; i < 3; ++i) {
    c.acc.m[i][i] = 1 << 29;
    c.gyr.m[i][i] = 1 << 29;
  }
  return c;
}

sc_comp_sample_t step16(sc_comp_t &c, std::int16_t a, std::int16_t g) {
  const sc_raw16_sample_t in = {{a, 0, 0}, {0, 0, g}, 25 * 65536};
  sc_comp_sample_t out;
  sc_comp_apply16(&c, &in, &out);
  return out;
}

sc_comp_sample_t step32(sc_comp_t &c, std::int32_t a, std::int32_t g) {
  const sc_raw_sample_t in = {{0, a, 0}, {g, 0, 0}, 25 * 65536};
  sc_comp_sample_t out;
  sc_comp_apply(&c, &in, &out);
  return out;
}

constexpr std::uint32_t kSatOv = SC_FLAG_INPUT_SATURATED | SC_FLAG_OVERLOAD;

// n = u - K2 u^2 with u = r internal LSB: K2 = 2^30 raw (Qm9.41: 2^-11 s^2/m) and r = 2^20 give
// K2 u^2 = 2^30 * 2^40 * 2^-63 = 128 internal LSB exactly, both signs of u (the square).
TEST(CompK2, ExactOnTheIdentitySet) {
  sc_cal_t cal = identity_cal();
  cal.acc_k2_s2_per_m[0] = 1 << 30;
  cal.acc_k2_s2_per_m[1] = -(1 << 30);
  sc_comp_t c;
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  const sc_raw_sample_t in = {{1 << 20, 1 << 20, -(1 << 20)}, {0, 0, 0}, 25 * 65536};
  sc_comp_sample_t out;
  sc_comp_apply(&c, &in, &out);
  EXPECT_EQ(out.acc_mps2[0], ((1 << 20) - 128) / 4);  // K2 > 0 lowers |a|
  EXPECT_EQ(out.acc_mps2[1], ((1 << 20) + 128) / 4);  // K2 < 0 raises it
  EXPECT_EQ(out.acc_mps2[2], -(1 << 20) / 4);         // K2 = 0 on z
  EXPECT_EQ(out.flags, 0u);
  // The same through the double reference.
  sc_params_t p;
  sc_cal_to_params(&cal, &p);
  const double ra[3] = {1 << 20, 1 << 20, -(1 << 20)}, rg[3] = {0, 0, 0};
  double a[3], w[3];
  EXPECT_EQ(sc_ref_compensate(&p, ra, rg, 25.0, a, w), 0u);
  EXPECT_DOUBLE_EQ(a[0] * 1048576.0, ((1 << 20) - 128) / 4.0);
  EXPECT_DOUBLE_EQ(a[1] * 1048576.0, ((1 << 20) + 128) / 4.0);
}

// |r| >= S is saturated, on both paths and both signs; S - 1 and -(S - 1) are not.
TEST(CompOverload, ThresholdsAreExact) {
  for (std::int32_t s : {1, 2, 1000, 32767, 32768}) {
    sc_cal_t cal = identity_cal();
    cal.acc.sat_counts = s;
    cal.gyr.sat_counts = s;
    cal.overload_hold_ms = 0;  // no hold: the flags are those of the sample itself
    sc_comp_t c;
    ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
    for (std::int32_t r : {s - 1, -(s - 1), s, -s, s + 1, -s - 1}) {
      const bool want = r >= s || r <= -s;
      if (r >= -32768 && r <= 32767) {
        const auto i16 = static_cast<std::int16_t>(r);
        EXPECT_EQ(step16(c, i16, 0).flags & kSatOv, want ? kSatOv : 0u) << s << " " << r;
        EXPECT_EQ(step16(c, 0, i16).flags & kSatOv, want ? kSatOv : 0u) << s << " " << r;
      }
      EXPECT_EQ(step32(c, r, 0).flags & kSatOv, want ? kSatOv : 0u) << s << " " << r;
      EXPECT_EQ(step32(c, 0, r).flags & kSatOv, want ? kSatOv : 0u) << s << " " << r;
    }
  }
}

// Per triad: the accelerometer's threshold does not apply to the gyro, and 0 turns one off.
TEST(CompOverload, PerTriadAndOff) {
  sc_cal_t cal = identity_cal();
  cal.acc.sat_counts = 100;
  cal.gyr.sat_counts = 0;
  sc_comp_t c;
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  EXPECT_EQ(step16(c, 0, 32767).flags, 0u);
  EXPECT_EQ(step16(c, 0, -32768).flags, 0u);
  EXPECT_EQ(step32(c, 0, (1 << 23) - 1).flags, 0u);
  EXPECT_EQ(step16(c, -100, 0).flags & kSatOv, kSatOv);
  EXPECT_EQ(c.input_sat_count, 1u);
}

// The hold: the saturated sample and the hold_samples after the last one are flagged; a new
// saturation restarts it; the counters count samples. 100 ms at 200 Hz = 20 samples.
TEST(CompOverload, HoldFlagsTheFollowingSamplesAndRestarts) {
  sc_cal_t cal = identity_cal();
  cal.acc.sat_counts = 30000;
  cal.gyr.sat_counts = 30000;
  cal.overload_hold_ms = 100;
  sc_comp_t c;
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  EXPECT_EQ(c.hold_samples, 100u);  // SC_COMP_DEFAULT_RATE_HZ = 1000 until the rate is set
  sc_comp_set_rate(&c, 200);
  EXPECT_EQ(c.hold_samples, 20u);
  EXPECT_EQ(step16(c, 10, 0).flags, 0u);
  EXPECT_EQ(step16(c, 30000, 0).flags, kSatOv);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(step16(c, 10, 0).flags, SC_FLAG_OVERLOAD) << k;
  EXPECT_EQ(step16(c, 10, 0).flags, 0u);
  EXPECT_EQ(c.input_sat_count, 1u);
  EXPECT_EQ(c.overload_count, 21u);
  // Restart inside a hold: 5 samples in, a new saturation, then 20 more.
  EXPECT_EQ(step32(c, 0, -30000).flags, kSatOv);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(step32(c, 1, 1).flags, SC_FLAG_OVERLOAD);
  EXPECT_EQ(step16(c, 0, -31000).flags, kSatOv);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(step32(c, 1, 1).flags, SC_FLAG_OVERLOAD) << k;
  EXPECT_EQ(step32(c, 1, 1).flags, 0u);
  EXPECT_EQ(c.input_sat_count, 3u);
  EXPECT_EQ(c.overload_count, 21u + 1u + 5u + 1u + 20u);
  // The overload never changes the compensated values: the chain is the same.
  EXPECT_EQ(step16(c, 30000, 0).acc_mps2[0], 30000 / 4);
  // Rates outside 1..8000 Hz are ignored; the rounding is to nearest (100 ms at 8 kHz: 800).
  sc_comp_set_rate(&c, 0);
  EXPECT_EQ(c.hold_samples, 20u);
  sc_comp_set_rate(&c, 8001);
  EXPECT_EQ(c.hold_samples, 20u);
  sc_comp_set_rate(&c, 8000);
  EXPECT_EQ(c.hold_samples, 800u);
  sc_comp_set_rate(&c, 7);  // 0.7 samples -> 1
  EXPECT_EQ(c.hold_samples, 1u);
  // sc_comp_init resets the hold and the counters.
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  EXPECT_EQ(c.hold_left, 0u);
  EXPECT_EQ(c.input_sat_count, 0u);
  EXPECT_EQ(c.overload_count, 0u);
}

TEST(CompOverload, CountersStopAtMax) {
  sc_cal_t cal = identity_cal();
  cal.acc.sat_counts = 5;
  sc_comp_t c;
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  c.input_sat_count = UINT32_MAX;
  c.overload_count = UINT32_MAX;
  EXPECT_EQ(step16(c, 5, 0).flags, kSatOv);
  EXPECT_EQ(c.input_sat_count, UINT32_MAX);
  EXPECT_EQ(c.overload_count, UINT32_MAX);
}

// A version 1 image (older firmware's) means the old chain exactly: same outputs as the
// version 2 image of the same set without its new terms, and no overload detection at all.
TEST(CompOverload, Version1ImageIsTheOldChain) {
  sc_cal_t cal = identity_cal();
  cal.acc.bias[1][0] = 12345;
  cal.gyr.m[0][1] = 1 << 20;
  cal.g_sens_rad_s_per_mps2[2][0] = 1 << 24;
  cal.acc_k2_s2_per_m[1] = 1 << 28;
  cal.acc.sat_counts = 100;
  cal.overload_hold_ms = 50;
  std::vector<std::uint8_t> img(SC_IMAGE_SIZE);
  std::size_t len = 0;
  ASSERT_EQ(sc_image_encode(&cal, img.data(), img.size(), &len), SC_OK);
  std::vector<std::uint8_t> v1(img.begin(), img.begin() + 300);
  sc_le_put16(v1.data() + 4, 1);
  sc_le_put16(v1.data() + 6, SC_IMAGE_V1_SIZE);
  v1.resize(SC_IMAGE_V1_SIZE);
  sc_le_put32(v1.data() + 300, sc_crc32c(v1.data(), 300));
  sc_cal_t old;
  ASSERT_EQ(sc_image_decode(v1.data(), v1.size(), &old), SC_OK);
  sc_cal_t plain = cal;  // the same set as version 2, new terms off
  std::memset(plain.acc_k2_s2_per_m, 0, sizeof plain.acc_k2_s2_per_m);
  plain.acc.sat_counts = 0;
  plain.overload_hold_ms = 0;
  sc_comp_t a, b;
  ASSERT_EQ(sc_comp_init(&a, &old, nullptr), SC_OK);
  ASSERT_EQ(sc_comp_init(&b, &plain, nullptr), SC_OK);
  for (std::int32_t r : {-32768, -20000, -100, 0, 99, 100, 5000, 32767}) {
    const sc_comp_sample_t x =
        step16(a, static_cast<std::int16_t>(r), static_cast<std::int16_t>(-r));
    const sc_comp_sample_t y =
        step16(b, static_cast<std::int16_t>(r), static_cast<std::int16_t>(-r));
    EXPECT_EQ(std::memcmp(&x, &y, sizeof x), 0) << r;
    EXPECT_EQ(x.flags & kSatOv, 0u) << r;
  }
}

}  // namespace
