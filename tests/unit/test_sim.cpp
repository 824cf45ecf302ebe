// Simulator tests: the inversion of the model is right (simulated raw counts, compensated with
// the double reference and the truth, give back the true specific force and rate), runs are
// deterministic for a seed, the drawn unit is realistic and fits the firmware formats, and the
// plans have what a calibration needs.
#include <gtest/gtest.h>

#include "io/params_json.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include "io/error.hpp"
#include "io/session_csv.hpp"
#include "sc/image.h"
#include "sim/sim.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double norm3(const double v[3]) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

void compensate(const sc_params_t &p, const sc::Sample &s, double a[3], double w[3]) {
  sc_ref_compensate(&p, s.acc, s.gyr, s.temp_degc, a, w);
}

TEST(SimGravity, Wgs84NormalGravity) {
  // NIMA TR8350.2 table values: equator 9.7803253359, pole 9.8321849379 m/s^2.
  EXPECT_NEAR(sc::sim::normal_gravity_mps2(0, 0), 9.7803253359, 1e-9);
  EXPECT_NEAR(sc::sim::normal_gravity_mps2(90, 0), 9.8321849379, 1e-9);
  EXPECT_NEAR(sc::sim::normal_gravity_mps2(-90, 0), 9.8321849379, 1e-9);
  // Free-air gradient about -3.086e-6 (m/s^2)/m at mid latitude.
  const double d = sc::sim::normal_gravity_mps2(45, 1000) - sc::sim::normal_gravity_mps2(45, 0);
  EXPECT_NEAR(d / 1000.0, -3.086e-6, 0.01e-6);
}

TEST(SimUnit, EveryTermNonZeroAndQuantisable) {
  for (std::uint64_t seed : {1ull, 2ull, 12345ull, 999999999999ull, 18446744073709551615ull}) {
    const sc_params_t p = sc::sim::random_unit(seed);
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 4; ++k) {
        EXPECT_NE(p.acc.bias[i][k], 0.0);
        EXPECT_NE(p.gyr.bias[i][k], 0.0);
      }
      for (int k = 0; k < 2; ++k) {
        EXPECT_NE(p.acc.scale_tc[i][k], 0.0);
        EXPECT_NE(p.gyr.scale_tc[i][k], 0.0);
      }
      for (int j = 0; j < 3; ++j) {
        EXPECT_NE(p.gyr.m[i][j], 0.0);
        EXPECT_NE(p.g_sens_rad_s_per_mps2[i][j], 0.0);
        if (j <= i) {
          EXPECT_NE(p.acc.m[i][j], 0.0);
        } else {
          EXPECT_EQ(p.acc.m[i][j], 0.0) << "M_a must be lower-triangular";
        }
        if (i == j) {
          EXPECT_LT(std::fabs(p.acc.m[i][i] - 1), 0.0101);
          EXPECT_LT(std::fabs(p.gyr.m[i][i] - 1), 0.0101);
        } else {
          EXPECT_LT(std::fabs(p.gyr.m[i][j]), 0.0051);
        }
      }
    }
    // Exactly representable: quantising again changes nothing.
    sc_cal_t cal;
    ASSERT_EQ(sc_cal_from_params(&p, &cal), SC_OK);
    sc_params_t q;
    sc_cal_to_params(&cal, &q);
    // Compared value by value (a memcmp would also compare the struct's padding bytes).
    EXPECT_EQ(sc::params_to_json(p), sc::params_to_json(q));
    // The weight is the quantised nominal weight of a 16-bit +-16 g / +-2000 deg/s part.
    EXPECT_NEAR(p.acc.lsb_weight, 32 * 9.80665 / 65536, sc_cal_lsb_weight(SC_TRIAD_ACC));
    EXPECT_NEAR(p.gyr.lsb_weight, 4000 * kDeg / 65536, sc_cal_lsb_weight(SC_TRIAD_GYR));
    const std::string serial(p.serial, strnlen(p.serial, SC_SERIAL_LEN));
    if (seed == 12345) {
      EXPECT_EQ(serial, "SIM-12345");
    }
    EXPECT_EQ(serial.compare(0, 4, "SIM-"), 0);
  }
  // Different seeds, different units.
  const sc_params_t a = sc::sim::random_unit(1), b = sc::sim::random_unit(2);
  EXPECT_NE(a.acc.bias[0][0], b.acc.bias[0][0]);
}

