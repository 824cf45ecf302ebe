// Parameter image (common/src/image.c): round trips, every rejection code, every truncation,
// every single-bit flip (for version 2, which encode writes, and version 1, which decode still
// reads as the old model), and the quantisation bound of every field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "sc/crc32c.h"
#include "sc/image.h"
#include "sc/le.h"

namespace {

// A valid parameter set with every field non-zero, drawn from a seed.
sc_params_t random_params(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  sc_params_t p;
  sc_params_identity(&p, 16 * 9.80665 / 32768.0, 2000.0 * M_PI / 180.0 / 32768.0);
  std::strncpy(p.serial, "UNIT-42", SC_SERIAL_LEN);
  p.cal_id = 1765000000u + static_cast<std::uint32_t>(seed);
  p.t_ref_degc = 25.0 + 5 * u(rng);
  p.t_min_degc = -40.0;
  p.t_max_degc = 85.0;
  for (sc_triad_params_t *t : {&p.acc, &p.gyr}) {
    const double fs = (t == &p.acc) ? 0.5 : 0.05;  // bias magnitude scale in unit
    for (int i = 0; i < 3; ++i) {
      t->bias[i][0] = fs * u(rng);
      t->bias[i][1] = 1e-3 * fs * u(rng);
      t->bias[i][2] = 1e-5 * fs * u(rng);
      t->bias[i][3] = 1e-7 * fs * u(rng);
      for (int j = 0; j < 3; ++j) t->m[i][j] = (i == j ? 1.0 : 0.0) + 0.01 * u(rng);
      t->scale_tc[i][0] = 2e-4 * u(rng);
      t->scale_tc[i][1] = 2e-6 * u(rng);
    }
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p.g_sens_rad_s_per_mps2[i][j] = 3e-4 * u(rng);
  // Version 2 terms: K2 up to 0.5 mg/g^2, G2 up to 1e-6 (rad/s)/(m/s^2)^2, detection near the
  // int16 full scale, a hold of 20..200 ms.
  for (int i = 0; i < 3; ++i) {
    p.acc_k2_s2_per_m[i] = 5e-5 * u(rng);
    for (int k = 0; k < SC_GSENS2_TERMS; ++k) p.g_sens2_rad_s_per_mps2sq[i][k] = 1e-6 * u(rng);
  }
  p.acc.sat_counts = 32000 + static_cast<std::int32_t>(700 * u(rng));
  p.gyr.sat_counts = 32767;
  p.overload_hold_s = 0.11 + 0.09 * u(rng);
  return p;
}

// The version 1 image of a set (docs/image.md): bytes 0..299 of version 2 under the version 1
// header, with its own CRC.
std::vector<std::uint8_t> to_v1(const std::vector<std::uint8_t> &v2) {
  std::vector<std::uint8_t> v1(v2.begin(), v2.begin() + 300);
  sc_le_put16(v1.data() + 4, 1);
  sc_le_put16(v1.data() + 6, SC_IMAGE_V1_SIZE);
  v1.resize(SC_IMAGE_V1_SIZE);
  sc_le_put32(v1.data() + 300, sc_crc32c(v1.data(), 300));
  return v1;
}

// What a version 1 image means: the set without the version 2 terms.
sc_cal_t without_v2_terms(sc_cal_t c) {
  std::memset(c.acc_k2_s2_per_m, 0, sizeof c.acc_k2_s2_per_m);
  std::memset(c.g_sens2_rad_s_per_mps2sq, 0, sizeof c.g_sens2_rad_s_per_mps2sq);
  c.acc.sat_counts = 0;
  c.gyr.sat_counts = 0;
  c.overload_hold_ms = 0;
  return c;
}

std::vector<std::uint8_t> encode(const sc_cal_t &cal) {
  std::vector<std::uint8_t> img(SC_IMAGE_SIZE);
  std::size_t len = 0;
  EXPECT_EQ(sc_image_encode(&cal, img.data(), img.size(), &len), SC_OK);
  EXPECT_EQ(len, SC_IMAGE_SIZE);
  return img;
}

sc_cal_t valid_cal(std::uint64_t seed = 1) {
  const sc_params_t p = random_params(seed);
  sc_cal_t cal;
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_OK);
  return cal;
}

void refresh_crc(std::vector<std::uint8_t> &img) {
  const std::size_t off = img.size() - 4;
  sc_le_put32(img.data() + off, sc_crc32c(img.data(), off));
}

TEST(Image, RoundTripIsExact) {
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const sc_cal_t cal = valid_cal(seed);
    const auto img = encode(cal);
    sc_cal_t back;
    ASSERT_EQ(sc_image_decode(img.data(), img.size(), &back), SC_OK);
    EXPECT_EQ(std::memcmp(&back, &cal, sizeof cal), 0) << "seed " << seed;
    EXPECT_EQ(encode(back), img);
  }
}

