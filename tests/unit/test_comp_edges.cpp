// Fixed-point compensation (comp.c): the clamp and saturation edges, the counters, and the
// refusal of parameter sets outside the admissible limits. Each expectation is derived from the
// model by hand (identity calibration, so the outputs are the scaled readings themselves).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "sc/comp.h"
#include "sc/image.h"

namespace {

// Identity set: w = 1 internal LSB per count (Q17.15 raw 2^15), unit matrices, no terms,
// T range -40..85 about 25 degC. With w = 1, r counts give r internal LSB = r/4 output LSB.
sc_cal_t identity_cal(std::int32_t w_raw = 1 << 15) {
  sc_cal_t c;
  std::memset(&c, 0, sizeof c);
  std::memcpy(c.serial, "EDGE", 4);
  c.t_ref_degc = 25 * 65536;
  c.t_min_degc = -40 * 65536;
  c.t_max_degc = 85 * 65536;
  c.acc.lsb_weight = w_raw;
  c.gyr.lsb_weight = w_raw;
  for (int i = 0; i < 3; ++i) {
    c.acc.m[i][i] = 1 << 29;
    c.gyr.m[i][i] = 1 << 29;
  }
  return c;
}

sc_comp_sample_t apply32(sc_comp_t &c, std::int32_t a, std::int32_t g, std::int32_t t) {
  sc_raw_sample_t in = {{a, a, a}, {g, g, g}, t};
  sc_comp_sample_t out;
  sc_comp_apply(&c, &in, &out);
  return out;
}

TEST(CompEdges, IdentityIsExactQuarter) {
  sc_comp_t c;
  const sc_cal_t cal = identity_cal();
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  // r internal LSB -> r/4 output LSB, rounded half up.
  const sc_comp_sample_t o = apply32(c, 4001, -4002, 25 * 65536);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(o.acc_mps2[i], 1000);    // 1000.25 -> 1000
    EXPECT_EQ(o.gyr_rad_s[i], -1000);  // -1000.5 -> -1000 (ties toward +inf)
  }
  EXPECT_EQ(o.flags, 0u);
}

TEST(CompEdges, TemperatureClampAtBothLimits) {
  sc_cal_t cal = identity_cal();
  cal.acc.bias[0][1] = 1 << 20;  // c1' : b = c1' * tau, tau = dT/128
  sc_comp_t c;
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  // At T_max exactly: not clamped; tau = 60/128; b = 2^20 * 60/128 = 491520 internal LSB.
  sc_comp_sample_t o = apply32(c, 0, 0, 85 * 65536);
  EXPECT_EQ(o.flags, 0u);
  EXPECT_EQ(o.acc_mps2[0], -491520 / 4);
  // One Q16.16 LSB above: clamped, same value, flag and counter.
  o = apply32(c, 0, 0, 85 * 65536 + 1);
  EXPECT_EQ(o.flags, SC_FLAG_TEMP_CLAMPED);
  EXPECT_EQ(o.acc_mps2[0], -491520 / 4);
  // Extremes of the Q16.16 input clamp too, never wrap.
  o = apply32(c, 0, 0, INT32_MAX);
  EXPECT_EQ(o.flags, SC_FLAG_TEMP_CLAMPED);
  EXPECT_EQ(o.acc_mps2[0], -491520 / 4);
  o = apply32(c, 0, 0, INT32_MIN);
  EXPECT_EQ(o.flags, SC_FLAG_TEMP_CLAMPED);
  EXPECT_EQ(o.acc_mps2[0], 133120);  // clamped to -40: b = 2^20 * -65/128 = -532480, /4
  o = apply32(c, 0, 0, -40 * 65536);
  EXPECT_EQ(o.flags, 0u);
  EXPECT_EQ(c.temp_clamp_count, 3u);
  EXPECT_EQ(c.sample_count, 5u);
  EXPECT_EQ(c.saturation_count, 0u);
}

TEST(CompEdges, InputSaturatesWithCorrectSignInt32) {
  // w = 256 LSB/count: the int32 count range [-2^23, 2^23 - 1] is exactly the chain's range.
  sc_comp_t c;
  const sc_cal_t cal = identity_cal(256 << 15);
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  sc_comp_sample_t o = apply32(c, (1 << 23) - 1, -(1 << 23), 0);  // the limits: exact
  EXPECT_EQ(o.flags, 0u);
  EXPECT_EQ(o.acc_mps2[0], ((1 << 23) - 1) * 64);
  EXPECT_EQ(o.gyr_rad_s[0], -(1 << 29));
  o = apply32(c, 1 << 23, INT32_MIN, 0);  // beyond: counts clamp, flagged, sign kept
  EXPECT_EQ(o.flags, SC_FLAG_SATURATED);
  EXPECT_EQ(o.acc_mps2[0], ((1 << 23) - 1) * 64);
  EXPECT_EQ(o.gyr_rad_s[0], -(1 << 29));
  o = apply32(c, INT32_MAX, INT32_MAX, 0);
  EXPECT_EQ(o.acc_mps2[2], ((1 << 23) - 1) * 64);
  EXPECT_EQ(o.gyr_rad_s[2], ((1 << 23) - 1) * 64);
  EXPECT_EQ(c.saturation_count, 2u);
}