TEST(SimPlan, DefaultPlanHasInitialRestAndTwelveDistinctPoses) {
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  const sc_params_t truth = sc::sim::random_unit(3);
  const auto r = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  ASSERT_GE(r.rest_intervals.size(), 13u);
  const auto &first = r.intervals[r.rest_intervals[0]];
  EXPECT_EQ(first.begin, 0u);
  EXPECT_GE(first.t_end_s - first.t_begin_s, 45.0);
  // Distinct gravity directions (> 10 deg apart) among the rests after the initial one.
  std::vector<std::array<double, 3>> dirs;
  for (std::size_t k = 1; k < r.rest_intervals.size(); ++k) {
    const auto &it = r.intervals[r.rest_intervals[k]];
    const double d = it.t_end_s - it.t_begin_s;
    EXPECT_GE(d, 2.0);
    EXPECT_LE(d, 4.0);
    const double n = norm3(it.f_body_mps2);
    std::array<double, 3> u{it.f_body_mps2[0] / n, it.f_body_mps2[1] / n, it.f_body_mps2[2] / n};
    bool fresh = true;
    for (const auto &v : dirs)
      if (u[0] * v[0] + u[1] * v[1] + u[2] * v[2] > std::cos(10 * kDeg)) fresh = false;
    if (fresh) dirs.push_back(u);
  }
  EXPECT_GE(dirs.size(), 12u);
  // All six faces are among them.
  for (int axis = 0; axis < 3; ++axis)
    for (double sgn : {-1.0, 1.0}) {
      bool found = false;
      for (const auto &v : dirs) found = found || v[std::size_t(axis)] * sgn > 0.999;
      EXPECT_TRUE(found) << "face " << axis << " " << sgn;
    }
  // Motions stay well inside the gyro range: peak rate of 90 deg in 1.5 s is 120 deg/s.
  EXPECT_EQ(r.saturated_samples, 0u);
}

TEST(SimPlan, FaceUpReachesTheTarget) {
  sc::sim::Plan p;
  const double ups[][3] = {{1, 0, 0}, {0, 0, -1}, {0, 0, 1}, {1, 2, -3}, {-1, -2, 3}};
  for (const auto &u : ups) {
    sc::sim::Segment s;
    s.kind = sc::sim::Segment::Kind::FaceUp;
    s.duration_s = 1;
    std::memcpy(s.up, u, sizeof s.up);
    p.segments.push_back(s);
  }
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  const auto r = sc::sim::simulate(sc::sim::random_unit(1), p, cfg);
  ASSERT_EQ(r.intervals.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    double n[3], w[3];
    const double l = norm3(ups[i]);
    for (int k = 0; k < 3; ++k) n[k] = ups[i][k] / l;
    sc::sim::quat_rotate(r.intervals[i].q_end, n, w);
    EXPECT_NEAR(w[2], 1.0, 1e-12) << i;
  }
}

TEST(SimInversion, NoiseFreeCompensationGivesTruthEverywhere) {
  // Without noise and quantisation, the reference compensation with the truth must return the
  // true specific force and rate at every sample, during motions and across temperature
  // (thermal-style ramp with self-heating), up to rounding.
  sc::sim::Plan p = sc::sim::default_plan();
  p.initial_temp_degc = -10;
  p.self_heat_degc = 5;
  p.self_heat_tau_s = 30;
  p.segments.front().temp_end_degc = 85;  // ramp during the initial rest, beyond T_max = 85
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  cfg.sensor.temp_lsb_degc = 0;
  cfg.record_truth = true;
  cfg.rate_hz = 50;
  const sc_params_t truth = sc::sim::random_unit(77);
  const auto r = sc::sim::simulate(truth, p, cfg);
  ASSERT_EQ(r.truth_samples.size(), r.session.samples.size());
  double max_da = 0, max_dw = 0, max_rate = 0, tmin = 1e9, tmax = -1e9;
  for (std::size_t k = 0; k < r.session.samples.size(); ++k) {
    double a[3], w[3];
    const auto &ts = r.truth_samples[k];
    EXPECT_EQ(r.session.samples[k].temp_degc, ts.temp_degc);
    compensate(truth, r.session.samples[k], a, w);
    for (int i = 0; i < 3; ++i) {
      max_da = std::max(max_da, std::fabs(a[i] - ts.f_body_mps2[i]));
      max_dw = std::max(max_dw, std::fabs(w[i] - ts.w_body_rad_s[i]));
    }
    max_rate = std::max(max_rate, norm3(ts.w_body_rad_s));
    tmin = std::min(tmin, ts.temp_degc);
    tmax = std::max(tmax, ts.temp_degc);
    EXPECT_NEAR(norm3(ts.f_body_mps2), r.g_mps2, 1e-12);
  }
  EXPECT_LT(max_da, 1e-12);
  EXPECT_LT(max_dw, 1e-14);
  EXPECT_GT(max_rate, 1.0);  // the motions are there
  EXPECT_LT(tmin, -9);
  EXPECT_GT(tmax, 89);  // clamped in both the inversion and the compensation
}