TEST(Image, WritesVersion2) {
  const auto img = encode(valid_cal());
  EXPECT_EQ(img.size(), 400u);
  EXPECT_EQ(sc_le_get16(img.data() + 4), 2u);
  EXPECT_EQ(sc_le_get16(img.data() + 6), 400u);
  EXPECT_EQ(sc_image_version(img.data(), img.size()), 2u);
  // Not an image: no version.
  auto bad = img;
  bad[1] ^= 0x01;
  EXPECT_EQ(sc_image_version(bad.data(), bad.size()), 0u);
  EXPECT_EQ(sc_image_version(img.data(), 7), 0u);
  EXPECT_EQ(sc_image_version(nullptr, 400), 0u);
}

TEST(Image, Version1DecodesAsTheOldModel) {
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const sc_cal_t cal = valid_cal(seed);
    const auto v1 = to_v1(encode(cal));
    EXPECT_EQ(sc_image_version(v1.data(), v1.size()), 1u);
    sc_cal_t back;
    ASSERT_EQ(sc_image_decode(v1.data(), v1.size(), &back), SC_OK) << "seed " << seed;
    const sc_cal_t want = without_v2_terms(cal);
    EXPECT_EQ(std::memcmp(&back, &want, sizeof want), 0) << "seed " << seed;
    // Encoding it again gives version 2 with the same old terms and the new ones off.
    const auto again = encode(back);
    EXPECT_TRUE(std::equal(again.begin() + 8, again.begin() + 300, v1.begin() + 8));
  }
}

TEST(Image, RejectsWrongMagic) {
  auto img = encode(valid_cal());
  img[0] ^= 0x01;
  sc_cal_t out;
  EXPECT_EQ(sc_image_decode(img.data(), img.size(), &out), SC_ERR_MAGIC);
}

TEST(Image, RejectsUnsupportedVersion) {
  for (std::uint16_t v : {0, 3, 0x0102, 0xFFFF}) {
    auto img = encode(valid_cal());
    sc_le_put16(img.data() + 4, v);
    refresh_crc(img);
    sc_cal_t out;
    EXPECT_EQ(sc_image_decode(img.data(), img.size(), &out), SC_ERR_VERSION) << v;
  }
}

// Each version has its own size: the other version's length is wrong, in the header or the
// buffer.
TEST(Image, RejectsTheOtherVersionsLength) {
  sc_cal_t out;
  auto v2 = encode(valid_cal());
  sc_le_put16(v2.data() + 4, 1);  // a version 1 header over 400 bytes
  refresh_crc(v2);
  EXPECT_EQ(sc_image_decode(v2.data(), v2.size(), &out), SC_ERR_LENGTH);
  auto v1 = to_v1(encode(valid_cal()));
  sc_le_put16(v1.data() + 4, 2);  // a version 2 header over 304 bytes
  refresh_crc(v1);
  EXPECT_EQ(sc_image_decode(v1.data(), v1.size(), &out), SC_ERR_LENGTH);
  auto v1b = to_v1(encode(valid_cal()));
  sc_le_put16(v1b.data() + 6, SC_IMAGE_V2_SIZE);  // version 1 claiming 400 bytes
  refresh_crc(v1b);
  EXPECT_EQ(sc_image_decode(v1b.data(), v1b.size(), &out), SC_ERR_LENGTH);
}