TEST(CompEdges, Int32LargeWeightClampsTheProduct) {
  // w = 65536 LSB/count (raw INT32_MAX) on the int32 path: w*r leaves the chain for |r| > 2^15.
  sc_comp_t c;
  const sc_cal_t cal = identity_cal(INT32_MAX);
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  // 30000 * (2^31 - 1) / 2^15 = 1966079999.08 -> u = 1966079999 -> /4 rounded = 491520000.
  sc_comp_sample_t o = apply32(c, 30000, -30000, 0);
  EXPECT_EQ(o.flags, 0u);
  EXPECT_EQ(o.acc_mps2[0], 491520000);
  EXPECT_EQ(o.gyr_rad_s[0], -491520000);
  o = apply32(c, 40000, -(1 << 20), 0);  // w*r clamps to +-2^31 internal LSB: u saturates
  EXPECT_EQ(o.flags, SC_FLAG_SATURATED);
  EXPECT_EQ(o.acc_mps2[0], 1 << 29);
  EXPECT_EQ(o.gyr_rad_s[0], -(1 << 29));
}

TEST(CompEdges, Int16FullScaleAtMaxWeightStaysExact) {
  // The largest Q17.15 weight times -32768 is just inside the chain: no saturation.
  sc_comp_t c;
  const sc_cal_t cal = identity_cal(INT32_MAX);
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  const sc_raw16_sample_t in = {{-32768, 32767, 0}, {-32768, 32767, 1}, 25 * 65536};
  sc_comp_sample_t o;
  sc_comp_apply16(&c, &in, &o);
  EXPECT_EQ(o.flags, 0u);
  // -32768 * (2^31 - 1) / 2^15 = -(2^31 - 1) internal LSB -> /4 rounded half up: -2^29.
  EXPECT_EQ(o.acc_mps2[0], -(1 << 29));
  // 32767 * (2^31 - 1) / 2^15 = 2147418111.00003 -> u = 2147418111 -> /4 -> 536854528.
  EXPECT_EQ(o.acc_mps2[1], (1 << 29) - (1 << 14));
}

TEST(CompEdges, BiasSaturatesU) {
  // u_y = w r - c0 with c0 = 1 - 2^30 and w r = 2^31 - 2^16: beyond the chain, u_y = INT32_MAX.
  sc_cal_t cal = identity_cal(INT32_MAX);
  cal.acc.bias[1][0] = 1 - (1 << 30);
  sc_comp_t c;
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  const sc_raw16_sample_t in = {{0, 32767, 0}, {0, 0, 0}, 25 * 65536};
  sc_comp_sample_t o;
  sc_comp_apply16(&c, &in, &o);
  EXPECT_EQ(o.flags, SC_FLAG_SATURATED);
  EXPECT_EQ(o.acc_mps2[1], 1 << 29);  // rshr(INT32_MAX, 2)
  EXPECT_EQ(o.acc_mps2[0], 0);
}

TEST(CompEdges, OutputSaturatesExactlyAtTheFormatLimits) {
  // v_x = u_x + 2.9 u_y (sum |M| = 3.9 < 4), sf_x = 1 + s1' tau = 1.1171875 at T_max (tau =
  // 60/128): with full-scale u the output needs 1.09 * 2^31 LSB and saturates exactly at
  // INT32_MAX/MIN.
  sc_cal_t cal = identity_cal(INT32_MAX);
  cal.acc.m[0][1] = static_cast<std::int32_t>(2.9 * (1 << 29));
  cal.acc.scale_tc[0][0] = 1 << 29;  // s1' = 0.25
  sc_comp_t c;
  ASSERT_EQ(sc_comp_init(&c, &cal, nullptr), SC_OK);
  sc_raw16_sample_t in = {{32767, 32767, 0}, {0, 0, 0}, 85 * 65536};
  sc_comp_sample_t o;
  sc_comp_apply16(&c, &in, &o);
  EXPECT_EQ(o.flags, SC_FLAG_SATURATED);
  EXPECT_EQ(o.acc_mps2[0], INT32_MAX);
  EXPECT_EQ(o.acc_mps2[1], (1 << 29) - (1 << 14));
  in.acc_lsb[0] = in.acc_lsb[1] = -32768;
  sc_comp_apply16(&c, &in, &o);
  EXPECT_EQ(o.flags, SC_FLAG_SATURATED);
  EXPECT_EQ(o.acc_mps2[0], INT32_MIN);
  in.acc_lsb[1] = 0;  // v_x = u_x only: 1.117 * 2^29 output LSB, in range
  sc_comp_apply16(&c, &in, &o);
  EXPECT_EQ(o.flags, 0u);
  EXPECT_EQ(o.acc_mps2[0], -599785472);  // -(2^31 - 1) * 1.1171875 / 4 = -599785471.7
}