TEST(SimInversion, NoisyStaticIntervalsGiveGravityAndEarthRate) {
  // With the default noise and integer quantisation, the mean compensated reading of each rest
  // matches |f| = g and the true (Earth) rate to within the noise: white noise averaged over the
  // interval plus the bias-instability / random-walk processes (a few x their Allan level).
  sc::sim::Config cfg;  // default noise, quantised
  cfg.seed = 5;
  cfg.lat_deg = 52;
  const sc_params_t truth = sc::sim::random_unit(5);
  const auto r = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  const sc::sim::NoiseModel nm = sc::sim::default_noise();
  for (std::size_t idx : r.rest_intervals) {
    const auto &it = r.intervals[idx];
    double sa[3] = {0, 0, 0}, sw[3] = {0, 0, 0};
    const std::size_t n = it.end - it.begin;
    ASSERT_GT(n, 100u);
    for (std::size_t k = it.begin; k < it.end; ++k) {
      double a[3], w[3];
      compensate(truth, r.session.samples[k], a, w);
      for (int i = 0; i < 3; ++i) {
        sa[i] += a[i];
        sw[i] += w[i];
      }
    }
    for (int i = 0; i < 3; ++i) {
      sa[i] /= double(n);
      sw[i] /= double(n);
    }
    // Bounds: 5 sigma of the white mean + the quantisation step / sqrt(12 n) + 3 x B.
    const double acc_tol = 5 * (nm.acc.white[0] * std::sqrt(cfg.rate_hz / double(n)) +
                                truth.acc.lsb_weight / std::sqrt(12.0 * double(n))) +
                           3 * nm.acc.bias_instability[0];
    const double gyr_tol = 5 * (nm.gyr.white[0] * std::sqrt(cfg.rate_hz / double(n)) +
                                truth.gyr.lsb_weight / std::sqrt(12.0 * double(n))) +
                           3 * nm.gyr.bias_instability[0];
    EXPECT_NEAR(norm3(sa), r.g_mps2, acc_tol) << "rest " << idx;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(sa[i], it.f_body_mps2[i], acc_tol) << "rest " << idx << " axis " << i;
      EXPECT_NEAR(sw[i], it.w_body_rad_s[i], gyr_tol) << "rest " << idx << " axis " << i;
    }
    // The tolerance is far below what a wrong inversion would give: 1 % of g, 0.1 deg/s.
    EXPECT_LT(acc_tol, 0.01 * r.g_mps2);
    EXPECT_LT(gyr_tol, 0.1 * kDeg);
  }
  // Raw values are integer counts.
  for (std::size_t k = 0; k < r.session.samples.size(); k += 97)
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(r.session.samples[k].acc[i], std::nearbyint(r.session.samples[k].acc[i]));
      EXPECT_EQ(r.session.samples[k].gyr[i], std::nearbyint(r.session.samples[k].gyr[i]));
    }
}

TEST(SimNoise, WhiteNoiseLevelMatchesDensity) {
  // White noise only, no quantisation: the per-sample std of the compensated static reading is
  // N * sqrt(rate) (M and scale ~1 change it by < 1.5 %).
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  for (int i = 0; i < 3; ++i) {
    cfg.noise.acc.white[i] = 1e-3;
    cfg.noise.gyr.white[i] = 1e-4;
  }
  cfg.rate_hz = 200;
  const sc_params_t truth = sc::sim::random_unit(9);
  const auto r = sc::sim::simulate(truth, sc::sim::static_plan(100), cfg);
  const auto &it = r.intervals[0];
  double s2a[3] = {0, 0, 0}, s2w[3] = {0, 0, 0};
  for (std::size_t k = it.begin; k < it.end; ++k) {
    double a[3], w[3];
    compensate(truth, r.session.samples[k], a, w);
    for (int i = 0; i < 3; ++i) {
      s2a[i] += (a[i] - it.f_body_mps2[i]) * (a[i] - it.f_body_mps2[i]);
      s2w[i] += (w[i] - it.w_body_rad_s[i]) * (w[i] - it.w_body_rad_s[i]);
    }
  }
  const double n = double(it.end - it.begin);
  for (int i = 0; i < 3; ++i) {
    // 20000 samples: the std estimate has a relative sigma of 0.5 %; 4 % covers M as well.
    EXPECT_NEAR(std::sqrt(s2a[i] / n), 1e-3 * std::sqrt(200.0), 0.04 * 1e-3 * std::sqrt(200.0));
    EXPECT_NEAR(std::sqrt(s2w[i] / n), 1e-4 * std::sqrt(200.0), 0.04 * 1e-4 * std::sqrt(200.0));
  }
}