TEST(Image, RejectsWrongEncodedLength) {
  auto img = encode(valid_cal());
  sc_le_put16(img.data() + 6, SC_IMAGE_SIZE - 4);
  refresh_crc(img);
  sc_cal_t out;
  EXPECT_EQ(sc_image_decode(img.data(), img.size(), &out), SC_ERR_LENGTH);
  // A longer buffer than the encoded length is also wrong (trailing bytes are not ignored).
  auto longer = encode(valid_cal());
  longer.push_back(0);
  EXPECT_EQ(sc_image_decode(longer.data(), longer.size(), &out), SC_ERR_LENGTH);
}

TEST(Image, RejectsBadCrc) {
  auto img = encode(valid_cal());
  img[397] ^= 0x80;
  sc_cal_t out;
  EXPECT_EQ(sc_image_decode(img.data(), img.size(), &out), SC_ERR_CRC);
  auto v1 = to_v1(encode(valid_cal()));
  v1[301] ^= 0x80;
  EXPECT_EQ(sc_image_decode(v1.data(), v1.size(), &out), SC_ERR_CRC);
}

// Each semantic rule of sc_cal_validate, with a correct CRC so only the field check can fire.
TEST(Image, RejectsOutOfRangeFields) {
  struct Case {
    const char *what;
    void (*mutate)(sc_cal_t &);
  };
  const Case cases[] = {
      {"T_min >= T_max", [](sc_cal_t &c) { c.t_min_degc = c.t_max_degc; }},
      {"T_ref below T_min", [](sc_cal_t &c) { c.t_ref_degc = c.t_min_degc - 1; }},
      {"T_ref above T_max", [](sc_cal_t &c) { c.t_ref_degc = c.t_max_degc + 1; }},
      {"span above T_ref >= 128 degC",
       [](sc_cal_t &c) { c.t_max_degc = c.t_ref_degc + (128 << 16); }},
      {"span below T_ref >= 128 degC",
       [](sc_cal_t &c) { c.t_min_degc = c.t_ref_degc - (128 << 16); }},
      {"acc weight zero", [](sc_cal_t &c) { c.acc.lsb_weight = 0; }},
      {"gyro weight negative", [](sc_cal_t &c) { c.gyr.lsb_weight = -5; }},
      {"acc scale below 0.25", [](sc_cal_t &c) { c.acc.m[1][1] = (1 << 27) - 1; }},
      {"gyro scale negative", [](sc_cal_t &c) { c.gyr.m[2][2] = -(1 << 29); }},
      {"serial control char", [](sc_cal_t &c) { c.serial[2] = '\n'; }},
      {"serial text after NUL", [](sc_cal_t &c) { c.serial[10] = 'X'; }},
      {"acc sat_counts negative", [](sc_cal_t &c) { c.acc.sat_counts = -1; }},
      {"gyro sat_counts negative", [](sc_cal_t &c) { c.gyr.sat_counts = INT32_MIN; }},
      {"overload hold beyond 60 s", [](sc_cal_t &c) { c.overload_hold_ms = 60001u; }},
      {"K2 INT32_MIN (its negation would not fit)",
       [](sc_cal_t &c) { c.acc_k2_s2_per_m[1] = INT32_MIN; }},
      {"G2 row sum with G beyond the accumulator",
       [](sc_cal_t &c) {
         c.g_sens_rad_s_per_mps2[2][0] = 0x7FFFFFFF;  // sum |G| alone just below 2^32
         c.g_sens_rad_s_per_mps2[2][1] = 0x7FFFFFFF;
         c.g_sens_rad_s_per_mps2[2][2] = 0;
         c.g_sens2_rad_s_per_mps2sq[2][5] = 1;  // counted twice: 2^32 reached
       }},
  };
  for (const Case &k : cases) {
    sc_cal_t cal = valid_cal();
    auto img = encode(cal);
    k.mutate(cal);
    EXPECT_EQ(sc_cal_validate(&cal), SC_ERR_FIELD) << k.what;
    std::size_t len = 0;
    std::vector<std::uint8_t> out(SC_IMAGE_SIZE);
    EXPECT_EQ(sc_image_encode(&cal, out.data(), out.size(), &len), SC_ERR_FIELD) << k.what;
    // Craft the bad image by hand: overwrite the bytes of the fields the cases touch at their
    // documented offsets (docs/image.md), then fix the CRC so only the field check can fire.
    std::vector<std::uint8_t> bad = img;
    const auto put = [&](std::size_t off, std::int32_t v) {
      sc_le_put32(bad.data() + off, sc_i32_to_u32(v));
    };
    put(28, cal.t_ref_degc);
    put(32, cal.t_min_degc);
    put(36, cal.t_max_degc);
    put(40, cal.acc.lsb_weight);
    put(152, cal.gyr.lsb_weight);
    for (int i = 0; i < 3; ++i) {
      put(40 + 52 + (i * 3 + i) * 4, cal.acc.m[i][i]);
      put(152 + 52 + (i * 3 + i) * 4, cal.gyr.m[i][i]);
    }
    for (int i = 0; i < SC_SERIAL_LEN; ++i) bad[8 + i] = static_cast<std::uint8_t>(cal.serial[i]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) put(264 + (i * 3 + j) * 4, cal.g_sens_rad_s_per_mps2[i][j]);
    for (int i = 0; i < 3; ++i) put(300 + i * 4, cal.acc_k2_s2_per_m[i]);
    for (int i = 0; i < 3; ++i)
      for (int t = 0; t < 6; ++t) put(312 + (i * 6 + t) * 4, cal.g_sens2_rad_s_per_mps2sq[i][t]);
    put(384, cal.acc.sat_counts);
    put(388, cal.gyr.sat_counts);
    sc_le_put32(bad.data() + 392, cal.overload_hold_ms);
    refresh_crc(bad);
    sc_cal_t dec;
    std::memset(&dec, 0x5A, sizeof dec);
    const sc_cal_t before = dec;
    EXPECT_EQ(sc_image_decode(bad.data(), bad.size(), &dec), SC_ERR_FIELD) << k.what;
    EXPECT_EQ(std::memcmp(&dec, &before, sizeof dec), 0) << "output touched on error: " << k.what;
  }
}

