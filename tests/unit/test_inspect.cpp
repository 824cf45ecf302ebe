// strapcal inspect: the figures of the JSON output on a simulated session with known rests and
// poses, the time-step analysis on doctored timestamps, and one real recording.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include "fit/inspect.hpp"
#include "real_data.hpp"
#include "sim/sim.hpp"

namespace {

sc::sim::SimResult simulate(std::uint64_t seed) {
  sc::sim::Config cfg;
  cfg.rate_hz = 100;
  cfg.seed = seed;
  cfg.lat_deg = 45;
  return sc::sim::simulate(sc::sim::random_unit(seed, cfg.sensor), sc::sim::default_plan(), cfg);
}

sc::fit::FitOptions options(const sc::sim::SimResult &r) {
  sc::fit::FitOptions o;
  o.g_mps2 = r.g_mps2;
  o.has_lat = true;
  o.lat_deg = r.lat_deg;
  o.acc_lsb_mps2 = r.truth.acc.lsb_weight;
  o.gyr_lsb_rad_s = r.truth.gyr.lsb_weight;
  return o;
}

// The default plan: a 50 s rest (+z up), then 18 poses: the 6 faces, the 8 corners and the 4
// edges -y-z, +y+z, +x-z, +x+y (sim.cpp, append_poses).
TEST(Inspect, SimulatedDefaultSessionJson) {
  const auto sim = simulate(31);
  const auto in = sc::fit::inspect_session(sim.session, options(sim));
  const nlohmann::json j = sc::fit::inspection_to_json(in);
  std::printf("%s", sc::fit::inspection_text(in).c_str());
  EXPECT_EQ(j["samples"].get<std::size_t>(), sim.session.samples.size());
  EXPECT_NEAR(j["time"]["rate_hz"].get<double>(), 100.0, 1e-6);
  EXPECT_EQ(j["time"]["gaps"].get<std::size_t>(), 0u);
  EXPECT_LT(j["time"]["jitter_max_s"].get<double>(), 1e-9);
  EXPECT_EQ(j["rests"].size(), 19u);
  EXPECT_EQ(j["orientations"].get<std::size_t>(), 18u);
  EXPECT_TRUE(j["initial_rest"]["present"].get<bool>());
  EXPECT_NEAR(j["initial_rest"]["length_s"].get<double>(), 50.0, 0.5);
  EXPECT_EQ(j["noise"]["from"], "initial rest");
  EXPECT_TRUE(j["directions_bias_removed"].get<bool>());
  // Rest start times against the plan.
  std::size_t k = 0;
  for (std::size_t ri : sim.rest_intervals) {
    ASSERT_LT(k, j["rests"].size());
    const double t = j["rests"][k]["t_start_s"].get<double>();
    EXPECT_GE(t, sim.intervals[ri].t_begin_s - 1e-9);
    EXPECT_LT(t, sim.intervals[ri].t_begin_s + 0.3);
    ++k;
  }
  std::set<std::string> covered,
      expect = {"+x",     "-x",     "+y",     "-y",     "+z",     "-z",
                "-y-z",   "+y+z",   "+x-z",   "+x+y",   "+x+y+z", "+x+y-z",
                "+x-y+z", "+x-y-z", "-x+y+z", "-x+y-z", "-x-y+z", "-x-y-z"};
  for (const auto &c : j["cube"]["directions"])
    if (c["covered"].get<bool>()) covered.insert(c["name"].get<std::string>());
  EXPECT_EQ(covered, expect);
  EXPECT_EQ(j["cube"]["covered"].get<std::size_t>(), 18u);
  EXPECT_EQ(j["cube"]["directions"].size(), 26u);
  EXPECT_EQ(j["motions"]["count"].get<std::size_t>(), 18u);
  EXPECT_EQ(j["saturation"]["gyr_samples"].get<std::size_t>(), 0u);
  EXPECT_EQ(j["saturation"]["acc_samples"].get<std::size_t>(), 0u);
  EXPECT_FALSE(j["temperature"].is_null());
  EXPECT_TRUE(j["fit"]["ok"].get<bool>()) << j["fit"]["error"];
  EXPECT_EQ(j["fit"]["poses"].get<std::size_t>(), 19u);
  EXPECT_NE(j["verdict"].get<std::string>().find("fit would succeed"), std::string::npos);
}

// Doctored timestamps: 5 samples dropped (a 6-period step) and +-0.2 period of jitter.
TEST(Inspect, TimeQualityGapsAndJitter) {
  auto sim = simulate(32);
  auto &v = sim.session.samples;
  for (std::size_t i = 2000; i < 3000; ++i) v[i].t_s += (i % 2 ? 0.2 : -0.2) * 0.01;
  v.erase(v.begin() + 5001, v.begin() + 5006);
  const auto q = sc::fit::time_quality(sim.session);
  EXPECT_NEAR(q.median_dt_s, 0.01, 1e-9);
  EXPECT_EQ(q.n_gaps, 1u);
  EXPECT_NEAR(q.longest_gap_s, 0.06, 1e-9);
  EXPECT_NEAR(q.gap_total_s, 0.05, 1e-9);
  ASSERT_EQ(q.gaps.size(), 1u);
  EXPECT_NEAR(q.gaps[0].t_s, 50.00, 1e-9);
  // Steps of 1.4 and 0.6 periods inside the jittered stretch.
  EXPECT_NEAR(q.jitter_max_s, 0.004, 1e-9);
  EXPECT_GT(q.jitter_rms_s, 0.0);
  EXPECT_LT(q.jitter_rms_s, 0.004);
}

// MPU-6050 calibration session (PROVENANCE.txt: 36.5 s initial rest by its header, about 37 s
// seen, then 9 poses; the gyro saturates in 18 samples).
TEST(Inspect, RealMpu6050CalibrationSession) {
  const auto s = sc::testdata::tomisuarez("example_data_calibration.csv");
  sc::fit::FitOptions o;
  const auto in = sc::fit::inspect_session(s, o);
  const nlohmann::json j = sc::fit::inspection_to_json(in);
  std::printf("%s", sc::fit::inspection_text(in).c_str());
  EXPECT_NEAR(j["time"]["rate_hz"].get<double>(), 100.0, 1e-6);
  EXPECT_EQ(j["rests"].size(), 10u);
  EXPECT_EQ(j["orientations"].get<std::size_t>(), 10u);
  EXPECT_TRUE(j["initial_rest"]["present"].get<bool>());
  EXPECT_NEAR(j["initial_rest"]["length_s"].get<double>(), 37.0, 1.0);
  EXPECT_EQ(j["saturation"]["gyr_samples"].get<std::size_t>(), 18u);
  EXPECT_EQ(j["saturation"]["acc_samples"].get<std::size_t>(), 0u);
  EXPECT_TRUE(j["temperature"].is_null());
  EXPECT_FALSE(j["verdict"].get<std::string>().empty());
}

}  // namespace