TEST(SimNoise, BiasInstabilityAllanFloor) {
  // Bias instability only: the Allan deviation of a long static run has its maximum close to
  // 0.664 B (the GM sum is scaled to that). Sampled at 1 Hz to keep it quick (also under ASan);
  // the maximum lies between ~10 and ~2000 s.
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  const double B = 1e-3;
  cfg.noise.acc.bias_instability[0] = B;
  cfg.rate_hz = 1;
  const sc_params_t truth = sc::sim::random_unit(11);
  double worst_rel = 0;
  double best = 0;
  const int runs = 6;
  std::vector<double> avar(6, 0.0);
  const double taus[6] = {3, 10, 30, 100, 300, 1000};
  for (int run = 0; run < runs; ++run) {
    cfg.seed = 100 + std::uint64_t(run);
    const auto r = sc::sim::simulate(truth, sc::sim::static_plan(40000), cfg);
    std::vector<double> x;
    const auto &it = r.intervals[0];
    x.reserve(it.end - it.begin);
    for (std::size_t k = it.begin; k < it.end; ++k) {
      double a[3], w[3];
      compensate(truth, r.session.samples[k], a, w);
      // back to the sensor axis (M_a lower-triangular: x_b is the sensor x axis)
      x.push_back(a[0] - it.f_body_mps2[0]);
    }
    for (int ti = 0; ti < 6; ++ti) {
      const std::size_t m = std::size_t(taus[ti] * cfg.rate_hz);
      std::vector<double> means;
      for (std::size_t b = 0; b + m <= x.size(); b += m) {
        double s = 0;
        for (std::size_t k = b; k < b + m; ++k) s += x[k];
        means.push_back(s / double(m));
      }
      double acc = 0;
      for (std::size_t b = 1; b < means.size(); ++b)
        acc += 0.5 * (means[b] - means[b - 1]) * (means[b] - means[b - 1]);
      avar[std::size_t(ti)] += acc / double(means.size() - 1) / runs;
    }
  }
  for (int ti = 0; ti < 6; ++ti) best = std::max(best, std::sqrt(avar[std::size_t(ti)]));
  worst_rel = std::fabs(best / (0.664 * B * truth.acc.m[0][0]) - 1);
  std::printf("Allan maximum %.4g, 0.664 B = %.4g\n", best, 0.664 * B * truth.acc.m[0][0]);
  EXPECT_LT(worst_rel, 0.25) << "Allan maximum " << best << " vs 0.664 B = " << 0.664 * B;
}

TEST(SimDeterminism, SameSeedSameSessionOtherSeedOther) {
  sc::sim::Config cfg;
  cfg.seed = 42;
  const sc_params_t truth = sc::sim::random_unit(42);
  const auto a = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  const auto b = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  ASSERT_EQ(a.session.samples.size(), b.session.samples.size());
  EXPECT_EQ(std::memcmp(a.session.samples.data(), b.session.samples.data(),
                        a.session.samples.size() * sizeof(sc::Sample)),
            0);
  cfg.seed = 43;
  const auto c = sc::sim::simulate(truth, sc::sim::default_plan(), cfg);
  std::size_t differ = 0;
  for (std::size_t k = 0; k < a.session.samples.size(); ++k)
    differ += a.session.samples[k].acc[0] != c.session.samples[k].acc[0];
  EXPECT_GT(differ, a.session.samples.size() / 4);
  // 50 s initial rest + 18 x 1.5 s motions + 6 x (2.5 + 3 + 3.5) s rests at 100 Hz.
  EXPECT_EQ(a.session.samples.size(), 13100u);
}

