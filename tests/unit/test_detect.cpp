// Static detector: noise from the quietest windows, threshold chosen by the coarse ellipsoid,
// initial rest optional; on simulated sessions with known rests and on real recordings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fit/detect.hpp"
#include "io/error.hpp"
#include "real_data.hpp"
#include "sim/sim.hpp"

namespace {

void print(const char *name, const sc::Session &s, const sc::fit::Detection &d) {
  std::printf(
      "%s: %zu samples, W %zu, noise from %s, acc sd %.4g %.4g %.4g gyr sd %.4g %.4g %.4g\n", name,
      s.samples.size(), d.window, d.noise_from.c_str(), std::sqrt(d.acc_var[0]),
      std::sqrt(d.acc_var[1]), std::sqrt(d.acc_var[2]), std::sqrt(d.gyr_var[0]),
      std::sqrt(d.gyr_var[1]), std::sqrt(d.gyr_var[2]));
  for (std::size_t j = 0; j < d.candidates.size(); ++j) {
    const auto &c = d.candidates[j];
    std::printf("  %s k %8.3f  intervals %3zu  orient %3zu  static %6.1f s  score %.3e%s\n",
                j == d.chosen ? "*" : " ", c.factor, c.n_intervals, c.n_orientations, c.static_s,
                c.score, c.eligible ? "" : "  (not eligible)");
  }
  std::printf("  gyro gate %.1f, initial gyro stat %.1f\n", d.gyr_threshold_factor,
              d.initial_gyr_stat);
  std::printf("  initial rest %d (%.2f s), %zu statics, %zu orientations, sat gyr %zu acc %zu\n",
              d.has_initial_rest ? 1 : 0, d.initial_rest_s, d.statics.size(), d.n_orientations,
              d.n_saturated, d.n_acc_saturated);
  for (const auto &iv : d.statics)
    std::printf("    %8.2f .. %8.2f  (%5.2f s)\n", s.samples[iv.first].t_s,
                s.samples[iv.last - 1].t_s, s.samples[iv.last - 1].t_s - s.samples[iv.first].t_s);
}

sc::fit::DetectOptions lenient() {
  sc::fit::DetectOptions o;
  o.require_initial_rest = false;
  return o;
}

TEST(DetectReal, Mikoff) {
  for (int f = 0; f < 5; ++f) {
    const auto s = sc::testdata::mikoff(f);
    const auto d = sc::fit::detect_static(s, lenient());
    print(("imu" + std::to_string(f)).c_str(), s, d);
  }
}

TEST(DetectReal, Tomisuarez) {
  const auto s = sc::testdata::tomisuarez("example_data_calibration.csv");
  const auto d = sc::fit::detect_static(s, lenient());
  print("mpu6050", s, d);
}

}  // namespace

namespace {

sc::sim::SimResult simulate(std::uint64_t seed, const sc::sim::Plan &plan, double rate_hz = 100) {
  sc::sim::Config cfg;
  cfg.rate_hz = rate_hz;
  cfg.seed = seed;
  cfg.lat_deg = 45;
  return sc::sim::simulate(sc::sim::random_unit(seed, cfg.sensor), plan, cfg);
}

// Per-sample accelerometer noise variance of the simulator, counts^2 (white + quantisation).
double sim_acc_var(const sc::sim::SimResult &r, int axis) {
  const sc::sim::NoiseModel nm = sc::sim::default_noise();
  const double sd = nm.acc.white[axis] * std::sqrt(100.0) / r.truth.acc.lsb_weight;
  return sd * sd + 1.0 / 12.0;
}

// Every true rest of >= 2 s is found once, inside it, covering most of it; no detected interval
// reaches into a motion.
void expect_rests_match(const sc::sim::SimResult &sim, const sc::fit::Detection &d) {
  std::size_t n_rest = 0;
  for (std::size_t ri : sim.rest_intervals) {
    const auto &iv = sim.intervals[ri];
    if (iv.t_end_s - iv.t_begin_s < 2.0) continue;
    ++n_rest;
    int found = 0;
    for (const auto &s : d.statics)
      if (s.first < iv.end && s.last > iv.begin) {
        ++found;
        EXPECT_GE(s.first, iv.begin) << "rest at " << iv.t_begin_s;
        EXPECT_LE(s.last, iv.end) << "rest at " << iv.t_begin_s;
        EXPECT_GT(static_cast<double>(s.last - s.first),
                  0.75 * static_cast<double>(iv.end - iv.begin))
            << "rest at " << iv.t_begin_s;
      }
    EXPECT_EQ(found, 1) << "rest at " << iv.t_begin_s;
  }
  EXPECT_EQ(d.statics.size(), n_rest);
}

sc::sim::Plan default_with_initial_rest(double rest_s) {
  sc::sim::Plan p = sc::sim::default_plan();
  if (rest_s > 0)
    p.segments.front().duration_s = rest_s;
  else
    p.segments.erase(p.segments.begin());
  return p;
}

TEST(DetectSim, DefaultPlan) {
  const auto sim = simulate(21, sc::sim::default_plan());
  const auto d = sc::fit::detect_static(sim.session);
  print("sim default", sim.session, d);
  expect_rests_match(sim, d);
  EXPECT_TRUE(d.has_initial_rest);
  EXPECT_NEAR(d.initial_rest_s, 50.0, 0.5);
  EXPECT_EQ(d.noise_from, "initial rest");
  // 18 distinct up-directions; the initial rest has +z up like the 12th pose.
  EXPECT_EQ(d.n_orientations, 18u);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(d.acc_var[a] / sim_acc_var(sim, a), 1.0, 0.1) << a;
  EXPECT_EQ(d.n_saturated, 0u);
  EXPECT_EQ(d.n_acc_saturated, 0u);
}

TEST(DetectSim, ShortInitialRest) {
  const auto sim = simulate(22, default_with_initial_rest(2.5));
  const auto d = sc::fit::detect_static(sim.session, lenient());
  print("sim 2.5 s rest", sim.session, d);
  expect_rests_match(sim, d);
  EXPECT_TRUE(d.has_initial_rest);
  EXPECT_GE(d.initial_rest_s, sc::fit::kMinInitialRestS);
  EXPECT_LE(d.initial_rest_s, 2.5);
  EXPECT_EQ(d.n_orientations, 18u);  // the initial pose is the last one's neighbour (35 deg)
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(d.acc_var[a] / sim_acc_var(sim, a), 1.0, 0.15) << a;
}

TEST(DetectSim, NoInitialRest) {
  const auto sim = simulate(23, default_with_initial_rest(0));
  EXPECT_THROW(sc::fit::detect_static(sim.session), sc::Error);  // the fit's contract today
  const auto d = sc::fit::detect_static(sim.session, lenient());
  print("sim no rest", sim.session, d);
  expect_rests_match(sim, d);
  EXPECT_FALSE(d.has_initial_rest);
  EXPECT_EQ(d.initial_rest_s, 0.0);
  EXPECT_EQ(d.noise_from, "quietest windows");
  EXPECT_GE(d.statics.front().first, sim.intervals[0].end);  // first static after the motion
  EXPECT_EQ(d.n_orientations, 18u);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(d.acc_var[a] / sim_acc_var(sim, a), 1.0, 0.15) << a;
}

}  // namespace