TEST(Image, EveryTruncationIsRejected) {
  for (const auto &img : {encode(valid_cal()), to_v1(encode(valid_cal()))})
    for (std::size_t n = 0; n < img.size(); ++n) {
      // A heap copy of exactly n bytes, so ASan reports any read beyond it.
      std::vector<std::uint8_t> cut(img.begin(), img.begin() + static_cast<std::ptrdiff_t>(n));
      sc_cal_t out;
      const sc_status_t st = sc_image_decode(cut.empty() ? nullptr : cut.data(), n, &out);
      if (n == 0)
        EXPECT_EQ(st, SC_ERR_ARG);  // a null buffer
      else
        EXPECT_EQ(st, SC_ERR_LENGTH) << "length " << n;
    }
}

TEST(Image, EverySingleBitFlipIsDetected) {
  for (const auto &img : {encode(valid_cal()), to_v1(encode(valid_cal()))}) {
    std::size_t detected = 0;
    for (std::size_t byte = 0; byte < img.size(); ++byte) {
      for (int bit = 0; bit < 8; ++bit) {
        auto bad = img;
        bad[byte] ^= static_cast<std::uint8_t>(1u << bit);
        sc_cal_t out;
        const sc_status_t st = sc_image_decode(bad.data(), bad.size(), &out);
        EXPECT_NE(st, SC_OK) << "byte " << byte << " bit " << bit;
        detected += st != SC_OK;
      }
    }
    EXPECT_EQ(detected, img.size() * 8);
  }
}

TEST(Image, EncodeNeedsRoom) {
  const sc_cal_t cal = valid_cal();
  std::uint8_t buf[SC_IMAGE_SIZE - 1];
  std::size_t len = 0;
  EXPECT_EQ(sc_image_encode(&cal, buf, sizeof buf, &len), SC_ERR_BUF);
}

