// Static detector: noise from the quietest windows, threshold chosen by the coarse ellipsoid,
// initial rest optional; on simulated sessions with known rests and on real recordings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ctime>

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
  std::printf(
      "  initial rest %d (%.2f s), %zu statics (%zu refused as not stationary), %zu "
      "orientations, sat gyr %zu acc %zu\n",
      d.has_initial_rest ? 1 : 0, d.initial_rest_s, d.statics.size(), d.n_rejected,
      d.n_orientations, d.n_saturated, d.n_acc_saturated);
  for (const auto &iv : d.statics)
    std::printf("    %8.2f .. %8.2f  (%5.2f s)\n", s.samples[iv.first].t_s,
                s.samples[iv.last - 1].t_s, s.samples[iv.last - 1].t_s - s.samples[iv.first].t_s);
}

sc::fit::DetectOptions lenient() {
  sc::fit::DetectOptions o;
  o.require_initial_rest = false;
  return o;
}

// Five MPU-9150 sessions (PROVENANCE.txt: 100 Hz, about 160 s, the first ~7 s handled). The
// gyro norm over 0.5 s blocks (see docs/fit.md, section 1) shows 22 still stretches between the
// turns of every file: the handled start (gyro sd 0.006-0.017 rad/s, ten times the clean rests'
// 0.0009), six hand-held poses with a similar tremor, and 15 clean rests; one slow drift at
// 15.8-18 s (gyro sd 0.03-0.05 rad/s, a rotation of a few deg/s) is not still. Each stretch is at
// its own orientation. The handled start is a pose for the accelerometer but not an initial
// rest (its gyro window variance is 50-80 times the rest noise).
TEST(DetectReal, MikoffMpu9150) {
  for (int f = 0; f < 5; ++f) {
    const auto s = sc::testdata::mikoff(f);
    const auto d = sc::fit::detect_static(s, lenient());
    print(("imu" + std::to_string(f)).c_str(), s, d);
    EXPECT_EQ(d.statics.size(), 22u) << f;
    EXPECT_EQ(d.n_orientations, 22u) << f;
    EXPECT_FALSE(d.has_initial_rest) << f;
    EXPECT_EQ(d.noise_from, "quietest windows") << f;
    ASSERT_FALSE(d.statics.empty());
    EXPECT_LT(s.samples[d.statics[0].first].t_s, 1.0) << f;  // the handled start, as a pose
    // Clean-rest gyro noise: the quantisation step 0.00106 rad/s (sd 0.0003) plus white noise.
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(std::sqrt(d.gyr_var[a]), 0.0006) << f;
      EXPECT_LT(std::sqrt(d.gyr_var[a]), 0.0013) << f;
    }
    EXPECT_TRUE(d.ellipsoid.ok) << f;
    EXPECT_TRUE(d.candidates[d.chosen].eligible) << f;
    EXPECT_LT(d.candidates[d.chosen].score, 2.0) << f;  // consistent with white noise
    EXPECT_EQ(d.n_saturated + d.n_acc_saturated, 0u) << f;
  }
  // Without the relaxed option, the fit's current contract: no initial rest is an error.
  EXPECT_THROW(sc::fit::detect_static(sc::testdata::mikoff(0)), sc::Error);
}

