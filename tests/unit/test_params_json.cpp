// Parameter JSON (host/src/io/params_json.cpp): exact round trip, the image round trip bound per
// field, and clear errors for malformed documents.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "io/error.hpp"
#include "io/params_json.hpp"
#include "sc/image.h"

namespace {

sc_params_t sample_params() {
  sc_params_t p;
  sc_params_identity(&p, 16 * 9.80665 / 32768.0, 2000.0 * M_PI / 180.0 / 32768.0);
  sc::set_serial(p, "SN-JSON-1");
  p.cal_id = 1765000123u;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (sc_triad_params_t *t : {&p.acc, &p.gyr})
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 4; ++k) t->bias[i][k] = 0.01 * std::pow(1e-2, k) * u(rng);
      for (int j = 0; j < 3; ++j) t->m[i][j] += 0.01 * u(rng);
      t->scale_tc[i][0] = 1e-4 * u(rng);
      t->scale_tc[i][1] = 1e-6 * u(rng);
    }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.g_sens_rad_s_per_mps2[i][j] = 1e-4 * u(rng);
    p.field_bias_rad_s[i] = 1e-4 * u(rng);
  }
  return p;
}

TEST(ParamsJson, RoundTripIsExact) {
  const sc_params_t p = sample_params();
  const auto text = sc::params_to_json(p).dump();
  const sc_params_t back = sc::params_from_json(nlohmann::json::parse(text));
  EXPECT_EQ(sc::params_to_json(p), sc::params_to_json(back));  // value by value, not padding
  EXPECT_EQ(sc::serial_string(p), sc::serial_string(back));
}

// JSON -> image -> JSON: every field within half an LSB of its format; the field bias is not
// carried by the image (it lives in the device's field-bias record) and comes back as zero.
TEST(ParamsJson, ImageRoundTripWithinHalfLsbPerField) {
  const sc_params_t p = sample_params();
  sc_cal_t cal;
  ASSERT_EQ(sc_cal_from_params(&p, &cal), SC_OK);
  sc_params_t q;
  sc_cal_to_params(&cal, &q);
  const auto half = [](double lsb) { return 0.5 * lsb * (1 + 1e-12); };
  EXPECT_LE(std::fabs(q.t_ref_degc - p.t_ref_degc), half(sc_cal_lsb_temp()));
  const sc_triad_params_t *tp[2] = {&p.acc, &p.gyr}, *tq[2] = {&q.acc, &q.gyr};
  for (int g = 0; g < 2; ++g) {
    EXPECT_LE(std::fabs(tq[g]->lsb_weight - tp[g]->lsb_weight),
              half(sc_cal_lsb_weight(g ? SC_TRIAD_GYR : SC_TRIAD_ACC)));
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 4; ++k)
        EXPECT_LE(std::fabs(tq[g]->bias[i][k] - tp[g]->bias[i][k]),
                  half(sc_cal_lsb_bias(g ? SC_TRIAD_GYR : SC_TRIAD_ACC, k)));
      for (int j = 0; j < 3; ++j)
        EXPECT_LE(std::fabs(tq[g]->m[i][j] - tp[g]->m[i][j]), half(sc_cal_lsb_m()));
      for (int k = 0; k < 2; ++k)
        EXPECT_LE(std::fabs(tq[g]->scale_tc[i][k] - tp[g]->scale_tc[i][k]),
                  half(sc_cal_lsb_scale_tc(k + 1)));
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      EXPECT_LE(std::fabs(q.g_sens_rad_s_per_mps2[i][j] - p.g_sens_rad_s_per_mps2[i][j]),
                half(sc_cal_lsb_g_sens()));
    EXPECT_EQ(q.field_bias_rad_s[i], 0.0);
  }
  EXPECT_EQ(sc::serial_string(q), "SN-JSON-1");
  EXPECT_EQ(q.cal_id, p.cal_id);
}

std::string error_of(const nlohmann::json &j) {
  try {
    (void)sc::params_from_json(j);
  } catch (const sc::Error &e) {
    return e.what();
  }
  return "";
}

TEST(ParamsJson, MalformedDocumentsGiveClearErrors) {
  const nlohmann::json good = sc::params_to_json(sample_params());
  auto j = good;
  j["accelerometer"].erase("m");
  EXPECT_NE(error_of(j).find("missing \"m\""), std::string::npos) << error_of(j);
  j = good;
  j["gyroscope"]["bais_rad_s"] = 1;
  EXPECT_NE(error_of(j).find("unknown key \"bais_rad_s\""), std::string::npos);
  j = good;
  j["accelerometer"]["m"][1][2] = "x";
  EXPECT_NE(error_of(j).find("accelerometer.m[1][2]: expected a number"), std::string::npos);
  j = good;
  j["gyroscope"]["field_bias_rad_s"] = {1, 2};
  EXPECT_NE(error_of(j).find("field_bias_rad_s: expected an array of 3"), std::string::npos);
  j = good;
  j["schema"] = "other/1";
  EXPECT_NE(error_of(j).find("schema"), std::string::npos);
  j = good;
  j["serial"] = "THIS-SERIAL-IS-TOO-LONG";
  EXPECT_NE(error_of(j).find("longer than 16"), std::string::npos);
  j = good;
  j["calibration_id"] = -1;
  EXPECT_NE(error_of(j).find("calibration_id"), std::string::npos);
  EXPECT_EQ(error_of(good), "");
}