TEST(Fixed, ConversionChecksRange) {
  std::int32_t q = 7;
  EXPECT_EQ(sc_fix_from_double(NAN, 20, &q), SC_ERR_NOT_FINITE);
  EXPECT_EQ(sc_fix_from_double(INFINITY, 20, &q), SC_ERR_NOT_FINITE);
  EXPECT_EQ(sc_fix_from_double(-INFINITY, 20, &q), SC_ERR_NOT_FINITE);
  EXPECT_EQ(q, 7);
  EXPECT_EQ(sc_fix_from_double(2048.0, 20, &q), SC_ERR_RANGE);  // Q12.20 holds < 2048
  EXPECT_EQ(sc_fix_from_double(-2048.0 - 1e-6, 20, &q), SC_ERR_RANGE);
  EXPECT_EQ(q, 7);
  EXPECT_EQ(sc_fix_from_double(-2048.0, 20, &q), SC_OK);
  EXPECT_EQ(q, INT32_MIN);
  EXPECT_EQ(sc_fix_from_double(2048.0 - std::ldexp(1.0, -20), 20, &q), SC_OK);
  EXPECT_EQ(q, INT32_MAX);
  EXPECT_EQ(sc_fix_from_double(1.5 * std::ldexp(1.0, -20), 20, &q), SC_OK);
  EXPECT_EQ(q, 2);  // ties away from zero
  EXPECT_EQ(sc_fix_from_double(-1.5 * std::ldexp(1.0, -20), 20, &q), SC_OK);
  EXPECT_EQ(q, -2);
}

TEST(Quantise, FormatsOfTheVersion2Terms) {
  EXPECT_EQ(sc_cal_lsb_k2(), std::ldexp(1.0, -41));
  EXPECT_EQ(sc_cal_lsb_g_sens2(), std::ldexp(1.0, -47));
  sc_params_t p = random_params(7);
  p.acc.sat_counts = 12345;
  p.gyr.sat_counts = 0;
  p.overload_hold_s = 0.0994;  // 99.4 ms rounds to 99
  sc_cal_t cal;
  ASSERT_EQ(sc_cal_from_params(&p, &cal), SC_OK);
  EXPECT_EQ(cal.acc.sat_counts, 12345);
  EXPECT_EQ(cal.gyr.sat_counts, 0);
  EXPECT_EQ(cal.overload_hold_ms, 99u);
  sc_params_t back;
  sc_cal_to_params(&cal, &back);
  EXPECT_EQ(back.acc.sat_counts, 12345);
  EXPECT_DOUBLE_EQ(back.overload_hold_s, 0.099);
}

TEST(Quantise, OutOfRangeOrNonFiniteLeavesOutputUntouched) {
  sc_params_t p = random_params(3);
  sc_cal_t cal;
  std::memset(&cal, 0x33, sizeof cal);
  const sc_cal_t before = cal;
  p.acc.m[0][0] = 4.5;  // beyond Q3.29
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_RANGE);
  p = random_params(3);
  p.gyr.bias[1][2] = NAN;
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_NOT_FINITE);
  p = random_params(3);
  p.g_sens_rad_s_per_mps2[0][1] = 0.02;  // beyond Qm5.37 (+-0.0156)
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_RANGE);
  p = random_params(3);
  p.acc_k2_s2_per_m[2] = 1e-3;  // beyond Qm9.41 (+-9.77e-4 s^2/m)
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_RANGE);
  p = random_params(3);
  p.g_sens2_rad_s_per_mps2sq[1][4] = 2e-5;  // beyond Qm16.47 (+-1.53e-5)
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_RANGE);
  p = random_params(3);
  p.acc.sat_counts = -3;
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_RANGE);
  p = random_params(3);
  p.overload_hold_s = 60.0006;  // 60001 ms
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_RANGE);
  p = random_params(3);
  p.overload_hold_s = -0.001;
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_RANGE);
  p = random_params(3);
  p.overload_hold_s = NAN;
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_NOT_FINITE);
  p = random_params(3);
  p.t_min_degc = 90.0;  // fits the format, fails validation
  EXPECT_EQ(sc_cal_from_params(&p, &cal), SC_ERR_FIELD);
  EXPECT_EQ(std::memcmp(&cal, &before, sizeof cal), 0);
}