// MPU-6050 calibration session (PROVENANCE.txt: 36.5 s initial rest by the header, 9 poses of
// 2.5-6.5 s, the gyro at +-32768 in 18 samples).
TEST(DetectReal, Mpu6050CalibrationSession) {
  const auto s = sc::testdata::tomisuarez("example_data_calibration.csv");
  const auto d = sc::fit::detect_static(s);
  print("mpu6050", s, d);
  EXPECT_EQ(d.statics.size(), 10u);
  EXPECT_GE(d.n_orientations, 9u);
  EXPECT_EQ(d.n_orientations, 10u);
  EXPECT_TRUE(d.has_initial_rest);
  EXPECT_NEAR(d.initial_rest_s, 37.0, 1.0);
  EXPECT_EQ(d.noise_from, "initial rest");
  EXPECT_EQ(d.n_saturated, 18u);
  EXPECT_EQ(d.n_acc_saturated, 0u);
  EXPECT_TRUE(d.ellipsoid.ok);
  // Offset removed: the ellipsoid's bias is tens to hundreds of counts, its radius ~16384.
  const double r = 1.0 / std::cbrt(d.ellipsoid.m.determinant());
  EXPECT_GT(r, 14000);
  EXPECT_LT(r, 19000);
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

namespace {

// Hand tremor (9 Hz, 10 counts amplitude on every gyro axis, 14x the noise sd) on every third
// pose and, in a second session, on the initial rest: every rest is still found; a trembling
// start is a pose, not an initial rest.
void add_tremor(sc::Session &s, std::size_t first, std::size_t last) {
  for (std::size_t i = first; i < last; ++i)
    for (int a = 0; a < 3; ++a)
      s.samples[i].gyr[a] += std::round(10.0 * std::sin(2 * M_PI * 9.0 * s.samples[i].t_s + a));
}

TEST(DetectSim, TremorOnPosesAndStart) {
  auto sim = simulate(24, sc::sim::default_plan());
  for (std::size_t k = 1; k < sim.rest_intervals.size(); k += 3) {
    const auto &iv = sim.intervals[sim.rest_intervals[k]];
    add_tremor(sim.session, iv.begin, iv.end);
  }
  const auto d = sc::fit::detect_static(sim.session);
  print("sim tremor poses", sim.session, d);
  expect_rests_match(sim, d);
  EXPECT_TRUE(d.has_initial_rest);
  EXPECT_EQ(d.n_orientations, 18u);
  const auto &r0 = sim.intervals[sim.rest_intervals[0]];
  add_tremor(sim.session, r0.begin, r0.end);
  const auto d2 = sc::fit::detect_static(sim.session, lenient());
  expect_rests_match(sim, d2);
  EXPECT_FALSE(d2.has_initial_rest);
  EXPECT_EQ(d2.noise_from, "quietest windows");
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(d2.gyr_var[a] / d.gyr_var[a], 1.0, 0.15) << a;
}

// The boundary rule (docs/fit.md, "Boundaries"): on the default plan every rest begins and ends
// within 60 ms of the truth (the turns are rest-to-rest: no one could draw them closer than the
// few samples whose rate is below the noise), and a rest that a slow turn (5 deg/s) interrupts
// is not found as one. Before the boundary rule the gate's trimmed runs were 100-200 ms off.
TEST(DetectSim, BoundariesWithinSixtyMilliseconds) {
  const auto sim = simulate(7, sc::sim::default_plan());
  const auto d = sc::fit::detect_static(sim.session);
  expect_rests_match(sim, d);
  std::size_t matched = 0;
  for (std::size_t ri : sim.rest_intervals) {
    const auto &iv = sim.intervals[ri];
    for (const auto &s : d.statics)
      if (s.first < iv.end && s.last > iv.begin) {
        ++matched;
        EXPECT_LE(static_cast<double>(s.first) - static_cast<double>(iv.begin), 6.0)
            << "rest at " << iv.t_begin_s;
        EXPECT_LE(static_cast<double>(iv.end) - static_cast<double>(s.last), 6.0)
            << "rest at " << iv.t_begin_s;
      }
  }
  EXPECT_EQ(matched, sim.rest_intervals.size());
}

// coarse_ellipsoid on exact means of a known ellipsoid with a large offset (offset-binary
// counts): bias and matrix recovered; means in one plane: not determined.
TEST(CoarseEllipsoid, RecoversOffsetAndMatrixAndRefusesAPlane) {
  Eigen::Matrix3d m;
  m << 1.0 / 16000, 2e-7, -1e-7, 2e-7, 1.0 / 16500, 3e-7, -1e-7, 3e-7, 1.0 / 15800;
  const Eigen::Vector3d b(32768 + 120, 32768 - 340, 32768 + 55);
  std::vector<Eigen::Vector3d> means, plane;
  const Eigen::Matrix3d minv = m.inverse();
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        if (!x && !y && !z) continue;
        means.push_back(b + minv * Eigen::Vector3d(x, y, z).normalized());
        if (z == 0) plane.push_back(b + minv * Eigen::Vector3d(x, y, 0).normalized());
      }
  const auto e = sc::fit::coarse_ellipsoid(means);
  ASSERT_TRUE(e.ok);
  EXPECT_LT((e.bias - b).norm(), 1e-3);
  EXPECT_LT((e.m - m).norm() / m.norm(), 1e-8);
  EXPECT_LT(e.rms_rel, 1e-10);
  EXPECT_EQ(sc::fit::count_distinct_directions([&] {
              std::vector<Eigen::Vector3d> d;
              for (const auto &x : means) d.push_back(e.direction(x));
              return d;
            }()),
            26u);
  EXPECT_FALSE(sc::fit::coarse_ellipsoid(plane).ok);
  EXPECT_FALSE(sc::fit::coarse_ellipsoid({means.begin(), means.begin() + 8}).ok);
}

}  // namespace

namespace {

// Speed: the 1-hour 1 kHz thermal session of the fit benchmark (3.4 M samples) detects in well
// under a second of CPU.
// A long session at a high rate is detected correctly. Its speed is a benchmark figure
// (bench_fit's stage times), not asserted here: timed tests fail under sanitizers and load.
TEST(DetectLong, OneHourAtOneKilohertz) {
  const auto sim = simulate(4242, sc::sim::thermal_plan(), 1000);
  const std::clock_t c0 = std::clock();
  const auto d = sc::fit::detect_static(sim.session);
  const double cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("detect_static: %zu samples, %zu statics, %.3f s CPU\n", sim.session.samples.size(),
              d.statics.size(), cpu_s);
  EXPECT_TRUE(d.has_initial_rest);
  EXPECT_GE(d.n_orientations, 18u);
}

}  // namespace
