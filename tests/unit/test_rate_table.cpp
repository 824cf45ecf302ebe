// Rate-table sessions (sim/plans_table.hpp, io/session_table.hpp, fit/table.hpp): the log's
// CSV columns and their refusals, the simulator's table kinematics, the fit from known rates
// (gyro scale and misalignment against truth, with honest sigmas over seeds), and the side by
// side with hand turns on the same simulated unit (same truth seed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "expect_error_code.hpp"
#include "fit/fit.hpp"
#include "fit/table.hpp"
#include "io/error.hpp"
#include "io/session_csv.hpp"
#include "rate_table_cases.hpp"
#include "sim/plans_table.hpp"
#include "sim/sim.hpp"

namespace {

using sc::test::gyro_errors;
using sc::test::GyroErrors;

std::string table_csv(const std::string &rows, const std::string &head = "") {
  return head +
         "t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb,temp_degc,"
         "table_rate_dps,table_axis_x,table_axis_y,table_axis_z\n" +
         rows;
}

sc::Session parse(const std::string &text) {
  return sc::parse_session_csv(text.data(), text.size(), "t.csv");
}

std::string error_of(const std::string &text) {
  try {
    parse(text);
  } catch (const sc::Error &e) {
    return e.what();
  }
  return "";
}

TEST(RateTableCsv, ColumnsAndGeometryRoundTrip) {
  const std::string text = table_csv(
      "0,1,2,3,4,5,6,25,0,0,0,0\n0.01,1,2,3,4,5,6,25,0,0,0,1\n0.02,1,2,3,4,5,6,25,-30.5,0,0,1\n",
      "# table_axis_elevation_deg = 90\n# table_lat_deg = 45.5\n# table_rate_accuracy_ppm = 3\n");
  const sc::Session s = parse(text);
  ASSERT_EQ(s.table.size(), 3u);
  EXPECT_EQ(s.table[2].rate_dps, -30.5);
  EXPECT_EQ(s.table[1].axis[2], 1.0);
  EXPECT_EQ(s.table[0].axis[2], 0.0);
  EXPECT_EQ(s.table_geom.axis_elevation_deg, 90.0);
  EXPECT_EQ(s.table_geom.lat_deg, 45.5);
  EXPECT_EQ(s.table_geom.rate_accuracy_ppm, 3.0);
  EXPECT_TRUE(std::isnan(s.table_geom.axis_heading_deg));
  const std::string again = sc::session_csv_text(s);
  const sc::Session t = parse(again);
  ASSERT_EQ(t.table.size(), 3u);
  EXPECT_EQ(t.table[2].rate_dps, -30.5);
  EXPECT_EQ(t.table_geom.lat_deg, 45.5);
  EXPECT_TRUE(sc::fit::has_table_log(t));
}

TEST(RateTableCsv, OldFilesHaveNoTable) {
  const std::string text =
      "t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb\n0,1,2,3,4,5,6\n";
  const sc::Session s = parse(text);
  EXPECT_TRUE(s.table.empty());
  EXPECT_FALSE(sc::fit::has_table_log(s));
  EXPECT_EQ(sc::session_csv_text(s).find("table"), std::string::npos);
}

TEST(RateTableCsv, BadValuesNameLineAndColumn) {
  // Not a unit vector: line 3, the largest component's column (field 12, table_axis_z).
  std::string e = error_of(table_csv("0,1,2,3,4,5,6,25,0,0,0,1\n0.01,1,2,3,4,5,6,25,10,0,0.5,2\n"));
  EXPECT_NE(e.find("t.csv:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("table_axis_z"), std::string::npos) << e;
  // A turning table with no mounting declared.
  e = error_of(table_csv("0,1,2,3,4,5,6,25,10,0,0,0\n"));
  EXPECT_NE(e.find("t.csv:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("table_rate_dps"), std::string::npos) << e;
  // Not a number in the rate column.
  e = error_of(table_csv("0,1,2,3,4,5,6,25,fast,0,0,1\n"));
  EXPECT_NE(e.find("t.csv:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("table_rate_dps"), std::string::npos) << e;
  // Only some of the four columns.
  e = error_of(
      "t_s,acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb,table_rate_dps\n"
      "0,1,2,3,4,5,6,0\n");
  EXPECT_NE(e.find("missing column table_axis_x"), std::string::npos) << e;
  // A geometry value out of range.
  e = error_of(table_csv("0,1,2,3,4,5,6,25,0,0,0,1\n", "# table_lat_deg = 95\n"));
  EXPECT_NE(e.find("t.csv:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("table_lat_deg"), std::string::npos) << e;
}

// The simulator's spin: the body rate of a turn about a world-fixed axis, integrated, is the
// commanded angle; the true rate is the commanded one times (1 + rate error).
TEST(RateTableSim, SpinRateAndLog) {
  sc::sim::RateTableOptions o;
  o.rates_dps = {30};
  o.rate_error_ppm = 50;
  const auto tp = sc::sim::make_rate_table_plan(o);
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  cfg.record_truth = true;
  const sc_params_t truth = sc::sim::random_unit(3, cfg.sensor);
  const auto r = sc::sim::simulate_rate_table(truth, tp, cfg);
  ASSERT_EQ(r.session.table.size(), r.session.samples.size());
  int spins = 0;
  for (std::size_t k = 0; k < r.intervals.size(); ++k) {
    const auto &it = r.intervals[k];
    if (tp.plan.segments[k].kind != sc::sim::Segment::Kind::Spin) continue;
    ++spins;
    // Rate along the table axis at the middle of the hold, against the command.
    const std::size_t mid = (it.begin + it.end) / 2;
    const auto &ts = r.truth_samples[mid];
    const double along = ts.w_body_rad_s[0] * it.axis_body[0] +
                         ts.w_body_rad_s[1] * it.axis_body[1] +
                         ts.w_body_rad_s[2] * it.axis_body[2];
    const double cmd = r.session.table[mid].rate_dps * M_PI / 180.0;
    // Along the table axis: the true rate cmd (1 + 50 ppm) plus the Earth rate's part along
    // the levelled axis, W sin(lat).
    const double earth = sc::sim::kEarthRate_rad_s * std::sin(cfg.lat_deg * M_PI / 180.0);
    EXPECT_NEAR(along, cmd * (1 + 50e-6) + earth, 1e-9 * std::fabs(cmd));
  }
  EXPECT_EQ(spins, 12);
  EXPECT_EQ(r.session.table_geom.axis_elevation_deg, 90.0);
}

TEST(RateTableFit, ChosenAutomaticallyAndRecoversTheGyro) {
  const auto c = sc::test::run_rate_table_case(11);
  EXPECT_EQ(c.table_fit.method, sc::fit::FitMethod::RateTable);
  ASSERT_FALSE(c.table_fit.warnings.empty());
  EXPECT_NE(c.table_fit.warnings[0].find("rate-table method"), std::string::npos);
  const GyroErrors e = gyro_errors(c.table_fit, c.truth);
  // A table with 5 ppm rate error and the default noise: scale within 30 ppm, misalignment
  // within 0.1 mrad of the truth (the fixture's 8 mrad misalignment removed).
  EXPECT_LT(e.scale_rms_ppm, 30.0);
  EXPECT_LT(e.misalign_rms_mrad, 0.1);
  EXPECT_GT(e.scale_sigma_rms_ppm, 0.0);
}

// Honest sigmas: normalised errors (error / sigma) of the fitted terms over seeds, per group,
// RMS between 0.5 and 1.6.
TEST(RateTableFit, SigmasHonestOverSeeds) {
  std::vector<std::string> groups = {"gyr.m", "gyr.bias.c0", "gyr.g_sens", "acc.m", "acc.bias.c0"};
  std::vector<double> sum(groups.size(), 0.0);
  std::vector<int> n(groups.size(), 0);
  for (std::uint64_t seed = 21; seed < 33; ++seed) {
    sc::sim::Config cfg = sc::test::table_config(seed);
    const sc_params_t truth = sc::sim::random_unit(seed, cfg.sensor);
    sc::sim::RateTableOptions to;
    to.seed = seed;
    to.rates_dps = {30, 300};
    const auto r = sc::sim::simulate_rate_table(truth, sc::sim::make_rate_table_plan(to), cfg);
    const auto fit = sc::fit::fit_session(r.session, sc::test::table_options(truth, r.g_mps2));
    for (const auto &e : fit.entries) {
      if (!e.fitted || !(e.sigma > 0)) continue;
      const double z = (e.value - e.id.in(truth)) / e.sigma;
      for (std::size_t g = 0; g < groups.size(); ++g)
        if (e.id.group() == groups[g]) {
          sum[g] += z * z;
          ++n[g];
        }
    }
  }
  for (std::size_t g = 0; g < groups.size(); ++g) {
    ASSERT_GT(n[g], 0) << groups[g];
    const double rms = std::sqrt(sum[g] / n[g]);
    std::printf("%s: normalised error rms %.3f over %d terms\n", groups[g].c_str(), rms, n[g]);
    EXPECT_GT(rms, 0.5) << groups[g];
    EXPECT_LT(rms, 1.6) << groups[g];
  }
}

// The side by side of the issue: the same unit (same truth seed) calibrated by hand turns (the
// default plan) and by the rate table. The table must give the better gyro scale, by far.
TEST(RateTableFit, BetterGyroScaleThanHandTurnsOnTheSameUnit) {
  const auto c = sc::test::run_rate_table_case(5);
  const GyroErrors t = gyro_errors(c.table_fit, c.truth);
  const GyroErrors h = gyro_errors(c.hand_fit, c.truth);
  EXPECT_LT(t.scale_rms_ppm * 3.0, h.scale_rms_ppm)
      << "table " << t.scale_rms_ppm << " ppm, hand turns " << h.scale_rms_ppm << " ppm";
  EXPECT_LT(t.scale_sigma_rms_ppm * 3.0, h.scale_sigma_rms_ppm);
}

// A log that states nothing of the table (levelling, latitude, accuracy): the Earth rate along
// the axis becomes one bounded unknown; the matrix does not need it (the mounting offsets take
// it), the bias comes from the +- symmetry. Both said in the warnings.
TEST(RateTableFit, WithoutGeometry) {
  sc::sim::Config cfg = sc::test::table_config(8);
  const sc_params_t truth = sc::sim::random_unit(8, cfg.sensor);
  sc::sim::RateTableOptions to;
  to.seed = 8;
  to.state_geometry = false;
  const auto r = sc::sim::simulate_rate_table(truth, sc::sim::make_rate_table_plan(to), cfg);
  sc::fit::FitOptions o = sc::test::table_options(truth, r.g_mps2);
  o.has_lat = false;
  const auto fit = sc::fit::fit_session(r.session, o);
  EXPECT_EQ(fit.method, sc::fit::FitMethod::RateTable);
  bool earth = false, accuracy = false;
  for (const auto &w : fit.warnings) {
    earth = earth || w.find("Earth rate along the table axis is not known") != std::string::npos;
    accuracy = accuracy || w.find("rate accuracy is not stated") != std::string::npos;
  }
  EXPECT_TRUE(earth);
  EXPECT_TRUE(accuracy);
  const GyroErrors e = gyro_errors(fit, truth);
  EXPECT_LT(e.scale_rms_ppm, 30.0);
  EXPECT_LT(e.misalign_rms_mrad, 0.2);
  for (const auto &en : fit.entries) {
    if (en.fitted && en.id.group() == "gyr.bias.c0") {
      EXPECT_LT(std::fabs(en.value - en.id.in(truth)), 4.0 * en.sigma) << en.name;
    }
  }
}

// A given T_ref more than 0.5 degC outside the session is refused, as by the other methods
// (fit/context.hpp; the rate table used to take it); one within 0.5 degC is taken, inside the
// calibrated range.
TEST(RateTableFit, ReferenceTemperatureCheckedAgainstTheSession) {
  sc::sim::Config cfg = sc::test::table_config(3);
  const sc_params_t truth = sc::sim::random_unit(3, cfg.sensor);
  sc::sim::RateTableOptions to;
  to.seed = 3;
  const auto r = sc::sim::simulate_rate_table(truth, sc::sim::make_rate_table_plan(to), cfg);
  double t_max = -1e9;
  for (const auto &x : r.session.samples) t_max = std::max(t_max, x.temp_degc);
  sc::fit::FitOptions o = sc::test::table_options(truth, r.g_mps2);
  o.t_ref_degc = t_max + 5.0;
  EXPECT_ERROR_CODE(sc::fit::fit_session(r.session, o), sc::ErrorCode::BadInput);
  o.t_ref_degc = t_max + 0.4;
  const auto fit = sc::fit::fit_session(r.session, o);
  EXPECT_EQ(fit.method, sc::fit::FitMethod::RateTable);
  EXPECT_EQ(fit.params.t_ref_degc, o.t_ref_degc);
  EXPECT_GE(fit.params.t_max_degc, o.t_ref_degc);
}

TEST(RateTableFit, RefusesTooFewMountings) {
  sc::sim::Config cfg = sc::test::table_config(2);
  const sc_params_t truth = sc::sim::random_unit(2, cfg.sensor);
  sc::sim::RateTableOptions to;
  to.rates_dps = {100};
  auto tp = sc::sim::make_rate_table_plan(to);
  auto r = sc::sim::simulate_rate_table(truth, tp, cfg);
  // Keep only the first two mountings' rows declared.
  int mounts = 0;
  double last[3] = {0, 0, 0};
  for (auto &t : r.session.table) {
    const bool declared = t.axis[0] != 0 || t.axis[1] != 0 || t.axis[2] != 0;
    if (declared && (t.axis[0] != last[0] || t.axis[1] != last[1] || t.axis[2] != last[2])) {
      ++mounts;
      for (int i = 0; i < 3; ++i) last[i] = t.axis[i];
    }
    if (mounts > 2) t = sc::TableSample{};
  }
  EXPECT_ERROR_CODE(sc::fit::fit_session(r.session, sc::test::table_options(truth, r.g_mps2)),
                    sc::ErrorCode::NotObservable);
}

}  // namespace