// Schema 2 carries K2, G2, the saturation counts and the overload hold, exactly.
TEST(ParamsJson, NewTermsRoundTripExactly) {
  sc_params_t p = sample_params();
  for (int i = 0; i < 3; ++i) {
    p.acc_k2_s2_per_m[i] = (i + 1) * 3.1e-5;
    for (int k = 0; k < SC_GSENS2_TERMS; ++k) p.g_sens2_rad_s_per_mps2sq[i][k] = (k - i) * 1.7e-9;
  }
  p.acc.sat_counts = 32000;
  p.gyr.sat_counts = 524287;
  p.overload_hold_s = 0.25;
  const nlohmann::json j = sc::params_to_json(p);
  EXPECT_EQ(j["schema"], "strapcal-params/2");
  const sc_params_t back = sc::params_from_json(nlohmann::json::parse(j.dump()));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(back.acc_k2_s2_per_m[i], p.acc_k2_s2_per_m[i]);
    for (int k = 0; k < SC_GSENS2_TERMS; ++k)
      EXPECT_EQ(back.g_sens2_rad_s_per_mps2sq[i][k], p.g_sens2_rad_s_per_mps2sq[i][k]);
  }
  EXPECT_EQ(back.acc.sat_counts, 32000);
  EXPECT_EQ(back.gyr.sat_counts, 524287);
  EXPECT_EQ(back.overload_hold_s, 0.25);
}

// A file of schema 1 (written before these terms) means the old model: the new terms zero and
// no saturation detection; schema 1 does not accept the new keys; schema 2 requires them.
TEST(ParamsJson, SchemaOneIsReadAsTheOldModel) {
  nlohmann::json j = sc::params_to_json(sample_params());
  j["schema"] = "strapcal-params/1";
  j["accelerometer"].erase("sat_counts");
  j["accelerometer"].erase("k2_s2_per_m");
  j["gyroscope"].erase("sat_counts");
  j["gyroscope"].erase("g_sens2_rad_s_per_mps2sq");
  j.erase("overload");
  const sc_params_t q = sc::params_from_json(j);
  EXPECT_EQ(q.acc.sat_counts, 0);
  EXPECT_EQ(q.gyr.sat_counts, 0);
  EXPECT_EQ(q.overload_hold_s, 0.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(q.acc_k2_s2_per_m[i], 0.0);
    for (int k = 0; k < SC_GSENS2_TERMS; ++k) EXPECT_EQ(q.g_sens2_rad_s_per_mps2sq[i][k], 0.0);
  }
  auto k = j;
  k["accelerometer"]["k2_s2_per_m"] = {0, 0, 0};
  EXPECT_NE(error_of(k).find("unknown key \"k2_s2_per_m\""), std::string::npos) << error_of(k);

  const nlohmann::json good = sc::params_to_json(sample_params());
  auto m = good;
  m["gyroscope"].erase("g_sens2_rad_s_per_mps2sq");
  EXPECT_NE(error_of(m).find("missing \"g_sens2_rad_s_per_mps2sq\""), std::string::npos);
  m = good;
  m["gyroscope"]["g_sens2_rad_s_per_mps2sq"][2] = {1, 2, 3};
  EXPECT_NE(error_of(m).find("g_sens2_rad_s_per_mps2sq[2]: expected an array of 6"),
            std::string::npos)
      << error_of(m);
  m = good;
  m["accelerometer"]["sat_counts"] = -5;
  EXPECT_NE(error_of(m).find("accelerometer.sat_counts"), std::string::npos);
  m = good;
  m["overload"]["hold_s"] = 1e9;
  EXPECT_NE(error_of(m).find("overload.hold_s"), std::string::npos);
  m = good;
  m.erase("overload");
  EXPECT_NE(error_of(m).find("missing \"overload\""), std::string::npos);
}

// Issue 27 item 2: 100,000 nested brackets (200 kB) overflowed the stack of the reader
// (exit 139); now a clear error before parsing. Brackets inside strings do not count.
TEST(ParamsJson, DeepNestingIsRefusedBeforeParsing) {
  std::string deep = sc::params_to_json(sample_params()).dump();
  deep.pop_back();  // a valid parameter set whose provenance is 100,000 arrays deep
  deep += ", \"provenance\": " + std::string(100000, '[') + std::string(100000, ']') + "}";
  try {
    (void)sc::parse_params_text(deep, "deep.json");
    FAIL() << "accepted";
  } catch (const sc::Error &e) {
    EXPECT_EQ(e.code(), sc::ErrorCode::BadInput);
    EXPECT_NE(std::string(e.what()).find("deep.json: JSON nested deeper than 64 levels"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(sc::check_json_depth("{\"a\": \"" + std::string(1000, '[') + "\"}", "s.json"));
  EXPECT_NO_THROW(sc::check_json_depth(std::string(64, '[') + std::string(64, ']'), "ok.json"));
}

}  // namespace