TEST(CompEdges, FieldBiasSaturatesAndCountersStopAtMax) {
  sc_comp_t c;
  const sc_cal_t cal = identity_cal(256 << 15);
  const sc_q10_22_t fb[3] = {INT32_MIN, INT32_MAX, 5};
  ASSERT_EQ(sc_comp_init(&c, &cal, fb), SC_OK);
  c.saturation_count = UINT32_MAX - 1u;
  c.sample_count = UINT32_MAX - 1u;
  sc_comp_sample_t o = apply32(c, 0, 1 << 20, 0);  // gyro 2^20*64 = 2^26 output LSB before fb
  EXPECT_EQ(o.flags, SC_FLAG_SATURATED);
  EXPECT_EQ(o.gyr_rad_s[0], INT32_MAX);
  EXPECT_EQ(o.gyr_rad_s[1], (1 << 26) - INT32_MAX);
  EXPECT_EQ(o.gyr_rad_s[2], (1 << 26) - 5);
  o = apply32(c, 0, 1 << 20, 0);
  o = apply32(c, 0, 1 << 20, 0);
  EXPECT_EQ(c.saturation_count, UINT32_MAX);
  EXPECT_EQ(c.sample_count, UINT32_MAX);
  const sc_q10_22_t fb2[3] = {1, 2, 3};
  sc_comp_set_field_bias(&c, fb2);
  o = apply32(c, 0, 1 << 20, 0);
  EXPECT_EQ(o.flags, 0u);
  EXPECT_EQ(o.gyr_rad_s[2], (1 << 26) - 3);
}

TEST(CompEdges, InitRefusesInadmissibleAndInvalidSetsAndKeepsState) {
  sc_comp_t c;
  const sc_cal_t good = identity_cal();
  ASSERT_EQ(sc_comp_init(&c, &good, nullptr), SC_OK);
  (void)apply32(c, 1, 1, 0);
  sc_comp_t before;
  std::memcpy(&before, &c, sizeof c);

  sc_cal_t bad = good;  // (C1) bias sum reaching 2^30
  bad.gyr.bias[2][0] = 1 << 29;
  bad.gyr.bias[2][3] = -(1 << 29);
  EXPECT_EQ(sc_comp_init(&c, &bad, nullptr), SC_ERR_FIELD);
  bad.gyr.bias[2][0] = (1 << 29) - 1;  // 2^30 - 1: admissible
  sc_comp_t scratch;
  EXPECT_EQ(sc_comp_init(&scratch, &bad, nullptr), SC_OK);

  bad = good;                    // (C2) row sum of |M| reaching 4
  bad.acc.m[1][0] = -(1 << 30);  // -2
  bad.acc.m[1][1] = 1 << 30;     // 2
  EXPECT_EQ(sc_comp_init(&c, &bad, nullptr), SC_ERR_FIELD);
  bad.acc.m[1][1] = (1 << 30) - 1;
  EXPECT_EQ(sc_comp_init(&scratch, &bad, nullptr), SC_OK);

  bad = good;  // (C3) |s1'| + |s2'| reaching 1/2
  bad.acc.scale_tc[0][0] = 1 << 29;
  bad.acc.scale_tc[0][1] = -(1 << 29);
  EXPECT_EQ(sc_comp_init(&c, &bad, nullptr), SC_ERR_FIELD);
  bad.acc.scale_tc[0][1] = -(1 << 29) + 1;
  EXPECT_EQ(sc_comp_init(&scratch, &bad, nullptr), SC_OK);

  bad = good;  // (C4) row sum of |G| reaching 2^32 raw; each entry alone may be full scale
  bad.g_sens_rad_s_per_mps2[2][0] = INT32_MIN;
  bad.g_sens_rad_s_per_mps2[2][2] = INT32_MIN;
  EXPECT_EQ(sc_comp_init(&c, &bad, nullptr), SC_ERR_FIELD);
  bad.g_sens_rad_s_per_mps2[2][2] = INT32_MAX;
  EXPECT_EQ(sc_comp_init(&scratch, &bad, nullptr), SC_OK);

  bad = good;  // sc_cal_validate: diagonal of M below 0.25
  bad.gyr.m[0][0] = (1 << 27) - 1;
  EXPECT_EQ(sc_comp_init(&c, &bad, nullptr), SC_ERR_FIELD);
  EXPECT_EQ(sc_comp_init(nullptr, &good, nullptr), SC_ERR_ARG);
  EXPECT_EQ(sc_comp_init(&c, nullptr, nullptr), SC_ERR_ARG);
  EXPECT_EQ(std::memcmp(&before, &c, sizeof c), 0);
}

}  // namespace