// For every field, the round-trip error params -> cal -> params is at most half an LSB of the
// field's format, and values drawn across LSB cells reach that bound (so the LSB is the one the
// documentation states, not a finer or coarser one).
TEST(Quantise, WorstCaseErrorIsHalfAnLsbPerField) {
  struct Field {
    const char *name;
    double *(*at)(sc_params_t &);
    double lsb;
    double centre;
  };
  const Field fields[] = {
      {"t_ref", [](sc_params_t &p) { return &p.t_ref_degc; }, sc_cal_lsb_temp(), 25.0},
      {"acc.lsb_weight", [](sc_params_t &p) { return &p.acc.lsb_weight; },
       sc_cal_lsb_weight(SC_TRIAD_ACC), 4.8e-3},
      {"gyr.lsb_weight", [](sc_params_t &p) { return &p.gyr.lsb_weight; },
       sc_cal_lsb_weight(SC_TRIAD_GYR), 1.0e-3},
      {"acc.c0", [](sc_params_t &p) { return &p.acc.bias[0][0]; }, sc_cal_lsb_bias(SC_TRIAD_ACC, 0),
       0.3},
      {"acc.c1", [](sc_params_t &p) { return &p.acc.bias[1][1]; }, sc_cal_lsb_bias(SC_TRIAD_ACC, 1),
       1e-3},
      {"acc.c2", [](sc_params_t &p) { return &p.acc.bias[2][2]; }, sc_cal_lsb_bias(SC_TRIAD_ACC, 2),
       1e-5},
      {"acc.c3", [](sc_params_t &p) { return &p.acc.bias[0][3]; }, sc_cal_lsb_bias(SC_TRIAD_ACC, 3),
       1e-7},
      {"gyr.c0", [](sc_params_t &p) { return &p.gyr.bias[0][0]; }, sc_cal_lsb_bias(SC_TRIAD_GYR, 0),
       0.02},
      {"gyr.c1", [](sc_params_t &p) { return &p.gyr.bias[1][1]; }, sc_cal_lsb_bias(SC_TRIAD_GYR, 1),
       1e-4},
      {"gyr.c2", [](sc_params_t &p) { return &p.gyr.bias[2][2]; }, sc_cal_lsb_bias(SC_TRIAD_GYR, 2),
       1e-6},
      {"gyr.c3", [](sc_params_t &p) { return &p.gyr.bias[1][3]; }, sc_cal_lsb_bias(SC_TRIAD_GYR, 3),
       1e-8},
      {"acc.m", [](sc_params_t &p) { return &p.acc.m[1][0]; }, sc_cal_lsb_m(), 0.003},
      {"gyr.m", [](sc_params_t &p) { return &p.gyr.m[2][2]; }, sc_cal_lsb_m(), 1.01},
      {"acc.s1", [](sc_params_t &p) { return &p.acc.scale_tc[0][0]; }, sc_cal_lsb_scale_tc(1),
       1e-4},
      {"gyr.s2", [](sc_params_t &p) { return &p.gyr.scale_tc[2][1]; }, sc_cal_lsb_scale_tc(2),
       1e-6},
      {"g_sens", [](sc_params_t &p) { return &p.g_sens_rad_s_per_mps2[1][2]; }, sc_cal_lsb_g_sens(),
       2e-4},
      {"k2", [](sc_params_t &p) { return &p.acc_k2_s2_per_m[1]; }, sc_cal_lsb_k2(), 3e-5},
      {"g_sens2", [](sc_params_t &p) { return &p.g_sens2_rad_s_per_mps2sq[2][4]; },
       sc_cal_lsb_g_sens2(), 4e-7},
      {"overload_hold_s", [](sc_params_t &p) { return &p.overload_hold_s; }, 1e-3, 0.1},
  };
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> frac(0.0, 1.0);
  for (const Field &f : fields) {
    double worst = 0.0;
    for (int n = 0; n < 2000; ++n) {
      sc_params_t p = random_params(5);
      // A value at a random position inside an LSB cell near the field's typical value.
      const double v = (std::floor(f.centre / f.lsb) + frac(rng)) * f.lsb;
      *f.at(p) = v;
      sc_cal_t cal;
      ASSERT_EQ(sc_cal_from_params(&p, &cal), SC_OK) << f.name;
      sc_params_t back;
      sc_cal_to_params(&cal, &back);
      const double err = std::fabs(*f.at(back) - v);
      EXPECT_LE(err, 0.5 * f.lsb * (1 + 1e-9)) << f.name;
      worst = std::max(worst, err);
    }
    EXPECT_GT(worst, 0.49 * f.lsb) << f.name << ": bound not reached, LSB wrong?";
  }
}

}  // namespace