TEST(SimPlan, ThermalPlanSpansTheTemperatures) {
  const sc::sim::Plan p = sc::sim::thermal_plan();
  EXPECT_GT(p.duration_s(), 50 * 60.0);
  EXPECT_LT(p.duration_s(), 62 * 60.0);
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  cfg.rate_hz = 2;  // cheap: only the temperatures and the rests matter here
  const auto r = sc::sim::simulate(sc::sim::random_unit(1), p, cfg);
  std::set<long> plateaus;
  for (std::size_t idx : r.rest_intervals) {
    const auto &it = r.intervals[idx];
    if (std::fabs(it.temp_begin_degc - it.temp_end_degc) < 1e-9)
      plateaus.insert(std::lround(it.temp_begin_degc));
  }
  EXPECT_EQ(plateaus, (std::set<long>{-20, 0, 25, 50, 70}));
}

TEST(SimPlanJson, RoundTripAndErrors) {
  const sc::sim::Plan p = sc::sim::thermal_plan({10, 40}, 5, 20);
  const nlohmann::json j = sc::sim::plan_to_json(p);
  const sc::sim::Plan q = sc::sim::plan_from_json(j);
  EXPECT_EQ(sc::sim::plan_to_json(q), j);
  EXPECT_EQ(q.segments.size(), p.segments.size());

  auto bad = [](const char *text, const char *expect) {
    try {
      sc::sim::plan_from_json(nlohmann::json::parse(text), "p.json");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const sc::Error &e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  bad(R"({"segments": [{"rest_s": 1}]})", "schema");
  bad(R"({"schema": "strapcal-plan/1", "segments": []})", "segments");
  bad(R"({"schema": "strapcal-plan/1", "segments": [{"rest_s": 0}]})", "segments[0]: duration");
  bad(R"({"schema": "strapcal-plan/1", "segments": [{"rest_s": 1, "foo": 2}]})", "unknown key");
  bad(R"({"schema": "strapcal-plan/1", "segments": [{"face_up": [0,0,0], "duration_s": 1}]})",
      "zero");
  bad(R"({"schema": "strapcal-plan/1", "segments": [{"rotate": {"axis": [1,0,0]}, "duration_s": 1}]})",
      "angle_deg");
  bad(R"({"schema": "strapcal-plan/1", "segments": [{"face_up": [0,0,1]}]})", "duration_s");
  bad(R"({"schema": "strapcal-plan/1", "segments": [{"rest_s": 1, "rotate": {}}]})", "exactly one");
}

TEST(SimRotate, RotateSegmentIntegratesToItsAngle) {
  // A 'rotate' leg of 120 deg about a skew body axis: the true rate integrates (trapezoid on a
  // fine grid) to the angle, and the end attitude is q0 * q(axis, angle).
  sc::sim::Plan p;
  sc::sim::Segment s;
  s.kind = sc::sim::Segment::Kind::Rotate;
  s.axis[0] = 1;
  s.axis[1] = -2;
  s.axis[2] = 0.5;
  s.angle_deg = 120;
  s.duration_s = 2;
  p.segments.push_back(s);
  sc::sim::Segment rst;
  rst.duration_s = 0.1;
  p.segments.push_back(rst);
  sc::sim::Config cfg;
  cfg.noise = sc::sim::no_noise();
  cfg.record_truth = true;
  cfg.rate_hz = 2000;
  cfg.lat_deg = 90;  // Earth rate along world z
  const auto r = sc::sim::simulate(sc::sim::random_unit(1), p, cfg);
  const auto &leg = r.intervals[0];
  double ang = 0;
  for (std::size_t k = leg.begin + 1; k < leg.end; ++k) {
    const double *w0 = r.truth_samples[k - 1].w_body_rad_s, *w1 = r.truth_samples[k].w_body_rad_s;
    double d0 = 0, d1 = 0;
    for (int i = 0; i < 3; ++i) {
      d0 += w0[i] * leg.axis_body[i];
      d1 += w1[i] * leg.axis_body[i];
    }
    ang += 0.5 * (d0 + d1) / cfg.rate_hz;
  }
  // The Earth-rate share over 2 s is < 1.5e-4 rad, the end-sample effect (zero rate) ~ 0.
  EXPECT_NEAR(ang, 120 * kDeg, 2e-4);
  EXPECT_NEAR(leg.angle_rad, 120 * kDeg, 1e-12);
}

}  // namespace
