// The fit methods' shared set-up (fit/context.hpp): gravity and its source, the latitude, T_ref
// and the calibrated range, the given count weights, for the scalar, six-face and rate-table
// methods alike, and the one place where they differ on purpose (the rate table's log).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "expect_error_code.hpp"
#include "fit/context.hpp"
#include "fit/fit.hpp"
#include "io/error.hpp"

namespace {

using sc::fit::FitContext;
using sc::fit::FitMethod;
using sc::fit::FitOptions;
using sc::fit::GravitySource;
using sc::fit::resolve_context;

constexpr FitMethod kMethods[] = {FitMethod::Scalar, FitMethod::Faces, FitMethod::RateTable};

// Four samples with temperatures t0..t3 (counts; the latitude of the table log as given).
sc::Session session(double t0, double t1, double t2, double t3, double log_lat_deg = NAN) {
  sc::Session s;
  s.source = "s.csv";
  for (double t : {t0, t1, t2, t3}) {
    sc::Sample x;
    x.temp_degc = t;
    s.samples.push_back(x);
  }
  s.table_geom.lat_deg = log_lat_deg;
  return s;
}

bool has_warning(const FitContext &c, const std::string &words) {
  for (const auto &w : c.warnings)
    if (w.find(words) != std::string::npos) return true;
  return false;
}

TEST(FitContext, GravityGivenThenLatitudeThenStandard) {
  const sc::Session s = session(20, 21, 22, 23);
  for (FitMethod m : kMethods) {
    FitOptions o;
    o.g_mps2 = 9.81;
    o.has_lat = true;
    o.lat_deg = 45;
    FitContext c = resolve_context(s, o, m);
    EXPECT_EQ(c.g_mps2, 9.81);
    EXPECT_EQ(c.g_source, GravitySource::Given);
    EXPECT_TRUE(c.has_lat);
    EXPECT_TRUE(c.warnings.empty());
    o.g_mps2 = 0;
    o.alt_m = 300;
    c = resolve_context(s, o, m);
    EXPECT_EQ(c.g_source, GravitySource::NormalAtLatitude);
    EXPECT_EQ(c.g_mps2, sc::fit::normal_gravity_mps2(45, 300));
    EXPECT_TRUE(c.warnings.empty());
    o.has_lat = false;
    c = resolve_context(s, o, m);
    EXPECT_EQ(c.g_source, GravitySource::Standard);
    EXPECT_EQ(c.g_mps2, sc::kStandardGravity_mps2);
    EXPECT_FALSE(c.has_lat);
    EXPECT_TRUE(has_warning(c, "standard gravity 9.80665 m/s^2 assumed"));
    // The scalar and six-face methods say what the unknown latitude costs them; the rate table
    // says it with the log's geometry (stage_gyr_table.cpp).
    EXPECT_EQ(has_warning(c, "latitude not given (--lat)"), m != FitMethod::RateTable);
  }
}

// Only the rate table reads the log's latitude (a table station states where it stands), for
// gravity and the Earth rate; --lat wins over it.
TEST(FitContext, TableLogLatitudeOnlyForTheRateTable) {
  const sc::Session s = session(25, 25, 25, 25, 30.0);
  FitOptions o;
  FitContext c = resolve_context(s, o, FitMethod::RateTable);
  EXPECT_EQ(c.g_source, GravitySource::TableLogLatitude);
  EXPECT_EQ(c.g_mps2, sc::fit::normal_gravity_mps2(30, 0));
  EXPECT_TRUE(c.has_lat);
  EXPECT_EQ(c.lat_deg, 30.0);
  EXPECT_TRUE(c.warnings.empty());
  for (FitMethod m : {FitMethod::Scalar, FitMethod::Faces}) {
    c = resolve_context(s, o, m);
    EXPECT_EQ(c.g_source, GravitySource::Standard);
    EXPECT_FALSE(c.has_lat);
  }
  o.has_lat = true;
  o.lat_deg = 50;
  c = resolve_context(s, o, FitMethod::RateTable);
  EXPECT_EQ(c.g_source, GravitySource::NormalAtLatitude);
  EXPECT_EQ(c.lat_deg, 50.0);
}

TEST(FitContext, ReferenceTemperatureAndRange) {
  for (FitMethod m : kMethods) {
    // Midpoint 22.525 rounded to 0.1 degC; the range to 0.01 degC outwards.
    FitContext c = resolve_context(session(20.004, 22, 23, 25.046), FitOptions{}, m);
    EXPECT_DOUBLE_EQ(c.session_t_min_degc, 20.004);
    EXPECT_DOUBLE_EQ(c.session_t_max_degc, 25.046);
    EXPECT_DOUBLE_EQ(c.t_ref_degc, 22.5);
    EXPECT_DOUBLE_EQ(c.t_min_degc, 20.0);
    EXPECT_DOUBLE_EQ(c.t_max_degc, 25.05);
    // A narrow session: 1 degC about its midpoint (25.25 degC; T_ref rounds half away).
    c = resolve_context(session(25.125, 25.2, 25.3, 25.375), FitOptions{}, m);
    EXPECT_DOUBLE_EQ(c.t_ref_degc, 25.3);
    EXPECT_DOUBLE_EQ(c.t_min_degc, 24.75);
    EXPECT_DOUBLE_EQ(c.t_max_degc, 25.75);
    // A given T_ref up to 0.5 degC outside the session widens the range to it.
    FitOptions o;
    o.t_ref_degc = 25.85;
    c = resolve_context(session(25.125, 25.2, 25.3, 25.375), o, m);
    EXPECT_DOUBLE_EQ(c.t_ref_degc, 25.85);
    EXPECT_DOUBLE_EQ(c.t_max_degc, 25.85);
    // No temperature column: 25 degC, and any given T_ref taken.
    sc::Session n = session(0, 0, 0, 0);
    n.has_temp = false;
    o.t_ref_degc = 40;
    c = resolve_context(n, o, m);
    EXPECT_EQ(c.session_t_min_degc, 25.0);
    EXPECT_EQ(c.t_ref_degc, 40.0);
    EXPECT_DOUBLE_EQ(c.t_min_degc, 24.5);
    EXPECT_DOUBLE_EQ(c.t_max_degc, 40.0);
  }
}

// Every method refuses a T_ref more than 0.5 degC outside the session (the rate table used to
// take it) and a temperature that is not finite, with the same one line.
TEST(FitContext, RefusalsAlike) {
  for (FitMethod m : kMethods) {
    FitOptions o;
    o.t_ref_degc = 26.0;
    EXPECT_ERROR_CODE(resolve_context(session(25.2, 25.2, 25.4, 25.4), o, m),
                      sc::ErrorCode::BadInput);
    try {
      resolve_context(session(25.2, 25.2, 25.4, 25.4), o, m);
    } catch (const sc::Error &e) {
      EXPECT_STREQ(e.what(),
                   "s.csv: reference temperature 26.00 degC is outside the session's range "
                   "25.20..25.40 degC");
    }
    EXPECT_ERROR_CODE(resolve_context(session(25, INFINITY, 25, 25), FitOptions{}, m),
                      sc::ErrorCode::BadInput);
  }
}

// The count weights the options or the units fix; 0 where the method estimates them.
TEST(FitContext, CountWeights) {
  sc::Session s = session(25, 25, 25, 25);
  FitOptions o;
  for (FitMethod m : kMethods) {
    FitContext c = resolve_context(s, o, m);
    EXPECT_EQ(c.acc_weight_mps2, 0.0);
    EXPECT_EQ(c.gyr_weight_rad_s, 0.0);
  }
  o.acc_lsb_mps2 = 1e-3;
  o.gyr_lsb_rad_s = 2e-4;
  FitContext c = resolve_context(s, o, FitMethod::Faces);
  EXPECT_EQ(c.acc_weight_mps2, 1e-3);
  EXPECT_EQ(c.gyr_weight_rad_s, 2e-4);
  s.acc_unit = sc::AccUnit::G;
  s.gyr_unit = sc::GyrUnit::Dps;
  c = resolve_context(s, o, FitMethod::Scalar);  // the unit wins over an option for counts
  EXPECT_DOUBLE_EQ(c.acc_weight_mps2, sc::kStandardGravity_mps2);
  EXPECT_DOUBLE_EQ(c.gyr_weight_rad_s, sc::kPi / 180.0);
}

}  // namespace
